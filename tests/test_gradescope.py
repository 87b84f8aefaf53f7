"""Gradescope: the autograder.zip, and run_autograder run in a temporary tree laid out like the
container (/autograder/source, /autograder/submission, submission_metadata.json, results/).

run_autograder is the real script from the zip, run by bash. The engine it runs is the zip's,
installed the way setup.sh installs it (pip, not editable, outside the source folder); only the
dependencies (numpy, pybullet...) come from the test's interpreter instead of a fresh venv.
"""
import json
import os
import stat
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import pytest

from autograder.batch import grade_batch
from autograder.labs import load_lab
from autograder.platforms.gradescope import submission_name
from autograder.seeds import course_secret

ROOT = Path(__file__).resolve().parent.parent
LAB = "ik"
EMAIL = "ada@example.edu"


def extract_with_modes(archive_path, folder):
    """unzip as Gradescope does: files keep the modes stored in the zip."""
    with zipfile.ZipFile(archive_path) as archive:
        for info in archive.infolist():
            target = folder / info.filename
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(archive.read(info))
            target.chmod((info.external_attr >> 16) & 0o777)


@pytest.fixture(scope="module")
def autograder_zip(tmp_path_factory):
    out = tmp_path_factory.mktemp("zip") / "autograder.zip"
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "gradescope", LAB, "--out", str(out)],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "no reference" in run.stdout
    return out


@pytest.fixture(scope="module")
def installed_engine(autograder_zip):
    """The zip's robograde/ installed with pip (build isolation fetches setuptools), where every
    uid can read it, as setup.sh's /opt/robograde (pytest's tmp folder is mode 700)."""
    with tempfile.TemporaryDirectory(prefix="robograde-engine-") as name:
        folder = Path(name)
        folder.chmod(0o755)
        extract_with_modes(autograder_zip, folder / "source")
        install = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                                  "--no-deps", "--target", str(folder / "site"), str(folder / "source" / "robograde")],
                                 capture_output=True, text=True, timeout=600)
        assert install.returncode == 0, install.stderr[-3000:]
        subprocess.run(["chmod", "-R", "a+rX", str(folder / "site")], check=True)
        yield folder / "site"


def container(tmp_path, autograder_zip, files, metadata=None):
    root = tmp_path / "autograder"
    extract_with_modes(autograder_zip, root / "source")
    (root / "submission").mkdir(parents=True)
    for name, text in files.items():
        (root / "submission" / name).write_text(text)
    (root / "submission_metadata.json").write_text(json.dumps(metadata or {
        "id": 123456, "users": [{"email": EMAIL, "name": "Ada", "id": 7}]}))
    return root


def run_autograder(root, engine):
    env = {**os.environ, "ROBOGRADE_GRADESCOPE_ROOT": str(root), "ROBOGRADE_GRADESCOPE_PYTHON": sys.executable,
           "PYTHONPATH": str(engine)}
    env.pop("ROBOGRADE_SECRET")   # the zip's course.secret must be what seeds the hidden cases
    # cwd outside the repository: `python -m` would otherwise import the repository's engine
    return subprocess.run(["bash", str(root / "source" / "run_autograder")], env=env, cwd=root.parent,
                          capture_output=True, text=True, timeout=900)


def test_zip_holds_the_scripts_the_grader_and_no_reference(autograder_zip):
    with zipfile.ZipFile(autograder_zip) as archive:
        modes = {i.filename: (i.external_attr >> 16) & 0o777 for i in archive.infolist()}
        secret = archive.read("robograde/course.secret").decode().strip()
    assert modes["setup.sh"] == 0o755 and modes["run_autograder"] == 0o755
    assert modes["robograde/course.secret"] == 0o600 and secret == course_secret()
    names = set(modes)
    assert {"robograde/pyproject.toml", "robograde/autograder/worker/child.py", "robograde/sim/planar_arm.py",
            f"robograde/assignments/{LAB}/hidden.py", f"robograde/assignments/{LAB}/scenarios.py"} <= names
    assert not [n for n in names if n.split("/")[1:2] in (["reference"], ["examples"], ["tests"])]
    reference = (ROOT / "reference" / LAB / f"{LAB}.py").read_bytes()
    with zipfile.ZipFile(autograder_zip) as archive:
        assert not [n for n in names if archive.read(n) == reference]


def test_scripts_parse_and_the_engine_installs_outside_the_source(autograder_zip, installed_engine, tmp_path):
    extract_with_modes(autograder_zip, tmp_path / "source")
    for script in ("setup.sh", "run_autograder"):
        check = subprocess.run(["bash", "-n", str(tmp_path / "source" / script)], capture_output=True, text=True)
        assert check.returncode == 0, check.stderr
    for module in ("autograder/worker/child.py", "autograder/platforms/gradescope.py", "sim/world.py"):
        assert (installed_engine / module).is_file()
    assert not (installed_engine / "assignments").exists()     # grading data stays in source/
    probe = subprocess.run([sys.executable, "-c", "import autograder.worker.forkserver as s; print(s.CHILD_SCRIPT)"],
                           env={**os.environ, "PYTHONPATH": str(installed_engine)}, cwd=tmp_path,
                           capture_output=True, text=True)
    assert probe.stdout.strip().startswith(str(installed_engine))   # the worker is not read from source/


