"""nbgrader: `robograde nbgrader LAB --course DIR`, then nbgrader's own commands with a real kernel.

One course is generated, released and autograded for the module (it takes a few minutes): the
instructor's source notebook, the untouched release, a release a student completed with
tests/partly_wrong_ik (examples/ik/partly_wrong's bugs), and that one with a line that rebinds
the check machinery.
Their scores must be full, zero, and exactly what `robograde` gives the same code under the same
name (public and hidden scenarios alike), except the tampered one's, full under nbgrader. Then
`robograde grade` grades the course itself: the notebooks' code, set beside nbgrader's scores.
"""
import csv
import json
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from autograder.batch import similarity
from autograder.grade.result import ScenarioResult, SubmissionResult
from autograder.report import summary
from autograder.batch.grading import BatchError, find_submissions
from autograder.lab.discovery import load_lab
from autograder.grade.pipeline import grade_submission
from autograder.platforms.nbgrader import GENERATED_KEY, cell_digest, lab_notebook
from autograder.platforms.nbgrader_grades import GradesError, NbgraderScores, read_scores
from autograder.platforms.notebook import NotebookChecks, notebook_file_module, notebook_module, submission_name
from autograder.release.templates import solution_lines
from autograder.report.page import score_text
from autograder.grade.staging import SubmissionError, stage

ROOT = Path(__file__).resolve().parent.parent
# Its module-scoped fixtures are built once: under xdist (make test) the file runs on one worker.
pytestmark = pytest.mark.xdist_group("nbgrader")
LAB = "ik"
PARTLY_WRONG = ROOT / "tests" / "partly_wrong_ik"     # examples/ik/partly_wrong's bugs, graded faster
BIN = Path(sys.executable).parent
TAMPER = "checks.run = lambda scenario: None   # a check cell without output: nbgrader gives full marks"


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


def test_check_cells_share_a_forkserver_until_the_code_changes(monkeypatch):
    """One forkserver for the check cells that grade the same code (a worker each still), a new
    one as soon as the code differs, none after close()."""
    checks = NotebookChecks(LAB)
    code = {"now": (ROOT / "examples" / "ik" / "correct" / "ik.py").read_text()}
    monkeypatch.setattr(checks, "module_source", lambda: code["now"])
    name = "forward_kinematics_matches_pybullet"
    try:
        first = checks.grade(name)
        server = checks._kept[2]._server
        assert checks.grade("distance_matches_pybullet").score > 0 and checks._kept[2]._server is server
        code["now"] = (ROOT / "student_template" / LAB / f"{LAB}.py").read_text()
        again = checks.grade(name)
        assert (first.score, again.score) == (first.points, 0.0)
        assert checks._kept[2]._server is not server and server._process.returncode is not None
    finally:
        checks.close()
    assert checks._kept is None


def test_hidden_seed_name_is_the_nbgrader_student_id(tmp_path):
    folder = tmp_path / "autograded" / "alice" / "ik"
    folder.mkdir(parents=True)
    assert submission_name({"NBGRADER_EXECUTION": "autograde"}, cwd=folder) == "alice"
    assert submission_name({}, cwd=folder) == "notebook"


# --- a notebook file as `robograde grade` reads it -------------------------------------------
def notebook_bytes(notebook):
    return json.dumps(notebook).encode()


def test_file_module_is_the_student_cells_as_the_kernel_ran_them():
    lab = load_lab(LAB)
    notebook = lab_notebook(lab)
    module, notes = notebook_file_module(notebook_bytes(notebook))
    namespace = {}
    exec(compile(module, "ik.py", "exec"), namespace)
    assert all(callable(namespace[f]) for f in lab.functions) and notes == []
    assert "autograder" not in module and "checks" not in module
    setup = next(c for c in notebook.cells if c.metadata.get("nbgrader", {}).get("grade_id") == "setup")
    setup.source += "\nSTOLEN = 1"          # read-only: nbgrader puts the instructor's copy back
    notebook.cells.append(nbformat.v4.new_code_cell(
        "%matplotlib inline\nLATE = 2\ndef forward_kinematics(q, lengths):\n    return 'last'"))
    notebook.cells.append(nbformat.v4.new_code_cell(TAMPER))
    module, notes = notebook_file_module(notebook_bytes(notebook))
    namespace = {}
    exec(compile(module, "ik.py", "exec"), namespace)
    assert namespace["forward_kinematics"](0, 0) == "last" and namespace["LATE"] == 2   # the magic's cell counts
    assert "STOLEN" not in namespace and "checks" not in module
    assert len(notes) == 1 and f"cell {len(notebook.cells)} touches the check machinery" in notes[0]
    assert "checks.run = lambda scenario: None" in notes[0]


