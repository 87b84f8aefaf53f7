"""make bench: seconds per submission per lab, graded four ways on the same code, in one run.

    python -m bench.bench [--copies N] [--rounds R] [--labs ik,rrt] [--quick] [--write docs/benchmarks.md]
    python -m bench.bench --only check [--rounds R] [--labs ik,rrt]    (make bench-check)

The work is the same everywhere: N copies of each of examples/LAB/correct and
examples/LAB/partly_wrong. The four ways are what a course would run instead of one another:

    robograde grade      a TA grades the batch: one fresh `robograde grade` process, all
                         scenarios (public and hidden), reports and figures, --jobs as default;
    nbgrader autograde   the same lab as our own nbgrader course (`robograde nbgrader`), every
                         submission a completed notebook: one `nbgrader autograde LAB --force`
                         of the batch, a real kernel per notebook running every check cell;
    Gradescope           its model, one container per submission: the zip's run_autograder
                         (`robograde gradescope`), one fresh process per submission in a fresh
                         tree laid out like /autograder, the engine installed once as setup.sh does;
    robograde check      a student's run on one submission: a fresh process, public scenarios.

--only check times `robograde check` alone, on the reference and both examples of each lab:
wall, first row and CPU seconds (a minute or two, where the whole run takes most of an hour).

Every cell is wall seconds per submission: a round runs each lab's four ways one after the
other (so all four see the same minutes of a shared machine), R rounds, the median reported.
Below the table, the engine's own costs (worker start, fork, call round trip, figures).
Everything written to docs/benchmarks.md is generated here; timings never go in tests.
"""
import argparse
import contextlib
import dataclasses
import importlib.metadata
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import nbformat

from autograder.lab import plots
from autograder.sandbox.cores import unpinned
from autograder.lab.discovery import all_lab_names, load_lab
from autograder.grade.pipeline import grade_submission
from autograder.sandbox.student_process import StudentProcess, start_forkserver

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
EXAMPLES = ("correct", "partly_wrong")
TIMEOUT = 3600
SECRET = "bench"   # hidden seeds for grade, check and nbgrader; the Gradescope zip carries its own


def run_command(command, what, **kwargs):
    """Wall seconds of a command that must succeed (its stderr's tail in the error)."""
    started = time.perf_counter()
    run = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT, **kwargs)
    wall = time.perf_counter() - started
    if run.returncode != 0:
        raise RuntimeError(f"{what} failed (exit status {run.returncode}): {run.stderr[-1500:]}")
    return wall


def robograde(*args):
    """The command line a user types: the venv's robograde script."""
    script = BIN / "robograde"
    return [str(script), *map(str, args)] if script.exists() else [sys.executable, "-m", "autograder.cli", *map(str, args)]


def lab_examples(lab):
    """The lab's example folders benchmarked: a correct one and a partly wrong one."""
    found = [lab.examples_dir / name for name in EXAMPLES if (lab.examples_dir / name).is_dir()]
    if len(found) != len(EXAMPLES):
        raise RuntimeError(f"lab {lab.name} lacks examples/{lab.name}/{{{','.join(EXAMPLES)}}}")
    return found


def batch_names(examples, copies):
    """(submission name, example folder) for `copies` copies of each example."""
    return [(f"{example.name}-{i:02d}", example) for example in examples for i in range(copies)]


# -- the four ways ---------------------------------------------------------------------------
class RobogradeGrade:
    """`robograde grade LAB BATCH --out OUT --force` of the whole batch, as a TA runs it."""

    def __init__(self, lab, examples, copies, folder):
        self.lab, self.batch, self.out = lab, folder / "class", folder / "graded"
        self.count = len(batch_names(examples, copies))
        for name, example in batch_names(examples, copies):
            shutil.copytree(example, self.batch / name)

    def seconds(self):
        wall = run_command(robograde("grade", self.lab.name, self.batch, "--out", self.out, "--force"),
                           f"robograde grade {self.lab.name}")
        graded = list(self.out.glob("*/grading.json"))
        if len(graded) != self.count:
            raise RuntimeError(f"robograde grade {self.lab.name} graded {len(graded)} of {self.count}")
        return wall / self.count


