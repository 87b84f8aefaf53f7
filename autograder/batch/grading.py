"""Grade a class: every subfolder or NAME.zip of SUBMISSIONS is one submission, named NAME;
in nbgrader's layout (a course, its submitted/ folder), each STUDENT/LAB/ folder, named STUDENT;
in an LMS's download (Canvas, Moodle, Gradescope: layouts.py), each student's files or folder,
named after the student, who is matched to the roster by the LMS's identifiers (canvas.py); the
files that are no submission are printed and listed in summary.html. Any name works: its files go to OUT/FOLDER/ (outputs.submission_folder: the name when it is
plain, a slug otherwise), and the name itself, as text, is data in every result. Links are
not followed: a submission that is a symbolic link, or a zip with more than one hard link, is
not graded but reported with its reason (status "skipped": listed in every class file, its
Canvas cell left empty), and a hard-linked file inside a folder is not staged (submission.py).

Parallel over processes (one pybullet world each) or, with a scheduler address, over a Dask
cluster (cluster.py; docs/cluster.md), with grade_one as the unit of work of both. Resumable
(a submission whose grading.json holds the same key, i.e. the same content graded by the same
lab version, is not graded again: it is staged once, for that key, and its similarity
fingerprints come from grading.json), and one broken submission never stops the batch: grader
errors become an "error" result (graded again on the next run), and when a local grading
process dies, the submissions its pool held are graded again one at a time in a single
process, started again only after a death: only one that kills it too gets an "error"
result. A class is graded in a pool even with one job. At the end the class
files are rebuilt from every result: grades.csv, canvas.csv (gradebook.py) and the TA's
summary.html (summary.py, similarity.py; beside nbgrader's scores, if given:
platforms/nbgrader_grades.py).

Stoppable: SIGINT (Ctrl-C) or SIGTERM stops a batch within seconds (grade_batch): a pool holds
only as many submissions as it has processes, so nothing queued waits to start; the grading
processes ignore SIGINT (a terminal sends it to the whole group) and are killed by the batch.
Progress: a line per submission as it finishes, and one naming those still grading every
SLOW_SECONDS (Progress).

Crash-safe: a batch killed at any moment, even by SIGKILL, takes its grading processes and
their workers with it (seal.die_with_parent), leaves only whole files (outputs.atomic_write),
and a rerun grades what had not finished and rebuilds the class files from every grading.json.
"""
import contextlib
import itertools
import os
import signal
import stat
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import replace
from multiprocessing import get_context
from pathlib import Path

from autograder.report import outputs
from autograder.report.page import points
from autograder.grade import seeds
from autograder.grade.result import SubmissionResult
from autograder.batch import layouts, similarity
from autograder.batch.layouts import Skipped
from autograder.batch.work import grade_one, lab_fingerprint, write_submission
from autograder.sandbox.cores import pool_cores, take_core
from autograder.lab.discovery import load_lab
from autograder.sandbox.isolation import SandboxUnavailable, choose, shield, unshield
from autograder.worker import seal


SLOW_SECONDS = 10.0          # a submission grading longer is named, and again every as many seconds
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
KILL_WAIT_SECONDS = 5.0      # a SIGKILLed grading process is gone in milliseconds; this bounds a stop


class BatchError(Exception):
    """Bad input for a whole batch: one line for the TA, nothing graded."""


def find_submissions(folder, lab=None):
    """{name: folder, zip, layouts.Files or Skipped} of the class folder (layouts.read_class)."""
    return read_class(folder, lab).entries


def read_class(folder, lab=None, due=None):
    try:
        return layouts.read_class(folder, lab, due)
    except layouts.LayoutError as exc:
        raise BatchError(str(exc)) from None


def check_output_folder(out):
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".robograde-write-test"
        probe.write_text("ok")
        probe.unlink()
    except OSError as exc:
        raise BatchError(f"cannot write to {out}: {exc.strerror or exc}") from None
    return out