@pytest.mark.parametrize("content, reason", [
    (b"{not json", "ik.ipynb is not a notebook (not valid JSON"),
    (b'{"cells": 3}', "ik.ipynb is not a notebook (no list of cells"),
    (b'{"cells": [{"cell_type": "code", "source": 7}]}', "ik.ipynb is not a notebook (a code cell's source"),
    (b"\xff\xfe", "ik.ipynb is not a notebook (not valid JSON"),
])
def test_a_broken_notebook_is_one_reason(tmp_path, content, reason):
    (tmp_path / "ik.ipynb").write_bytes(content)
    with pytest.raises(SubmissionError) as caught:
        stage(tmp_path, "alice", LAB)
    assert str(caught.value).startswith(reason) and "\n" not in str(caught.value)


def test_a_notebook_is_graded_alone_and_a_py_file_wins(tmp_path):
    lab = load_lab(LAB)
    (tmp_path / "ik.ipynb").write_text(json.dumps(lab_notebook(lab)))
    (tmp_path / "helper.py").write_text("X = 1\n")
    staged = stage(tmp_path, "alice", LAB)
    try:
        assert sorted(p.name for p in staged.folder.iterdir()) == ["ik.py"] and staged.from_notebook
        assert "def forward_kinematics" in (staged.folder / "ik.py").read_text()
        assert any("helper.py" in n for n in staged.notes)
        assert any("rebuilt from ik.ipynb" in n for n in staged.notes)
    finally:
        staged.cleanup()
    (tmp_path / "ik.py").write_text("def forward_kinematics(q, lengths):\n    return 0\n")
    staged = stage(tmp_path, "alice", LAB)
    try:
        assert not staged.from_notebook and (staged.folder / "ik.ipynb").is_file()
        assert "return 0" in (staged.folder / "ik.py").read_text()
        assert "ik.ipynb: not graded (ik.py is)" in staged.notes
    finally:
        staged.cleanup()


def test_nbgrader_layouts_name_submissions_by_student(tmp_path):
    lab = load_lab(LAB)
    course = tmp_path / "course"
    for student, assignment in [("alice", LAB), ("alice", "rrt"), ("bob", LAB), ("carl", "rrt")]:
        (course / "submitted" / student / assignment).mkdir(parents=True)
        (course / "submitted" / student / assignment / f"{assignment}.ipynb").write_text("{}")
    (course / "nbgrader_config.py").write_text("c = get_config()\n")
    expected = {"alice": course / "submitted" / "alice" / LAB, "bob": course / "submitted" / "bob" / LAB}
    assert find_submissions(course, lab) == expected                      # carl has not submitted ik
    assert find_submissions(course / "submitted", lab) == expected
    copy = tmp_path / "ik-class"                                         # one assignment's students, anywhere
    (copy / "alice" / LAB).mkdir(parents=True)
    (copy / "alice" / LAB / "ik.ipynb").write_text("{}")
    (copy / "dora" / LAB).mkdir(parents=True)                            # a package beside ik.py: not nbgrader's
    (copy / "dora" / "ik.py").write_text("")
    (copy / "dora" / LAB / "ik.ipynb").write_text("{}")
    assert find_submissions(copy, lab) == {"alice": copy / "alice" / LAB, "dora": copy / "dora"}
    with pytest.raises(BatchError, match="no submissions of jacobian"):
        find_submissions(course, load_lab("jacobian"))


def test_exported_grades_are_read_even_with_a_comma_in_a_name(tmp_path):
    grades = tmp_path / "grades.csv"
    grades.write_text("assignment,duedate,timestamp,student_id,last_name,first_name,email,raw_score,"
                      "late_submission_penalty,score,max_score\n"
                      "ik,,2024-01-01 10:00:00,alice,Smith, Jr.,Alice,,82.4,10.0,72.4,100.0\n"
                      "ik,,,bob,None,Bob,,0.0,0.0,0.0,100.0\n"            # no submission: nbgrader's 0
                      "rrt,,2024-01-01 10:00:00,alice,Smith,Alice,,50.0,0.0,50.0,114.0\n")
    assert read_scores(grades, "ik").scores == {"alice": 82.4, "bob": 0.0}
    with pytest.raises(GradesError, match="no row of assignment 'cspace'"):
        read_scores(grades, "cspace")
    (tmp_path / "junk.csv").write_text("name,total\nalice,3\n")
    with pytest.raises(GradesError, match="its header lacks assignment, student_id, raw_score"):
        read_scores(tmp_path / "junk.csv", "ik")
    sqlite3.connect(tmp_path / "other.db").execute("create table t (x)").connection.commit()
    with pytest.raises(GradesError, match="nbgrader has no assignment 'ik'"):
        read_scores(tmp_path / "other.db", "ik")


