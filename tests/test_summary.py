"""The TA's class files: summary.html, canvas.csv and the similarity flags behind them.

A tiny lab graded through the real CLI (real workers), so every status a class produces
(success, partial credit, a syntax error, a missing file, a timeout) reaches the summary.
"""
import csv
import io
import os
import re
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import jinja2
import pytest

from autograder.grade.result import ScenarioResult, SubmissionResult
from autograder.platforms import canvas as gradebook
from autograder.batch import similarity
from autograder.report import summary
from autograder.lab.discovery import load_lab

ROOT = Path(__file__).resolve().parent.parent
# Its module-scoped fixtures are built once: under xdist (make test) the file runs on one worker.
pytestmark = pytest.mark.xdist_group("summary")

LAB = {
    "lab.toml": 'title = "Vectors"\nmodule = "vec"\nfunctions = ["norm", "unit"]\n'
                "[limits]\ncall_seconds = 2\nscenario_seconds = 4\n",
    "scenarios.py": '''
from autograder.lab.scenario import Tally, Verdict, expect_scalar, scenario


@scenario(points=5)
def norm_of_vectors(ctx):
    """norm(v) is the Euclidean length"""
    tally = Tally()
    for v in ([3, 4], [1, 0], [ctx.rng.uniform(), 2.0]):
        with tally.case(f"norm({v})") as case:
            got = expect_scalar(ctx.student.norm(v), "norm")
            want = (v[0] ** 2 + v[1] ** 2) ** 0.5
            case.check(abs(got - want) < 1e-9, f"norm is off by {abs(got - want):.3g}")
    return tally.verdict("lengths right")


@scenario(points=5)
def unit_vectors(ctx):
    """unit(v) has length 1"""
    got = ctx.student.unit([3.0, 4.0])
    return Verdict(float(abs(got[0] - 0.6) < 1e-9), f"unit([3, 4]) = {got}")
''',
}
# Long enough for fingerprints: helpers and a docstring like a real student file.
GOOD = '''"""My vector helpers."""
import math


def squares(values):
    total = 0.0
    for value in values:
        total = total + value * value
    return total


def norm(v):
    """Euclidean length of v."""
    if len(v) == 0:
        raise ValueError("empty vector")
    return math.sqrt(squares([float(x) for x in v]))


def unit(v):
    length = norm(v)
    if length == 0:
        raise ValueError("zero vector has no direction")
    return [float(x) / length for x in v]
'''
RENAMED = (GOOD.replace("values", "xs").replace("value", "x_i").replace("total", "acc")
               .replace("length", "n").replace("My vector helpers.", "Homework 1, vectors"))
DIFFERENT = '''import numpy as np


def norm(v):
    return float(np.hypot(*np.asarray(v, dtype=float)[:2]))


def unit(v):
    arr = np.asarray(v, dtype=float)
    return (arr / np.linalg.norm(arr)).tolist()
'''


