"""The CLI end to end, as students and TAs run it: real subprocesses, real files.

Most tests use a tiny lab written into a temporary assignments folder (the engine finds any
folder with a lab.toml), so they exercise discovery too; one runs the real ik lab.
"""
import csv
import json
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path
from urllib.parse import quote

import pytest

ROOT = Path(__file__).resolve().parent.parent
PARTLY_WRONG_IK = ROOT / "tests" / "partly_wrong_ik"     # examples/ik/partly_wrong's bugs, graded faster

TINY_LAB = {
    "lab.toml": 'title = "Adding numbers"\nmodule = "adder"\nfunctions = ["add", "halve"]\n'
                "[limits]\ncall_seconds = 2\nscenario_seconds = 5\n",
    "scenarios.py": '''
from autograder.lab.scenario import Tally, expect_scalar, scenario


@scenario(points=6)
def adds(ctx):
    """add(a, b) returns a + b"""
    tally = Tally()
    for a, b in [(1, 2), (-1.5, 4), (ctx.rng.uniform(), 3)]:
        with tally.case(f"add({a}, {b})") as case:
            got = expect_scalar(ctx.student.add(a, b), "add")
            case.check(abs(got - (a + b)) < 1e-9, f"{got}, expected {a + b}")
    return tally.verdict("sums right")


@scenario(points=4)
def halves(ctx):
    """halve(x) returns x / 2"""
    got = expect_scalar(ctx.student.halve(3.0), "halve")
    from autograder.lab.scenario import Verdict
    return Verdict(float(abs(got - 1.5) < 1e-9), f"halve(3) = {got}, expected 1.5")
''',
    "hidden.py": '''
from autograder.lab.scenario import Verdict, expect_scalar, scenario


@scenario(points=5)
def hidden_adds(ctx):
    """add on hidden numbers"""
    a, b = ctx.rng.uniform(-9, 9, 2)
    got = expect_scalar(ctx.student.add(float(a), float(b)), "add")
    return Verdict(float(abs(got - a - b) < 1e-9), f"add({a:.3f}, {b:.3f}) = {got:.3f}", {"a": a, "b": b})
''',
}
GOOD = "def add(a, b):\n    return a + b\n\ndef halve(x):\n    return x / 2\n"


@pytest.fixture
def tiny_lab(tmp_path, monkeypatch):
    root = tmp_path / "assignments"
    for name, text in TINY_LAB.items():
        (root / "adder" / name).parent.mkdir(parents=True, exist_ok=True)
        (root / "adder" / name).write_text(text)
    monkeypatch.setenv("ROBOGRADE_ASSIGNMENTS", str(root))
    return root


def robograde(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "autograder.cli", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd or ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=600)


def class_folder(tmp_path, submissions):
    folder = tmp_path / "class"
    for name, files in submissions.items():
        if name.endswith(".zip"):
            folder.mkdir(exist_ok=True)
            with zipfile.ZipFile(folder / name, "w") as archive:
                for filename, text in files.items():
                    archive.writestr(filename, text)
            continue
        for filename, text in files.items():
            (folder / name / filename).parent.mkdir(parents=True, exist_ok=True)
            (folder / name / filename).write_text(text)
    return folder


def test_labs_lists_points_and_scenario_counts(tiny_lab):
    run = robograde("labs")
    assert run.returncode == 0, run.stderr
    row = [line for line in run.stdout.splitlines() if line.startswith("adder")][0].split()
    assert row[-3:] == ["15", "2", "1"]


def test_unknown_lab_is_one_line_listing_the_labs(tiny_lab):
    run = robograde("check", "nolab")
    assert run.returncode == 2
    assert run.stderr.strip() == "robograde: unknown lab 'nolab' (labs: adder)"


def test_an_unknown_limit_in_lab_toml_is_one_line_naming_it(tiny_lab, tmp_path):
    config = tiny_lab / "adder" / "lab.toml"
    config.write_text(config.read_text().replace("call_seconds = 2", "call_secs = 2"))
    (tmp_path / "alice").mkdir()
    (tmp_path / "alice" / "adder.py").write_text(GOOD)
    run = robograde("check", "adder", tmp_path / "alice")
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip() == (f"robograde: {config}: unknown [limits] key 'call_secs' (known: call_seconds, "
                                  "scenario_seconds, import_seconds, cpu_seconds, memory_mb, file_mb, processes, "
                                  "output_bytes)")