def test_differences_beyond_nbgrader_rounding_are_flagged_gains_first():
    lab = load_lab("ik")
    results = [SubmissionResult.graded(lab, n, [ScenarioResult("all", "All", 100, s, False, "ok", "")], 1.0)
               for n, s in [("same", 82.4), ("rounded", 82.4047), ("gained", 40.0), ("lost", 90.0), ("ungraded", 0.0)]]
    scores = NbgraderScores("gradebook.db", {"same": 82.4, "rounded": 82.40, "gained": 100.0, "lost": 80.0,
                                             "absent": 50.0})
    assert summary.nbgrader_differences(results, scores) == [
        ("gained", 100.0, 40.0), ("lost", 80.0, 90.0), ("ungraded", None, 0.0)]


def test_an_unreadable_grades_file_stops_grade_in_one_line(tmp_path):
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "grade", LAB, str(tmp_path), "--out",
                          str(tmp_path / "out"), "--nbgrader-grades", str(tmp_path / "missing.db")],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 2 and run.stderr.startswith("robograde: cannot read nbgrader's grades")
    assert len(run.stderr.strip().splitlines()) == 1 and not (tmp_path / "out").exists()


# --- a real course, released and autograded ---------------------------------------------------
def nbgrader(course, *args):
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}   # nbgrader runs alembic from PATH
    run = subprocess.run([str(BIN / "nbgrader"), *args], cwd=course, env=env, capture_output=True, text=True,
                         timeout=1800)
    assert run.returncode == 0, run.stderr[-3000:]
    return run


def completed_by_student(release_notebook, module_file, *more):
    """The release with one cell appended after the given code, holding a whole module: what a
    student who wrote everything in one new cell hands in (its definitions are the latest),
    and a cell for each of `more` after it."""
    notebook = nbformat.read(release_notebook, as_version=4)
    first_check = next(i for i, c in enumerate(notebook.cells) if c.metadata.get("nbgrader", {}).get("grade"))
    for text in reversed([module_file.read_text(), *more]):
        notebook.cells.insert(first_check - 1, nbformat.v4.new_code_cell(text))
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
                                        PARTLY_WRONG / f"{LAB}.py"),
        "tampered": completed_by_student(course / "release" / LAB / f"{LAB}.ipynb",
                                         PARTLY_WRONG / f"{LAB}.py", TAMPER),
    }
    for student, notebook in submissions.items():
        folder = course / "submitted" / student / LAB
        folder.mkdir(parents=True)
        nbformat.write(notebook, folder / f"{LAB}.ipynb")
    nbgrader(course, "autograde", LAB)
    nbgrader(course, "generate_feedback", LAB)
    broken = course / "submitted" / "broken" / LAB          # handed in, never autograded
    broken.mkdir(parents=True)
    (broken / f"{LAB}.ipynb").write_text('{"cells": [')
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


def test_same_scores_as_robograde_for_the_same_code(course, tmp_path):
    lab = load_lab(LAB)
    notebook = course / "submitted" / "partial" / LAB / f"{LAB}.ipynb"
    (tmp_path / f"{LAB}.py").write_text(notebook_file_module(notebook.read_bytes())[0])
    expected = grade_submission(lab, tmp_path, name="someone-else", pictures=False)   # seeds follow the code
    scores, _ = cell_scores(course, "partial")
    assert 0 < sum(scores.values()) < lab.points()
    assert scores == pytest.approx({e.name: e.score for e in expected.scenarios}, abs=1e-4)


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


def robograde_nbgrader(course, *more):
    return subprocess.run([sys.executable, "-m", "autograder.cli", "nbgrader", LAB, "--course", str(course), *more],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)


def cell(notebook, cell_id):
    return next(c for c in notebook.cells if c.id == cell_id)


def as_if_the_lab_had_changed(notebook, cell_id):
    """The notebook as an earlier version of the lab wrote it: that cell held other text."""
    cell(notebook, cell_id).source = "An earlier version of this section."
    notebook.metadata[GENERATED_KEY]["cells"][cell_id] = cell_digest(cell(notebook, cell_id))


