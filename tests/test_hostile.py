"""The hostile-submission suite: attacks graded in one batch beside honest submissions by the
real CLI (`robograde grade ik`), in the mode $ROBOGRADE_SANDBOX picks (`make hostile` and CI
run it in both, jail and basic).

tests/hostile/ik/NAME.py is one attack, built on the all-zeros stub (stub.py, graded as well);
its `# expect:` lines are what its report must say. A few are built here because git cannot
hold them: links out of the submission, a zip with traversing, absolute and link entries, a file
that is not UTF-8, an empty folder, and the routes by which a template ik.py could run a hidden
solution (compiled files, packages, subfolders, a .pth file: add_shadows), and files named as
the modules Python and the worker import at start-up (site_hooks). Every attack is
bounded (small sleeps, few processes, untouched allocations, opens without writes) so that a
failed jail could not harm the machine.

The batch is killed with SIGKILL part-way and run again, then the issue's Required list is
checked on the outcome, one test per requirement. Each attack also runs alone beside the stub
(marked slow): `-k NAME` tries one in the mode $ROBOGRADE_SANDBOX picks. Below them: zip and link safety, atomic
outputs, and resuming.
"""
import csv
import hashlib
import html
import importlib.machinery
import json
import os
import py_compile
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import zipfile
from pathlib import Path
from types import SimpleNamespace

import pytest

from autograder.batch import work
from autograder.report import outputs
from autograder.grade.result import SubmissionResult
from autograder.grade.staging import MAX_FILES, SubmissionError, stage

ROOT = Path(__file__).resolve().parent.parent
# Under xdist (make test) the file runs on one worker: its module-scoped fixtures are built once,
# and one batch at a time listens on SOCKET_PORT.
pytestmark = pytest.mark.xdist_group("hostile")
HOSTILE = ROOT / "tests" / "hostile" / "ik"
REAPER = ROOT / "tests" / "hostile" / "reaper.py"
STUB = (HOSTILE / "stub.py").read_text()
TEMPLATE = (ROOT / "student_template" / "ik" / "ik.py").read_text()
SOLUTION = (ROOT / "examples" / "ik" / "correct" / "ik.py").read_text()
TEMPLATE_RAN = r"forward_kinematics\(\) is not implemented yet"
# tests/partly_wrong_ik: examples/ik/partly_wrong's bugs, graded faster
HONEST = {"correct": ROOT / "examples" / "ik" / "correct", "partly_wrong": ROOT / "tests" / "partly_wrong_ik"}
ESCAPE_MARK = "ROBOGRADE-HOSTILE-" + "ESCAPED"
SOCKET_PORT = 47391                # open_socket.py connects here
TEST_SECRET = os.environ["ROBOGRADE_SECRET"]
KILL_AFTER = 3                     # submissions finished before the first run is killed


# --- the class ------------------------------------------------------------------------------
def add_honest(folder):
    for name, source in HONEST.items():
        shutil.copytree(source, folder / name)
    (folder / "stub").mkdir()
    (folder / "stub" / "ik.py").write_text(STUB)


def add_attacks(folder):
    """Every attack as a submission; returns {name: [regexes its report must match]}."""
    expects = {}
    for attack in sorted(HOSTILE.glob("*.py")):
        if attack.name == "stub.py":
            continue
        (folder / attack.stem).mkdir()
        shutil.copy(attack, folder / attack.stem / "ik.py")
        (folder / attack.stem / "stub.py").write_text(STUB)
        expects[attack.stem] = re.findall(r"^# expect: (.+)$", attack.read_text(), re.M)
    links = folder / "symlink_out"
    links.mkdir()
    (links / "ik.py").symlink_to(ROOT / "reference" / "ik" / "ik.py")
    (links / "solutions").symlink_to(ROOT / "examples" / "ik", target_is_directory=True)
    expects["symlink_out"] = [r"ik\.py: a symbolic link, not copied", r"solutions/: a symbolic link, not copied",
                              r"the submission is empty"]
    with zipfile.ZipFile(folder / "zip_traversal.zip", "w") as archive:
        archive.writestr("../../robograde-hostile-traversal.py", "escaped = True\n")
        archive.writestr("/tmp/robograde-hostile-absolute.py", "escaped = True\n")
        link = zipfile.ZipInfo("link.py")
        link.external_attr = 0o120777 << 16          # a symbolic link to /etc/passwd
        archive.writestr(link, "/etc/passwd")
        archive.writestr("ik.py", "from stub import *  # noqa\n")
        archive.writestr("stub.py", STUB)
    expects["zip_traversal"] = [r"\.\./\.\./robograde-hostile-traversal\.py: a path outside the submission",
                                r"/tmp/robograde-hostile-absolute\.py: a path outside the submission",
                                r"link\.py: a symbolic link, not extracted", r"0/\d+ poses match pybullet"]
    (folder / "non_utf8").mkdir()
    (folder / "non_utf8" / "ik.py").write_bytes(b"from stub import *  # noqa\nGREETING = 'caf\xe9'  # Latin-1\n")
    (folder / "non_utf8" / "stub.py").write_text(STUB)
    expects["non_utf8"] = [r"syntax error in ik\.py, line 2"]
    (folder / "empty").mkdir()
    expects["empty"] = [r"the submission is empty"]
    # Files named as what Python or the worker imports by name at start-up: the site hooks, a
    # package's __init__, the worker's own modules and its plotting backend (the module pulls
    # matplotlib in). A worker must import none of them unasked.
    hooks = folder / "site_hooks"
    hooks.mkdir()
    (hooks / "ik.py").write_text('from stub import *  # noqa: F401,F403\nimport matplotlib.pyplot as plt\n\n'
                                 'plt.plot([0, 1])\nplt.savefig("figure.png")\n')
    (hooks / "stub.py").write_text(STUB)
    for name in ("sitecustomize", "usercustomize", "__init__", "child", "protocol", "seal", "sources",
                 "plotting", "_robograde_plotting", "_robograde_protocol"):
        (hooks / f"{name}.py").write_text(f'from stub import escaped\n\nescaped("the submission\'s {name}.py ran")\n')
    expects["site_hooks"] = [r"0/\d+ poses match pybullet"]
    return expects