def test_check_runs_public_scenarios_and_writes_a_report(tiny_lab, tmp_path):
    student = tmp_path / "me"
    student.mkdir()
    (student / "adder.py").write_text("def add(a, b):\n    return a + b if a > 0 else a - b\n")
    run = robograde("check", "adder", cwd=student)
    assert run.returncode == 0, run.stderr
    assert "hidden_adds" not in run.stdout           # students run public scenarios only
    assert "2/3 sums right" in run.stdout and "defines no function halve()" in run.stdout
    worth = ("public checks: 4/10 (failed); the lab is worth 15: 5 more points are 1 hidden scenario "
             "the TA grades")
    assert run.stdout.rstrip().splitlines()[-2] == worth     # the report's path follows
    report = (student / "feedback" / "adder" / "report.html").read_text()
    assert "defines no function halve" in report and "expected 2.5" in report
    assert worth in report
    # the scenarios listed at the top, each a link to its card, and the date the report was made
    contents = report.split('<nav class="contents">')[1].split("</nav>")[0]
    assert [contents.index(f'href="#{name}"') for name in ("adds", "halves")] == sorted(
        contents.index(f'href="#{name}"') for name in ("adds", "halves"))
    assert "4 / 6" in contents and "0 / 4" in contents
    assert 'id="adds"' in report and 'id="halves"' in report
    assert re.search(r"made \d{4}-\d\d-\d\d \d\d:\d\d", report)


def test_a_bundle_without_hidden_py_still_says_what_the_lab_is_worth(tiny_lab, tmp_path):
    (tiny_lab / "adder" / "hidden.py").unlink()          # as in a students' bundle
    (tiny_lab / "adder" / "hidden_worth.json").write_text('{"points": 30, "scenarios": 4}')
    (tmp_path / "me").mkdir()
    (tmp_path / "me" / "adder.py").write_text(GOOD)
    run = robograde("check", "adder", tmp_path / "me")
    assert run.returncode == 0, run.stderr
    assert ("public checks: 10/10 (graded); the lab is worth 40: 30 more points are 4 hidden scenarios "
            "the TA grades") in run.stdout
    (tiny_lab / "adder" / "hidden_worth.json").unlink()   # a lab with no hidden part: the plain total
    assert "total: 10/10 (graded)" in robograde("check", "adder", tmp_path / "me").stdout


def test_grade_a_class_with_zips_broken_and_missing_files(tiny_lab, tmp_path):
    folder = class_folder(tmp_path, {
        "alice": {"adder.py": GOOD},
        "bob.zip": {"bob/adder.py": GOOD.replace("x / 2", "x * 2")},
        "carol": {"adder.py": "def add(a, b)\n    return a + b\n"},
        "dave": {"notes.txt": "I forgot"},
        "erin": {"Adder.py": GOOD},
    })
    out = tmp_path / "out"
    run = robograde("grade", "adder", folder, "--out", out, "--jobs", "2")
    assert run.returncode == 0, run.stderr
    rows = {r["name"]: r for r in csv.DictReader((out / "grades.csv").open())}
    assert set(rows) == {"alice", "bob", "carol", "dave", "erin"}
    assert list(rows["alice"]) == ["name", "total", "max", "adds", "halves", "hidden_adds", "status", "late", "folder"]
    assert (rows["alice"]["total"], rows["alice"]["max"]) == ("15", "15")
    assert rows["bob"]["halves"] == "0" and rows["bob"]["adds"] == "6"   # partial credit from a zip
    assert rows["carol"]["total"] == "0"
    carol = json.loads((out / "carol" / "results.json").read_text())
    assert "syntax error in adder.py, line 1" in carol["tests"][0]["output"]
    dave = json.loads((out / "dave" / "grading.json").read_text())
    assert "no adder.py in the submission" in dave["scenarios"][0]["reason"]
    erin = json.loads((out / "erin" / "grading.json").read_text())
    assert "rename it to adder.py" in erin["scenarios"][0]["reason"]
    results = json.loads((out / "alice" / "results.json").read_text())
    assert "tests" in results and "score" not in results      # Gradescope sums the tests (outputs.py)
    assert sum(t["score"] for t in results["tests"]) == 15
    hidden = [t for t in results["tests"] if t["name"] == "add on hidden numbers"][0]
    assert hidden["visibility"] == "after_published" and hidden["status"] == "passed"
    assert {"name", "score", "max_score", "status", "output", "visibility"} <= set(results["tests"][0])