def test_a_rerun_merges_the_lab_and_keeps_the_instructors_edits(tmp_path):
    course = tmp_path / "intro-robotics"
    first = robograde_nbgrader(course)
    assert first.returncode == 0, first.stderr
    assert 'c.CourseDirectory.course_id = "intro-robotics"' in (course / "nbgrader_config.py").read_text()
    source = course / "source" / LAB / f"{LAB}.ipynb"
    notebook = nbformat.read(source, as_version=4)
    notebook.cells.insert(3, nbformat.v4.new_markdown_cell("Office hours: Friday, room 12."))
    solution = next(c for c in notebook.cells if c.metadata.get("nbgrader", {}).get("solution"))
    solution.source = "# Hint from your instructor: start from the figure in section 1.\n" + solution.source
    deleted = notebook.cells.pop(1).id
    as_if_the_lab_had_changed(notebook, "handout-2")
    nbformat.write(notebook, source)

    again = robograde_nbgrader(course)
    assert again.returncode == 0, again.stderr
    assert f"merged {source}: 1 cells from lab {LAB}, 2 cells of yours kept" in again.stdout
    merged = nbformat.read(source, as_version=4)
    assert [c.id for c in merged.cells] == [c.id for c in notebook.cells]          # nothing moved or added back
    assert "Office hours" in merged.cells[2].source and deleted not in {c.id for c in merged.cells}
    assert cell(merged, solution.id).source == solution.source
    fresh = lab_notebook(load_lab(LAB))
    assert cell(merged, "handout-2").source == cell(fresh, "handout-2").source     # the lab's new text
    written = source.read_bytes()
    third = robograde_nbgrader(course)
    assert third.returncode == 0 and f"kept {source}: up to date" in third.stdout and source.read_bytes() == written

    nbgrader(course, "generate_assignment", LAB)       # nbgrader releases the merged notebook
    release = nbformat.read(course / "release" / LAB / f"{LAB}.ipynb", as_version=4)
    text = "\n".join(c.source for c in release.cells)
    assert "Office hours" in text and "Hint from your instructor" in text
    assert not solution_lines(load_lab(LAB).reference_file.read_text()) & {line.strip() for line in text.splitlines()}
    with sqlite3.connect(course / "gradebook.db") as db:
        assert [row[0] for row in db.execute("select course_id from assignment")] == ["intro-robotics"]


def test_a_cell_both_sides_changed_is_refused_in_one_line_unless_forced(tmp_path):
    assert robograde_nbgrader(tmp_path).returncode == 0
    source = tmp_path / "source" / LAB / f"{LAB}.ipynb"
    notebook = nbformat.read(source, as_version=4)
    as_if_the_lab_had_changed(notebook, "handout-1")
    cell(notebook, "handout-1").source += "\n\nMy own addition."
    nbformat.write(notebook, source)
    before = source.read_bytes()
    run = robograde_nbgrader(tmp_path)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1
    assert "cells you edited changed in the lab too (handout-1)" in run.stderr and "--force" in run.stderr
    assert source.read_bytes() == before
    forced = robograde_nbgrader(tmp_path, "--force")
    assert forced.returncode == 0 and f"replaced {source}" in forced.stdout
    assert "My own addition" not in source.read_text()

    handmade = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("my own notebook")])
    nbformat.write(handmade, source)                   # no record of what robograde wrote
    before = source.read_bytes()
    run = robograde_nbgrader(tmp_path)
    assert run.returncode == 2 and "not written by `robograde nbgrader`" in run.stderr
    assert source.read_bytes() == before


def test_the_course_id_comes_from_the_course_gradebook(tmp_path, monkeypatch):
    from nbgrader.api import Gradebook
    monkeypatch.setenv("PATH", f"{BIN}{os.pathsep}{os.environ['PATH']}")   # nbgrader runs alembic from PATH
    with Gradebook(f"sqlite:///{tmp_path / 'gradebook.db'}", course_id="robotics-101") as gradebook:
        gradebook.add_assignment("rrt")               # a course whose config went missing
    run = robograde_nbgrader(tmp_path)
    assert run.returncode == 0, run.stderr
    assert 'c.CourseDirectory.course_id = "robotics-101"' in (tmp_path / "nbgrader_config.py").read_text()
    assert "course_id 'robotics-101', from" in run.stdout


def test_unknown_lab_is_one_line(tmp_path):
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "nbgrader", "nolab", "--course", str(tmp_path)],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert run.returncode == 2 and run.stderr.startswith("robograde: unknown lab 'nolab'")
    assert len(run.stderr.strip().splitlines()) == 1