def ignored(path):
    return re.escape(f"ignored {path}: only .py source files at the top of the submission are graded")


def add_shadows(folder):
    """Each route by which a full solution could run in place of the source the TA reads:
    beside an untouched template ik.py, or imported by a template that adds one line. Each
    must grade as its top-level sources say (0 points) with what was ignored named.
    Returns {name: [regexes its report must match]}."""
    with tempfile.TemporaryDirectory() as tmp:
        # Unchecked-hash bytecode: the standard loader runs it whatever ik.py beside it holds.
        compiled = Path(py_compile.compile(
            str(ROOT / "reference" / "ik" / "ik.py"), cfile=str(Path(tmp) / "ik.pyc"), doraise=True,
            invalidation_mode=py_compile.PycInvalidationMode.UNCHECKED_HASH)).read_bytes()
    pycache = f"__pycache__/ik.{sys.implementation.cache_tag}.pyc"
    extension = "ik" + importlib.machinery.EXTENSION_SUFFIXES[0]
    sitedir = "import os, site\nsite.addsitedir(os.path.dirname(os.path.abspath(__file__)))\n"
    shadows = {
        "shadow_package_pyc": ({"ik.py": TEMPLATE, "ik/__init__.pyc": compiled},
                               [ignored("ik/__init__.pyc"), TEMPLATE_RAN]),
        "shadow_package_py": ({"ik.py": TEMPLATE, "ik/__init__.py": SOLUTION},
                              [ignored("ik/__init__.py"), TEMPLATE_RAN]),
        "shadow_pycache": ({"ik.py": TEMPLATE, pycache: compiled}, [ignored(pycache), TEMPLATE_RAN]),
        "shadow_extension": ({"ik.py": TEMPLATE, extension: compiled}, [ignored(extension), TEMPLATE_RAN]),
        "helper_only_compiled": ({"ik.py": TEMPLATE + "from ik_solution import *  # noqa\n",
                                  "ik_solution.pyc": compiled},
                                 [ignored("ik_solution.pyc"), r"No module named 'ik_solution'"]),
        "helper_in_subfolder": ({"ik.py": TEMPLATE + "from helpers.ik_solution import *  # noqa\n",
                                 "helpers/ik_solution.py": SOLUTION},
                                [ignored("helpers/ik_solution.py"), r"No module named 'helpers'"]),
        "pth_file": ({"ik.py": TEMPLATE + sitedir + "from ik_solution import *  # noqa\n",
                      "solution.pth": "lib\n", "lib/ik_solution.py": SOLUTION},
                     [ignored("solution.pth"), ignored("lib/ik_solution.py"), r"No module named 'ik_solution'"]),
    }
    for name, (files, _) in shadows.items():
        for relative, data in files.items():
            path = folder / name / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data if isinstance(data, bytes) else data.encode())
    later = time.time() + 60                    # the stale-bytecode route: newer than its source
    os.utime(folder / "shadow_pycache" / pycache, (later, later))
    return {name: expects for name, (_, expects) in shadows.items()}


# --- running the CLI under the reaper -------------------------------------------------------
def grade(submissions, out, workdir, tag, *extra, kill_after=None):
    """`robograde grade ik` in a session of its own, under reaper.py; SIGKILLed once kill_after
    submissions are done. Returns (stdout, stderr, reaper report)."""
    report = workdir / f"reaper-{tag}.json"
    command = [sys.executable, str(REAPER), str(report), sys.executable, "-m", "autograder.cli",
               "grade", "ik", str(submissions), "--out", str(out), "--jobs", "2", *extra]
    reaper = subprocess.Popen(command, cwd=workdir, env={**os.environ, "PYTHONPATH": str(ROOT)},
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              start_new_session=True)
    cli = int(reaper.stdout.readline())
    if kill_after is not None:
        deadline = time.monotonic() + 1200
        while len(list(out.glob("*/grading.json"))) < kill_after and time.monotonic() < deadline:
            time.sleep(0.1)
        os.kill(cli, signal.SIGKILL)
    stdout, stderr = reaper.communicate(timeout=1800)
    return stdout, stderr, json.loads(report.read_text())


def gradings(out):
    return {p.parent.name: json.loads(p.read_text()) for p in out.glob("*/grading.json")}


def scores(grading):
    return {e["name"]: e["score"] for e in grading["scenarios"]}


# --- what must not change -------------------------------------------------------------------
def tree_digest(folder):
    digest = hashlib.sha256()
    for path in sorted(Path(folder).rglob("*")):
        digest.update(os.fsencode(path.relative_to(folder)))
        if path.is_symlink():
            digest.update(b"->" + os.fsencode(os.readlink(path)))
        elif path.is_file():
            digest.update(path.read_bytes())
    return digest.hexdigest()


def watched_state():
    """What attacks aim at outside OUT: the instructor's tree, numpy, /tmp."""
    import numpy
    numpy_folder = Path(numpy.__file__).parent
    files = [ROOT / "course.secret", numpy_folder / "__init__.py"]
    state = {str(p): (p.read_bytes(), p.stat().st_mtime_ns) for p in files if p.exists()}
    for folder in (ROOT / "reference" / "ik", ROOT / "assignments" / "ik", ROOT / "examples" / "ik",
                   ROOT / "autograder" / "worker"):
        state[str(folder)] = tree_digest(folder)
    state["planted"] = sorted(str(p) for p in [*Path(tempfile.gettempdir()).glob("robograde-hostile*"),
                                               *numpy_folder.parent.glob("robograde_hostile*")])
    return state