def test_rerun_resumes_and_force_regrades_identically(tiny_lab, tmp_path):
    folder = class_folder(tmp_path, {"alice": {"adder.py": GOOD}, "bob": {"adder.py": GOOD}})
    out = tmp_path / "out"
    assert robograde("grade", "adder", folder, "--out", out, "--jobs", "1").returncode == 0
    first = json.loads((out / "alice" / "grading.json").read_text())
    (folder / "bob" / "adder.py").write_text(GOOD.replace("a + b", "a * b"))
    again = robograde("grade", "adder", folder, "--out", out, "--jobs", "1")
    assert "alice: unchanged, kept" in again.stderr and "bob: unchanged" not in again.stderr
    assert json.loads((out / "alice" / "grading.json").read_text()) == first
    forced = robograde("grade", "adder", folder, "--out", out, "--jobs", "1", "--force")
    assert "unchanged" not in forced.stderr
    regraded = json.loads((out / "alice" / "grading.json").read_text())
    assert [t["score"] for t in regraded["scenarios"]] == [t["score"] for t in first["scenarios"]]


def test_hidden_seeds_follow_the_code_not_the_name(tiny_lab, tmp_path):
    restyled = "# my adder\ndef add(a,b):\n\n    return a+b   # sum\n\ndef halve(x):\n    return x/2\n"
    changed = GOOD.replace("x / 2", "x * 0.5")
    folder = class_folder(tmp_path, {"alice": {"adder.py": GOOD}, "bob": {"adder.py": restyled},
                                     "carol": {"adder.py": changed}})
    out = tmp_path / "out"
    assert robograde("grade", "adder", folder, "--out", out).returncode == 0
    seed = lambda name: [s["seed"] for s in json.loads((out / name / "grading.json").read_text())["scenarios"]
                         if s["hidden"]][0]
    alice = seed("alice")
    assert seed("bob") == alice      # comments and layout do not count
    assert seed("carol") != alice    # a change to the code meets new cases
    assert robograde("grade", "adder", folder, "--out", out, "--force").returncode == 0
    assert seed("alice") == alice


HOSTILE_NAMES = {                     # submission (folder or zip) -> its name in the class files
    "alice": "alice", "Alice Smith_1234": "Alice Smith_1234",
    "grades.csv": "grades.csv", "GRADES.CSV": "GRADES.CSV", "summary.html.zip": "summary.html",
    "canvas.csv.zip": "canvas.csv", os.fsdecode(b"caf\xe9"): "caf\\xe9",
    "=HYPERLINK(\"x\",\"y\")": "=HYPERLINK(\"x\",\"y\")", "@SUM(1)": "@SUM(1)", "-2+3": "-2+3",
    "\x1b]0;pwned\x07\r    100 of 100": "\\x1b]0;pwned\\x07\\x0d    100 of 100",
    "dir_helper": "dir_helper", "dir_module": "dir_module",
}
FORMULA = ("=", "+", "-", "@")


def hostile_class(tmp_path):
    """Every name of HOSTILE_NAMES: each submission GOOD, but for folders named like the code."""
    folder = tmp_path / "class"
    folder.mkdir()
    for name in HOSTILE_NAMES:
        if name.endswith(".zip"):
            with zipfile.ZipFile(folder / name, "w") as archive:
                archive.writestr("adder.py", GOOD)
            continue
        (folder / name).mkdir()
        if name == "dir_module":
            (folder / name / "adder.py").mkdir()          # a folder named like the module
            (folder / name / "adder.py" / "notes.txt").write_text("x")
            continue
        (folder / name / "adder.py").write_text(GOOD)
    (folder / "dir_helper" / "helper.py").mkdir()          # a folder named like a helper
    (folder / "dir_helper" / "helper.py" / "x.py").write_text("x = 1\n")
    return folder


