"""A TA's batch: stopping it (SIGINT, SIGTERM), its progress lines, the LMS's download layouts.
Real subprocesses, real files, a tiny lab written into a temporary assignments folder."""
import csv
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from process_tree import descendants, still_running

ROOT = Path(__file__).resolve().parent.parent

LAB_TOML = ('title = "Adding slowly"\nmodule = "adder"\nfunctions = ["add"]\n'
            "[limits]\ncall_seconds = 100\nscenario_seconds = 100\n")
SCENARIOS = '''
from autograder.lab.scenario import Verdict, expect_scalar, scenario


@scenario(points=3)
def adds(ctx):
    """add(a, b) returns a + b"""
    got = expect_scalar(ctx.student.add(1, 2), "add")
    return Verdict(float(got == 3), f"add(1, 2) = {got}")
'''
GOOD = "def add(a, b):\n    return a + b\n"
SLOW = "import time\n\ndef add(a, b):\n    time.sleep(90)\n    return a + b\n"


@pytest.fixture
def slow_lab(tmp_path, monkeypatch):
    root = tmp_path / "assignments"
    (root / "adder").mkdir(parents=True)
    (root / "adder" / "lab.toml").write_text(LAB_TOML)
    (root / "adder" / "scenarios.py").write_text(SCENARIOS)
    monkeypatch.setenv("ROBOGRADE_ASSIGNMENTS", str(root))
    return root


def write_class(folder, submissions):
    for name, text in submissions.items():
        (folder / name).mkdir(parents=True)
        (folder / name / "adder.py").write_text(text)
    return folder