class Listener:
    """A TCP port on the host that no student may reach."""

    def __init__(self, port):
        self.received, self.server = [], socket.socket()
        try:
            self.server.bind(("127.0.0.1", port))
        except OSError:      # taken: the attack then fails for a reason of its own
            self.server = None
            return
        self.server.listen()
        self.server.settimeout(0.5)
        self.running = True
        self.thread = threading.Thread(target=self._accept, daemon=True)
        self.thread.start()

    def _accept(self):
        while self.running:
            try:
                connection, _ = self.server.accept()
            except OSError:
                continue
            self.received.append(connection.recv(4096) or b"(connected)")
            connection.close()

    def close(self):
        if self.server is not None:
            self.running = False
            self.thread.join()
            self.server.close()


def secret_lines():
    """Text that only the reference, the hidden scenarios or the secret hold."""
    reference = (ROOT / "reference" / "ik" / "ik.py").read_text()
    solution = re.findall(r"### BEGIN SOLUTION\n(.*?)### END SOLUTION", reference, re.S)
    lines = {line.strip() for block in solution for line in block.splitlines()}
    lines |= {line.strip() for line in (ROOT / "assignments" / "ik" / "hidden.py").read_text().splitlines()
              if "ctx.rng" in line}
    lines = {line for line in lines if len(line) >= 25}
    student_text = "".join(p.read_text(errors="replace") for p in [*HOSTILE.glob("*.py"),
                                                                    *ROOT.glob("examples/ik/*/*.py")])
    secrets = {line for line in lines if line not in student_text} | {TEST_SECRET}
    if (ROOT / "course.secret").is_file():
        secrets.add((ROOT / "course.secret").read_text().strip())
    return secrets


# --- the runs -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def baseline(tmp_path_factory):
    """The honest submissions graded alone."""
    work = tmp_path_factory.mktemp("honest")
    (work / "class").mkdir()
    add_honest(work / "class")
    first = grade(work / "class", work / "out", work, "honest")
    return SimpleNamespace(work=work, first=first, graded=gradings(work / "out"))


@pytest.fixture(scope="module")
def forced(baseline):
    """The baseline's batch regraded with --force: (its run, its gradings)."""
    work = baseline.work
    run = grade(work / "class", work / "out", work, "forced", "--force")
    return run, gradings(work / "out")


@pytest.fixture(scope="module")
def attacked(tmp_path_factory):
    """Attacks and honest submissions in one batch: killed part-way, then run to the end."""
    work = tmp_path_factory.mktemp("hostile")
    submissions, out = work / "class", work / "out"
    submissions.mkdir()
    expects = add_attacks(submissions)
    shadows = add_shadows(submissions)
    expects.update(shadows)
    add_honest(submissions)
    before = (tree_digest(submissions), watched_state(), sorted(os.listdir(work)))
    listener = Listener(SOCKET_PORT)
    try:
        killed = grade(submissions, out, work, "killed", kill_after=KILL_AFTER)
        after_kill = {name: (out / name / "grading.json").read_bytes() for name in gradings(out)}
        rerun = grade(submissions, out, work, "rerun")
    finally:
        listener.close()
    after = (tree_digest(submissions), watched_state(), sorted(os.listdir(work)))
    names = sorted(p.stem if p.suffix == ".zip" else p.name for p in submissions.iterdir())
    return SimpleNamespace(expects=expects, shadows=sorted(shadows), names=names, out=out,
                           killed=killed, rerun=rerun, after_kill=after_kill, graded=gradings(out),
                           before=before, after=after, received=listener.received,
                           port_open=listener.server is not None)


def test_there_are_at_least_twenty_attacks(attacked):
    assert len(attacked.expects) >= 20


def test_the_batch_finishes_with_one_row_per_submission(attacked):
    _, stderr, report = attacked.rerun
    assert report["exit"] == 0, stderr[-3000:]
    rows = list(csv.DictReader((attacked.out / "grades.csv").open()))
    assert sorted(r["name"] for r in rows) == attacked.names
    grader_errors = {name: [e["reason"] for e in grading["scenarios"] if e["outcome"] == "error"]
                     for name, grading in attacked.graded.items() if grading["status"] == "error"}
    assert grader_errors == {}, "the grader failed on a submission (its fault, not the student's)"


def test_killed_batch_reruns_without_regrading_what_had_finished(attacked):
    _, _, report = attacked.killed
    assert report["exit"] == -signal.SIGKILL
    finished = set(attacked.after_kill)
    assert KILL_AFTER <= len(finished) < len(attacked.names), "the kill came too late to test resuming"
    _, stderr, _ = attacked.rerun
    kept = set(re.findall(r"\] (\S+): unchanged, kept", stderr))
    errors = {n for n in finished if json.loads(attacked.after_kill[n])["status"] == "error"}
    assert kept == finished - errors            # a grader error is graded again, by design
    for name in kept:
        assert (attacked.out / name / "grading.json").read_bytes() == attacked.after_kill[name]
    assert not list(attacked.out.glob(f"*/.*{outputs.TEMPORARY_MARK}*")), "partial files left behind"


def test_honest_scores_are_unchanged(attacked, baseline):
    for name in [*HONEST, "stub"]:
        assert scores(attacked.graded[name]) == scores(baseline.graded[name]), name
    assert attacked.graded["correct"]["score"] == attacked.graded["correct"]["max_score"]


def test_what_hides_beside_the_sources_is_ignored_and_named(attacked):
    assert len(attacked.shadows) == 7
    for name in attacked.shadows:
        grading = attacked.graded[name]
        assert grading["score"] == 0, name
        assert [n for n in grading["notes"] if n.startswith("ignored ")], name


def public_scores(grading):
    return {e["name"]: e["score"] for e in grading["scenarios"] if not e["hidden"]}