@pytest.mark.parametrize("sandbox", ["jail", "basic"])
def test_any_name_leaves_a_complete_batch_on_every_run(tiny_lab, tmp_path, monkeypatch, sandbox):
    monkeypatch.setenv("ROBOGRADE_SANDBOX", sandbox)
    folder, out = hostile_class(tmp_path), tmp_path / "out"
    for run in range(2):
        graded = robograde("grade", "adder", folder, "--out", out, "--jobs", "2")
        assert graded.returncode == 0, graded.stderr
        assert not set("\x1b\x07\r") & set(graded.stdout + graded.stderr), "a name reached the terminal raw"
        if run:
            assert graded.stderr.count("unchanged, kept") == len(HOSTILE_NAMES)
        for class_file in ("grades.csv", "canvas.csv", "summary.html"):
            assert (out / class_file).is_file()
        rows = list(csv.DictReader((out / "grades.csv").open(encoding="utf-8")))
        names = {r["name"]: r for r in rows}
        expected = {("'" + n if n.startswith(FORMULA) else n) for n in HOSTILE_NAMES.values()}
        assert len(rows) == len(HOSTILE_NAMES) and set(names) == expected
        assert {r["total"] for n, r in names.items() if not n.startswith("dir_module")} == {"15"}
        assert names["dir_module"]["total"] == "0"
        assert len({r["folder"] for r in rows}) == len(rows)
        page = (out / "summary.html").read_text(encoding="utf-8")
        for row in rows:
            assert (out / row["folder"] / "report.html").is_file() and "~" not in row["name"]
            assert f'href="{quote(row["folder"])}/report.html"' in page
        canvas = list(csv.reader((out / "canvas.csv").open(encoding="utf-8")))[2:]
        assert sorted(r[0] for r in canvas) == sorted(names) and {r[-1] for r in canvas} >= {"15"}
    grading = json.loads((out / names["caf\\xe9"]["folder"] / "grading.json").read_text())
    assert grading["name"] == "caf\\xe9" and names["alice"]["folder"] == "alice"


def test_printable_escapes_what_a_terminal_would_obey():
    from autograder.commands.common import printable
    assert printable("a\x1b[2Jb\x07\r\x9b\u202eZ\tc") == "a\\x1b[2Jb\\x07\\x0d\\x9b\\u202eZ\\x09c"
    assert printable(os.fsdecode(b"caf\xe9")) == "caf\\xe9" and printable("José 100/100") == "José 100/100"


@pytest.mark.parametrize("problem, message", [
    ("missing", "no such folder of submissions"),
    ("empty", "no submissions"),
    ("unwritable", "cannot write to"),
])
def test_bad_batch_input_is_one_line_and_grades_nothing(tiny_lab, tmp_path, problem, message):
    folder = tmp_path / "class"
    if problem != "missing":
        folder.mkdir()
    if problem == "unwritable":
        (folder / "alice").mkdir()
        (folder / "alice" / "adder.py").write_text(GOOD)
        blocker = tmp_path / "file"
        blocker.write_text("not a folder")
        out = blocker / "out"
    else:
        out = tmp_path / "out"
    run = robograde("grade", "adder", folder, "--out", out)
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and message in run.stderr


def test_missing_secret_stops_a_hidden_grading(tiny_lab, tmp_path, monkeypatch):
    monkeypatch.delenv("ROBOGRADE_SECRET")
    monkeypatch.setattr("autograder.grade.seeds.SECRET_FILE", tmp_path / "none")
    from autograder.grade.seeds import MissingSecret, course_secret
    with pytest.raises(MissingSecret):
        course_secret()


def test_ik_end_to_end_report_shows_plots_and_the_failing_scenario(tmp_path):
    folder = tmp_path / "class"
    (folder / "kim").mkdir(parents=True)
    (folder / "kim" / "ik.py").write_text((PARTLY_WRONG_IK / "ik.py").read_text())
    out = tmp_path / "out"
    run = robograde("grade", "ik", folder, "--out", out)
    assert run.returncode == 0, run.stderr
    grading = json.loads((out / "kim" / "grading.json").read_text())
    lost = {e["name"] for e in grading["scenarios"] if e["score"] < e["points"]}
    assert "analytic_ik_reaches_targets" in lost
    report = (out / "kim" / "report.html").read_text()
    shown = [e for e in grading["scenarios"] if not e["hidden"] or e["score"] < e["points"]]
    assert any(e["hidden"] for e in shown)           # a hidden scenario that lost points
    assert report.count("data:image/png;base64,") >= len(shown)
    assert "first failure" in report