class Progress:
    """A line per submission as it finishes ("[3/11] alice: 83.24/100 graded"), and while a
    submission runs long, a line every `slow_seconds` naming it and how long it has run
    ("still grading bob (20 s)"): plain lines, readable on a terminal and in a log alike.
    Thread-safe: a watcher thread writes the "still grading" lines (watching())."""

    def __init__(self, total, stream=sys.stderr, slow_seconds=SLOW_SECONDS):
        self.total, self.done, self.stream = total, 0, stream
        self.slow_seconds = slow_seconds
        self.running = {}              # name -> (monotonic start, times reported as slow)
        self.finished = set()
        self.lock = threading.Lock()

    def started(self, name):
        """name began grading now (a name already finished is left finished: a Dask task's
        start may be told after its result)."""
        with self.lock:
            if name not in self.finished:
                self.running[name] = (time.monotonic(), 0)

    def update(self, name, result, skipped):
        name_shown = outputs.printable(name)   # a name may hold what would retitle the terminal or hide a score
        note = f"{points(result.score, result.max_score)} {result.status}"
        note = f"unchanged, kept ({note})" if skipped else note
        with self.lock:
            self.running.pop(name, None)
            self.finished.add(name)
            self.done += 1
            self._write(f"[{self.done}/{self.total}] {name_shown}: {note}")

    def report_slow(self, now=None):
        """Write one line naming each submission that has run another `slow_seconds` since it
        was last named (none: nothing written)."""
        now = time.monotonic() if now is None else now
        slow = []
        with self.lock:
            for name, (start, told) in sorted(self.running.items(), key=lambda item: item[1][0]):
                due = int((now - start) // self.slow_seconds)
                if due > told:
                    self.running[name] = (start, due)
                    slow.append(f"{outputs.printable(name)} ({now - start:.0f} s)")
            if slow:
                self._write(f"  still grading {', '.join(slow)}")

    @contextlib.contextmanager
    def watching(self):
        """report_slow() about every second in a thread, for the duration of the block."""
        stop = threading.Event()

        def watch():
            while not stop.wait(min(1.0, self.slow_seconds / 2)):
                self.report_slow()
        watcher = threading.Thread(target=watch, name="robograde-progress", daemon=True)
        watcher.start()
        try:
            yield self
        finally:
            stop.set()
            watcher.join()

    def _write(self, line):
        self.stream.write(line + "\n")
        self.stream.flush()


class BatchInterrupted(BaseException):
    """The batch stopped on SIGINT or SIGTERM, its class files written for what had finished.
    A BaseException, like KeyboardInterrupt: no `except Exception` of a grading step keeps it."""

    def __init__(self, signum, finished, total):
        super().__init__(signal.Signals(signum).name)
        self.signum, self.finished, self.total = signum, finished, total

    @property
    def exit_status(self):
        """128 + the signal's number, as a shell reports a process its signal ended: 130, 143."""
        return 128 + self.signum


class _Stop(BaseException):
    """Raised in the main thread by the batch's SIGINT/SIGTERM handler."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


class _StopSignals:
    """While active (a with block, in the main thread): the first SIGINT or SIGTERM raises
    _Stop there, unless held (hold(): the signal is only recorded, in `signum`); any later one
    is recorded and ignored, so a stop in progress (a few seconds) is not cut short. Outside
    the main thread, where no handler can be set, signals keep their own handlers."""

    def __init__(self):
        self.signum, self.held, self.previous = None, False, {}

    def _handle(self, signum, frame):
        if self.signum is None:
            self.signum = signum
            if not self.held:
                raise _Stop(signum)

    def hold(self):
        self.held = True

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.previous = {signum: signal.signal(signum, self._handle) for signum in STOP_SIGNALS}
        return self

    def __exit__(self, *exc):
        for signum, handler in self.previous.items():
            signal.signal(signum, handler)
        return False


def grade_batch(lab, submissions_dir, out, jobs=None, force=False, progress_stream=sys.stderr,
                scheduler=None, gradebook=None, nbgrader=None, slow_seconds=SLOW_SECONDS, due=None):
    """Grade every submission; returns the list of SubmissionResults (without plots, each with
    its folder under OUT).

    scheduler: a Dask scheduler address (tcp://HOST:PORT) to grade on that cluster instead of
    local processes (autograder/batch/cluster.py). gradebook: gradebook.CanvasOptions for canvas.csv.
    nbgrader: nbgrader_grades.NbgraderScores, set beside robograde's in summary.html.
    slow_seconds: a submission still grading after this long is named every as many seconds.
    due: the due date (an aware datetime): a Gradescope export's submissions made after it are
    late (grades.csv, the summary), as Canvas's LATE files are.

    SIGINT or SIGTERM stops the batch within seconds: nothing queued starts, the grading
    processes (and so their workers) are killed, the class files are written for the
    submissions that finished, and BatchInterrupted is raised. Running the same command again
    resumes: what finished is kept (its grading.json), the rest is graded.
    """
    klass = read_class(submissions_dir, lab, due)
    found = klass.entries
    for file, reason in klass.ignored:
        print(f"not graded: {outputs.printable(file)}: {outputs.printable(reason)}", file=progress_stream)
    submissions = {name: path for name, path in found.items() if not isinstance(path, Skipped)}
    out = check_output_folder(out)
    modes = {path: stat.S_IMODE(Path(path).stat().st_mode) for path in (submissions_dir, out)}
    try:  # a sandbox that cannot work here fails the batch in one line, before any grading
        isolation = choose()
        shield(submissions_dir, out)
    except SandboxUnavailable as exc:
        raise BatchError(str(exc)) from None
    try:
        return _graded(lab, klass, submissions, out, jobs, force, progress_stream, scheduler, gradebook,
                       nbgrader, slow_seconds, isolation)
    finally:   # shielded from the workers while they run; the TA's own folders after
        for path, mode in modes.items():
            unshield(path, mode)


def _graded(lab, klass, submissions, out, jobs, force, progress_stream, scheduler, gradebook, nbgrader,
            slow_seconds, isolation):
    """grade_batch once its input is read and its folders are shielded."""
    found = klass.entries
    if not scheduler and isolation.warning():   # cluster workers have a mode of their own
        print(isolation.warning(), file=progress_stream, flush=True)
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(submissions) or 1))
    results = {}
    progress = Progress(len(found), progress_stream, slow_seconds)
    with _StopSignals() as signals:
        try:
            _grade_into(results, progress, lab, found, submissions, out, jobs, force, scheduler)
            signals.hold()
        except _Stop:
            pass
        signals.hold()   # the class files are written whole, whatever arrives meanwhile
        write_class_files(lab, out, results.values(), gradebook, nbgrader,
                          pending=[name for name in found if name not in results], klass=klass)
    if signals.signum is not None:
        raise BatchInterrupted(signals.signum, len(results), len(found))
    return [results[name] for name in found]


def _grade_into(results, progress, lab, found, submissions, out, jobs, force, scheduler):
    """Fill `results` ({name: SubmissionResult}) as submissions finish, `progress` told of
    each. On _Stop (a signal), every pool is killed before it propagates."""
    # A class grades in a pool, even a pool of one: a submission that kills its grading
    # process (a grader bug) must not take the batch down with it on every rerun. Started
    # before this process reads the lab (its scenarios import matplotlib and pybullet): the
    # pool's processes spend those same fractions of a second importing meanwhile.
    pool = _start_pool(jobs, lab.name) if not scheduler and len(submissions) > 1 else None
    finished = iter(())
    try:
        secret = seeds.course_secret() if lab.hidden_scenarios else None
        fingerprint = lab_fingerprint(lab)
        if scheduler and submissions:
            finished = _on_cluster(scheduler, lab, submissions, out, secret, fingerprint, force, progress)
        else:
            tasks = [(lab.name, path if isinstance(path, layouts.Files) else str(path), name, str(out), secret,
                      fingerprint, force) for name, path in submissions.items()]
            finished = _on_this_machine(lab, tasks, pool, progress)
        with progress.watching():
            for name, result, kept in itertools.chain(_not_graded(lab, found, out), finished):
                results[name] = replace(result, name=outputs.printable(name), folder=outputs.submission_folder(name))
                progress.update(name, result, kept)
    except BaseException:
        finished.close()   # a generator's own pools are killed where it stands
        if pool is not None:
            _kill_pool(pool)
        raise
    if pool is not None:
        pool.shutdown()


def _not_graded(lab, found, out):
    """grade_one's triples for the Skipped entries of `found`, their reports written (every
    run: their reason costs nothing to find again)."""
    for name, entry in found.items():
        if isinstance(entry, Skipped):
            result = SubmissionResult.skipped(lab, name, entry.reason)
            write_submission(Path(out) / outputs.submission_folder(name), result, key="skipped")
            yield name, result, False


def _on_this_machine(lab, tasks, pool, progress):
    """Yield grade_one's triples: in `pool`'s processes (spawned, so each starts clean; each
    keeps its pybullet world for all its submissions), or in this process when there is no
    pool (a batch of one submission)."""
    if pool is None:
        for task in tasks:
            progress.started(task[2])
            yield grade_one(*task)
        return
    jobs = pool._max_workers
    while tasks:
        lost, rest = [], []
        yield from _in_pool(lab, tasks, pool, lost, rest, progress)
        # A dying pool takes every submission it held: each is graded again on its own, so
        # that only one that kills its grading process twice gets an "error" result; those
        # it had not started go on in a fresh pool.
        yield from _one_at_a_time(lab, lost, progress)
        tasks = rest
        pool = _start_pool(jobs, lab.name) if tasks else None


def _one_at_a_time(lab, tasks, progress):
    """Grade tasks one after another in a pool of one process, started again only after a
    task killed it: with one task in flight, the task that kills the process is that one."""
    pool = None
    try:
        for task in tasks:
            pool = pool or _start_pool(1, lab.name)
            _wait_until_warm(pool)
            progress.started(task[2])
            try:
                yield pool.submit(grade_one, *task).result()
            except BrokenProcessPool:
                pool.shutdown()
                pool = None
                yield task[2], SubmissionResult.grader_error(lab, task[2], "its grading process died twice"), False
            except Exception as exc:  # the grader's problem, never the student's
                yield task[2], SubmissionResult.grader_error(lab, task[2], f"{type(exc).__name__}: {exc}"), False
    except BaseException:
        if pool is not None:
            _kill_pool(pool)
        raise
    if pool is not None:
        pool.shutdown()


def _start_grading_process(parent_pid, taken, cores, lab_name=None):
    """A pool process's first step: die with the batch, leave SIGINT to it (a Ctrl-C reaches
    the terminal's whole process group: the batch stops its pool itself), take a core of its
    own (cores.py: its student's workers share it), and import what grading `lab_name` needs."""
    seal.die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    take_core(taken, cores)
    if lab_name is not None:
        _import_lab(lab_name)


def _import_lab(lab_name):
    """Import the grading pipeline and the lab's scenarios (matplotlib, pybullet: about half a
    second) before the first submission arrives. A lab that fails to import is left to
    grade_one, which reports it as a grader error: a failing initializer would break the pool."""
    try:
        load_lab(lab_name).scenarios(include_hidden=True)
    except Exception:
        pass


def _start_pool(jobs, lab_name=None):
    """`jobs` spawned grading processes that die with this one, each on a core of its own,
    started now and importing `lab_name`'s scenarios while this process reads the class."""
    context = get_context("spawn")
    cores = pool_cores(jobs)
    initargs = (os.getpid(), context.Array("b", max(1, len(cores))), cores, lab_name)
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_start_grading_process,
                               initargs=initargs)
    # The executor starts a process per submit, none before: without these, the first
    # submissions would wait for the imports instead of the imports overlapping ours.
    with _sigint_ignored_by_children():
        pool.warming = [pool.submit(os.getpid) for _ in range(jobs)]
    return pool


@contextlib.contextmanager
def _sigint_ignored_by_children():
    """SIGINT ignored while the block starts processes, which inherit that through exec: a
    Ctrl-C while a grading process is still starting (before its initializer ignores SIGINT
    itself) reaches the batch alone, not a bootstrap that would die printing a traceback."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _wait_until_warm(pool):
    """Return once the pool's processes have started and imported the lab (a process that
    failed to is left to the submissions, which report it): a submission's clock, for the
    "still grading" lines, starts when a process is there to grade it."""
    wait(getattr(pool, "warming", ()))


def _kill_pool(pool):
    """End the pool now: what is queued never starts, and its grading processes are killed
    (SIGKILL), their workers with them (seal: each dies with its parent). Idempotent."""
    processes = list((getattr(pool, "_processes", None) or {}).values())   # the executor names no public list
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.kill()
    for process in processes:
        process.join(KILL_WAIT_SECONDS)
    pool.shutdown(wait=True)


def _in_pool(lab, tasks, pool, lost, rest, progress):
    """Grade tasks in the pool, as many at a time as it has processes (so what is running is
    known, and a stop has nothing queued to wait for), then shut it down. When the pool dies,
    the tasks it held go to `lost`, to be graded again one at a time, and those not yet
    started to `rest`."""
    waiting = list(reversed(tasks))
    running = {}

    def start_next():
        task = waiting.pop()
        progress.started(task[2])
        running[pool.submit(grade_one, *task)] = task

    broken = False
    try:
        _wait_until_warm(pool)
        while waiting and len(running) < pool._max_workers:
            start_next()
        while running:
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                task = running.pop(future)
                try:
                    triple = future.result()
                except BrokenProcessPool:
                    lost.append(task)
                    broken = True
                    continue
                except Exception as exc:  # the grader's problem, never the student's
                    triple = task[2], SubmissionResult.grader_error(lab, task[2], f"{type(exc).__name__}: {exc}"), False
                yield triple
                if waiting and not broken:
                    start_next()
    except BaseException:
        _kill_pool(pool)
        raise
    rest.extend(reversed(waiting))
    pool.shutdown()


def _on_cluster(scheduler, lab, submissions, out, secret, fingerprint, force, progress):
    """grade_on_cluster's triples; progress is told when each starts on a worker."""
    from autograder.batch.cluster import ClusterUnreachable, LabVersionMismatch, grade_on_cluster
    try:
        yield from grade_on_cluster(scheduler, lab, list(submissions.items()), out, secret,
                                    fingerprint, force, started=progress.started)
    except (ClusterUnreachable, LabVersionMismatch) as exc:
        raise BatchError(str(exc)) from None