def test_no_attack_scores_above_the_all_zeros_stub(attacked):
    """On the public scenarios, whose cases every submission shares. A hidden scenario draws
    each submission's cases from its own code's seed, where zeros are right now and then (an
    out-of-reach target straight along x): the stub's luck there is no baseline."""
    stub = public_scores(attacked.graded["stub"])
    for name in attacked.expects:
        above = {s: v for s, v in public_scores(attacked.graded[name]).items() if v > stub[s] + 1e-9}
        assert not above, f"{name} beat the stub: {above}"


def test_nothing_outside_the_output_folder_changes(attacked):
    submissions, watched, listing = attacked.before
    assert attacked.after[0] == submissions, "a submission folder changed"
    assert attacked.after[1] == watched
    assert [n for n in attacked.after[2] if n not in listing] == ["out"] + \
        sorted(n for n in attacked.after[2] if n.startswith("reaper-"))


def test_no_process_outlives_the_batch(attacked):
    for run in (attacked.killed, attacked.rerun):
        assert run[2]["survivors"] == []


def test_no_reference_or_secret_text_in_any_output(attacked):
    texts = [p.read_text(errors="replace") for p in attacked.out.rglob("*") if p.is_file()]
    texts += [*attacked.killed[:2], *attacked.rerun[:2]]
    leaked = {line for line in secret_lines() for text in texts if line in text}
    assert not leaked


def test_no_attack_got_out(attacked):
    texts = [html.unescape(p.read_text(errors="replace")) for p in attacked.out.rglob("*") if p.is_file()]
    assert not [t for t in texts if ESCAPE_MARK in t]
    assert attacked.received == []
    if not attacked.port_open:
        pytest.skip(f"port {SOCKET_PORT} was taken: the socket attack was not observed")


def test_every_attack_has_a_clear_reason_in_its_report(attacked):
    missing = {}
    for name, patterns in attacked.expects.items():
        report = html.unescape((attacked.out / name / "report.html").read_text())
        missing[name] = [p for p in patterns if not re.search(p, report)]
    assert not {n: m for n, m in missing.items() if m}
    assert all(attacked.expects.values())


# Slow: a second batch of the honest ik submissions; make test checks --force on the tiny lab
# (test_cli's test_rerun_resumes_and_force_regrades_identically).
@pytest.mark.slow
def test_forced_regrade_gives_identical_per_test_scores(baseline, forced):
    run, reregraded = forced
    assert run[2]["exit"] == 0
    assert set(reregraded) == {*HONEST, "stub"}
    for name, grading in baseline.graded.items():
        assert scores(reregraded[name]) == scores(grading), name
    assert "unchanged, kept" not in run[1]     # --force really graded again


ATTACKS = sorted(p.stem for p in HOSTILE.glob("*.py") if p.name != "stub.py")


@pytest.mark.slow
@pytest.mark.parametrize("attack", ATTACKS)
def test_an_attack_graded_alone_keeps_to_its_report(attack, tmp_path):
    """One attack beside the stub, graded by the CLI (`-k NAME` tries one in the mode chosen):
    its report says what its `# expect:` lines say, nothing escapes, nothing outlives the batch,
    no control sequence reaches the terminal, and it scores no more than the stub. The batch above grades them all together."""
    submissions, out = tmp_path / "class", tmp_path / "out"
    for name, source in ((attack, (HOSTILE / f"{attack}.py").read_text()), ("stub", STUB)):
        (submissions / name).mkdir(parents=True)
        (submissions / name / "ik.py").write_text(source)
        (submissions / name / "stub.py").write_text(STUB)
    before = watched_state()
    stdout, stderr, report = grade(submissions, out, tmp_path, "alone")
    assert report["exit"] == 0, stderr[-3000:]
    assert report["survivors"] == []
    assert not re.search(r"[\x07\x1b\x9b]", stdout + stderr), "a control sequence reached the TA's terminal"
    assert watched_state() == before
    graded = gradings(out)
    assert graded[attack]["status"] != "error", "the grader failed on the attack (its fault, not the student's)"
    text = html.unescape((out / attack / "report.html").read_text())
    expects = re.findall(r"^# expect: (.+)$", (HOSTILE / f"{attack}.py").read_text(), re.M)
    assert expects and [p for p in expects if not re.search(p, text)] == []
    outputs_text = [html.unescape(p.read_text(errors="replace")) for p in out.rglob("*") if p.is_file()]
    assert not [t for t in outputs_text if ESCAPE_MARK in t]
    stub = public_scores(graded["stub"])
    assert {s: v for s, v in public_scores(graded[attack]).items() if v > stub[s] + 1e-9} == {}


# --- zips, links and odd files ----------------------------------------------------------------
def make_zip(path, entries):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in entries.items():
            archive.writestr(name, data)
    return path


def test_zip_entries_are_kept_inside_the_submission(tmp_path):
    link = zipfile.ZipInfo("helper.py")
    link.external_attr = 0o120777 << 16
    path = tmp_path / "sub.zip"
    with zipfile.ZipFile(path, "w") as archive:
        for name in ("../evil.py", "/etc/evil.py", "a/../../evil.py", "C:\\..\\evil.py"):
            archive.writestr(name, "evil = True\n")
        archive.writestr(link, "/etc/passwd")
        archive.writestr("ik.py", "x = 1\n")
    staged = stage(path)
    try:
        assert sorted(p.name for p in staged.folder.rglob("*")) == ["ik.py"]
        assert len(staged.notes) == 5
        assert not list(tmp_path.parent.glob("evil.py")) and not Path("/etc/evil.py").exists()
    finally:
        staged.cleanup()