def start_batch(*args):
    return subprocess.Popen([sys.executable, "-m", "autograder.cli", "grade", "adder", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                            env={**os.environ, "PYTHONPATH": str(ROOT)}, start_new_session=True)


def read_until(stream, text):
    """The lines of stream up to the first that holds text."""
    lines = []
    for line in stream:
        lines.append(line)
        if text in line:
            return lines
    raise AssertionError(f"{text!r} never came: {''.join(lines)}")




def stop_batch(batch, signum, after):
    """Send signum once the line holding `after` is printed; (stderr, the processes that were
    running below the batch then)."""
    head = read_until(batch.stderr, after)
    below = descendants(batch.pid)
    assert below, "the batch runs its grading in processes of its own"
    if signum == signal.SIGINT:
        os.killpg(batch.pid, signum)      # as Ctrl-C does: to the terminal's whole process group
    else:
        batch.send_signal(signum)         # as `kill` or `docker stop` does: to the batch alone
    try:
        rest = batch.communicate(timeout=30)[1]    # the slow submissions would take 90 s each
    except subprocess.TimeoutExpired:
        batch.kill()
        raise AssertionError("the batch did not stop on " + signal.Signals(signum).name)
    return "".join(head) + rest, below


def test_a_signal_stops_the_batch_at_once_keeping_what_finished(slow_lab, tmp_path):
    folder = write_class(tmp_path / "class", {"alice": GOOD, "bob": SLOW, "carol": SLOW, "dave": SLOW})
    out = tmp_path / "out"

    batch = start_batch(folder, "--out", out, "--jobs", "2")
    stderr, below = stop_batch(batch, signal.SIGINT, "alice: 3/3")
    assert batch.returncode == 130, stderr
    assert "run the same command again" in stderr and "1 of 4 submissions finished" in stderr
    assert "leaked semaphore" not in stderr and "Traceback" not in stderr
    rows = {r["name"]: r for r in csv.DictReader((out / "grades.csv").open())}
    assert {name: r["total"] for name, r in rows.items()} == {"alice": "3"}
    assert "alice" in (out / "canvas.csv").read_text()
    summary = (out / "summary.html").read_text()
    assert "Interrupted" in summary and "bob" in summary
    deadline = time.monotonic() + 10
    while still_running(below) and time.monotonic() < deadline:   # SIGKILL is delivered, not awaited
        time.sleep(0.2)
    assert still_running(below) == []

    # The same command resumes: alice is kept, not graded again; SIGTERM stops it alike.
    again = start_batch(folder, "--out", out, "--jobs", "2")
    stderr, below = stop_batch(again, signal.SIGTERM, "alice: unchanged, kept")
    assert again.returncode == 143, stderr
    assert "leaked semaphore" not in stderr and "Traceback" not in stderr
    rows = {r["name"]: r for r in csv.DictReader((out / "grades.csv").open())}
    assert {name: r["total"] for name, r in rows.items()} == {"alice": "3"}
    deadline = time.monotonic() + 10
    while still_running(below) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert still_running(below) == []


def test_the_batch_prints_each_submission_as_it_finishes_and_names_one_that_runs_long(slow_lab, tmp_path):
    import io
    from autograder.batch.grading import grade_batch
    from autograder.lab.discovery import load_lab
    folder = write_class(tmp_path / "class", {"alice": GOOD, "bob": SLOW.replace("sleep(90)", "sleep(4)")})
    log = io.StringIO()
    grade_batch(load_lab("adder"), folder, tmp_path / "out", jobs=2, progress_stream=log, slow_seconds=1)
    lines = log.getvalue().splitlines()
    assert "[1/2] alice: 3/3 graded" in lines and "[2/2] bob: 3/3 graded" in lines
    slow = [line for line in lines if line.startswith("  still grading")]
    assert any(re.search(r"bob \(([2-9]|\d\d+) s\)", line) for line in slow), lines   # named again as it runs on
    assert lines.index("[2/2] bob: 3/3 graded") > lines.index(slow[0])
    assert not [line for line in lines[lines.index("[2/2] bob: 3/3 graded"):] if "still grading" in line]


def test_what_a_batch_writes_follows_the_umask_and_the_secret_stays_private(slow_lab, tmp_path, monkeypatch):
    import stat
    from autograder.batch.grading import grade_batch
    from autograder.grade import seeds
    from autograder.lab.discovery import load_lab
    from autograder.sandbox import isolation
    if os.geteuid() == 0:   # as root without Landlock, the batch shuts its folders to worker uids while it runs
        monkeypatch.setenv(isolation.SANDBOX_ENV, "basic")
        monkeypatch.setattr(isolation, "_chosen", {})
        monkeypatch.setattr(isolation, "landlock_abi", lambda: 0)
    folder = write_class(tmp_path / "class", {"alice": GOOD})
    out = tmp_path / "out"
    out.mkdir(mode=0o755)
    mode = lambda path: stat.S_IMODE(path.stat().st_mode)
    previous = os.umask(0o022)
    try:
        grade_batch(load_lab("adder"), folder, out, jobs=1, progress_stream=open(os.devnull, "w"))
        monkeypatch.setattr(seeds, "SECRET_FILE", tmp_path / "course.secret")
        seeds.ensure_secret_file()
    finally:
        os.umask(previous)
    written = [out / name for name in ("grades.csv", "canvas.csv", "summary.html")]
    written += [out / "alice" / name for name in ("report.html", "results.json", "grading.json")]
    assert {path.name: mode(path) for path in written} == {path.name: 0o644 for path in written}
    assert mode(out) == 0o755 and mode(folder) == 0o755     # the TA's folders again, once the workers are gone
    assert mode(tmp_path / "course.secret") == 0o600


def test_people_read_two_decimals_and_json_keeps_full_precision(slow_lab, tmp_path):
    import json
    (slow_lab / "adder" / "scenarios.py").write_text(SCENARIOS.replace("float(got == 3)", "5 / 7 if got == 3 else 0.0"))
    folder = write_class(tmp_path / "class", {"alice": GOOD, "bob": GOOD})
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "grade", "adder", folder, "--out", out],
                         capture_output=True, text=True, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert run.returncode == 0, run.stderr
    assert "alice: 2.14/3 graded" in run.stderr                       # 3 * 5/7 = 2.142857...
    rows = {r["name"]: r for r in csv.DictReader((out / "grades.csv").open())}
    assert (rows["alice"]["total"], rows["alice"]["adds"], rows["alice"]["max"]) == ("2.14", "2.14", "3")
    assert (out / "canvas.csv").read_text().splitlines()[2].endswith(",2.14")
    assert "2.14 / 3" in (out / "alice" / "report.html").read_text()
    summary = (out / "summary.html").read_text()
    assert "2.14 / 3" in summary and "2.142" not in summary
    graded = json.loads((out / "alice" / "grading.json").read_text())
    assert graded["score"] == graded["scenarios"][0]["score"] == 5 / 7 * 3          # not 2.1429
    tests = json.loads((out / "alice" / "results.json").read_text())["tests"]
    assert [t["score"] for t in tests] == [5 / 7 * 3]                                # Gradescope sums these


