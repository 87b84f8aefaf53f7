"""make bench: seconds per submission per lab (1 and 2 workers) beside nbgrader's, in one run.

    python -m bench.bench [--copies N] [--rounds R] [--labs ik,cspace] [--write docs/benchmarks.md]

What it measures, all on this machine and in the same run (the machine may be shared: the
load average before and after is printed with the tables, read the numbers against it):

- per lab, R rounds of `robograde grade` (a fresh process, as a TA runs it) of N copies of
  examples/LAB/correct with all scenarios (public and hidden, reports included) with 1 and
  with 2 local workers: wall seconds per submission;
- per lab, where one submission's CPU goes: the grading process (scenario code and pybullet),
  of which figure rendering, and the sandboxed student workers (their start-up and calls);
- the anchor: `nbgrader autograde` of N trivial one-cell notebooks in a real nbgrader course
  (real kernel), seconds per notebook, before the first batch and after every batch (the
  machine's speed drifts: each batch is read against the two anchors beside it), and of one
  notebook alone;
- the worker: start to ready, and the round trip of one call (the protocol's overhead).

Timings live here and in docs/benchmarks.md, never in tests.
"""
import argparse
import contextlib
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
from pathlib import Path

from autograder.lab import plots
from autograder.sandbox.cores import unpinned
from autograder.lab.discovery import all_lab_names, load_lab
from autograder.grade.pipeline import grade_submission
from autograder.sandbox.student_process import StudentProcess, start_forkserver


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


def sample_submission(lab):
    return next((f for f in sorted(lab.examples_dir.glob("*/")) if f.name == "correct"), None)


class Stopwatch:
    """Wall seconds and CPU seconds (this process and its reaped children) of a block: CPU
    does not depend on what else the machine runs, wall time does."""

    @staticmethod
    def _cpu():
        own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
        return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime

    def __enter__(self):
        self._wall, self._cpu_start = time.perf_counter(), self._cpu()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self._wall
        self.cpu = self._cpu() - self._cpu_start


def seconds_per_submission(lab, copies, jobs):
    """Wall seconds per submission of `robograde grade LAB CLASS --jobs N` on `copies` copies of
    examples/LAB/correct, run as a TA runs it: a fresh process, imports and pool start included
    (as nbgrader's anchor includes its own)."""
    sample = sample_submission(lab)
    with tempfile.TemporaryDirectory() as tmp:
        batch = Path(tmp, "class")
        for i in range(copies):
            shutil.copytree(sample, batch / f"student{i:03d}")
        command = [sys.executable, "-m", "autograder.cli", "grade", lab.name, str(batch), "--out",
                   str(Path(tmp, "out")), "--jobs", str(jobs), "--force"]
        with Stopwatch() as watch:
            run = subprocess.run(command, capture_output=True, text=True, timeout=3600)
        if run.returncode != 0:
            raise RuntimeError(f"robograde grade {lab.name} failed: {run.stderr[-600:]}")
        return watch.wall / copies


def cpu_breakdown(lab):
    """CPU seconds of one graded submission: (grading process, of which figures, workers).

    Graded in this process after a warm-up submission, so imports are not counted; figure
    time is measured by wrapping plots.figure_png for the duration. Run it in the basic
    sandbox (cpu_breakdown_basic): in the jail a worker is bubblewrap's grandchild, killed with
    its parent, and its CPU time never reaches this process's RUSAGE_CHILDREN."""
    sample = sample_submission(lab)
    grade_submission(lab, sample, "warmup", secret="bench")
    figures = [0.0]
    render = plots.figure_png

    def timed(figure):
        started = time.process_time()
        try:
            return render(figure)
        finally:
            figures[0] += time.process_time() - started

    plots.figure_png = timed
    try:
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.process_time()
        grade_submission(lab, sample, "student", secret="bench")
        grader = time.process_time() - started
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    finally:
        plots.figure_png = render
    workers = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime)
    return grader, figures[0], workers


def cpu_breakdown_basic(lab_name):
    """cpu_breakdown in a fresh process whose workers run in the basic sandbox (same worker
    code, limits and seccomp; no bubblewrap, whose own start, about 6 ms, is not counted)."""
    env = {**os.environ, "ROBOGRADE_SANDBOX": "basic"}
    run = subprocess.run([sys.executable, "-m", "bench.bench", "--breakdown", lab_name],
                         capture_output=True, text=True, env=env, timeout=1800)
    if run.returncode != 0:
        raise RuntimeError(f"the CPU breakdown of {lab_name} failed: {run.stderr[-600:]}")
    return json.loads(run.stdout.strip().splitlines()[-1])