def cli(*args, assignments):
    return subprocess.run([sys.executable, "-m", "autograder.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT), "ROBOGRADE_ASSIGNMENTS": str(assignments)},
                          timeout=600)


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("summary")
    for name, text in LAB.items():
        (tmp / "assignments" / "vec").mkdir(parents=True, exist_ok=True)
        (tmp / "assignments" / "vec" / name).write_text(text)
    students = {
        "alice": GOOD, "frank": RENAMED, "gina": DIFFERENT,
        "bob": GOOD.replace("math.sqrt(squares", "(squares"),                 # forgot the root
        "carol": "def norm(v)\n    return 0\n",                               # syntax error
        "erin": GOOD.replace("def unit(v):\n", "def unit(v):\n    while True:\n        pass\n"),
    }
    for name, text in students.items():
        (tmp / "class" / name).mkdir(parents=True)
        (tmp / "class" / name / "vec.py").write_text(text)
    (tmp / "class" / "dave").mkdir()
    (tmp / "class" / "dave" / "readme.txt").write_text("no code")
    roster = tmp / "roster.csv"
    roster.write_text("Student,ID,SIS User ID,SIS Login ID,Section,Lab 0 (7)\n"
                      "    Points Possible,,,,,10\n"
                      "\"Liddell, Alice\",101,S-101,alice,Mon\n\"Bee, Bob\",102,S-102,BOB,Tue\n")
    run = cli("grade", "vec", tmp / "class", "--out", tmp / "out", "--jobs", "2", "--roster", roster,
              "--canvas-column", "Vectors (4242)", assignments=tmp / "assignments")
    assert run.returncode == 0, run.stderr
    return tmp, run


def test_summary_shows_histogram_rates_failures_and_links(graded):
    tmp, _ = graded
    page = (tmp / "out" / "summary.html").read_text()
    for name in ("alice", "bob", "carol", "dave", "erin", "frank", "gina"):
        assert f'href="{name}/report.html"' in page
    assert "<title>0 to 1: 2</title>" in page          # carol and dave scored 0 of 10
    assert "<title>9 to 10: 3</title>" in page         # alice, frank and gina: full marks
    assert "<title>5 to 6: 1</title>" in page          # erin: norm right, unit never returns
    rates = {r["name"]: r for r in summary.scenario_rates(_results(tmp))}
    assert rates["norm_of_vectors"]["full"] == pytest.approx(4 / 7)   # all but bob, carol, dave
    assert rates["unit_vectors"]["not_ok"] == 3        # carol's import, dave's file, erin's loop
    assert "every scenario" in page                    # carol's and dave's one reason, counted once
    assert "syntax error in vec.py, line 1" in page
    assert "did not return within" in page             # erin's timeout is listed with its reason


def _results(tmp):
    from autograder.report import outputs
    return [outputs.read_grading(folder) for folder in sorted((tmp / "out").iterdir()) if folder.is_dir()]


def test_similar_pairs_are_in_the_summary_only(graded):
    tmp, _ = graded
    page = (tmp / "out" / "summary.html").read_text()
    section = page.split("Similar submissions")[1].split("Every submission")[0]
    assert re.search(r"alice/report.html.*frank/report.html.*100%", section, re.S)
    assert "gina/" not in section                       # an honest, different solution
    for folder in (tmp / "out").iterdir():
        if folder.is_dir():
            student_view = (folder / "report.html").read_text() + (folder / "results.json").read_text()
            assert "Similar submissions" not in student_view
    assert "frank" not in (tmp / "out" / "alice" / "report.html").read_text()


def test_canvas_csv_uses_the_roster_and_the_assignment_column(graded):
    tmp, run = graded
    rows = list(csv.reader((tmp / "out" / "canvas.csv").open()))
    assert rows[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "Vectors (4242)"]
    assert rows[1] == ["    Points Possible", "", "", "", "", "10"]
    by_login = {r[3]: r for r in rows[2:]}
    assert by_login["alice"] == ["Liddell, Alice", "101", "S-101", "alice", "Mon", "10"]
    assert by_login["BOB"][:3] == ["Bee, Bob", "102", "S-102"]          # matched case-insensitively
    assert by_login["dave"] == ["dave", "", "", "dave", "", "0"]
    assert "5 not in the roster" in run.stdout


def test_a_grader_error_leaves_the_canvas_cell_empty():
    lab = load_lab("ik")
    results = [SubmissionResult.grader_error(lab, "x", "KeyError: 'q'"),
               replace(SubmissionResult.failed(lab, "y", "no ik.py"), score=12.5)]
    rows = gradebook.canvas_rows(lab, results, gradebook.CanvasOptions())
    assert rows[2][-1] == "" and rows[3][-1] == "12.5"


def test_a_file_that_is_not_a_canvas_export_is_one_line(graded, tmp_path):
    tmp, _ = graded
    bad = tmp_path / "roster.csv"
    bad.write_text("name,email\nalice,a@example.org\n")
    run = cli("grade", "vec", tmp / "class", "--out", tmp_path / "out", "--roster", bad,
              assignments=tmp / "assignments")
    assert run.returncode == 2 and run.stderr.count("\n") == 1
    assert "not a Canvas gradebook export" in run.stderr
    assert not (tmp_path / "out").exists()


def test_histogram_bins_hold_zero_and_full_marks():
    lab = load_lab("ik")
    results = [SubmissionResult.graded(lab, f"s{s}", [ScenarioResult("all", "All", 10, s, False, "ok", "")], 1.0)
               for s in (0, 0.9, 5, 9.99, 10)]
    assert summary.histogram_counts(results) == [2, 0, 0, 0, 0, 1, 0, 0, 0, 2]


def test_reasons_differing_only_in_numbers_group_together():
    assert summary.reason_pattern("off by 0.12 m at q=[1, -2e-3]") == summary.reason_pattern("off by 3 m at q=[0.5, 7]")
    assert summary.reason_pattern("off by 1 m") != summary.reason_pattern("raised ValueError")


def test_renaming_and_comments_do_not_hide_a_copy():
    a = similarity.text_fingerprints([GOOD])
    b = similarity.text_fingerprints([RENAMED + "\n# my own work\n"])
    c = similarity.text_fingerprints([DIFFERENT])
    assert len(a & b) / len(a | b) == pytest.approx(1.0)
    assert len(a & c) / len(a | c) < 0.2


def test_untouched_templates_are_not_flagged(tmp_path):
    lab = load_lab("ik")
    template = lab.template_dir / "ik.py"
    if not template.is_file():
        pytest.skip("no student_template/ik yet")
    for name in ("alice", "bob", "carl"):
        (tmp_path / name).mkdir()
        shutil.copy(template, tmp_path / name / "ik.py")
    prints = {n: similarity.submission_fingerprints(tmp_path / n, lab.module) for n in ("alice", "bob", "carl")}
    assert similarity.similar_pairs(prints, lab) == []


def test_similarity_reads_exactly_the_files_graded(tmp_path):
    """A copy counts where the worker imports it (a top-level .py), nowhere else."""
    lab = load_lab("ik")
    folders = {"alice": {"vec.py": GOOD}, "frank": {"vec.py": RENAMED},
               "gina": {"vec.py": DIFFERENT, "lib/vec.py": GOOD, "vec/__init__.py": GOOD,
                        "vec copy.py": GOOD, "vec.txt": GOOD}}
    for name, files in folders.items():
        for relative, text in files.items():
            (tmp_path / name / relative).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / name / relative).write_text(text)
    assert similarity.submission_fingerprints(tmp_path / "gina") == similarity.text_fingerprints([DIFFERENT])
    pairs = similarity.similar_pairs({name: similarity.submission_fingerprints(tmp_path / name)
                                      for name in folders}, lab)
    assert [(p["a"], p["b"]) for p in pairs] == [("alice", "frank")]


