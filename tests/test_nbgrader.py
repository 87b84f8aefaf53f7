"""nbgrader: `robograde nbgrader LAB --course DIR`, then nbgrader's own commands with a real kernel.

One course is generated, released and autograded for the module (it takes a minute): the
instructor's source notebook, the untouched release, and a release a student completed with the
partly wrong example of lab ik. Their scores must be full, zero, and exactly what `robograde`
gives the same code under the same name (public and hidden scenarios alike).
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from autograder.labs import load_lab
from autograder.pipeline import grade_submission
from autograder.platforms.notebook import notebook_module, submission_name
from autograder.release import solution_lines

ROOT = Path(__file__).resolve().parent.parent
LAB = "ik"
BIN = Path(sys.executable).parent


# --- the notebook's module: what the kernel ran, as a .py file would hold it ----------------
def test_module_keeps_latest_definitions_and_leaves_experiments_out():
    history = [
        "",
        "import numpy as np\nfrom autograder.platforms.notebook import NotebookChecks\nchecks = NotebookChecks('ik')",
        "SCALE = 2.0\n\ndef f(x):\n    return SCALE * x\n",
        "path = f(3)\nprint(path)\nf(4)",               # an experiment: never part of the module
        "def f(x):\n    return SCALE * x + 1\n",          # re-run with a change: replaces f in place
        "def broken(:\n    pass",                         # rejected by the kernel too
        "@staticmethod\ndef g():\n    return np.pi",
        "checks.run('x')",
    ]
    module = notebook_module(history)
    namespace = {}
    exec(compile(module, "module.py", "exec"), namespace)
    assert namespace["f"](3) == 7.0 and namespace["SCALE"] == 2.0 and "g" in namespace
    assert "path" not in namespace and "checks" not in namespace and "broken" not in namespace
    assert "autograder" not in module and "print" not in module
    assert module.index("SCALE = 2.0") < module.index("def f")


def test_hidden_seed_name_is_the_nbgrader_student_id(tmp_path):
    folder = tmp_path / "autograded" / "alice" / "ik"
    folder.mkdir(parents=True)
    assert submission_name({"NBGRADER_EXECUTION": "autograde"}, cwd=folder) == "alice"
    assert submission_name({}, cwd=folder) == "notebook"


# --- a real course, released and autograded ---------------------------------------------------
def nbgrader(course, *args):
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}   # nbgrader runs alembic from PATH
    run = subprocess.run([str(BIN / "nbgrader"), *args], cwd=course, env=env, capture_output=True, text=True,
                         timeout=1800)
    assert run.returncode == 0, run.stderr[-3000:]
    return run


def completed_by_student(release_notebook, module_file):
    """The release with one cell appended after the given code, holding a whole module: what a
    student who wrote everything in one new cell hands in (its definitions are the latest)."""
    notebook = nbformat.read(release_notebook, as_version=4)
    first_check = next(i for i, c in enumerate(notebook.cells) if c.metadata.get("nbgrader", {}).get("grade"))
    notebook.cells.insert(first_check - 1, nbformat.v4.new_code_cell(module_file.read_text()))
    return notebook


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    course = tmp_path_factory.mktemp("course")
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "nbgrader", LAB, "--course", str(course)],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 0, run.stderr
    nbgrader(course, "generate_assignment", LAB)
    submissions = {
        "instructor": nbformat.read(course / "source" / LAB / f"{LAB}.ipynb", as_version=4),
        "blank": nbformat.read(course / "release" / LAB / f"{LAB}.ipynb", as_version=4),
        "partial": completed_by_student(course / "release" / LAB / f"{LAB}.ipynb",
                                        ROOT / "examples" / LAB / "partly_wrong" / f"{LAB}.py"),
    }
    for student, notebook in submissions.items():
        folder = course / "submitted" / student / LAB
        folder.mkdir(parents=True)
        nbformat.write(notebook, folder / f"{LAB}.ipynb")
    nbgrader(course, "autograde", LAB)
    nbgrader(course, "generate_feedback", LAB)
    return course


def cell_scores(course, student):
    from nbgrader.api import Gradebook
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gradebook:
        notebook = gradebook.find_submission_notebook(LAB, LAB, student)
        return {grade.name: grade.score for grade in notebook.grades}, notebook.max_score


def test_source_notebook_is_the_handout_reference_and_a_check_per_scenario(course):
    lab = load_lab(LAB)
    notebook = nbformat.read(course / "source" / LAB / f"{LAB}.ipynb", as_version=4)
    text = "\n".join(c.source for c in notebook.cells)
    assert "## 2. Analytic IK" in text                               # the handout, section by section
    checks = {c.metadata.nbgrader["grade_id"]: c.metadata.nbgrader["points"] for c in notebook.cells
              if c.metadata.get("nbgrader", {}).get("grade")}
    assert checks == {s.name: s.points for s in lab.scenarios(include_hidden=True)}
    solution_cells = [c for c in notebook.cells if c.metadata.get("nbgrader", {}).get("solution")]
    assert len(solution_cells) == len(lab.functions)


def test_release_holds_no_solution_and_no_hidden_check(course):
    lab = load_lab(LAB)
    release = (course / "release" / LAB / f"{LAB}.ipynb").read_text()
    stripped = {line.strip() for c in json.loads(release)["cells"] for line in "".join(c["source"]).splitlines()}
    assert not solution_lines(lab.reference_file.read_text()) & stripped
    assert not [s.name for s in lab.hidden_scenarios if f'checks.run("{s.name}")' in release]
    assert "raise NotImplementedError()" in release


def test_instructor_full_marks_release_zero(course):
    lab = load_lab(LAB)
    scores, max_score = cell_scores(course, "instructor")
    assert max_score == lab.points() and sum(scores.values()) == pytest.approx(lab.points())
    blank, _ = cell_scores(course, "blank")
    assert sum(blank.values()) == 0 and len(blank) == len(lab.scenarios())


def test_same_scores_as_robograde_for_the_same_code_and_name(course):
    lab = load_lab(LAB)
    expected = grade_submission(lab, ROOT / "examples" / LAB / "partly_wrong", name="partial")
    scores, _ = cell_scores(course, "partial")
    assert 0 < sum(scores.values()) < lab.points()
    assert scores == pytest.approx({e["name"]: e["score"] for e in expected["scenarios"]}, abs=1e-4)


def test_feedback_shows_scores_reasons_and_plots(course):
    html = (course / "feedback" / "partial" / LAB / f"{LAB}.html").read_text()
    scores, max_score = cell_scores(course, "partial")
    assert f"Score: {round(sum(scores.values()), 2)} / {max_score}" in html   # nbgrader rounds to 0.01
    lab = load_lab(LAB)
    lost_or_public = [s for s in lab.scenarios() if not s.hidden or scores[s.name] < s.points]
    assert html.count("data:image/png") >= len(lost_or_public)    # all but hidden passes show plots
    assert "first failure" in html                                # and the scenario's reason


def test_kept_instructor_config_gets_a_note(tmp_path):
    (tmp_path / "nbgrader_config.py").write_text("c = get_config()\n")
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "nbgrader", LAB, "--course", str(tmp_path)],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "nbgrader_config.py").read_text() == "c = get_config()\n"
    assert "Execute.timeout" in run.stdout and (tmp_path / "source" / LAB / f"{LAB}.ipynb").is_file()


def test_unknown_lab_is_one_line(tmp_path):
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "nbgrader", "nolab", "--course", str(tmp_path)],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 2 and run.stderr.startswith("robograde: unknown lab 'nolab'")
    assert len(run.stderr.strip().splitlines()) == 1