def test_pictures_of_every_public_scenario_and_of_hidden_ones_that_lost_points():
    from autograder.lab.discovery import load_lab
    from autograder.grade.pipeline import grade_submission
    lab = load_lab("ik")
    result = grade_submission(lab, PARTLY_WRONG_IK, name="kim", include_hidden=True)
    hidden_passed = [e for e in result.scenarios if e.hidden and e.score >= e.points]
    hidden_lost = [e for e in result.scenarios if e.hidden and e.score < e.points]
    assert hidden_passed and hidden_lost
    assert all(e.plots for e in result.scenarios if not e.hidden)
    assert all(e.plots for e in hidden_lost) and not any(e.plots for e in hidden_passed)
    # a replay shows everything: the TA asked for that scenario
    replay = grade_submission(lab, PARTLY_WRONG_IK, name="kim", include_hidden=True,
                              only={hidden_passed[0].name}, every_picture=True)
    assert replay.scenarios[0].score == hidden_passed[0].score and replay.scenarios[0].plots


LAZY_PICTURES = '''
from autograder.lab.plots import new_figure
from autograder.lab.scenario import Verdict, expect_scalar, scenario

DRAWN = []


def picture(name):
    DRAWN.append(name)
    figure, axes = new_figure(3, 2)
    axes.plot([0, 1], [0, 1])
    return figure


@scenario(points=2)
def NAME(ctx):
    """add, with its picture drawn only when shown"""
    got = expect_scalar(ctx.student.add(1.0, 2.0), "add")
    return Verdict(float(got == 3.0), f"add(1, 2) = {got}", figures=[lambda: picture("NAME")])
'''


def test_a_picture_given_as_a_function_is_drawn_only_when_the_report_shows_it(tiny_lab, tmp_path):
    (tiny_lab / "adder" / "scenarios.py").write_text(LAZY_PICTURES.replace("NAME", "public_sum"))
    (tiny_lab / "adder" / "hidden.py").write_text(LAZY_PICTURES.replace("NAME", "hidden_sum"))
    from autograder.lab.discovery import load_lab
    from autograder.grade.pipeline import grade_submission
    lab = load_lab("adder")
    drawn = {spec.name: spec.function.__globals__["DRAWN"] for spec in lab.scenarios(include_hidden=True)}
    for name, source, hidden_drawn in (("good", GOOD, []), ("wrong", GOOD.replace("a + b", "a - b"), ["hidden_sum"])):
        (tmp_path / name).mkdir()
        (tmp_path / name / "adder.py").write_text(source)
        for pictures in drawn.values():
            pictures.clear()
        result = grade_submission(lab, tmp_path / name, name=name, include_hidden=True, secret="s")
        plots = {e.name: len(e.plots) for e in result.scenarios}
        assert drawn["public_sum"] == ["public_sum"] and plots["public_sum"] == 1
        assert drawn["hidden_sum"] == hidden_drawn and plots["hidden_sum"] == len(hidden_drawn)


def test_a_picture_that_fails_to_draw_keeps_the_score_and_marks_a_grader_error(tiny_lab, tmp_path):
    broken = LAZY_PICTURES.replace("NAME", "public_sum").replace("DRAWN.append(name)", "raise KeyError(name)")
    (tiny_lab / "adder" / "scenarios.py").write_text(broken)
    from autograder.lab.discovery import load_lab
    from autograder.grade.pipeline import grade_submission
    (tmp_path / "good").mkdir()
    (tmp_path / "good" / "adder.py").write_text(GOOD)
    result = grade_submission(load_lab("adder"), tmp_path / "good", name="good", include_hidden=True, secret="s")
    entries = {e.name: e for e in result.scenarios}
    assert entries["public_sum"].score == 2 and entries["public_sum"].outcome == "error"
    assert "grader error drawing its picture: KeyError" in entries["public_sum"].reason
    assert entries["hidden_adds"].outcome == "ok" and result.status == "error"


@pytest.mark.parametrize("jobs", ["2", "1"])
def test_a_grading_process_that_dies_is_replaced_and_its_submission_marked_after_two_deaths(tiny_lab, tmp_path,
                                                                                            jobs):
    # A grader bug that kills its process on one submission's answer: the batch goes on in a
    # fresh pool, every other submission is graded, that one gets an "error" result. With one
    # job too: the class is graded in a pool of one, never in the command's own process.
    scenarios = tiny_lab / "adder" / "scenarios.py"
    scenarios.write_text(scenarios.read_text().replace(
        'got = expect_scalar(ctx.student.halve(3.0), "halve")',
        'got = expect_scalar(ctx.student.halve(3.0), "halve")\n    if got == 666:\n        import os; os._exit(3)'))
    folder = class_folder(tmp_path, {"alice": {"adder.py": GOOD}, "bob": {"adder.py": GOOD},
                                     "mallory": {"adder.py": GOOD.replace("x / 2", "666")},
                                     "zoe": {"adder.py": GOOD}})
    out = tmp_path / "out"
    run = robograde("grade", "adder", folder, "--out", out, "--jobs", jobs)
    assert run.returncode == 0, run.stderr
    rows = {r["name"]: r for r in csv.DictReader((out / "grades.csv").open())}
    assert {name: rows[name]["status"] for name in rows} == {"alice": "graded", "bob": "graded",
                                                             "mallory": "error", "zoe": "graded"}
    assert {rows[name]["total"] for name in ("alice", "bob", "zoe")} == {"15"}
    # the TA reads why in summary.html; no grading.json, so the next run grades mallory again
    assert "its grading process died twice" in (out / "summary.html").read_text()
    assert not (out / "mallory" / "grading.json").exists()