# -- the nbgrader anchor --------------------------------------------------------------------
NBGRADER_CONFIG = """c = get_config()
c.CourseDirectory.course_id = "anchor"
c.CourseDirectory.root = "."
c.CourseDirectory.db_assignments = [dict(name="ps1")]
c.CourseDirectory.db_students = [dict(id=f"s{i:03d}") for i in range(%d)]
"""


def nbgrader_course(root, students):
    """A real nbgrader course: one assignment, one solution cell and one graded test cell,
    released with `nbgrader generate_assignment` and answered correctly by every student."""
    import nbformat

    Path(root, "nbgrader_config.py").write_text(NBGRADER_CONFIG % students)
    solution = nbformat.v4.new_code_cell(
        "def add(a, b):\n    ### BEGIN SOLUTION\n    return a + b\n    ### END SOLUTION\n")
    solution.metadata["nbgrader"] = {"grade": False, "solution": True, "locked": False,
                                     "grade_id": "add", "schema_version": 3}
    test = nbformat.v4.new_code_cell("assert add(1, 2) == 3")
    test.metadata["nbgrader"] = {"grade": True, "solution": False, "locked": True, "points": 1,
                                 "grade_id": "test_add", "schema_version": 3}
    notebook = nbformat.v4.new_notebook(cells=[solution, test])
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    Path(root, "source", "ps1").mkdir(parents=True)
    nbformat.write(notebook, Path(root, "source", "ps1", "ps1.ipynb"))
    nbgrader(root, "generate_assignment", "ps1")
    released = Path(root, "release", "ps1", "ps1.ipynb").read_text()
    answered = released.replace("raise NotImplementedError()", "return a + b")
    for i in range(students):
        folder = Path(root, "submitted", f"s{i:03d}", "ps1")
        folder.mkdir(parents=True)
        (folder / "ps1.ipynb").write_text(answered)


def nbgrader(root, *args):
    """Run nbgrader with the venv's bin first on PATH: it creates its database with alembic."""
    bin_dir = str(Path(sys.executable).parent)
    env = {**os.environ, "PATH": bin_dir + os.pathsep + os.environ.get("PATH", "")}
    run = subprocess.run([os.path.join(bin_dir, "nbgrader"), *args, "--force"], cwd=root, env=env,
                         capture_output=True, text=True, timeout=1800)
    if run.returncode != 0:
        raise RuntimeError(f"nbgrader {args[0]} failed: {run.stderr[-600:]}")
    return run


def nbgrader_anchor(students, alone=True):
    """{"wall", "cpu"}: seconds per notebook when autograding `students` notebooks in one run
    (the kernel's CPU included), and "alone": wall seconds of one notebook on its own (None
    unless asked)."""
    with tempfile.TemporaryDirectory() as root:
        nbgrader_course(root, students)
        with Stopwatch() as watch:
            nbgrader(root, "autograde", "ps1")
        graded = list(Path(root, "autograded").glob("*/ps1/ps1.ipynb"))
        if len(graded) != students:
            raise RuntimeError(f"nbgrader autograded {len(graded)} of {students} notebooks")
        single = None
        if alone:
            with Stopwatch() as one:
                nbgrader(root, "autograde", "ps1", "--student", "s000")
            single = one.wall
    return {"wall": watch.wall / students, "cpu": watch.cpu / students, "alone": single}


