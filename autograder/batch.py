"""Grade a class: every subfolder or NAME.zip of SUBMISSIONS is one submission, named NAME.

Parallel over processes (one pybullet world each), resumable (a submission whose grading.json
holds the same key, i.e. the same content graded by the same lab version, is not graded again),
and one broken submission never stops the batch: grader errors become an "error" result.
"""
import hashlib
import os
import sys
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path

from . import __version__, outputs, seeds
from .labs import load_lab
from .pipeline import failed_submission, grade_staged
from .submission import SubmissionError, stage


class BatchError(Exception):
    """Bad input for a whole batch: one line for the TA, nothing graded."""


def find_submissions(folder):
    folder = Path(folder)
    if not folder.is_dir():
        raise BatchError(f"{folder}: no such folder of submissions")
    found = {}
    for path in sorted(folder.iterdir()):
        if path.name.startswith(".") or path.name == "feedback":
            continue
        if path.is_dir() and not path.is_symlink():
            found[path.name] = path
        elif path.is_file() and path.suffix == ".zip":
            found.setdefault(path.stem, path)
    if not found:
        raise BatchError(f"{folder}: no submissions (expected one subfolder or NAME.zip per student)")
    return found


def lab_fingerprint(lab):
    """Changes whenever the lab's scenarios or the engine version change: results then go stale."""
    digest = hashlib.sha256(__version__.encode())
    for path in sorted(lab.folder.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts:
            digest.update(path.name.encode() + path.read_bytes())
    return digest.hexdigest()[:16]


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


def grade_one(lab_name, source, name, out, secret, fingerprint, force):
    """One submission, start to finish, in a pool process; returns (name, result, skipped)."""
    lab = load_lab(lab_name)
    folder = Path(out) / name
    try:
        staged = stage(source, name)
    except SubmissionError as exc:
        result = failed_submission(lab, name, str(exc))
        outputs.write_submission(folder, result, key=f"unreadable:{fingerprint}")
        return name, outputs.without_plots(result), False
    try:
        key = f"{staged.sha256}:{fingerprint}"
        previous = outputs.read_grading(folder)
        if not force and previous is not None and previous.get("key") == key:
            return name, previous, True
        try:
            result = grade_staged(lab, staged, include_hidden=True, secret=secret,
                                  reference=None)
        except Exception as exc:  # the grader's fault: record it, keep the batch going
            result = failed_submission(lab, name, f"grader error: {type(exc).__name__}: {exc}")
            result["status"] = "error"
            result["notes"].append(traceback.format_exc()[-2000:])
        outputs.write_submission(folder, result, key)
        return name, outputs.without_plots(result), False
    finally:
        staged.cleanup()


class Progress:
    """A one-line bar on a terminal; a line per submission in a log."""

    def __init__(self, total, stream=sys.stderr):
        self.total, self.done, self.stream = total, 0, stream
        self.tty = hasattr(stream, "isatty") and stream.isatty()
        self.started = time.monotonic()

    def update(self, name, result, skipped):
        self.done += 1
        note = "unchanged, kept" if skipped else f"{result['score']:g}/{result['max_score']:g} {result['status']}"
        if self.tty:
            filled = int(30 * self.done / self.total)
            self.stream.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {self.done}/{self.total} "
                              f"{name[:24]:<24} {note:<28}")
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(f"[{self.done}/{self.total}] {name}: {note}\n")
        self.stream.flush()


def grade_batch(lab, submissions_dir, out, jobs=None, force=False, progress_stream=sys.stderr):
    """Grade every submission; returns the list of results (without plots)."""
    submissions = find_submissions(submissions_dir)
    out = check_output_folder(out)
    secret = seeds.course_secret() if lab.hidden_scenarios else None
    fingerprint = lab_fingerprint(lab)
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(submissions)))
    progress = Progress(len(submissions), progress_stream)
    results = {}
    tasks = [(lab.name, str(path), name, str(out), secret, fingerprint, force)
             for name, path in submissions.items()]
    if jobs == 1:
        for task in tasks:
            name, result, skipped = grade_one(*task)
            results[name] = result
            progress.update(name, result, skipped)
    else:
        with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(grade_one, *task): task[2] for task in tasks}
            for future in as_completed(futures):
                name = futures[future]
                try:
                    name, result, skipped = future.result()
                except Exception as exc:  # a pool process died: the grader's problem
                    result = failed_submission(lab, name, f"grader error: {type(exc).__name__}: {exc}")
                    result["status"], skipped = "error", False
                results[name] = result
                progress.update(name, result, skipped)
    write_class_files(lab, out, results.values())
    return [results[name] for name in submissions]


def write_class_files(lab, out, results):
    names = [s.name for s in lab.scenarios(include_hidden=True)]
    outputs.atomic_write(Path(out) / "grades.csv", outputs.grades_csv(list(results), names))