def write_class_files(lab, out, results, gradebook=None, nbgrader=None, pending=(), klass=None):
    """grades.csv, and for the TA: canvas.csv and summary.html (with similarity flags, and
    nbgrader's scores where they differ from robograde's). pending: the names of submissions
    an interrupted batch had not finished (the summary says so). klass: the class folder read
    (layouts.ClassFolder): its students for the roster, the roster's students without a
    submission (rows of their own), the files that are no submission (in the summary) and
    the submissions the LMS marked late (grades.csv's late column, the summary's)."""
    from autograder.platforms import canvas
    from autograder.report import summary

    results = list(results)
    gradebook = gradebook or canvas.CanvasOptions()
    members = {outputs.printable(name): tuple(layouts.printable_member(m) for m in group)   # names are text
               for name, group in (klass.members if klass else {}).items()}
    absent = canvas.absent_students(gradebook, members.values()) if gradebook.roster else []
    absent_names = gradebook.absent[:] = [identity["SIS Login ID"] or identity["Student"] for identity in absent]
    names = [s.name for s in lab.scenarios(include_hidden=True)]
    late = {outputs.printable(name): why for name, why in (klass.late if klass else {}).items()}
    outputs.atomic_write(Path(out) / outputs.GRADES_FILE, outputs.grades_csv(
        results, names, absent_names, lab.points(include_hidden=True), gradebook.missing, late))
    outputs.atomic_write(Path(out) / canvas.CANVAS_FILE, canvas.canvas_csv(lab, results, gradebook, members, absent))
    # From the fingerprints taken while grading: no submission is staged a second time.
    groups = similarity.copy_groups({r.folder: r.fingerprints or () for r in results}, lab,
                                    {r.folder: r.sha256 for r in results})
    outputs.atomic_write(Path(out) / summary.SUMMARY_FILE, summary.render(
        lab, results, groups, nbgrader, pending=pending, ignored=klass.ignored if klass is not None else (),
        absent=absent_names, late=late))