def nbgrader_env():
    # nbgrader creates its gradebook with alembic, which it finds on PATH
    return {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}


def nbgrader(course, *args):
    return run_command([str(BIN / "nbgrader"), *args], f"nbgrader {' '.join(args)}", cwd=course, env=nbgrader_env())


def completed_notebook(release_notebook, module_file):
    """The released notebook with the student's whole module in one new cell before the checks:
    what a student who wrote everything in one cell hands in (tests/test_nbgrader.py does the same)."""
    notebook = nbformat.read(release_notebook, as_version=4)
    first_check = next(i for i, c in enumerate(notebook.cells) if c.metadata.get("nbgrader", {}).get("grade"))
    notebook.cells.insert(first_check - 1, nbformat.v4.new_code_cell(module_file.read_text()))
    return notebook


class NbgraderAutograde:
    """`nbgrader autograde LAB --force` of the batch in the lab's own course: written by
    `robograde nbgrader LAB --course`, released by `nbgrader generate_assignment`, and every
    submission the release completed with an example's code."""

    def __init__(self, lab, examples, copies, folder):
        self.lab, self.course = lab, folder / "course"
        self.count = len(batch_names(examples, copies))
        run_command(robograde("nbgrader", lab.name, "--course", self.course), f"robograde nbgrader {lab.name}")
        nbgrader(self.course, "generate_assignment", lab.name, "--force")
        release = self.course / "release" / lab.name / f"{lab.name}.ipynb"
        for name, example in batch_names(examples, copies):
            target = self.course / "submitted" / name / lab.name
            target.mkdir(parents=True)
            nbformat.write(completed_notebook(release, example / f"{lab.module}.py"), target / f"{lab.name}.ipynb")

    def seconds(self):
        wall = nbgrader(self.course, "autograde", self.lab.name, "--force")
        graded = list(self.course.glob(f"autograded/*/{self.lab.name}/{self.lab.name}.ipynb"))
        if len(graded) != self.count:
            raise RuntimeError(f"nbgrader autograded {len(graded)} of {self.count} notebooks of {self.lab.name}")
        return wall / self.count


def extract_with_modes(archive_path, folder):
    """unzip as Gradescope does: files keep the modes stored in the zip."""
    with zipfile.ZipFile(archive_path) as archive:
        for info in archive.infolist():
            target = folder / info.filename
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(archive.read(info))
            target.chmod((info.external_attr >> 16) & 0o777)


def install_engine(autograder_zip, folder):
    """The zip's robograde/ installed with pip outside the source, readable by every uid (the
    worker's uid runs it), as setup.sh installs it into /opt/robograde; only the dependencies
    (numpy, pybullet...) come from this interpreter instead of a fresh venv."""
    folder.chmod(0o755)
    extract_with_modes(autograder_zip, folder / "source")
    run_command([sys.executable, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-deps",
                 "--target", str(folder / "site"), str(folder / "source" / "robograde")], "installing the engine")
    subprocess.run(["chmod", "-R", "a+rX", str(folder / "site")], check=True)
    return folder / "site"


