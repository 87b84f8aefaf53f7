"""The unit of work of a batch, run alike by the local pool (grading.py) and by a Dask task
(cluster.py): stage one submission, skip it when its last grading still holds, grade it, write
its files."""
import hashlib
import json
import traceback
from dataclasses import replace
from pathlib import Path

from autograder import __version__
from autograder.batch import similarity
from autograder.grade.pipeline import grade_staged
from autograder.grade.result import SubmissionResult
from autograder.grade.staging import SubmissionError, stage
from autograder.lab.discovery import load_lab
from autograder.platforms.gradescope_results import results_json
from autograder.report import outputs
from autograder.report.outputs import GRADING_FILE, REPORT_FILE, RESULTS_FILE


def lab_fingerprint(lab):
    """Changes whenever the lab's scenarios or the engine version change: results then go stale."""
    digest = hashlib.sha256(__version__.encode())
    for path in sorted(lab.folder.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts:
            digest.update(path.name.encode() + path.read_bytes())
    return digest.hexdigest()[:16]


def stage_or_finish(lab, source, name, folder, fingerprint, force):
    """(staged, key, None) when the submission needs grading, else (None, None, triple): it is
    unreadable (its zero result is written to folder, if any) or unchanged since the last run.
    The module rebuilt from a notebook goes to folder too (OUT/NAME/MODULE.py, beside the report).
    The caller cleans the staged copy up."""
    try:
        staged = stage(source, name, lab.module)
    except SubmissionError as exc:
        result = SubmissionResult.failed(lab, name, str(exc))
        if folder is None:
            return None, None, (name, result, False)
        write_submission(folder, result, key=f"unreadable:{fingerprint}")
        return None, None, (name, outputs.without_plots(result), False)
    if staged.from_notebook and folder is not None:   # the code graded, for the TA to read
        rebuilt = (staged.folder / f"{lab.module}.py").read_text(encoding="utf-8")
        outputs.atomic_write(folder / f"{lab.module}.py", rebuilt)
    key = f"{staged.sha256}:{fingerprint}"
    previous = outputs.read_grading(folder) if folder is not None else None
    if not force and previous is not None and previous.key == key \
            and previous.status != "error" \
            and previous.fingerprints is not None:   # a grader error is retried, an older grading.json too
        staged.cleanup()
        return None, None, (name, previous, True)
    return staged, key, None


def grade_one(lab_name, source, name, out, secret, fingerprint, force, seeds=None):
    """One submission, start to finish: the unit of work of the local pool and of a Dask task.

    Returns (name, SubmissionResult, skipped). With out=None (a Dask worker) nothing is written
    and the result keeps its plots for the client to write; seeds ({scenario: seed}) replace the
    secret there, so the course secret never leaves the TA's machine.
    """
    lab = load_lab(lab_name)
    folder = Path(out) / outputs.submission_folder(name) if out is not None else None
    staged, key, finished = stage_or_finish(lab, source, name, folder, fingerprint, force)
    if finished is not None:
        return finished
    try:
        try:
            result = grade_staged(lab, staged, include_hidden=True, secret=secret,
                                  reference=None, seeds_override=seeds)
            # Bounded at once: the batch holds every result, and writes each in several forms.
            result = replace(outputs.bounded(result),
                             fingerprints=tuple(sorted(similarity.folder_fingerprints(staged.folder))))
        except Exception as exc:  # the grader's fault: record it, keep the batch going
            result = SubmissionResult.grader_error(lab, name, f"{type(exc).__name__}: {exc}",
                                                   trace=traceback.format_exc()[-2000:])
    finally:
        staged.cleanup()
    if folder is None:
        return name, result, False
    write_submission(folder, result, key)
    return name, outputs.without_plots(result), False


def write_submission(folder, result, key):
    """A graded submission's files in folder: report.html, results.json, then grading.json, whose
    presence (with the key) marks the submission done. Each file stays within FILE_BYTES."""
    folder = Path(folder)
    outputs.remove_partial_files(folder)
    outputs.atomic_write(folder / REPORT_FILE, outputs.report_html(result))
    outputs.atomic_write(folder / RESULTS_FILE, results_json(result))
    outputs.atomic_write(folder / GRADING_FILE, outputs.within_budget(
        lambda scale: json.dumps(replace(outputs.bounded(result, scale), key=key).to_json(plots=False), indent=2)))