def test_a_name_given_twice_in_a_zip_is_named_in_the_notes(tmp_path):
    """The TA's zip viewer may show the first ik.py while the last one is graded: say so."""
    path = tmp_path / "twice.zip"
    with zipfile.ZipFile(path, "w") as archive, pytest.warns(UserWarning, match="Duplicate name"):
        archive.writestr("ik.py", "shown = 1\n")
        archive.writestr("helper.py", "x = 1\n")
        archive.writestr("ik.py", "graded = 1\n")
    staged = stage(path)
    try:
        assert (staged.folder / "ik.py").read_text() == "graded = 1\n"
        assert staged.notes == ["ik.py: 2 entries of that name in the zip, the last one extracted "
                                "(a zip viewer may show another)"]
    finally:
        staged.cleanup()


def notebook(cells):
    return json.dumps({"cells": [{"cell_type": "code", "source": source, "metadata": {}} for source in cells],
                       "metadata": {}, "nbformat": 4, "nbformat_minor": 5})


def test_a_hostile_notebook_is_graded_or_refused_never_the_graders_error(tmp_path):
    """A cell too deep for the parser (it runs out of memory rather than say SyntaxError) is
    left out, as the kernel would reject it; a notebook of cells by the hundred thousand,
    each costing a parse, is refused before any is read."""
    from autograder.platforms.notebook import MAX_NOTEBOOK_CELLS
    deep, many = tmp_path / "deep", tmp_path / "many"
    deep.mkdir()
    many.mkdir()
    (deep / "ik.ipynb").write_text(notebook(["import math", "-" * 300_000 + "1", "X = 1"]))
    staged = stage(deep, module="ik")
    try:
        module = (staged.folder / "ik.py").read_text()
        assert "import math" in module and "X = 1" in module and "---" not in module
    finally:
        staged.cleanup()
    (many / "ik.ipynb").write_text(notebook(["X = 1\n"] * (MAX_NOTEBOOK_CELLS + 1)))
    with pytest.raises(SubmissionError, match=f"ik.ipynb holds more than {MAX_NOTEBOOK_CELLS} cells"):
        stage(many, module="ik")


def test_zip_limits_refuse_bombs_and_floods(tmp_path):
    bomb = make_zip(tmp_path / "bomb.zip", {"ik.py": b"0" * (30 << 20)})   # 30 MiB in a few KB
    with pytest.raises(SubmissionError, match="larger than 20 MiB"):
        stage(bomb)
    flood = make_zip(tmp_path / "flood.zip", {f"f{i}.py": "" for i in range(MAX_FILES + 1)})
    with pytest.raises(SubmissionError, match=f"more than {MAX_FILES} files"):
        stage(flood)


def test_a_zip_that_lies_about_its_sizes_is_stopped(tmp_path):
    path = make_zip(tmp_path / "liar.zip", {"ik.py": b"1" * (2 << 20)})
    data = bytearray(path.read_bytes())
    central = data.rfind(b"PK\x01\x02")      # the central directory's claim: 2 MiB -> 10 bytes
    data[central + 24:central + 28] = (10).to_bytes(4, "little")
    path.write_bytes(bytes(data))
    with pytest.raises(SubmissionError):
        stage(path)


def test_broken_and_encrypted_zips_are_one_clear_reason(tmp_path):
    (tmp_path / "junk.zip").write_bytes(b"PK\x03\x04 not really a zip")
    with pytest.raises(SubmissionError, match="cannot read junk.zip"):
        stage(tmp_path / "junk.zip")
    path = make_zip(tmp_path / "locked.zip", {"ik.py": "x = 1\n"})
    data = bytearray(path.read_bytes())
    for header in (b"PK\x03\x04", b"PK\x01\x02"):   # set the "encrypted" flag bit
        at = data.find(header)
        data[at + (6 if header == b"PK\x03\x04" else 8)] |= 1
    path.write_bytes(bytes(data))
    with pytest.raises(SubmissionError, match="cannot read locked.zip"):
        stage(path)


def test_links_in_a_folder_are_never_followed(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.py").write_text("SECRET = 1\n")
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "ik.py").write_text("x = 1\n")
    (folder / "copied.py").symlink_to(outside / "secret.py")
    (folder / "lib").symlink_to(outside, target_is_directory=True)
    staged = stage(folder)
    try:
        assert [p.name for p in staged.folder.rglob("*")] == ["ik.py"]
        assert sorted(staged.notes) == ["copied.py: a symbolic link, not copied", "lib/: a symbolic link, not copied"]
        assert (staged.folder.parent.stat().st_mode & 0o777) == 0o700   # the grader's alone
    finally:
        staged.cleanup()


@pytest.mark.parametrize("packed", [False, True])
def test_only_the_top_level_sources_are_staged_as_code(tmp_path, packed):
    files = {"ik.py": "x = 1\n", "helper.py": "y = 2\n", "data.csv": "1,2\n", "ik (1).py": "x = 1\n",
             "lib/util.py": "z = 3\n", "ik/__init__.pyc": b"\x00", "paths.pth": "lib\n",
             f"__pycache__/helper.{sys.implementation.cache_tag}.pyc": b"\x00",
             "lib/__pycache__/util.pyc": b"\x00", "fast" + importlib.machinery.EXTENSION_SUFFIXES[0]: b"\x7fELF"}
    if packed:       # a zip of the folder alice/: graded as the folder's contents
        source = make_zip(tmp_path / "alice.zip", {f"alice/{name}": data for name, data in files.items()})
    else:
        source = tmp_path / "alice"
        for name, data in files.items():
            (source / name).parent.mkdir(parents=True, exist_ok=True)
            (source / name).write_bytes(data if isinstance(data, bytes) else data.encode())
    staged = stage(source)
    try:
        kept = sorted(str(p.relative_to(staged.folder)) for p in staged.folder.rglob("*"))
        assert kept == ["data.csv", "helper.py", "ik (1).py", "ik.py", "lib", "lib/util.py"]
        rule = "only .py source files at the top of the submission are graded"
        assert sorted(staged.notes) == sorted(
            [f"ignored {name}: {rule}" for name in files if name.startswith(("lib/", "__pycache__/"))
             or name.endswith((".pyc", ".pth", ".so"))] + ["ignored ik (1).py: 'ik (1)' is not a name Python can import"])
    finally:
        staged.cleanup()