class GradescopeRun:
    """Per submission, a fresh tree like Gradescope's container (source/ unzipped, submission/,
    submission_metadata.json) and one `bash source/run_autograder` in it; only that run is timed."""

    def __init__(self, lab, examples, copies, folder, engine_folder):
        self.lab, self.folder = lab, folder
        self.zip = folder / "autograder.zip"
        run_command(robograde("gradescope", lab.name, "--out", self.zip), f"robograde gradescope {lab.name}")
        if not engine_folder.exists():   # the engine is the same in every lab's zip: install it once
            engine_folder.mkdir(parents=True)
            install_engine(self.zip, engine_folder)
        self.engine = engine_folder / "site"
        self.submissions = batch_names(examples, copies)
        self.runs = 0

    def seconds(self):
        walls = []
        for name, example in self.submissions:
            self.runs += 1
            root = self.folder / f"run-{self.runs:03d}" / "autograder"
            extract_with_modes(self.zip, root / "source")
            shutil.copytree(example, root / "submission")
            (root / "submission_metadata.json").write_text(json.dumps(
                {"id": self.runs, "users": [{"email": f"{name}@example.edu", "name": name, "id": self.runs}]}))
            env = {**os.environ, "ROBOGRADE_GRADESCOPE_ROOT": str(root), "ROBOGRADE_GRADESCOPE_PYTHON": sys.executable,
                   "PYTHONPATH": str(self.engine)}
            env.pop("ROBOGRADE_SECRET", None)   # the zip's course.secret seeds the hidden cases
            # cwd outside the repository: `python -m` would otherwise import the repository's engine
            walls.append(run_command(["bash", str(root / "source" / "run_autograder")],
                                     f"run_autograder {self.lab.name} {name}", cwd=root.parent, env=env))
            results = json.loads((root / "results" / "results.json").read_text())
            if not results.get("tests"):
                raise RuntimeError(f"run_autograder {self.lab.name} {name}: no tests in results.json")
            shutil.rmtree(root.parent)
        return statistics.mean(walls)


class RobogradeCheck:
    """`robograde check LAB DIR` on each example once (a copy: check writes DIR/feedback/);
    first_row: the mean seconds, in the last seconds() run, until its first scenario row."""

    def __init__(self, lab, examples, folder):
        self.lab, self.folders, self.first_row = lab, [], None
        for example in examples:
            shutil.copytree(example, folder / "check" / example.name)
            self.folders.append(folder / "check" / example.name)

    def seconds(self):
        runs = [timed_check(self.lab, f) for f in self.folders]
        self.first_row = statistics.mean(run.first_row for run in runs)
        return statistics.mean(run.wall for run in runs)


@dataclasses.dataclass(frozen=True)
class CheckRun:
    """One `robograde check`: wall seconds, seconds until its first scenario row, and CPU
    seconds (user + system) of its whole process tree (workers and picture drawers)."""
    wall: float
    first_row: float
    cpu: float


