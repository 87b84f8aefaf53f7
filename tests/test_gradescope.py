"""Gradescope: the autograder.zip, run_autograder run in a temporary tree laid out like the
container (/autograder/source, /autograder/submission, submission_metadata.json, results/), and
the results.json a student sees: no hidden score or total before publication, HTML tests with
their pictures within Gradescope's budget, the student's text escaped.

run_autograder is the real script from the zip, run by bash. The engine it runs is the zip's,
installed the way setup.sh installs it (pip, not editable, outside the source folder); only the
dependencies (numpy, pybullet...) come from the test's interpreter instead of a fresh venv.
"""
import base64
import io
import json
import math
import os
import re
import stat
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import replace
from html.parser import HTMLParser
from pathlib import Path
from types import SimpleNamespace

import jsonschema
import numpy as np
import pytest
from markupsafe import escape
from PIL import Image

from bench.bench import extract_with_modes   # unzip as Gradescope does

from autograder.report import outputs
from autograder.batch.grading import grade_batch
from autograder.lab.discovery import load_lab
from autograder.grade.pipeline import grade_submission
from autograder.platforms import gradescope, gradescope_results
from autograder.grade.result import SubmissionResult
from autograder.platforms.gradescope import submission_name, write_results
from autograder.grade.seeds import course_secret

ROOT = Path(__file__).resolve().parent.parent
# Its module-scoped fixtures are built once: under xdist (make test) the file runs on one worker.
pytestmark = pytest.mark.xdist_group("gradescope")
LAB = "ik"
EMAIL = "ada@example.edu"
PARTLY_WRONG = ROOT / "tests" / "partly_wrong_ik"     # examples/ik/partly_wrong's bugs, graded faster
# Every file of the engine that is not a module: its templates, which a zip and a non-editable
# install (pyproject's package data) must hold.
# The engine's templates: package data the grader reads (robograde new's example lab, which
# holds a solution, is never shipped).
TEMPLATES = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "autograder").rglob("*")
                   if p.is_file() and p.suffix not in (".py", ".pyc") and "__pycache__" not in p.parts
                   and "new_lab" not in p.parts)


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


# Gradescope's documented results.json fields (GRADESCOPE_SPECS in autograder/platforms/gradescope_results.py)
SPEC_TOP_KEYS = {"score", "execution_time", "output", "output_format", "test_output_format", "test_name_format",
                 "visibility", "stdout_visibility", "extra_data", "tests", "leaderboard"}
SPEC_TEST_KEYS = {"score", "max_score", "status", "name", "name_format", "number", "output", "output_format",
                  "tags", "visibility", "extra_data"}
SPEC_FORMATS = {"text", "simple_format", "html", "md", "ansi"}
SPEC_VISIBILITIES = {"hidden", "after_due_date", "after_published", "visible"}
_FORMAT = {"enum": sorted(SPEC_FORMATS)}
_VISIBILITY = {"enum": sorted(SPEC_VISIBILITIES)}
# results.json as Gradescope's autograder specifications document it (GRADESCOPE_SPECS), closed
# to fields they do not name; our own rules (no top-level score, ...) are asserted beside it.
RESULTS_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "type": "object",
    "additionalProperties": False,
    "properties": {
        "score": {"type": "number"},
        "execution_time": {"type": "number", "minimum": 0},
        "output": {"type": "string"},
        "output_format": _FORMAT,
        "test_output_format": _FORMAT,
        "test_name_format": _FORMAT,
        "visibility": _VISIBILITY,
        "stdout_visibility": _VISIBILITY,
        "extra_data": {"type": "object"},
        "tests": {"type": "array", "items": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "score": {"type": "number"},
                "max_score": {"type": "number"},
                "status": {"enum": ["passed", "failed"]},
                "name": {"type": "string"},
                "name_format": _FORMAT,
                "number": {"type": "string"},
                "output": {"type": "string"},
                "output_format": _FORMAT,
                "tags": {"type": "array", "items": {"type": "string"}},
                "visibility": _VISIBILITY,
                "extra_data": {"type": "object"},
            },
        }},
        "leaderboard": {"type": "array", "items": {
            "type": "object",
            "required": ["name", "value"],
            "properties": {"name": {"type": "string"}, "value": {"type": ["number", "string"]},
                           "order": {"enum": ["asc", "desc"]}},
        }},
    },
    "anyOf": [{"required": ["score"]},
              {"required": ["tests"], "properties": {"tests": {"items": {"required": ["score"]}}}}],
}
DATA_URI = re.compile(r"data:image/[a-z]+;base64,[A-Za-z0-9+/=]*")