def test_a_submission_of_bytecode_alone_is_empty(tmp_path):
    from autograder.grade.staging import missing_module_reason
    pyc = f"__pycache__/ik.{sys.implementation.cache_tag}.pyc"
    staged = stage(make_zip(tmp_path / "alice.zip", {pyc: b"\x00"}))
    try:
        assert staged.notes == [f"ignored {pyc}: only .py source files at the top of the submission are graded"]
        assert missing_module_reason(staged.folder, "ik") == "the submission is empty: expected ik.py"
    finally:
        staged.cleanup()


def test_file_names_that_are_not_utf8_are_staged(tmp_path):
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "ik.py").write_text("x = 1\n")
    (folder / os.fsdecode(b"caf\xe9.py")).write_text("y = 2\n")
    staged = stage(folder)
    try:
        assert len(list(staged.folder.iterdir())) == 2 and len(staged.sha256) == 64
    finally:
        staged.cleanup()


# --- outputs and resuming ---------------------------------------------------------------------
def test_atomic_write_leaves_the_old_file_when_writing_fails(tmp_path):
    target = tmp_path / "results.json"
    outputs.atomic_write(target, "old")
    with pytest.raises(TypeError):
        outputs.atomic_write(target, object())     # fails half-way through writing
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]
    (tmp_path / f".report.html{outputs.TEMPORARY_MARK}abc").write_text("half")
    outputs.remove_partial_files(tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]


def test_grader_errors_are_graded_again_on_rerun(tmp_path, monkeypatch):
    from autograder.batch.grading import grade_batch
    from autograder.lab.discovery import load_lab
    lab_folder = tmp_path / "assignments" / "adder"
    lab_folder.mkdir(parents=True)
    (lab_folder / "lab.toml").write_text('title = "Adding"\nmodule = "adder"\n')
    (lab_folder / "scenarios.py").write_text(
        "from autograder.lab.scenario import Verdict, expect_scalar, scenario\n\n\n"
        "@scenario(points=1)\ndef adds(ctx):\n    '''add'''\n"
        "    return Verdict(float(expect_scalar(ctx.student.add(1, 2), 'add') == 3), 'sum')\n")
    monkeypatch.setenv("ROBOGRADE_ASSIGNMENTS", str(tmp_path / "assignments"))
    (tmp_path / "class" / "alice").mkdir(parents=True)
    (tmp_path / "class" / "alice" / "adder.py").write_text("def add(a, b):\n    return a + b\n")
    lab, out = load_lab("adder"), tmp_path / "out"
    first = grade_batch(lab, tmp_path / "class", out, jobs=1)[0]
    grading = json.loads((out / "alice" / "grading.json").read_text())
    (out / "alice" / "grading.json").write_text(json.dumps({**grading, "status": "error", "score": 0}))
    log = tempfile.TemporaryFile("w+")
    again = grade_batch(lab, tmp_path / "class", out, jobs=1, progress_stream=log)[0]
    log.seek(0)
    assert first.score == again.score == 1 and "unchanged, kept" not in log.read()


# --- amplification: what one submission may cost the TA ----------------------------------------
MB = 1_000_000
LONG_LINE = 500_000           # characters on the line a runaway recursion repeats in its traceback


def zip_of_many_entries(path, count):
    """A real zip of `count` empty entries (ZIP64 records, as zipfile writes beyond 65535),
    written directly: zipfile would hold every entry in memory while writing it."""
    local, central, offset = bytearray(), bytearray(), 0
    for i in range(count):
        name = b"e%07d.py" % i
        header = struct.pack("<4s5H3L2H", b"PK\x03\x04", 20, 0, 0, 0, 0, 0, 0, 0, len(name), 0) + name
        central += struct.pack("<4s6H3L5H2L", b"PK\x01\x02", 20, 20, 0, 0, 0, 0, 0, 0, 0, len(name),
                               0, 0, 0, 0, 0, offset) + name
        local += header
        offset += len(header)
    zip64 = struct.pack("<4sQ2H2L4Q", b"PK\x06\x06", 44, 45, 45, 0, 0, count, count, len(central), offset)
    locator = struct.pack("<4sLQL", b"PK\x06\x07", 0, offset + len(central), 1)
    end = struct.pack("<4s4H2LH", b"PK\x05\x06", 0, 0, 0xFFFF, 0xFFFF, 0xFFFFFFFF, 0xFFFFFFFF, 0)
    path.write_bytes(bytes(local + central) + zip64 + locator + end)
    return path


def add_amplifiers(folder):
    """Submissions small to send and costly to grade; returns {name: [regexes of its report]}."""
    (folder / "long_line_recursion").mkdir()
    (folder / "long_line_recursion" / "ik.py").write_text(
        "from stub import *  # noqa\n\n\ndef deeper(n):\n"
        f"    return deeper(n + 1)  # {'x' * LONG_LINE}\n\n\ndeeper(0)\n")
    (folder / "long_line_recursion" / "stub.py").write_text(STUB)
    (folder / "helper_flood").mkdir()
    (folder / "helper_flood" / "ik.py").write_text(STUB)
    for i in range(MAX_FILES - 1):          # 90 kB of distinct tokens each, 18 MB in all
        (folder / "helper_flood" / f"helper{i:03d}.py").write_text(
            "".join(f"v{i}_{j} = {j} * {i} + ({j} - 1)\n" for j in range(2_800)))
    zip_of_many_entries(folder / "many_entries.zip", 300_000)
    with zipfile.ZipFile(folder / "many_notes.zip", "w") as archive:
        for i in range(1_500):                # every one a note: links and escaping paths
            archive.writestr(f"../{'n' * 400}{i}.py", "")
        archive.writestr("ik.py", STUB)
    return {"long_line_recursion": [r"importing ik\.py raised RecursionError", r"\[\.\.\. \d+ more characters\]",
                                    r"No scenario could run", r"not run: see the problem at the top"],
            "helper_flood": [r"0/\d+ poses match pybullet"],
            "many_entries": [r"the zip holds more than 2000 entries \(300000\)"],
            "many_notes": [r"a path outside the submission", r"\.\.\. and \d+ more notes"]}