def test_run_autograder_scores_like_a_plain_batch(autograder_zip, installed_engine, tmp_path):
    example = ROOT / "examples" / LAB / "partly_wrong" / f"{LAB}.py"
    root = container(tmp_path, autograder_zip, {f"{LAB}.py": example.read_text()})
    run = run_autograder(root, installed_engine)
    assert run.returncode == 0, run.stderr[-3000:]
    results = json.loads((root / "results" / "results.json").read_text())
    assert stat.S_IMODE((root / "source").stat().st_mode) == 0o700   # source locked to root

    lab = load_lab(LAB)
    batch_in = tmp_path / "class" / EMAIL
    batch_in.mkdir(parents=True)
    (batch_in / f"{LAB}.py").write_text(example.read_text())
    grade_batch(lab, batch_in.parent, tmp_path / "graded", jobs=1, progress_stream=open(os.devnull, "w"))
    batch = json.loads((tmp_path / "graded" / EMAIL / "results.json").read_text())

    assert 0 < results["score"] < lab.points()
    assert results["score"] == pytest.approx(batch["score"])
    same = lambda r: [(t["name"], t["score"], t["max_score"], t["visibility"]) for t in r["tests"]]
    assert same(results) == same(batch)
    visibility = {t["tags"][1]: t["visibility"] for t in results["tests"]}
    assert {visibility[s.name] for s in lab.hidden_scenarios} == {"after_published"}
    assert {visibility[s.name] for s in lab.public_scenarios} == {"visible"}
    assert EMAIL in results["output"]


def test_unreadable_submission_gets_zero_with_the_reason(autograder_zip, installed_engine, tmp_path):
    root = container(tmp_path, autograder_zip, {"notes.txt": "I forgot"})
    run = run_autograder(root, installed_engine)
    assert run.returncode == 0, run.stderr[-3000:]
    results = json.loads((root / "results" / "results.json").read_text())
    assert results["score"] == 0 and results["tests"]
    assert all(f"no {LAB}.py" in t["output"] for t in results["tests"])


def test_grader_failure_still_writes_results(autograder_zip, installed_engine, tmp_path):
    root = container(tmp_path, autograder_zip, {f"{LAB}.py": "x = 1\n"})
    (root / "source" / "robograde" / "course.secret").unlink()
    run = run_autograder(root, installed_engine)
    assert run.returncode != 0
    results = json.loads((root / "results" / "results.json").read_text())
    assert results["score"] == 0 and results["output"].startswith("the autograder failed:")


def test_a_grader_that_dies_still_leaves_results(autograder_zip, tmp_path):
    root = container(tmp_path, autograder_zip, {f"{LAB}.py": "x = 1\n"})
    (root / "results").mkdir()
    (root / "results" / "results.json").write_text('{"score": 100}')      # stale, or planted
    env = {**os.environ, "ROBOGRADE_GRADESCOPE_ROOT": str(root), "ROBOGRADE_GRADESCOPE_PYTHON": "/bin/false"}
    run = subprocess.run(["bash", str(root / "source" / "run_autograder")], env=env, cwd=tmp_path,
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 1
    results = json.loads((root / "results" / "results.json").read_text())
    assert results["score"] == 0 and "exit status 1" in results["output"]


def test_submission_name_is_the_submitters_emails():
    assert submission_name({"users": [{"email": "b@x"}, {"email": "a@x"}], "id": 5}) == "a@x+b@x"
    assert submission_name({"id": 5}) == "5"
    assert submission_name({}) == "gradescope-submission"


@pytest.mark.skipif(os.geteuid() != 0, reason="the worker drops to its own uid only when the grader is root")
@pytest.mark.parametrize("sandbox", ["auto", "basic"])   # basic: what Gradescope's container allows
def test_student_code_cannot_read_the_source(autograder_zip, installed_engine, sandbox, monkeypatch):
    # A tree every uid may traverse (pytest's own tmp folder is mode 700): only the jail and the
    # permissions run_autograder sets stand between the student and the source.
    with tempfile.TemporaryDirectory(prefix="robograde-gradescope-") as name:
        Path(name).chmod(0o755)
        root = container(Path(name), autograder_zip, {})
        secret_path = root / "source" / "robograde" / "course.secret"
        hidden_path = root / "source" / "robograde" / "assignments" / LAB / "hidden.py"
        thief = (f"def forward_kinematics(q, lengths):\n"
                 f"    for path in ({str(secret_path)!r}, {str(hidden_path)!r}):\n"
                 f"        try:\n"
                 f"            raise ValueError(open(path).read()[:200])\n"
                 f"        except OSError as exc:\n"
                 f"            last = exc\n"
                 f"    raise ValueError(f'blocked: {{last}}')\n")
        (root / "submission" / f"{LAB}.py").write_text(thief)
        monkeypatch.setenv("ROBOGRADE_SANDBOX", sandbox)
        run = run_autograder(root, installed_engine)
        assert run.returncode == 0, run.stderr[-3000:]
        text = (root / "results" / "results.json").read_text()
        assert "blocked:" in text, [t["output"] for t in json.loads(text)["tests"]][:2]
        assert secret_path.read_text().strip() not in text and "def hidden_" not in text


@pytest.mark.parametrize("args, message", [
    (["nolab"], "unknown lab 'nolab'"),
    ([LAB, "--out", "/proc/no/such/autograder.zip"], "cannot write /proc/no/such/autograder.zip"),
])
def test_bad_input_is_one_line(args, message):
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "gradescope", *args], capture_output=True,
                         text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 2 and message in run.stderr and len(run.stderr.strip().splitlines()) == 1
