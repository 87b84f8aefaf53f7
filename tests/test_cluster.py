"""`robograde grade --scheduler`: a real Dask scheduler and workers on loopback.

The cluster is started here as a course would start it (`dask scheduler`, `dask worker
--nthreads 1`), as separate processes. Its workers hold a *different* course secret from the
client's: equal seeds and scores then show that the client, not the worker, chose them.
"""
import csv
import json
import os
import socket
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# Its module-scoped fixtures are built once: under xdist (make test) the file runs on one worker.
pytestmark = pytest.mark.xdist_group("cluster")
VENV_BIN = Path(sys.executable).parent
PARTLY_WRONG_IK = ROOT / "tests" / "partly_wrong_ik"     # examples/ik/partly_wrong's bugs, graded faster

ADDER_LAB = {
    "lab.toml": 'title = "Adding numbers"\nmodule = "adder"\nfunctions = ["add"]\n'
                "[limits]\ncall_seconds = 2\nscenario_seconds = 5\n",
    "scenarios.py": '''
from autograder.lab.scenario import Verdict, expect_scalar, scenario


@scenario(points=4)
def adds(ctx):
    """add(1, 2) is 3"""
    got = expect_scalar(ctx.student.add(1, 2), "add")
    return Verdict(float(got == 3), f"add(1, 2) = {got}")
''',
    "hidden.py": '''
from autograder.lab.scenario import Verdict, expect_scalar, scenario


@scenario(points=6)
def hidden_adds(ctx):
    """add on hidden numbers"""
    a, b = (float(x) for x in ctx.rng.uniform(-9, 9, 2))
    got = expect_scalar(ctx.student.add(a, b), "add")
    return Verdict(float(abs(got - a - b) < 1e-9), f"add({a:.3f}, {b:.3f}) = {got:.3f}")
''',
}
GOOD_ADDER = "def add(a, b):\n    return a + b\n"


def free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def wait_for_port(port, process, seconds=60):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        assert process.poll() is None, "the Dask scheduler exited"
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            time.sleep(0.2)
    raise AssertionError(f"nothing listens on port {port}")


@pytest.fixture(scope="module")
def assignments(tmp_path_factory):
    """The real labs plus the tiny adder lab, as both the client and the workers see them."""
    root = tmp_path_factory.mktemp("assignments")
    for lab in (ROOT / "assignments").iterdir():
        if (lab / "lab.toml").is_file():
            (root / lab.name).symlink_to(lab)
    for name, text in ADDER_LAB.items():
        (root / "adder").mkdir(exist_ok=True)
        (root / "adder" / name).write_text(text)
    return root