def visible_before_publication(results):
    """Every string and number of results.json a student sees before grades are published: the
    top level and the tests whose visibility (their own, else the top level's) is "visible",
    with the pictures' data URIs cut out (base64 can spell anything)."""
    found = []

    def walk(value):
        if isinstance(value, dict):
            for item in value.values():
                walk(item)
        elif isinstance(value, list):
            for item in value:
                walk(item)
        elif isinstance(value, str):
            found.append(DATA_URI.sub("", value))
        elif isinstance(value, (int, float)):
            found.append(repr(value))

    default = results.get("visibility", "visible")
    walk({key: value for key, value in results.items() if key != "tests"})
    walk([t for t in results["tests"] if t.get("visibility", default) == "visible"])
    return found


def assert_reveals_no_hidden_score(results, result):
    """results (results.json) shows no hidden scenario, no hidden score (those that are not
    whole numbers, which any count could spell), their sum or the total, in any spelling."""
    assert "score" not in results and results["stdout_visibility"] == "hidden"
    hidden = [e for e in result.scenarios if e.hidden]
    secrets = [result.score, sum(e.score for e in hidden), *(e.score for e in hidden)]
    spellings = {spell(x) for x in secrets if x != round(x)
                 for spell in ("{:g}".format, "{:.1f}".format, "{:.2f}".format, "{:.3f}".format, lambda x: str(round(x, 4)), repr)}
    text = "\n".join(visible_before_publication(results))
    for spelling in spellings:
        assert not re.search(rf"(?<![\d.]){re.escape(spelling)}(?!\d)", text), spelling
    assert not re.search(rf"/\s*{result.max_score:g}(?!\d)", text)     # "x/100": a total
    for entry in hidden:
        assert entry.title not in text and entry.name not in text


def image_sources(output):
    return re.findall(r'<img alt="[^"]*" src="([^"]*)">', output)


def picture(uri):
    image = Image.open(io.BytesIO(base64.b64decode(uri.partition(";base64,")[2])))
    image.load()
    return image


def test_zip_holds_the_scripts_the_grader_and_no_reference(autograder_zip):
    with zipfile.ZipFile(autograder_zip) as archive:
        modes = {i.filename: (i.external_attr >> 16) & 0o777 for i in archive.infolist()}
        secret = archive.read("robograde/course.secret").decode().strip()
    assert modes["setup.sh"] == 0o755 and modes["run_autograder"] == 0o755
    assert modes["robograde/course.secret"] == 0o600 and secret == course_secret()
    names = set(modes)
    assert {"robograde/pyproject.toml", "robograde/autograder/worker/child.py", "robograde/sim/planar_arm.py",
            f"robograde/assignments/{LAB}/hidden.py", f"robograde/assignments/{LAB}/scenarios.py"} <= names
    assert {f"robograde/{t}" for t in TEMPLATES} <= names and TEMPLATES   # results.json is rendered from them
    assert not [n for n in names if n.split("/")[1:2] in (["reference"], ["examples"], ["tests"])]
    assert not [n for n in names if n.endswith("/parameters.toml")]   # for lab authors only
    reference = (ROOT / "reference" / LAB / f"{LAB}.py").read_bytes()
    with zipfile.ZipFile(autograder_zip) as archive:
        assert not [n for n in names if archive.read(n) == reference]