def measure(labs, copies, rounds=3):
    """Rounds of every lab, each batch between two nbgrader anchors (the VM's speed drifts within
    a minute, by up to 2x): anchor, 2 workers, anchor, 1 worker, anchor. A lab's ratio in a round
    is its 2-worker time over the mean of the two anchors beside that batch; its speed-up the
    1-worker time over the 2-worker time, raw and drift-corrected (each batch over the anchors
    beside it first: a machine a third slower for one batch slows its anchors too). Reported: the
    median over rounds, and every round."""
    loads = [os.getloadavg()[0]]
    start_ms, fork_ms, call_us = worker_costs()
    names = [n for n in labs if sample_submission(load_lab(n)) is not None]
    anchors = [nbgrader_anchor(copies)]
    runs = {name: [] for name in names}
    for _ in range(rounds):
        for name in names:
            lab = load_lab(name)
            two = seconds_per_submission(lab, copies, 2)
            anchors.append(nbgrader_anchor(copies, alone=False))
            one = seconds_per_submission(lab, copies, 1)
            anchors.append(nbgrader_anchor(copies, alone=False))
            beside_two, beside_one = anchors[-3:-1], anchors[-2:]
            wall_two = statistics.mean(a["wall"] for a in beside_two)
            wall_one = statistics.mean(a["wall"] for a in beside_one)
            runs[name].append({"one": one, "two": two, "anchor_wall": wall_two,
                               "anchor_cpu": statistics.mean(a["cpu"] for a in beside_two),
                               "corrected_speedup": (one / wall_one) / (two / wall_two)})
    rows = []
    for name in names:
        lab = load_lab(name)
        grader, figures, workers = cpu_breakdown_basic(name)
        mine = runs[name]
        rows.append({"lab": name, "scenarios": len(lab.scenarios()), "rounds": mine,
                     "one": statistics.median(r["one"] for r in mine),
                     "two": statistics.median(r["two"] for r in mine),
                     "speedup": statistics.median(r["one"] / r["two"] for r in mine),
                     "corrected_speedup": statistics.median(r["corrected_speedup"] for r in mine),
                     "ratio": statistics.median(r["two"] / r["anchor_wall"] for r in mine),
                     "anchor_wall": statistics.median(r["anchor_wall"] for r in mine),
                     "anchor_cpu": statistics.median(r["anchor_cpu"] for r in mine),
                     "cpu": grader + workers, "grader_cpu": grader, "figure_cpu": figures, "worker_cpu": workers})
    loads.append(os.getloadavg()[0])
    return {"rows": rows, "anchors": anchors, "start_ms": start_ms, "fork_ms": fork_ms, "call_us": call_us,
            "loads": loads, "copies": copies, "rounds": rounds, "cores": os.cpu_count()}