def test_a_grading_json_written_with_four_decimals_is_kept_on_resume(slow_lab, tmp_path):
    import json
    (slow_lab / "adder" / "scenarios.py").write_text(SCENARIOS.replace("float(got == 3)", "5 / 7 if got == 3 else 0.0"))
    folder = write_class(tmp_path / "class", {"alice": GOOD})
    out = tmp_path / "out"
    command = [sys.executable, "-m", "autograder.cli", "grade", "adder", folder, "--out", out]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    assert subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env).returncode == 0
    path = out / "alice" / "grading.json"
    older = json.loads(path.read_text())     # what the pipeline wrote when it rounded to 4 decimals
    older["score"] = older["scenarios"][0]["score"] = 2.1429
    path.write_text(json.dumps(older))
    again = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env)
    assert again.returncode == 0, again.stderr
    assert "alice: unchanged, kept (2.14/3 graded)" in again.stderr
    assert json.loads(path.read_text())["score"] == 2.1429
    rows = list(csv.DictReader((out / "grades.csv").open()))
    assert (rows[0]["total"], rows[0]["adds"]) == ("2.14", "2.14")


# --- the LMS's own download layouts -------------------------------------------------------------
ROSTER = ("Student,ID,SIS User ID,SIS Login ID,Section,adder\n"
          "    Points Possible,,,,,3\n"
          '"Liddell, Alice",101,S-101,alice,Mon,\n'
          '"Bee, Bob",102,S-102,bob,Mon,\n'
          '"Carroll, Carol",103,S-103,carol,Tue,\n'
          '"Dodo, Dora",104,S-104,dora,Tue,\n')
HELPED = "from helper import plus\n\ndef add(a, b):\n    return plus(a, b)\n"
HELPER = "def plus(a, b):\n    return a + b\n"
WRONG = "def add(a, b):\n    return a - b\n"


def grade_cli(folder, out, *args):
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "grade", "adder", folder, "--out", out,
                          "--jobs", "2", *map(str, args)], capture_output=True, text=True, cwd=ROOT,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=600)
    assert run.returncode == 0, run.stderr
    grades = {r["name"]: r for r in csv.DictReader((out / "grades.csv").open())}
    canvas = {r[1] or r[0]: r for r in list(csv.reader((out / "canvas.csv").open()))[2:]}
    return run, grades, canvas


def test_canvas_download_loose_files_late_resubmitted_zipped_and_anonymous(slow_lab, tmp_path):
    import zipfile
    folder = tmp_path / "canvas"
    folder.mkdir()
    files = {"liddellalice_101_5551_adder.py": HELPED, "liddellalice_101_5552_helper.py": HELPER,
             "beebob_LATE_102_5560_adder-1.py": GOOD, "LATE_anon_Zk9Qw_5581_adder.py": GOOD,
             "notes.txt": "grading notes", "adder.py": GOOD}
    for name, text in files.items():
        (folder / name).write_text(text)
    with zipfile.ZipFile(folder / "carrollcarol_103_5570_adder.zip", "w") as archive:
        archive.writestr("carol/adder.py", WRONG)
    (tmp_path / "roster.csv").write_text(ROSTER)
    out = tmp_path / "out"

    run, grades, canvas = grade_cli(folder, out, "--roster", tmp_path / "roster.csv")
    assert {n: r["total"] for n, r in grades.items()} == {
        "liddellalice": "3", "beebob": "3", "carrollcarol": "0", "anon_Zk9Qw": "3", "dora": ""}
    assert (grades["dora"]["status"], grades["dora"]["folder"], grades["dora"]["max"]) == ("missing", "", "3")
    # Canvas's LATE mark, shown and never costing a point
    assert {n: r["late"] for n, r in grades.items()} == {
        "liddellalice": "", "beebob": "yes", "carrollcarol": "", "anon_Zk9Qw": "yes", "dora": ""}
    assert canvas["101"] == ["Liddell, Alice", "101", "S-101", "alice", "Mon", "3"]     # matched by Canvas's user ID
    assert canvas["102"][-1] == "3" and canvas["103"][-1] == "0"
    assert canvas["104"] == ["Dodo, Dora", "104", "S-104", "dora", "Tue", ""]          # blank: Canvas leaves it
    assert "not graded: notes.txt: not a submission" in run.stderr
    assert "not graded: adder.py: adder.py at the top, named like the lab's own file" in run.stderr
    assert "1 students of the roster have no submission (dora)" in run.stdout
    summary = (out / "summary.html").read_text()
    assert "notes.txt" in summary and "dora" in summary.split("No submission")[1]
    everyone = summary.split("Every submission")[1]
    assert re.search(r">beebob<.*?<td class=\"late\" title=\"Canvas marked it LATE[^\"]*\">late</td>", everyone, re.S)
    assert not re.search(r">liddellalice<[^\n]*late", everyone)
    assert (out / "liddellalice" / "report.html").is_file()

    again, grades, canvas = grade_cli(folder, out, "--roster", tmp_path / "roster.csv", "--missing", "zero")
    assert (grades["dora"]["total"], canvas["104"][-1]) == ("0", "0")
    assert "liddellalice: unchanged, kept" in again.stderr