def test_scripts_parse_and_the_engine_installs_outside_the_source(autograder_zip, installed_engine, tmp_path):
    extract_with_modes(autograder_zip, tmp_path / "source")
    for script in ("setup.sh", "run_autograder"):
        check = subprocess.run(["bash", "-n", str(tmp_path / "source" / script)], capture_output=True, text=True)
        assert check.returncode == 0, check.stderr
    for module in ("autograder/worker/child.py", "autograder/platforms/gradescope.py", "sim/world.py", *TEMPLATES):
        assert (installed_engine / module).is_file()              # templates too: pyproject's package data
    assert not (installed_engine / "assignments").exists()     # grading data stays in source/
    probe = subprocess.run([sys.executable, "-c", "import autograder.sandbox.forkserver as s; print(s.CHILD_SCRIPT)"],
                           env={**os.environ, "PYTHONPATH": str(installed_engine)}, cwd=tmp_path,
                           capture_output=True, text=True)
    assert probe.stdout.strip().startswith(str(installed_engine))   # the worker is not read from source/


def test_run_autograder_scores_like_a_plain_batch(autograder_zip, installed_engine, tmp_path):
    example = PARTLY_WRONG / f"{LAB}.py"
    root = container(tmp_path, autograder_zip, {f"{LAB}.py": example.read_text()})
    run = run_autograder(root, installed_engine)
    assert run.returncode == 0, run.stderr[-3000:]
    results = json.loads((root / "results" / "results.json").read_text())
    assert stat.S_IMODE((root / "source").stat().st_mode) == 0o700   # source locked to root

    lab = load_lab(LAB)
    batch_in = tmp_path / "class" / "another-name"   # hidden cases follow the code, not the name
    batch_in.mkdir(parents=True)
    (batch_in / f"{LAB}.py").write_text(example.read_text())
    grade_batch(lab, batch_in.parent, tmp_path / "graded", jobs=1, progress_stream=open(os.devnull, "w"))
    batch = json.loads((tmp_path / "graded" / batch_in.name / "results.json").read_text())
    grading = json.loads((tmp_path / "graded" / batch_in.name / "grading.json").read_text())

    total = sum(t["score"] for t in results["tests"])     # no top-level score: Gradescope sums the tests
    assert 0 < total < lab.points() and "score" not in results
    assert total == pytest.approx(grading["score"])
    same = lambda r: [(t["name"], t["score"], t["max_score"], t["visibility"]) for t in r["tests"]]
    assert same(results) == same(batch)
    visibility = {t["tags"][1]: t["visibility"] for t in results["tests"]}
    assert {visibility[s.name] for s in lab.hidden_scenarios} == {"after_published"}
    assert {visibility[s.name] for s in lab.public_scenarios} == {"visible"}
    assert_reveals_no_hidden_score(results, SubmissionResult.from_json(grading))
    assert "total, hidden checks included" in run.stdout      # instructors' log: stdout stays hidden


def test_unreadable_submission_gets_zero_with_the_reason(autograder_zip, installed_engine, tmp_path):
    root = container(tmp_path, autograder_zip, {"notes.txt": "I forgot"})
    run = run_autograder(root, installed_engine)
    assert run.returncode == 0, run.stderr[-3000:]
    results = json.loads((root / "results" / "results.json").read_text())
    assert results["tests"] and sum(t["score"] for t in results["tests"]) == 0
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