def timed_check(lab, folder):
    """CheckRun of `robograde check LAB FOLDER`, which must succeed."""
    names = {spec.name for spec in lab.scenarios(include_hidden=False)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    process = subprocess.Popen(robograde("check", lab.name, folder), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    first = None
    for line in process.stdout:
        if first is None and line.split(" ", 1)[0] in names:
            first = time.perf_counter() - started
    stderr = process.stderr.read()
    if process.wait(timeout=TIMEOUT) != 0 or first is None:
        raise RuntimeError(f"robograde check {lab.name} failed (exit status {process.returncode}): "
                           f"{stderr[-1500:]}")
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return CheckRun(wall, first, cpu)


class CheckFirstRow:
    """The seconds until check's first row, from the check run just before (no run of its own)."""

    def __init__(self, check):
        self.check = check

    def seconds(self):
        return self.check.first_row


WAYS = ("grade", "nbgrader", "gradescope", "check", "check_first_row")


def measure_ways(labs, copies, rounds, folder):
    """{lab: {way: [seconds per submission, one per round]}}; every round runs every lab's
    four ways back to back (set-up, not timed, comes first)."""
    engine = folder / "engine"
    setups = {}
    for name in labs:
        lab = load_lab(name)
        examples = lab_examples(lab)
        lab_folder = folder / name
        setups[name] = {
            "grade": RobogradeGrade(lab, examples, copies, lab_folder / "grade"),
            "nbgrader": NbgraderAutograde(lab, examples, copies, lab_folder / "nbgrader"),
            "gradescope": GradescopeRun(lab, examples, copies, lab_folder / "gradescope", engine),
            "check": RobogradeCheck(lab, examples, lab_folder),
        }
        setups[name]["check_first_row"] = CheckFirstRow(setups[name]["check"])
    times = {name: {way: [] for way in WAYS} for name in labs}
    for round_number in range(rounds):
        for name in labs:
            for way in WAYS:
                seconds = setups[name][way].seconds()
                times[name][way].append(seconds)
                print(f"round {round_number + 1}/{rounds} {name:<9} {way:<10} {seconds:6.2f} s", file=sys.stderr)
    return times


# -- --only check: a student's check alone ---------------------------------------------------
CHECK_TARGET, FIRST_ROW_TARGET = 3.0, 1.0   # seconds on an idle 2-core machine (issue 23)


def check_submissions(lab):
    """(name, folder) of what --only check times: the reference, then the lab's examples."""
    found = [("reference", lab.reference_file.parent)] if lab.reference_file.is_file() else []
    return found + [(example.name, example) for example in lab_examples(lab)]


def measure_checks(labs, rounds, folder):
    """{lab: {submission: [CheckRun, one per round]}}; a round checks every lab's every
    submission once, on copies (check writes FOLDER/feedback/)."""
    copies = {}
    for name in labs:
        lab = load_lab(name)
        for submission, source in check_submissions(lab):
            copies.setdefault(name, {})[submission] = (lab, shutil.copytree(source, folder / name / submission))
    runs = {name: {submission: [] for submission in copies[name]} for name in labs}
    for round_number in range(rounds):
        for name in labs:
            for submission, (lab, copy) in copies[name].items():
                run = timed_check(lab, copy)
                runs[name][submission].append(run)
                print(f"round {round_number + 1}/{rounds} {name:<9} {submission:<12} {run.wall:5.2f} s, "
                      f"first row {run.first_row:4.2f} s, CPU {run.cpu:4.2f} s", file=sys.stderr)
    return runs


def check_markdown(runs, rounds, loads, info):
    """The --only check report: per lab and submission, medians over the rounds."""
    rows = []
    for name, submissions in runs.items():
        for submission, measured in submissions.items():
            wall = statistics.median(r.wall for r in measured)
            first = statistics.median(r.first_row for r in measured)
            cpu = statistics.median(r.cpu for r in measured)
            within = "yes" if wall <= CHECK_TARGET and first <= FIRST_ROW_TARGET else "no"
            rows.append(f"| {name} | {submission} | {wall:.2f} ({min(r.wall for r in measured):.2f}-"
                        f"{max(r.wall for r in measured):.2f}) | {first:.2f} | {cpu:.2f} | {within} |")
    return "\n".join([
        "## `robograde check`, alone",
        "",
        f"| lab | submission | check, wall s (range) | first row s | CPU s | within {CHECK_TARGET:g} s and "
        f"{FIRST_ROW_TARGET:g} s |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        f"- `robograde check LAB DIR` in a fresh process on a copy of each submission, {rounds} "
        f"round{'s' if rounds != 1 else ''}, medians. Wall: from the command's start to its exit (the report written); first row: to its "
        "first scenario line; CPU: user + system seconds of its whole process tree (grader, workers, "
        "picture drawers), steadier than wall on a shared machine.",
        f"- The target (issue 23) is for an idle machine: load average (1 min) here "
        f"{loads[0][0]:.2f} at the start, {loads[1][0]:.2f} at the end; {info['cores']} cores, {info['cpu']}.",
        f"- Run: {info['date']}.",
        "",
    ])


# -- the engine's own costs ------------------------------------------------------------------
def worker_costs(rounds=2000):
    """(ms from nothing to a ready worker: forkserver and all, ms to fork one more worker from a
    running forkserver to ready, us per round trip of a 6-float call with grader and worker on
    one core as a batch runs them (cores.py), the same across cores)."""
    def ready_ms(server=None):
        started = time.perf_counter()
        with StudentProcess("bench", folder, forkserver=server) as process:
            process.wait_ready()
            return 1000 * (time.perf_counter() - started)

    with tempfile.TemporaryDirectory() as folder:
        Path(folder, "bench.py").write_text("def f(*a):\n    return a[:2]\n")
        cold = statistics.median(ready_ms() for _ in range(5))
        with start_forkserver(folder) as server:
            forked = statistics.median(ready_ms(server) for _ in range(20))
        per_call = {}
        for where, pinning in (("one core", contextlib.nullcontext), ("two cores", unpinned)):
            with pinning(), StudentProcess("bench", folder) as process:
                process.call("f", 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
                started = time.perf_counter()
                for _ in range(rounds):
                    process.call("f", 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
                per_call[where] = 1e6 * (time.perf_counter() - started) / rounds
    return cold, forked, per_call


def cpu_breakdown(lab, warm_up=True):
    """CPU seconds of one graded submission (examples/LAB/correct, all scenarios): (grading
    process, of which figures, workers, figures drawn).

    Graded in this process after a warm-up submission (warm_up: grade one first; the first lab
    of a process needs it, the next ones share its imports), so imports are not counted; figure
    time is measured by wrapping plots.figure_png for the duration, with an empty picture
    cache (plots.PICTURES: a second identical submission draws nothing). Run it in the basic
    sandbox (cpu_breakdown_basic): in the jail a worker is bubblewrap's grandchild, killed with
    its parent, and its CPU time never reaches this process's RUSAGE_CHILDREN."""
    sample = lab.examples_dir / "correct"
    if warm_up:
        grade_submission(lab, sample, "warmup", secret=SECRET)
    plots.PICTURES.clear()   # the figures of a submission whose pictures no one drew before
    figures = [0.0, 0]
    render = plots.figure_png

    def timed(figure):
        started = time.process_time()
        try:
            return render(figure)
        finally:
            figures[0] += time.process_time() - started
            figures[1] += 1

    plots.figure_png = timed
    try:
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.process_time()
        grade_submission(lab, sample, "student", secret=SECRET)
        grader = time.process_time() - started
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    finally:
        plots.figure_png = render
    workers = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime)
    return grader, figures[0], workers, figures[1]


def cpu_breakdown_basic(lab_names):
    """{lab: cpu_breakdown} in one fresh process whose workers run in the basic sandbox (same
    worker code, limits and seccomp; no bubblewrap)."""
    env = {**os.environ, "ROBOGRADE_SANDBOX": "basic"}
    run = subprocess.run([sys.executable, "-m", "bench.bench", "--breakdown", ",".join(lab_names)],
                         capture_output=True, text=True, env=env, timeout=TIMEOUT, cwd=ROOT)
    if run.returncode != 0:
        raise RuntimeError(f"the CPU breakdown failed: {run.stderr[-1500:]}")
    return json.loads(run.stdout.strip().splitlines()[-1])


# -- the machine -----------------------------------------------------------------------------
def cpu_model():
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def os_name():
    with contextlib.suppress(OSError):
        for line in Path("/etc/os-release").read_text().splitlines():
            if line.startswith("PRETTY_NAME="):
                return f"{line.split('=', 1)[1].strip(chr(34))}, Linux {platform.release()}"
    return platform.platform()


def sandbox_mode():
    """The isolation students' code gets here, as `robograde doctor` reports it (first line)."""
    run = subprocess.run(robograde("doctor"), capture_output=True, text=True, timeout=300, cwd=ROOT)
    lines = (run.stdout or run.stderr).strip().splitlines()
    return lines[0].strip().removeprefix("isolation: ") if lines else "unknown"


def machine():
    version = importlib.metadata.version
    return {"cpu": cpu_model(), "cores": os.cpu_count(), "python": platform.python_version(), "os": os_name(),
            "pybullet": version("pybullet"), "nbgrader": version("nbgrader"), "sandbox": sandbox_mode(),
            "date": time.strftime("%Y-%m-%d %H:%M %Z")}


# -- the report ------------------------------------------------------------------------------
def markdown(m):
    copies, rounds, mc = m["copies"], m["rounds"], m["machine"]
    rows = []
    for name, ways in m["times"].items():
        lab = load_lab(name)
        med = {way: statistics.median(ways[way]) for way in WAYS}

        def versus(way):
            return f"{med[way]:.2f} ({med[way] / med['grade']:.1f}x)"
        rows.append(f"| {name} | {len(lab.scenarios())} ({len(lab.public_scenarios)}) | {med['grade']:.2f} "
                    f"| {versus('nbgrader')} | {versus('gradescope')} | {med['check']:.2f} "
                    f"| {med['check_first_row']:.2f} |")
    batch = len(EXAMPLES) * copies
    b = m["breakdown"]
    per_figure = [v[1] / v[3] * 1000 for v in b.values() if v[3]]
    share = [v[1] / v[0] for v in b.values() if v[0]]
    start_ms, fork_ms, call_us = m["workers"]
    load = m["loads"]
    return "\n".join([
        "# Benchmarks",
        "",
        "Generated by `make bench` (bench/bench.py); do not edit by hand, run it again.",
        "",
        "## Seconds per submission, four ways to grade the same code",
        "",
        "| lab | scenarios (public) | `robograde grade` | `nbgrader autograde` (vs grade) "
        "| Gradescope `run_autograder` (vs grade) | `robograde check` | check's first row |",
        "|---|---|---|---|---|---|---|",
        *rows,
        "",
        "## Method",
        "",
        f"- The work: {copies} {'copy' if copies == 1 else 'copies'} each of examples/LAB/correct and examples/LAB/partly_wrong, "
        f"a batch of {batch} submissions per lab; every way grades the same code.",
        "- `robograde grade`: one `robograde grade LAB BATCH --out OUT --force` of the batch, as a TA "
        f"runs it (a fresh process, imports and pool start included; --jobs as default, {mc['cores']} "
        "here); all scenarios, public and hidden, reports, figures and summary. Its wall time over "
        f"{batch}.",
        "- `nbgrader autograde`: the lab's own nbgrader course (`robograde nbgrader LAB --course`, "
        "`nbgrader generate_assignment`), each submission the release completed with the example's "
        "code in one cell; one `nbgrader autograde LAB --force` of the batch (a real kernel per "
        "notebook, a check cell per scenario, hidden ones included). Its wall time over "
        f"{batch}; feedback not generated.",
        "- Gradescope: Gradescope's model, one container per submission. Per submission a fresh tree "
        "laid out like /autograder (the zip of `robograde gradescope LAB` unzipped, submission/, "
        "submission_metadata.json) and one `bash run_autograder` in it, timed alone; the mean over "
        f"the {batch}. The engine is pip-installed once beforehand (setup.sh's job); the container's "
        "own start is not modelled. Workers run in this machine's sandbox (Gradescope allows only "
        "the basic one).",
        "- `robograde check`: a student's run, `robograde check LAB DIR` in a fresh process on a copy "
        "of each example (public scenarios, the report written); the mean over the two. Its first "
        "row: the seconds from the command's start to the first scenario's line on its output.",
        "- (vs grade): that way's seconds over `robograde grade`'s; above 1, slower.",
        f"- Rounds: {rounds}. A round runs every lab's four ways back to back, so they share the same "
        f"minutes of the machine; each cell is the median over the {rounds} rounds. Set-up (courses, "
        "zips, copies, the engine's install) comes first and is not timed.",
        "- Wall seconds: on a shared machine they depend on what else runs; compare within this table, "
        "not with another machine's.",
        "",
        "## Machine",
        "",
        f"- CPU: {mc['cpu']}, {mc['cores']} cores",
        f"- OS: {mc['os']}",
        f"- Python {mc['python']}, pybullet {mc['pybullet']}, nbgrader {mc['nbgrader']}",
        f"- Sandbox: {mc['sandbox']}",
        f"- Load average (1, 5, 15 min) at start: {', '.join(f'{x:.2f}' for x in load[0])}; "
        f"at the end: {', '.join(f'{x:.2f}' for x in load[1])} (the machine is shared)",
        f"- Run: {mc['date']}, {m['minutes']:.0f} minutes",
        "",
        "## The engine's own costs",
        "",
        "| cost | value |",
        "|---|---|",
        f"| a forkserver started and its first worker ready (interpreter, numpy, student import) | {start_ms:.0f} ms |",
        f"| each further worker of a submission: forked, sealed, student module imported | {fork_ms:.1f} ms |",
        f"| call round trip, 6 floats in, 2 out, grader and worker on one core (as graded) | {call_us['one core']:.0f} us |",
        f"| the same round trip, grader and worker free to use both cores | {call_us['two cores']:.0f} us |",
        f"| one figure drawn and encoded (plots.figure_png), CPU, median over labs | "
        f"{statistics.median(per_figure):.0f} ms |" if per_figure else "| one figure | none drawn |",
        f"| figures' share of the grading process's CPU (examples/LAB/correct), median over labs | "
        f"{100 * statistics.median(share):.0f} % ({100 * min(share):.0f}-{100 * max(share):.0f} %) |"
        if share else "| figures' share | none drawn |",
        "",
        "Worker costs: medians of 5 cold starts and 20 forks, the mean of 2000 calls. Figures: one "
        "submission per lab graded in one process after one warm-up grading, workers in the basic sandbox, "
        "the picture cache emptied in between (a submission whose pictures no one drew before; a "
        "second identical one draws none: `python -m bench.figure_cost` measures both).",
        "",
    ])


def measure(labs, copies, rounds):
    started = time.perf_counter()
    loads = [os.getloadavg()]
    info = machine()
    workers = worker_costs()
    breakdown = cpu_breakdown_basic(labs)
    with tempfile.TemporaryDirectory(prefix="robograde-bench-") as name:
        folder = Path(name)
        folder.chmod(0o755)   # the workers' uids traverse it to the Gradescope engine
        times = measure_ways(labs, copies, rounds, folder)
    loads.append(os.getloadavg())
    return {"times": times, "breakdown": breakdown, "workers": workers, "machine": info, "loads": loads,
            "copies": copies, "rounds": rounds, "minutes": (time.perf_counter() - started) / 60}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=1, help="copies of each example per batch")
    parser.add_argument("--rounds", type=int, default=3, help="times every lab's four ways are measured")
    parser.add_argument("--labs", help="comma-separated labs (default: every lab)")
    parser.add_argument("--quick", action="store_true", help="lab ik, 1 copy, 1 round: the harness works")
    parser.add_argument("--write", help="also write the report to this Markdown file")
    parser.add_argument("--json", help="also write the raw numbers to this file")
    parser.add_argument("--only", choices=("check",),
                        help="check: time `robograde check` alone (reference and examples, wall, first "
                             "row and CPU per lab); prints its table, writes docs/benchmarks.md only with --write")
    parser.add_argument("--breakdown", metavar="LABS", help=argparse.SUPPRESS)  # cpu_breakdown_basic
    args = parser.parse_args(argv)
    os.environ.setdefault("ROBOGRADE_SECRET", SECRET)
    if args.breakdown:
        names = args.breakdown.split(",")   # graded as a batch's process grades: the forkserver pins
        print(json.dumps({name: cpu_breakdown(load_lab(name), warm_up=name == names[0]) for name in names}))
        return 0
    if args.quick:
        args.labs, args.copies, args.rounds = args.labs or "ik", 1, 1
    labs = args.labs.split(",") if args.labs else all_lab_names()
    if args.only == "check":
        loads, info = [os.getloadavg()], machine()
        with tempfile.TemporaryDirectory(prefix="robograde-bench-") as name:
            runs = measure_checks(labs, args.rounds, Path(name))
        loads.append(os.getloadavg())
        text = check_markdown(runs, args.rounds, loads, info)
        print(text)
        if args.write:
            Path(args.write).write_text(text)
        if args.json:
            Path(args.json).write_text(json.dumps({lab: {sub: [dataclasses.asdict(r) for r in measured]
                                                         for sub, measured in subs.items()}
                                                   for lab, subs in runs.items()}, indent=2))
        return 0
    m = measure(labs, args.copies, args.rounds)
    text = markdown(m)
    print(text)
    if args.write:
        Path(args.write).parent.mkdir(parents=True, exist_ok=True)
        Path(args.write).write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps(m, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