def test_replay_reproduces_a_hidden_scenario_from_its_seed(tiny_lab, tmp_path):
    folder = class_folder(tmp_path, {"alice": {"adder.py": GOOD.replace("a + b", "round(a + b, 1)")}})
    out = tmp_path / "out"
    assert robograde("grade", "adder", folder, "--out", out).returncode == 0
    hidden = [s for s in json.loads((out / "alice" / "grading.json").read_text())["scenarios"] if s["hidden"]][0]
    replay = robograde("replay", "adder", folder / "alice", "hidden_adds", "--seed", hidden["seed"],
                       "--out", tmp_path / "replay.html")
    assert replay.returncode == 0, replay.stderr
    assert hidden["reason"] in replay.stdout and f"seed {hidden['seed']}" in replay.stdout
    other = robograde("replay", "adder", folder / "alice", "hidden_adds", "--seed", hidden["seed"] + 1,
                      "--out", tmp_path / "other.html")
    assert hidden["reason"] not in other.stdout
    assert robograde("replay", "adder", folder / "alice", "nope").returncode == 2


def test_replay_reads_what_grade_reads_and_writes_beside_not_into_the_submission(tiny_lab, tmp_path):
    code = GOOD.replace("a + b", "round(a + b, 1)")
    folder = class_folder(tmp_path, {"alice.zip": {"alice/adder.py": code}, "bob": {"adder.py": code}})
    (folder / "linked").symlink_to(folder / "bob")
    out = tmp_path / "out"
    assert robograde("grade", "adder", folder, "--out", out).returncode == 0
    hidden = [s for s in json.loads((out / "alice" / "grading.json").read_text())["scenarios"] if s["hidden"]][0]
    before = sorted(p.name for p in folder.iterdir())
    work = tmp_path / "ta"
    work.mkdir()
    replay = robograde("replay", "adder", folder / "alice.zip", "hidden_adds", "--seed", hidden["seed"], cwd=work)
    assert replay.returncode == 0, replay.stderr
    report = work / "replay" / "adder" / "alice" / "replay-hidden_adds.html"
    assert hidden["reason"] in replay.stdout and replay.stdout.rstrip().endswith(f"report: {report}")
    assert hidden["reason"] in report.read_text()
    # from the class folder, by the name grade gave it: the same seed without --seed
    by_name = robograde("replay", "adder", folder, "hidden_adds", "--student", "bob", "--out", work / "bob", cwd=work)
    assert by_name.returncode == 0, by_name.stderr
    assert f"seed {hidden['seed']}; report: {work / 'bob' / 'replay-hidden_adds.html'}" in by_name.stdout
    assert sorted(p.name for p in folder.iterdir()) == before and not (folder / "bob" / "feedback").exists()
    for refused, message in (((folder / "linked",), "is a symbolic link"),
                             ((folder, "--student", "linked"), "is a symbolic link"),
                             ((folder, "--student", "zoe"), "no submission named 'zoe'"),
                             ((folder / "bob",), "inside the submission")):
        run = robograde("replay", "adder", refused[0], "hidden_adds", *refused[1:], cwd=folder / "bob")
        assert run.returncode == 2 and message in run.stderr, (refused, run.stderr)


def test_a_lab_of_the_same_name_in_another_folder_is_loaded_afresh(tmp_path, monkeypatch):
    from autograder.lab.discovery import load_lab
    for version, points in (("one", 3), ("two", 5)):
        root = tmp_path / version
        (root / "same").mkdir(parents=True)
        (root / "same" / "lab.toml").write_text('title = "Same"\nmodule = "same"\n')
        (root / "same" / "scenarios.py").write_text(
            f"from autograder.lab.scenario import Verdict, scenario\n\n\n@scenario(points={points})\n"
            "def only(ctx):\n    '''only'''\n    return Verdict(1.0, 'ok')\n")
        monkeypatch.setenv("ROBOGRADE_ASSIGNMENTS", str(root))
        assert load_lab("same").points() == points