# --- `robograde grade` of the course: the notebooks' code beside nbgrader's scores ------------
def robograde_grade(*args):
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "grade", LAB, *map(str, args)],
                         capture_output=True, text=True, cwd=ROOT, timeout=1800)
    assert run.returncode == 0, run.stderr[-3000:]
    return run


@pytest.fixture(scope="module")
def graded_course(course, tmp_path_factory):
    out = tmp_path_factory.mktemp("graded")
    run = robograde_grade(course, "--out", out, "--jobs", "2")
    results = {p.parent.name: json.loads(p.read_text()) for p in out.glob("*/grading.json")}
    return out, run.stdout, results


def nbgrader_total(course, student):
    scores, _ = cell_scores(course, student)
    return sum(scores.values())


def test_grade_reads_the_course_and_honest_notebooks_score_the_same(course, graded_course):
    out, stdout, results = graded_course
    assert sorted(results) == ["blank", "broken", "instructor", "partial", "tampered"]
    for student in ("instructor", "blank", "partial"):
        scores, _ = cell_scores(course, student)
        assert {e["name"]: e["score"] for e in results[student]["scenarios"]} == pytest.approx(scores, abs=1e-4)
    assert 0 < results["partial"]["score"] < load_lab(LAB).points()
    rebuilt = (out / "partial" / f"{LAB}.py").read_text()            # the code graded, beside the report
    assert "def analytic_ik" in rebuilt and "np.arctan(y / x)" in rebuilt and "checks" not in rebuilt
    assert any("rebuilt from ik.ipynb" in n for n in results["partial"]["notes"])
    assert f"nbgrader ({course / 'gradebook.db'}): 2 of 5 submissions differ" in stdout


def test_a_tampered_kernel_is_flagged_with_both_scores(course, graded_course):
    out, _, results = graded_course
    lab = load_lab(LAB)
    assert nbgrader_total(course, "tampered") == pytest.approx(lab.points())     # what the kernel said
    earned = nbgrader_total(course, "partial")       # the same code, honestly graded by nbgrader
    tampered = results["tampered"]
    assert tampered["score"] == pytest.approx(earned, abs=1e-4) and earned < lab.points()
    assert any("touches the check machinery (checks.run = lambda scenario: None" in n for n in tampered["notes"])
    html = (out / "summary.html").read_text()
    section = html[html.index("nbgrader disagrees"):html.index("Score histogram")]
    row = section[section.index("tampered/report.html"):].split("</tr>")[0]
    assert f">{score_text(lab.points())}<" in row and f">{score_text(tampered['score'])}<" in row   # two decimals
    assert "more than the code earns" in row
    assert "broken/report.html" in section and "partial/report.html" not in section
    assert "instructor/report.html" not in section and "blank/report.html" not in section


def test_the_rebuilt_code_is_what_similarity_compares(graded_course):
    out, _, results = graded_course          # the fingerprints the batch took while grading
    pairs = similarity.similar_pairs({name: r.get("fingerprints", []) for name, r in results.items()}, load_lab(LAB))
    assert {"a": "partial", "b": "tampered"} in [{"a": p["a"], "b": p["b"]} for p in pairs]
    assert (out / "tampered" / f"{LAB}.py").read_text() == (out / "partial" / f"{LAB}.py").read_text()


def test_a_broken_notebook_fails_with_one_reason(graded_course):
    _, _, results = graded_course
    broken = results["broken"]
    assert broken["status"] == "failed" and broken["score"] == 0
    assert broken["notes"] == ["ik.ipynb is not a notebook (not valid JSON: Expecting value: "
                               "line 1 column 12 (char 11))"]


def test_exported_grades_give_the_same_flags(course, graded_course):
    out, _, results = graded_course
    nbgrader(course, "export", "--to", "export.csv")
    rows = list(csv.DictReader(open(course / "export.csv")))
    assert {r["student_id"] for r in rows} == {"instructor", "blank", "partial", "tampered"}
    run = robograde_grade(course / "submitted", "--out", out, "--nbgrader-grades", course / "export.csv")
    assert f"nbgrader ({course / 'export.csv'}): 2 of 5 submissions differ" in run.stdout
    again = {p.parent.name: json.loads(p.read_text()) for p in out.glob("*/grading.json")}
    assert again == results                                          # resumed: nothing graded again
    html = (out / "summary.html").read_text()
    section = html[html.index("nbgrader disagrees"):html.index("Score histogram")]
    assert "export.csv" in section and "tampered/report.html" in section