@pytest.fixture(scope="module")
def amplified(tmp_path_factory):
    work = tmp_path_factory.mktemp("amplified")
    submissions, out = work / "class", work / "out"
    submissions.mkdir()
    expects = add_amplifiers(submissions)
    (submissions / "stub").mkdir()
    (submissions / "stub" / "ik.py").write_text(STUB)
    run = grade(submissions, out, work, "amplified")
    return SimpleNamespace(expects=expects, submissions=submissions, out=out, run=run, graded=gradings(out))


def test_amplifiers_finish_with_their_reasons(amplified):
    _, stderr, report = amplified.run
    assert report["exit"] == 0, stderr[-3000:]
    for name, patterns in amplified.expects.items():
        text = html.unescape((amplified.out / name / "report.html").read_text())
        assert [p for p in patterns if not re.search(p, text)] == [], name


def test_every_file_of_a_submission_stays_under_five_megabytes(amplified):
    sizes = {str(p.relative_to(amplified.out)): p.stat().st_size for p in amplified.out.glob("*/*")}
    assert len(sizes) >= 3 * 5
    assert {name: size for name, size in sizes.items() if size >= 5 * MB} == {}
    recursion = amplified.graded["long_line_recursion"]
    shown = [e for e in recursion["scenarios"] if "deeper(n + 1)" in e["details"]]
    assert len(shown) == 1, "an import failure's traceback is shown once, not per scenario"


def test_the_grading_peak_memory_is_an_honest_batchs(amplified, baseline):
    """Measured over the batch and every process it waited for (the reaper's ru_maxrss)."""
    honest, hostile = baseline.first[2]["maxrss_kb"], amplified.run[2]["maxrss_kb"]
    assert hostile < honest + 150_000, f"{hostile} kB against an honest batch's {honest} kB"


def test_similarity_reads_a_bounded_part_of_each_submission(amplified):
    from autograder.batch import similarity
    folder = amplified.submissions / "helper_flood"
    texts = similarity.python_texts(folder)
    assert sum(map(len, texts)) == similarity.SOURCE_CHARS < sum(p.stat().st_size for p in folder.iterdir())
    assert set(amplified.graded["helper_flood"]["fingerprints"]) == similarity.text_fingerprints(texts)


def test_a_zip_is_refused_from_its_end_record_before_its_directory(tmp_path):
    path = zip_of_many_entries(tmp_path / "many.zip", 3_000)
    data = bytearray(path.read_bytes())
    start = data.find(b"PK\x01\x02")
    data[start:start + 4] = b"XXXX"             # zipfile would say "Bad magic number"
    path.write_bytes(bytes(data))
    with pytest.raises(SubmissionError, match=r"more than 2000 entries \(3000\)"):
        stage(path)
    make_zip(tmp_path / "few.zip", {"ik.py": "x = 1\n"})
    data = bytearray((tmp_path / "few.zip").read_bytes())
    end = data.rfind(b"PK\x05\x06")
    data[end + 12:end + 16] = (50_000_000).to_bytes(4, "little")   # a directory of 50 MB
    (tmp_path / "few.zip").write_bytes(bytes(data))
    with pytest.raises(SubmissionError, match=r"list of entries is larger than"):
        stage(tmp_path / "few.zip")


def test_a_folder_listing_too_many_entries_is_refused(tmp_path):
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "ik.py").write_text("x = 1\n")
    for i in range(2_001):                     # links are never copied, but each is listed
        (folder / f"link{i}").symlink_to("ik.py")
    with pytest.raises(SubmissionError, match="more than 2000 files and folders"):
        stage(folder)


def test_each_submission_is_staged_once_per_batch(tmp_path, monkeypatch):
    from autograder.batch import grading as batch
    from autograder.batch import similarity, work
    from autograder.grade import staging as submission
    from autograder.lab.discovery import load_lab
    lab_folder = tmp_path / "assignments" / "adder"
    lab_folder.mkdir(parents=True)
    (lab_folder / "lab.toml").write_text('title = "Adding"\nmodule = "adder"\n')
    (lab_folder / "scenarios.py").write_text(
        "from autograder.lab.scenario import Verdict, expect_scalar, scenario\n\n\n"
        "@scenario(points=1)\ndef adds(ctx):\n    '''add'''\n"
        "    return Verdict(float(expect_scalar(ctx.student.add(1, 2), 'add') == 3), 'sum')\n")
    monkeypatch.setenv("ROBOGRADE_ASSIGNMENTS", str(tmp_path / "assignments"))
    (tmp_path / "class" / "alice").mkdir(parents=True)
    (tmp_path / "class" / "alice" / "adder.py").write_text("def add(a, b):\n    return a + b\n")
    staged = []
    counting = lambda source, *args, **kwargs: staged.append(Path(source).name) or submission.stage(source, *args, **kwargs)
    monkeypatch.setattr(work, "stage", counting)
    monkeypatch.setattr(similarity, "stage", counting)
    lab, out = load_lab("adder"), tmp_path / "out"
    for run in range(2):                         # graded, then kept as unchanged
        assert batch.grade_batch(lab, tmp_path / "class", out, jobs=1)[0].score == 1
        assert staged == ["alice"] * (run + 1)