def modules_of_lab(lab_name):
    return sorted(m for m in sys.modules if m.startswith(f"robograde_labs.{lab_name}."))


@pytest.mark.parametrize("jobs", [2, 1])
def test_a_batchs_pool_starts_at_once_and_imports_the_lab_before_its_first_submission(jobs):
    """Its processes import the lab while the batch reads the class, not when grading starts."""
    import multiprocessing
    from autograder.batch import grading as batch

    before = set(multiprocessing.active_children())
    with batch._start_pool(jobs, "ik") as pool:
        assert len(set(multiprocessing.active_children()) - before) == jobs
        seen = list(pool.map(modules_of_lab, ["ik"] * 4))
    assert all({"robograde_labs.ik.scenarios", "robograde_labs.ik.hidden"} <= set(s) for s in seen)


def test_statuses_say_whether_the_code_ran(tiny_lab, tmp_path):
    """graded: the code ran, right or wrong; failed: it raised (in any case that cost points),
    is missing or does not import; the same word in grades.csv, grading.json and the summary."""
    raises = "def add(a, b):\n    raise NotImplementedError()\n\ndef halve(x):\n    raise NotImplementedError()\n"
    folder = class_folder(tmp_path, {
        "alice": {"adder.py": GOOD},
        "wrong": {"adder.py": GOOD.replace("a + b", "a - b").replace("x / 2", "x * 2")},
        "raises": {"adder.py": raises},
        "sometimes": {"adder.py": GOOD.replace("return a + b", "if a < 0:\n        raise KeyError(a)\n    return a * b")},
    })
    out = tmp_path / "out"
    run = robograde("grade", "adder", folder, "--out", out, "--jobs", "2")
    assert run.returncode == 0, run.stderr
    rows = {r["name"]: r for r in csv.DictReader((out / "grades.csv").open())}
    assert {name: rows[name]["status"] for name in rows} == {"alice": "graded", "wrong": "graded",
                                                             "raises": "failed", "sometimes": "failed"}
    assert rows["wrong"]["total"] == "0" and float(rows["sometimes"]["total"]) > 0
    sometimes = json.loads((out / "sometimes" / "grading.json").read_text())
    assert sometimes["status"] == "failed"
    outcomes = {s["name"]: s["outcome"] for s in sometimes["scenarios"]}
    assert (outcomes["adds"], outcomes["halves"]) == ("failed", "ok")   # add(-1.5, 4) raised
    adds = sometimes["scenarios"][0]
    assert adds["reason"].startswith("0/3 sums right; first failure, add(1, 2): 2.0, expected 3")
    assert adds["reason"].endswith("; the code raised in 1 call: add() raised KeyError: -1.5 (adder.py, line 3)")
    summary = (out / "summary.html").read_text()
    trouble = summary.split("Not graded cleanly")[1].split("</table>")[0]
    assert "raises/report.html" in trouble and "sometimes/report.html" in trouble
    assert "wrong/report.html" not in trouble and "alice/report.html" not in trouble
    assert "status: failed" in (out / "raises" / "report.html").read_text()


def test_an_expected_exception_is_no_failure_and_the_template_is_named():
    from autograder.grade.pipeline import grade_submission
    from autograder.lab.discovery import load_lab
    lab = load_lab("ik")
    scenario = {"analytic_ik_rejects_unreachable"}
    right = grade_submission(lab, ROOT / "reference" / "ik", include_hidden=False, only=scenario)
    assert (right.status, right.scenarios[0].outcome, right.score) == ("graded", "ok", right.max_score)
    wrong = grade_submission(lab, ROOT / "tests" / "submissions" / "ik" / "wrong_exception_type",
                             include_hidden=False, only=scenario)
    assert wrong.status == "failed" and wrong.score < wrong.max_score
    template = grade_submission(lab, lab.template_dir, include_hidden=False)
    assert template.status == "failed" and template.score == 0
    assert {e.outcome for e in template.scenarios} == {"failed"}
    assert "ik.py is the lab's template, unchanged: nothing is implemented yet" in template.notes
    assert not any("template" in note for note in right.notes)