def test_a_file_that_does_not_tokenize_still_fingerprints_its_start():
    broken = GOOD + '\ndef broken(:\n    s = """never closed\n'
    assert similarity.text_fingerprints([broken]) >= similarity.text_fingerprints([GOOD])


def test_csv_cells_that_a_spreadsheet_would_run_are_neutralised():
    from autograder.report.outputs import csv_cell, csv_text
    for formula in ("=1+1", "+SUM(A1)", "-2+3", "@cmd", "\tx", "\r=1", "-", "-inf"):
        assert csv_cell(formula) == "'" + formula
    for plain in ("alice", "15", "-1.5", "+3", "2.5e-3", " =x", "a=b", ""):
        assert csv_cell(plain) == plain
    assert list(csv.reader(io.StringIO(csv_text([["=x", 87.5, "-0.5"]])))) == [["'=x", "87.5", "-0.5"]]


def test_submission_folders_are_unique_safe_and_never_a_class_file():
    from autograder.report.outputs import CLASS_FILES, submission_folder
    names = ["alice", "Alice Smith", "José", "grades.csv", "Summary.HTML", "canvas.csv", "..x", "-rf",
             "a/b", "x.", "a" * 300, "", "\x1b]0;t\x07", os.fsdecode(b"caf\xe9"), "caf\\xe9", "a\u202eb",
             "alice ", "grades.csv~a71edd094cac548c"]
    folders = {name: submission_folder(name) for name in names}
    assert len(set(folders.values())) == len(names)
    assert {folders[n] for n in ("alice", "Alice Smith", "José")} == {"alice", "Alice Smith", "José"}
    for name, folder in folders.items():
        assert folder.lower() not in CLASS_FILES and "/" not in folder and len(folder) <= 100
        assert re.fullmatch(r"[^\W_][\w .@+~-]*", folder) and not folder.endswith((" ", ".")), folder
        assert folder == submission_folder(name)          # the same folder on every run


def test_a_template_missing_a_value_fails_loudly():
    """StrictUndefined: a value the code forgot to pass is an error, never an empty cell."""
    from autograder.report.page import TEMPLATES
    with pytest.raises(jinja2.UndefinedError):
        TEMPLATES.get_template("summary.html").render(lab=load_lab("ik"))
    with pytest.raises(jinja2.UndefinedError):
        TEMPLATES.get_template("report.html").render(result=SubmissionResult.failed(load_lab("ik"), "a", "no ik.py"))