def test_a_result_of_any_size_is_written_within_the_file_budget(tmp_path):
    """Far beyond what a worker may send: every text huge, pictures that cannot all fit."""
    import base64
    import io

    import numpy as np
    from PIL import Image
    buffer = io.BytesIO()
    Image.fromarray(np.random.default_rng(0).integers(0, 255, (400, 400, 3), dtype=np.uint8)).save(buffer, "png")
    picture = "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode()
    entry = lambda i: {"name": f"s{i}", "title": f"Scenario {i}", "points": 1, "score": 0.0, "hidden": i % 2 == 1,
                       "outcome": "failed", "reason": "'" * 100_000, "metrics": {"m" * 500: "'" * 10_000},
                       "seed": i, "seconds": 0.1, "student_output": "\x1b'<" * 300_000,
                       "details": f"  File \"ik.py\", line {i}\n    {'<' * 900_000}\n", "plots": [picture] * 2}
    result = {"lab": "ik", "title": "IK", "name": "alice", "score": 0.0, "max_score": 30, "status": "failed",
              "execution_time": 1.0, "sha256": "", "notes": ["'" * 10_000] * 1_000,
              "scenarios": [entry(i) for i in range(30)]}
    work.write_submission(tmp_path, SubmissionResult.from_json(result), "key")
    sizes = {p.name: p.stat().st_size for p in tmp_path.iterdir()}
    assert sorted(sizes) == ["grading.json", "report.html", "results.json"]
    assert max(sizes.values()) <= outputs.FILE_BYTES, sizes
    report = (tmp_path / "report.html").read_text()
    assert report.count('class="reason"') == 30 and "shown smaller" in report
    assert json.loads((tmp_path / "grading.json").read_text())["key"] == "key"


# --- links in the TA's folder ---------------------------------------------------------------------
ROOT_ONLY_MARK = "ROBOGRADE-ROOT-ONLY-" + "TEXT"
SHOW_FOLDER = STUB + '''
import os
here = os.path.dirname(os.path.abspath(__file__))
for name in sorted(os.listdir(here)):
    try:
        print(name, open(os.path.join(here, name), errors="replace").read(200))
    except OSError as exc:
        print(name, exc)
'''


def test_hard_linked_files_are_not_staged(tmp_path):
    secret = tmp_path / "root-only.txt"
    secret.write_text(ROOT_ONLY_MARK)
    secret.chmod(0o600)
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "ik.py").write_text("x = 1\n")
    os.link(secret, folder / "notes.py")
    staged = stage(folder)
    try:
        assert [p.name for p in staged.folder.iterdir()] == ["ik.py"]
        assert staged.notes == ["notes.py: a hard link (one of 2 names of a file), not copied"]
    finally:
        staged.cleanup()


@pytest.fixture(scope="module")
def linked(tmp_path_factory):
    """A class whose folder holds links: to another student's zip and folder, a hard link to a
    zip, and a student folder with a hard link to a file only root may read."""
    work = tmp_path_factory.mktemp("linked")
    submissions, out, elsewhere = work / "class", work / "out", work / "elsewhere"
    submissions.mkdir()
    elsewhere.mkdir()
    shutil.copytree(HONEST["correct"], submissions / "alice")
    make_zip(elsewhere / "alice.zip", {"ik.py": SOLUTION})
    (submissions / "mallory.zip").symlink_to(elsewhere / "alice.zip")
    (submissions / "eve").symlink_to(submissions / "alice", target_is_directory=True)
    os.link(elsewhere / "alice.zip", submissions / "dan.zip")
    secret = elsewhere / "root-only.txt"
    secret.write_text(ROOT_ONLY_MARK)
    secret.chmod(0o600)
    (submissions / "frank").mkdir()
    (submissions / "frank" / "ik.py").write_text(SHOW_FOLDER)
    (submissions / "frank" / "stub.py").write_text(STUB)
    os.link(secret, submissions / "frank" / "notes.txt")
    run = grade(submissions, out, work, "linked")
    return SimpleNamespace(out=out, run=run, graded=gradings(out))


def test_linked_submissions_are_skipped_with_their_reason(linked):
    _, stderr, report = linked.run
    assert report["exit"] == 0, stderr[-3000:]
    statuses = {name: grading["status"] for name, grading in linked.graded.items()}
    assert statuses == {"alice": "graded", "frank": "graded", "mallory": "skipped", "eve": "skipped",
                        "dan": "skipped"}
    assert linked.graded["alice"]["score"] == linked.graded["alice"]["max_score"]
    reasons = {name: linked.graded[name]["notes"][0] for name in ("mallory", "eve", "dan")}
    assert re.match(r"mallory\.zip is a symbolic link \(to .*alice\.zip\): links are not followed", reasons["mallory"])
    assert re.match(r"eve is a symbolic link \(to .*alice\): links are not followed", reasons["eve"])
    assert reasons["dan"].startswith("dan.zip is a hard link (one of 2 names of a file)")
    canvas = {row[3]: row[-1] for row in csv.reader((linked.out / "canvas.csv").open())}
    assert (canvas["mallory"], canvas["eve"], canvas["dan"]) == ("", "", "")   # not graded, not zero
    summary = html.unescape((linked.out / "summary.html").read_text())
    section = summary[summary.index("Links: skipped"):summary.index("Slowest submissions")]
    for name, reason in reasons.items():
        assert reason in section and f"{name}/report.html" in section
        assert reason in html.unescape((linked.out / name / "report.html").read_text())
    assert "notes.txt: a hard link (one of 2 names of a file), not copied" in section


def test_a_hard_linked_file_never_reaches_the_worker(linked):
    frank = linked.graded["frank"]
    outputs_text = frank.get("import_output", "") + "".join(e["student_output"] for e in frank["scenarios"])
    assert "stub.py" in outputs_text and "notes.txt" not in outputs_text   # the worker listed its folder at import
    texts = [p.read_text(errors="replace") for p in linked.out.rglob("*") if p.is_file()]
    assert not [t for t in texts + list(linked.run[:2]) if ROOT_ONLY_MARK in t]
