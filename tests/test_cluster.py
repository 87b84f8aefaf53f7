"""`robograde grade --scheduler`: a real Dask scheduler and workers on loopback.

The cluster is started here as a course would start it (`dask scheduler`, `dask worker
--nthreads 1`), as separate processes. Its workers hold a *different* course secret from the
client's: equal seeds and scores then show that the client, not the worker, chose them.
"""
import csv
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest
from process_tree import children, descendants, still_running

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
# The adder lab with limits that let a submission sleep through a batch's stop.
SLEEPY_LAB = {"lab.toml": ADDER_LAB["lab.toml"].replace("Adding numbers", "Adding slowly")
              .replace("call_seconds = 2", "call_seconds = 100").replace("scenario_seconds = 5", "scenario_seconds = 100"),
              "scenarios.py": ADDER_LAB["scenarios.py"]}
SLEEPY_ADDER = "import time\n\ndef add(a, b):\n    time.sleep(90)\n    return a + b\n"
CLUSTER = {}     # "workers": the pid of `dask worker` (its worker processes run below it)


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
    for lab, files in (("adder", ADDER_LAB), ("sleepy", SLEEPY_LAB)):
        (root / lab).mkdir()
        for name, text in files.items():
            (root / lab / name).write_text(text)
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
        CLUSTER["workers"] = started[1].pid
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




def sleepy_class(folder, sleepers):
    for name in ("alice", *sleepers):
        (folder / name).mkdir(parents=True)
        (folder / name / "adder.py").write_text(GOOD_ADDER if name == "alice" else SLEEPY_ADDER)
    return folder


def test_a_cluster_batch_names_what_is_still_grading(assignments, scheduler, tmp_path, monkeypatch):
    import io
    from autograder.batch.grading import grade_batch
    from autograder.lab.discovery import load_lab
    monkeypatch.setenv("ROBOGRADE_ASSIGNMENTS", str(assignments))
    folder = sleepy_class(tmp_path / "class", ["bob"])
    (folder / "bob" / "adder.py").write_text(SLEEPY_ADDER.replace("sleep(90)", "sleep(4)"))
    log = io.StringIO()
    grade_batch(load_lab("sleepy"), folder, tmp_path / "out", progress_stream=log, scheduler=scheduler,
                slow_seconds=1)
    lines = log.getvalue().splitlines()
    assert "[1/2] alice: 4/4 graded" in lines and "[2/2] bob: 4/4 graded" in lines, lines
    slow = [line for line in lines if line.startswith("  still grading")]
    assert any(re.search(r"bob \(([2-9]|\d\d+) s\)", line) for line in slow), lines   # named again as it runs on
    assert lines.index("[2/2] bob: 4/4 graded") > lines.index(slow[0])
    assert not [line for line in lines[lines.index("[2/2] bob: 4/4 graded"):] if "still grading" in line]


def grading_servers(pid):
    """{pid: its descendants} of the grading processes (cluster.GradingServer) below pid."""
    servers = {}
    for child in descendants(pid):
        try:
            command = Path(f"/proc/{child}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"autograder.batch.cluster" in command:
            servers[child] = descendants(child)
    return servers


def test_a_signal_stops_a_cluster_batch_and_ends_its_grading_on_the_workers(assignments, scheduler, tmp_path):
    folder = sleepy_class(tmp_path / "class", ["bob", "carol", "dave"])
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "ROBOGRADE_ASSIGNMENTS": str(assignments)}
    batch = subprocess.Popen([sys.executable, "-m", "autograder.cli", "grade", "sleepy", folder, "--out", out,
                              "--scheduler", scheduler], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, cwd=ROOT, env=env, start_new_session=True)
    head = []
    for line in batch.stderr:
        head.append(line)
        if "alice: 4/4" in line:
            break
    else:
        raise AssertionError("".join(head))
    for _ in range(100):            # both Dask workers grading a sleeper: a server with a worker below it
        busy = {server: below for server, below in grading_servers(CLUSTER["workers"]).items() if below}
        if len(busy) == 2:
            break
        time.sleep(0.1)
    assert len(busy) == 2, "each Dask worker grades a sleeper in a grading process of its own"
    ours = set(busy) | {pid for below in busy.values() for pid in below}
    # The cluster's own: `dask worker` and the worker processes right below it (what runs below
    # those comes and goes: grading processes, their forks before exec).
    cluster = {CLUSTER["workers"], *children(CLUSTER["workers"])} - ours
    assert len(cluster) >= 3, "dask worker and its two worker processes"
    os.killpg(batch.pid, signal.SIGINT)            # Ctrl-C: the terminal's whole process group
    try:
        rest = batch.communicate(timeout=30)[1]    # each sleeper would take 90 s
    except subprocess.TimeoutExpired:
        batch.kill()
        raise AssertionError("the cluster batch did not stop on SIGINT")
    stderr = "".join(head) + rest
    assert batch.returncode == 130, stderr
    assert "1 of 4 submissions finished" in stderr and "Traceback" not in stderr
    assert {r["name"]: r["total"] for r in grades(out)} == {"alice": "4"}
    assert "Interrupted" in (out / "summary.html").read_text()
    for _ in range(100):
        if not still_running(ours):
            break
        time.sleep(0.1)
    assert still_running(ours) == []                                # no grading of ours goes on
    assert set(still_running(cluster)) == cluster                   # the cluster's own processes do