def test_moodle_download_folders_and_loose_files_matched_to_the_roster_by_name(slow_lab, tmp_path):
    folder = tmp_path / "moodle"
    (folder / "Alice Liddell_4411_assignsubmission_file_").mkdir(parents=True)
    (folder / "Alice Liddell_4411_assignsubmission_file_" / "adder.py").write_text(GOOD)
    (folder / "Bob Bee_4412_assignsubmission_file_adder.py").write_text(WRONG)
    (folder / "Carol Carroll_4413_assignsubmission_onlinetext_").mkdir()
    (folder / "Carol Carroll_4413_assignsubmission_onlinetext_" / "onlinetext.html").write_text("<p>hi</p>")
    (tmp_path / "roster.csv").write_text(ROSTER)
    out = tmp_path / "out"
    run, grades, canvas = grade_cli(folder, out, "--roster", tmp_path / "roster.csv")
    assert {n: r["total"] for n, r in grades.items()} == {"Alice Liddell": "3", "Bob Bee": "0", "carol": "",
                                                          "dora": ""}
    assert canvas["101"][-1] == "3" and canvas["102"][-1] == "0"
    assert "Moodle's onlinetext submission, not a file to grade" in run.stderr
    assert (out / "Alice Liddell" / "report.html").is_file()


def test_gradescope_export_with_its_metadata_and_a_group_submission(slow_lab, tmp_path):
    export = tmp_path / "gradescope" / "assignment_77_export"
    for submission, text in (("submission_9001", GOOD), ("submission_9002", WRONG)):
        (export / submission).mkdir(parents=True)
        (export / submission / "adder.py").write_text(text)
    (export / "submission_metadata.yml").write_text(
        "---\nsubmission_9001:\n  :submitters:\n  - :name: Alice Liddell\n    :sid: S-101\n"
        "    :email: alice@example.edu\n  :created_at: 2026-01-01 00:00:00.000000000 -08:00\n  :score: 3.0\n"
        "submission_9002:\n  :submitters:\n  - :name: Bob Bee\n    :sid: 'S-102'\n    :email: bob@example.edu\n"
        "  - :name: Carol Carroll\n    :sid: ''\n    :email: carol@example.edu\n  :created_at: 2026-01-02 00:00:00\n")
    (tmp_path / "roster.csv").write_text(ROSTER)
    out = tmp_path / "out"
    run, grades, canvas = grade_cli(tmp_path / "gradescope", out, "--roster", tmp_path / "roster.csv")
    assert {n: r["total"] for n, r in grades.items()} == {"S-101": "3", "S-102+carol@example.edu": "0",
                                                          "dora": ""}
    assert {student: canvas[student][-1] for student in ("101", "102", "103", "104")} == {
        "101": "3", "102": "0", "103": "0", "104": ""}                  # each member of the group
    assert {n: r["late"] for n, r in grades.items()} == {"S-101": "", "S-102+carol@example.edu": "", "dora": ""}

    # Given the due date, the export's submission times say who was late (the scores stay)
    # 9001 at 08:00 UTC, 9002 at midnight local time: after 14:00 UTC in any zone up to +10
    run, grades, _ = grade_cli(tmp_path / "gradescope", out, "--roster", tmp_path / "roster.csv",
                               "--due", "2026-01-01 06:00 -08:00")
    assert {n: (r["late"], r["total"]) for n, r in grades.items()} == {
        "S-101": ("", "3"), "S-102+carol@example.edu": ("yes", "0"), "dora": ("", "")}
    assert "after the due date 2026-01-01 06:00:00-08:00" in (out / "summary.html").read_text()


def test_gradescope_metadata_reads_the_submitters_not_those_of_older_submissions(tmp_path):
    from autograder.batch.layouts import read_gradescope_metadata
    metadata = tmp_path / "submission_metadata.yml"
    metadata.write_text(
        "---\nsubmission_1:\n  :submitters:\n  - :name: \"Zo\\u00e9 O'Hara\"\n    :sid: '7'\n    :email: z@x.org\n"
        "  :history:\n  - :id: 9\n    :submitters:\n    - :name: Someone Else\n      :sid: '8'\n"
        "submission_2:\n  :submitters:\n    - :name: 'Ann ''Nan'' Lee'\n      :sid: ~\n      :email: ann@x.org\n")
    found = read_gradescope_metadata(metadata)
    assert [(m.student, m.sis_user_id, m.email) for m in found["submission_1"]] == [("Zo\u00e9 O'Hara", "7", "z@x.org")]
    assert [(m.student, m.sis_user_id, m.sis_login_id) for m in found["submission_2"]] == [
        ("Ann 'Nan' Lee", "", "ann@x.org")]