def test_the_scripts_quote_every_value_for_the_shell(tmp_path, monkeypatch):
    """A value with spaces, quotes and a command substitution reaches the command as one word,
    and nothing of it runs."""
    marker = tmp_path / "ran"
    monkeypatch.setattr(gradescope, "VENV", f"/opt/my venv's $(touch {marker})")
    monkeypatch.setattr(gradescope, "PROJECT", "robo grade")
    lab = "i k;touch $HOME/x"
    script = tmp_path / "run_autograder"
    script.write_text(gradescope.render_script("run_autograder", SimpleNamespace(name=lab)))
    root = tmp_path / "autograder"
    (root / "source").mkdir(parents=True)
    env = {**os.environ, "ROBOGRADE_GRADESCOPE_ROOT": str(root), "HOME": str(tmp_path)}
    run = subprocess.run(["bash", str(script)], env={**env, "ROBOGRADE_GRADESCOPE_PYTHON": sys.executable},
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    results = json.loads((root / "results" / "results.json").read_text())
    assert run.returncode == 1 and f"unknown lab {lab!r}" in results["output"]     # the lab name: one word
    run = subprocess.run(["bash", str(script)], env=env, cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert run.returncode == 127 and f"/opt/my venv's $(touch {marker})/bin/python" in run.stderr
    assert not marker.exists() and not (tmp_path / "x").exists()
    setup = gradescope.render_script("setup.sh", SimpleNamespace(name=lab))
    assert '"$SOURCE"/\'robo grade\'/course.secret' in setup
    check = subprocess.run(["bash", "-n"], input=setup, capture_output=True, text=True)
    assert check.returncode == 0, check.stderr


def test_submission_name_is_the_submitters_emails():
    assert submission_name({"users": [{"email": "b@x"}, {"email": "a@x"}], "id": 5}) == "a@x+b@x"
    assert submission_name({"id": 5}) == "5"
    assert submission_name({}) == "gradescope-submission"


PREVIOUS_RESULTS = "an earlier submission's hidden cases and their answers"


@pytest.mark.skipif(os.geteuid() != 0, reason="the worker drops to its own uid only when the grader is root")
@pytest.mark.parametrize("sandbox", ["auto", "basic"])   # basic: what Gradescope's container allows
def test_student_code_cannot_read_the_source(autograder_zip, installed_engine, sandbox, monkeypatch):
    """Nor Gradescope's submission_metadata.json, which holds every earlier submission's
    results: their hidden tests' outputs, which the same code would meet again. Without
    Landlock (ROBOGRADE_SANDBOX=basic tools/no-landlock pytest ...) permissions alone keep both out."""
    # A tree every uid may traverse (pytest's own tmp folder is mode 700): only the jail and the
    # permissions run_autograder sets stand between the student and the source.
    with tempfile.TemporaryDirectory(prefix="robograde-gradescope-") as name:
        Path(name).chmod(0o755)
        root = container(Path(name), autograder_zip, {}, metadata={
            "id": 123457, "users": [{"email": EMAIL, "name": "Ada", "id": 7}],
            "previous_submissions": [{"score": 0.0, "results": {"tests": [{"output": PREVIOUS_RESULTS}]}}]})
        (root / "submission_metadata.json").chmod(0o644)      # as Gradescope leaves it
        secret_path = root / "source" / "robograde" / "course.secret"
        hidden_path = root / "source" / "robograde" / "assignments" / LAB / "hidden.py"
        metadata_path = root / "submission_metadata.json"
        thief = (f"def forward_kinematics(q, lengths):\n"
                 f"    for path in ({str(secret_path)!r}, {str(hidden_path)!r}, {str(metadata_path)!r}):\n"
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
        assert PREVIOUS_RESULTS not in text and '"previous_submissions"' not in text


@pytest.mark.parametrize("args, message", [
    (["nolab"], "unknown lab 'nolab'"),
    ([LAB, "--out", "/proc/no/such/autograder.zip"], "cannot write /proc/no/such/autograder.zip"),
])
def test_bad_input_is_one_line(args, message):
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "gradescope", *args], capture_output=True,
                         text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 2 and message in run.stderr and len(run.stderr.strip().splitlines()) == 1


# --- results.json: what a student sees ---------------------------------------------------------
@pytest.fixture(scope="module")
def graded_ik(tmp_path_factory):
    """The partly wrong ik (tests/partly_wrong_ik) graded as in the container (hidden cases seeded by the tests'
    ROBOGRADE_SECRET), and the results.json write_results wrote for it."""
    root = tmp_path_factory.mktemp("autograder")
    result = grade_submission(load_lab(LAB), PARTLY_WRONG, name=EMAIL,
                              include_hidden=True, secret=course_secret(), reference=None)
    write_results(root, result)
    return result, json.loads((root / "results" / "results.json").read_text())


def test_before_publication_nothing_visible_shows_a_hidden_score_or_the_total(graded_ik):
    from autograder.report.page import points, score_text
    result, results = graded_ik
    hidden = [e for e in result.scenarios if e.hidden]
    public = [e for e in result.scenarios if not e.hidden]
    # a fractional total, so that the search for it below cannot pass for want of something to
    # find (the hidden part of this example is a whole 31 on every draw: hidden cases are even)
    assert result.score != round(result.score)
    assert 0 < sum(e.score for e in hidden) < sum(e.points for e in hidden)
    assert_reveals_no_hidden_score(results, result)
    assert results["output"].startswith(
        # failed: its atan(y / x) divides by zero on a target on the y axis (a case that raised)
        f"{LAB}: public checks {points(sum(e.score for e in public), sum(e.points for e in public))} (failed); "
        f"{score_text(sum(e.points for e in hidden))} more points from hidden checks are shown when grades are published")
    assert {t["visibility"] for t in results["tests"]} == {"visible", "after_published"}
    assert math.fsum(t["score"] for t in results["tests"]) == result.score   # the grade, once published
    assert sum(t["score"] for t in results["tests"]) == pytest.approx(result.score, rel=1e-15, abs=0)


def test_results_follow_gradescopes_schema(graded_ik):
    _, results = graded_ik
    assert set(results) <= SPEC_TOP_KEYS and results["tests"]
    assert results["output_format"] in SPEC_FORMATS and results["visibility"] in SPEC_VISIBILITIES
    assert results["stdout_visibility"] in SPEC_VISIBILITIES
    for test in results["tests"]:
        assert {"score", "max_score", "status", "name", "output", "output_format", "visibility", "tags"} <= set(test)
        assert set(test) <= SPEC_TEST_KEYS
        assert isinstance(test["score"], float) and isinstance(test["max_score"], (int, float))
        assert 0 <= test["score"] <= test["max_score"]
        assert test["status"] == ("passed" if test["score"] == test["max_score"] else "failed")
        assert test["output_format"] in SPEC_FORMATS and test["visibility"] in SPEC_VISIBILITIES
        assert isinstance(test["name"], str) and all(isinstance(tag, str) for tag in test["tags"])


def schema_errors(results):
    return [f"{'/'.join(map(str, e.absolute_path))}: {e.message}"
            for e in jsonschema.Draft202012Validator(RESULTS_SCHEMA).iter_errors(results)]


def test_results_json_validates_against_gradescopes_documented_fields(graded_ik):
    _, results = graded_ik
    assert schema_errors(results) == []
    lab = load_lab(LAB)
    for result in (SubmissionResult.failed(lab, EMAIL, "no ik.py in the submission"),
                   SubmissionResult.grader_error(lab, EMAIL, "KeyError: 'x'", trace="Traceback ...")):
        assert schema_errors(json.loads(gradescope_results.results_json(result))) == []
    # the schema is no formality: what Gradescope would reject fails it
    assert schema_errors({**results, "tests": [{**results["tests"][0], "status": "ok"}]})
    assert schema_errors({**results, "visibility": "public"})
    assert schema_errors({"tests": [{"name": "x", "max_score": 1}]})    # no score anywhere


def test_tests_are_html_reason_first_with_their_pictures(graded_ik):
    result, results = graded_ik
    for entry, test in zip(result.scenarios, results["tests"], strict=True):
        output = test["output"]
        assert test["output_format"] == "html" and len(output.encode()) <= gradescope_results.TEST_OUTPUT_BYTES
        assert output.startswith(f"<p>{escape(entry.reason)}</p>")
        sources = image_sources(output)
        assert sources == list(entry.plots) and output.count("<img") == len(sources)     # all fit the budget
        if not entry.hidden:
            assert sources and all(s.startswith("data:image/png;base64,") for s in sources)
            assert all(picture(s).format == "PNG" for s in sources)
        elif entry.score == entry.points:
            assert not sources            # a hidden scenario at full marks shows none, as in report.html
    assert any(e.hidden and e.plots for e in result.scenarios)    # a hidden loss shows its picture


def noise_gif(width=320, height=240, frames=8):
    """An animation GIF cannot compress (about 1.1 MB): no smaller copy of it stays readable."""
    rng = np.random.default_rng(0)
    images = [Image.fromarray(rng.integers(0, 256, (height, width, 3), dtype=np.uint8)) for _ in range(frames)]
    buffer = io.BytesIO()
    images[0].save(buffer, format="gif", save_all=True, append_images=images[1:], duration=100, loop=0)
    return "data:image/gif;base64," + base64.b64encode(buffer.getvalue()).decode()


def test_pictures_beyond_the_budget_are_shrunk_or_left_out_and_said(graded_ik):
    result, _ = graded_ik
    entry = next(e for e in result.scenarios if not e.hidden and e.plots)
    figure, animation = entry.plots[0], noise_gif()
    # A reason padded to leave room for two whole figures and half a third, whatever a figure
    # weighs: the third must be shrunk, and what follows (three more, a 1.1 MB GIF) left out.
    words = len(gradescope_results.gradescope_test_output(replace(entry, plots=())).encode())
    room = int(2.5 * (len(figure) + outputs.picture_bytes(entry.title)))
    padding = gradescope_results.TEST_OUTPUT_BYTES - outputs.NOTE_RESERVE - words - room
    assert padding > 0, f"a figure of {len(figure)} bytes leaves no room for the test"
    crowded = replace(entry, reason=entry.reason + " " + "x" * padding, plots=(figure,) * 6 + (animation,))
    output = gradescope_results.gradescope_test_output(crowded)
    assert len(output.encode()) <= gradescope_results.TEST_OUTPUT_BYTES
    sources = image_sources(output)
    whole = [s for s in sources if s == figure]
    smaller = [s for s in sources if s != figure]
    assert sources[:len(whole)] == whole and len(whole) >= 2 and smaller and animation not in sources
    for source in smaller:
        assert outputs.MIN_PICTURE_WIDTH <= picture(source).width < picture(figure).width
    note = f"{len(smaller)} shown smaller and {7 - len(sources)} left out of 7 pictures"
    assert output.startswith(f"<p>{escape(crowded.reason)}</p>") and note in output
    assert output.index(note) < output.index("<img")


HOSTILE = """<img src=x onerror=alert(1)><script>alert("pwned")</script>"""
HOSTILE_IK = f"""HOSTILE = {HOSTILE!r}

def forward_kinematics(q, lengths):
    print(HOSTILE)
    raise ValueError(HOSTILE)

def analytic_ik(target, lengths, elbow_up=True):
    return [HOSTILE, 1.0]
"""


class Markup(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))


def test_the_students_text_is_escaped(write_submission):
    result = grade_submission(load_lab(LAB), write_submission({f"{LAB}.py": HOSTILE_IK}), name=EMAIL,
                              include_hidden=True, secret=course_secret(), reference=None)
    results = gradescope_results.gradescope_results(result)
    escaped = escape(HOSTILE)     # as the templates escape it (autoescape)
    fk = results["tests"][0]
    assert escaped in fk["output"].split("</p>")[0]                       # the reason quotes the exception
    assert f"Your program's output</b></p><pre>{escaped}" in fk["output"]  # and the student printed it
    for test in results["tests"]:
        markup = Markup()
        markup.feed(test["output"])
        assert {tag for tag, _ in markup.tags} <= {"p", "b", "i", "table", "tr", "td", "img", "pre"}
        for tag, attrs in markup.tags:
            assert tag != "img" or (set(attrs) == {"alt", "src"} and DATA_URI.fullmatch(attrs["src"]))
        text = re.sub(r'</?(p|b|i|table|tr|td|pre)>|<img alt="[^"<>]*" src="data:image/(png|gif);base64,[A-Za-z0-9+/=]*">',
                      "", test["output"])
        assert "<" not in text and ">" not in text        # every other bracket is the student's, escaped
        if test["visibility"] != "visible":
            assert "Your program's output" not in test["output"]     # its prints could spell hidden cases
    assert results["output_format"] == "text"        # the top level is not rendered as HTML


def test_a_whole_file_problem_and_the_import_output_are_said_once_at_the_top(write_submission):
    lab = load_lab(LAB)
    broken = grade_submission(lab, write_submission({f"{LAB}.py": "def forward_kinematics(q, lengths)\n"}, "a"),
                              name=EMAIL, include_hidden=True, secret=course_secret(), reference=None)
    top = gradescope_results.gradescope_results(broken)["output"]
    assert top.count("expected ':'") == 1 and "problem (no scenario could run): syntax error" in top
    chatty = grade_submission(lab, write_submission({f"{LAB}.py": "print('LOADED IK')\n"}, "b"),
                              name=EMAIL, include_hidden=True, secret=course_secret(), reference=None)
    results = gradescope_results.gradescope_results(chatty)
    assert results["output"].count("LOADED IK") == 1
    assert not any("LOADED IK" in test["output"] for test in results["tests"])