@pytest.fixture(scope="module")
def scheduler(assignments, tmp_path_factory):
    """tcp://127.0.0.1:PORT of a running scheduler with two single-threaded workers."""
    port = free_port()
    logs = tmp_path_factory.mktemp("dask-logs")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "ROBOGRADE_ASSIGNMENTS": str(assignments),
           "ROBOGRADE_SECRET": "the-workers-do-not-know-the-course-secret"}
    started = []
    try:
        started.append(subprocess.Popen(
            [VENV_BIN / "dask", "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            env=env, stdout=subprocess.DEVNULL, stderr=open(logs / "scheduler.log", "w")))
        wait_for_port(port, started[0])
        address = f"tcp://127.0.0.1:{port}"
        started.append(subprocess.Popen(
            [VENV_BIN / "dask", "worker", address, "--nworkers", "2", "--nthreads", "1",
             "--host", "127.0.0.1", "--no-dashboard"],
            env=env, cwd=logs, stdout=subprocess.DEVNULL, stderr=open(logs / "worker.log", "w")))
        wait_for_workers(address, 2)
        yield address
    finally:
        for process in reversed(started):
            process.terminate()
        for process in started:
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()


def wait_for_workers(address, count, seconds=120):
    from distributed import Client
    with Client(address, timeout="30s") as client:
        client.wait_for_workers(count, timeout=seconds)


def robograde(*args, assignments):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "ROBOGRADE_ASSIGNMENTS": str(assignments)}
    return subprocess.run([sys.executable, "-m", "autograder.cli", *map(str, args)], capture_output=True,
                          text=True, cwd=ROOT, env=env, timeout=900)


def grades(out):
    return list(csv.DictReader((out / "grades.csv").open()))


def seeds(out, name):
    return [s["seed"] for s in json.loads((out / name / "grading.json").read_text())["scenarios"]]


def test_ik_on_the_cluster_scores_exactly_as_the_local_run(assignments, scheduler, tmp_path):
    folder = tmp_path / "class"
    for example, source in (("partly_wrong", PARTLY_WRONG_IK), ("crashing", ROOT / "examples" / "ik" / "crashing")):
        (folder / example).mkdir(parents=True)
        (folder / example / "ik.py").write_text((source / "ik.py").read_text())
    (folder / "syntax").mkdir()
    (folder / "syntax" / "ik.py").write_text("def forward_kinematics(q, lengths)\n    pass\n")
    (folder / "nofile").mkdir()
    (folder / "nofile" / "notes.txt").write_text("forgot it")
    with zipfile.ZipFile(folder / "zipped.zip", "w") as archive:
        archive.write(PARTLY_WRONG_IK / "ik.py", "zipped/ik.py")
    local = robograde("grade", "ik", folder, "--out", tmp_path / "local", "--jobs", "2", assignments=assignments)
    assert local.returncode == 0, local.stderr
    remote = robograde("grade", "ik", folder, "--out", tmp_path / "remote", "--scheduler", scheduler,
                       assignments=assignments)
    assert remote.returncode == 0, remote.stderr
    assert grades(tmp_path / "remote") == grades(tmp_path / "local")
    # each raises somewhere (partly_wrong's atan(y / x) on the y axis), or does not import
    assert {r["status"] for r in grades(tmp_path / "local")} == {"failed"}
    for name in ("partly_wrong", "zipped", "syntax"):
        assert seeds(tmp_path / "remote", name) == seeds(tmp_path / "local", name)
        pictures = (tmp_path / "remote" / name / "report.html").read_text().count("data:image/png")
        assert pictures == (tmp_path / "local" / name / "report.html").read_text().count("data:image/png")
        assert pictures >= 7 or name == "syntax"        # every public scenario, hidden ones that lost
    assert (tmp_path / "remote" / "canvas.csv").read_text() == (tmp_path / "local" / "canvas.csv").read_text()
    assert "zipped" in (tmp_path / "remote" / "summary.html").read_text()


def test_a_rerun_on_the_cluster_resumes_and_regrades_only_what_changed(assignments, scheduler, tmp_path):
    folder = tmp_path / "class"
    for name in ("alice", "bob"):
        (folder / name).mkdir(parents=True)
        (folder / name / "adder.py").write_text(GOOD_ADDER)
    out = tmp_path / "out"
    first = robograde("grade", "adder", folder, "--out", out, "--scheduler", scheduler, assignments=assignments)
    assert first.returncode == 0, first.stderr
    assert [r["total"] for r in grades(out)] == ["10", "10"]
    (folder / "bob" / "adder.py").write_text("def add(a, b):\n    return a - b\n")
    again = robograde("grade", "adder", folder, "--out", out, "--scheduler", scheduler, assignments=assignments)
    assert again.returncode == 0, again.stderr
    assert "alice: unchanged, kept" in again.stderr and "bob: unchanged" not in again.stderr
    assert {r["name"]: r["total"] for r in grades(out)} == {"alice": "10", "bob": "0"}


def test_a_worker_with_another_lab_version_stops_the_batch_in_one_line(assignments, scheduler, tmp_path):
    changed = tmp_path / "assignments"
    (changed / "adder").mkdir(parents=True)
    for name, text in ADDER_LAB.items():
        (changed / "adder" / name).write_text(text.replace("add(1, 2) is 3", "add(1, 2) makes 3"))
    (tmp_path / "class" / "alice").mkdir(parents=True)
    (tmp_path / "class" / "alice" / "adder.py").write_text(GOOD_ADDER)
    run = robograde("grade", "adder", tmp_path / "class", "--out", tmp_path / "out", "--scheduler", scheduler,
                    assignments=changed)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines()[-1].startswith("robograde: a Dask worker has another version of lab adder")


def test_an_unreachable_scheduler_is_one_line(assignments, tmp_path):
    (tmp_path / "class" / "alice").mkdir(parents=True)
    (tmp_path / "class" / "alice" / "adder.py").write_text(GOOD_ADDER)
    run = robograde("grade", "adder", tmp_path / "class", "--out", tmp_path / "out",
                    "--scheduler", f"tcp://127.0.0.1:{free_port()}", assignments=assignments)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines()[-1].startswith("robograde: cannot reach the Dask scheduler at tcp://127.0.0.1:")
    assert not (tmp_path / "out" / "alice").exists()


def test_the_course_secret_is_not_sent_with_a_task(assignments, monkeypatch):
    """The arguments of a Dask task: a zip, the submission's seeds and the lab's fingerprint."""
    monkeypatch.setenv("ROBOGRADE_ASSIGNMENTS", str(assignments))
    from autograder.batch.cluster import prepare
    from autograder.lab.discovery import load_lab
    from autograder.batch.work import lab_fingerprint
    import tempfile
    lab = load_lab("adder")
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "class" / "alice").mkdir(parents=True)
        (Path(tmp) / "class" / "alice" / "adder.py").write_text(GOOD_ADDER)
        kind, (key, args) = prepare(lab, "alice", Path(tmp) / "class" / "alice", Path(tmp) / "out",
                                    "s3cret-value", lab_fingerprint(lab), False)
    assert kind == "submit"
    assert "s3cret-value" not in repr(args)
    assert set(args[3]) == {"adds", "hidden_adds"}