# --- what a student sees: streaming rows, one problem once, tracebacks, hints ----------------
def test_check_prints_each_row_as_its_scenario_finishes(tiny_lab, tmp_path):
    (tmp_path / "me").mkdir()
    (tmp_path / "me" / "adder.py").write_text("def add(a, b):\n    return a + b\n\ndef halve(x):\n"
                                              "    while True:\n        pass\n")
    process = subprocess.Popen([sys.executable, "-m", "autograder.cli", "check", "adder", str(tmp_path / "me")],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=ROOT,
                               env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        first = ""
        while not first.startswith("adds"):
            first = process.stdout.readline()
            assert first, "check ended before the first row"
        # halve() loops until its 2 s call limit: the first row is out while that runs
        assert process.poll() is None and "3/3 sums right" in first
        rest = process.stdout.read()
    finally:
        process.kill()
        process.wait()
    assert "halve() did not return within 2 s" in rest and "public checks: 6/10 (timeout)" in rest


def test_a_whole_file_error_is_said_once_at_the_top(tiny_lab, tmp_path):
    (tmp_path / "me").mkdir()
    (tmp_path / "me" / "adder.py").write_text("def add(a, b)\n    return a + b\n")
    run = robograde("check", "adder", tmp_path / "me")
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0] == "problem: syntax error in adder.py, line 1: expected ':' (in: def add(a, b))"
    assert run.stdout.count("expected ':'") == 2            # the reason, and Python's own last line
    assert "                ^" in run.stdout and run.stdout.index("problem:") < run.stdout.index("scenario")
    assert [line.split()[0] for line in lines if "not run (the problem above)" in line] == ["adds", "halves"]
    report = (tmp_path / "me" / "feedback" / "adder" / "report.html").read_text()
    assert report.count("syntax error in adder.py") == 1 and report.count("not run: see the problem at the top") == 2
    assert "Traceback (your code)" not in report


def test_check_takes_the_labs_file_itself_or_says_what_to_pass(tiny_lab, tmp_path):
    (tmp_path / "me").mkdir()
    (tmp_path / "me" / "adder.py").write_text(GOOD)
    (tmp_path / "me" / "notes.py").write_text("")
    run = robograde("check", "adder", tmp_path / "me" / "adder.py")
    assert run.returncode == 0 and "public checks: 10/10" in run.stdout, run.stderr
    assert (tmp_path / "me" / "feedback" / "adder" / "report.html").is_file()
    wrong = robograde("check", "adder", tmp_path / "me" / "notes.py")
    assert wrong.returncode == 2 and wrong.stderr.count("\n") == 1
    assert "the folder that holds your adder.py" in wrong.stderr and str(tmp_path / "me") in wrong.stderr


def test_a_notebook_by_another_name_gets_a_hint_how_to_export_it(tiny_lab, tmp_path):
    (tmp_path / "me").mkdir()
    (tmp_path / "me" / "Lab 1.ipynb").write_text("{}")
    run = robograde("check", "adder", tmp_path / "me")
    assert run.returncode == 0, run.stderr
    printed = " ".join(run.stdout.split())          # the table wraps long reasons
    assert printed.count("jupyter nbconvert --to script Lab 1.ipynb") == 1
    assert "name the notebook adder.ipynb, which robograde reads" in printed


def test_messages_name_a_missing_return_and_show_the_students_own_traceback(tiny_lab, tmp_path):
    (tmp_path / "me").mkdir()
    (tmp_path / "me" / "adder.py").write_text(
        "import numpy as np\nprint('LOADING')\n\ndef add(a, b):\n    a + b\n\ndef halve(x):\n"
        "    print('halving', x)\n    return split(x)\n\ndef split(x):\n    return np.sqrt(x) / undefined\n")
    run = robograde("check", "adder", tmp_path / "me")
    assert run.returncode == 0, run.stderr
    assert "add returned None, expected a number (is its return statement missing?)" in " ".join(run.stdout.split())
    assert "shape ()" not in run.stdout
    for line in ['File "adder.py", line 9, in halve', "return split(x)", 'File "adder.py", line 12, in split',
                 "NameError: name 'undefined' is not defined"]:
        assert line in run.stdout
    assert "autograder" not in run.stdout.replace(str(tmp_path), "") and "child.py" not in run.stdout
    report = (tmp_path / "me" / "feedback" / "adder" / "report.html").read_text()
    assert report.count("LOADING") == 1 and "halving 3.0" in report      # import output once