# -- the report ---------------------------------------------------------------------------
def markdown(m):
    anchors, cores = m["anchors"], m["cores"]
    lab_rows = [f"| {r['lab']} | {r['scenarios']} | {r['one']:.2f} | {r['two']:.2f} | {r['speedup']:.2f}x "
                f"| {r['corrected_speedup']:.2f}x | {r['anchor_wall']:.2f} | {r['ratio']:.2f} | {r['cpu']:.2f} "
                f"| {r['cpu'] / cores / r['anchor_cpu']:.2f} |" for r in m["rows"]]
    round_rows = [f"| {r['lab']} | " + " | ".join(
        f"{x['two'] / x['anchor_wall']:.2f} ({x['one'] / x['two']:.2f}x, {x['corrected_speedup']:.2f}x)"
        for x in r["rounds"]) + " |"
        for r in m["rows"]]
    walls, cpus = [a["wall"] for a in anchors], [a["cpu"] for a in anchors]
    cpu_rows = [f"| {r['lab']} | {r['grader_cpu']:.2f} | {r['figure_cpu']:.2f} | {r['worker_cpu']:.2f} "
                f"| {r['grader_cpu'] + r['worker_cpu']:.2f} |" for r in m["rows"]]
    return "\n".join([
        "# Benchmarks",
        "",
        f"Measured by `make bench` on {platform.machine()}, {cores} cores, Python "
        f"{platform.python_version()}, {time.strftime('%Y-%m-%d')}; load average "
        f"{m['loads'][0]:.1f} before, {m['loads'][1]:.1f} after. Wall seconds depend on what else "
        "the machine runs, and on a shared VM CPU seconds do too: compare within one run (each "
        "batch is measured between two nbgrader anchors).",
        "",
        f"## Seconds per submission: a batch of {m['copies']} copies of examples/LAB/correct",
        "",
        "All scenarios (public and hidden), reports and figures included; `robograde grade --jobs N`.",
        f"Medians of {m['rounds']} rounds (every lab once a round). nbgrader s: nbgrader's wall seconds",
        "per trivial notebook, the mean of the runs just before and just after the 2-worker batch; vs",
        "nbgrader: the 2-worker wall time over it; speed-up: 1 worker over 2 workers in the same",
        "minutes; drift-corrected: each batch over the mean of the anchors beside it first. CPU s:",
        "one submission's CPU (grader and workers, the table below); CPU / cores vs nbgrader: that",
        f"spread over the {cores} cores, over nbgrader's CPU per notebook beside it. Below 1: cheaper.",
        "",
        "| lab | scenarios | s, 1 worker | s, 2 workers | speed-up | drift-corrected | nbgrader s "
        "| vs nbgrader | CPU s | CPU / cores vs nbgrader |",
        "|---|---|---|---|---|---|---|---|---|---|",
        *lab_rows,
        "",
        "Every round: 2 workers over nbgrader (speed-up 1 -> 2 workers, raw and drift-corrected).",
        "",
        "| lab | " + " | ".join(f"round {k + 1}" for k in range(m["rounds"])) + " |",
        "|---|" + "---|" * m["rounds"],
        *round_rows,
        "",
        "## The anchor: nbgrader on a trivial one-cell notebook",
        "",
        f"`nbgrader autograde ps1` of {m['copies']} notebooks (real course, real kernel), before the",
        "first batch and after every batch: how far the machine's speed drifted (slowest over",
        f"fastest: {max(walls) / min(walls):.2f}x; above about 1.5x the rounds disagree, read them).",
        "",
        "| nbgrader autograde | fastest | slowest | mean |",
        "|---|---|---|---|",
        f"| wall s per notebook | {min(walls):.2f} | {max(walls):.2f} | {statistics.mean(walls):.2f} |",
        f"| CPU s per notebook (nbgrader and its kernels) | {min(cpus):.2f} | {max(cpus):.2f} "
        f"| {statistics.mean(cpus):.2f} |",
        f"| wall s, one notebook alone (`--student s000`, once) | {anchors[0]['alone']:.2f} | | |",
        "",
        "## Where one submission's CPU goes (seconds, 1 worker)",
        "",
        "Graded on one core with its workers, as in a batch. Workers in the basic sandbox here: in",
        "the jail a worker's CPU time is not visible to the grader (it is bubblewrap's grandchild);",
        "bubblewrap's own start adds about 6 ms per submission.",
        "",
        "| lab | grading process | of which figures | student workers | total |",
        "|---|---|---|---|---|",
        *cpu_rows,
        "",
        "## The student worker",
        "",
        "| worker cost | value |",
        "|---|---|",
        f"| a forkserver started and its first worker ready (interpreter, numpy, student import) | {m['start_ms']:.0f} ms |",
        f"| each further worker of a submission: forked, sealed, student module imported | {m['fork_ms']:.1f} ms |",
        f"| call round trip, 6 floats in, 2 out (JSON frames), grader and worker on one core (as graded) | {m['call_us']['one core']:.0f} us |",
        f"| the same round trip with grader and worker free to run on different cores | {m['call_us']['two cores']:.0f} us |",
        "",
    ])


NOTES_MARK = "<!-- make bench keeps everything below this line -->"


def write_keeping_notes(path, text):
    """Replace the measured tables; keep the hand-written analysis under NOTES_MARK."""
    old = path.read_text() if path.is_file() else ""
    notes = old[old.index(NOTES_MARK):] if NOTES_MARK in old else NOTES_MARK + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text + "\n" + notes)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=12, help="submissions per batch (and notebooks)")
    parser.add_argument("--rounds", type=int, default=3, help="times every lab is measured")
    parser.add_argument("--labs", help="comma-separated labs (default: every lab with examples)")
    parser.add_argument("--write", help="also write the tables to this Markdown file")
    parser.add_argument("--json", help="also write the raw numbers to this file")
    parser.add_argument("--breakdown", metavar="LAB", help=argparse.SUPPRESS)  # cpu_breakdown_basic
    args = parser.parse_args(argv)
    os.environ.setdefault("ROBOGRADE_SECRET", "bench")
    if args.breakdown:
        print(json.dumps(cpu_breakdown(load_lab(args.breakdown))))
        return 0
    labs = args.labs.split(",") if args.labs else all_lab_names()
    m = measure(labs, args.copies, args.rounds)
    text = markdown(m)
    print(text)
    if args.write:
        write_keeping_notes(Path(args.write), text)
    if args.json:
        Path(args.json).write_text(json.dumps(m, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
