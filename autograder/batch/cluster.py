"""Grade a batch on an existing Dask distributed cluster: `robograde grade ... --scheduler ADDR`.

The client (the TA's machine) keeps everything that needs the class folder or the course
secret; a Dask task gets only what grading one submission needs:

    client: stage NAME (safe copy, sha256) -> resume check -> zip the staged copy and compute
            its seeds (the secret stays here) -> submit grade_packed(...)
    worker: grade_packed unpacks into a temporary folder and calls work.grade_one, the same
            unit of work as the local pool, with out=None: the full result comes back
    client: write OUT/FOLDER/ (report.html, results.json, grading.json) as a local run does

Student code still runs in its own sandboxed worker process on the Dask worker, and only JSON
crosses that sandbox. Dask itself pickles task arguments and results between the client and
the grader processes: those are trusted, and carry plain dicts, bytes and strings only.

Every Dask worker must have the same robograde checkout (engine and assignments/): a task
refuses to grade when its lab differs from the client's (LabVersionMismatch). Run workers
with one thread each (`dask worker ADDR --nworkers N --nthreads 1`): a process has one
pybullet world, so tasks in one process are graded one at a time anyway (_ONE_AT_A_TIME).
"""
import io
import tempfile
import threading
import zipfile
from collections import deque
from pathlib import Path

from autograder.report import outputs
from autograder.grade.pipeline import scenario_seed
from autograder.grade.result import SubmissionResult
from autograder.sandbox.cores import unpinned
from autograder.grade.seeds import folder_code_key
from autograder.batch.work import grade_one, lab_fingerprint, stage_or_finish, write_submission

CONNECT_TIMEOUT = "10s"
_ONE_AT_A_TIME = threading.Lock()


class LabVersionMismatch(RuntimeError):
    """A Dask worker holds another version of the lab than the client: its scores would differ."""


class ClusterUnreachable(RuntimeError):
    """No scheduler answered at the address given."""


def pack_folder(folder):
    """The files of a staged submission as zip bytes (stored, not compressed: they are small)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as archive:
        for path in sorted(p for p in Path(folder).rglob("*") if p.is_file()):
            archive.write(path, path.relative_to(folder).as_posix())
    return buffer.getvalue()


def submission_seeds(lab, folder, secret):
    """{scenario: seed} for the staged submission in folder, so that the course secret never
    leaves the client."""
    code = folder_code_key(folder)
    return {spec.name: scenario_seed(lab, spec, code, secret) for spec in lab.scenarios(True)}


def grade_packed(lab_name, name, packed, seeds, fingerprint):
    """Runs on a Dask worker: grade one zipped submission; returns work.grade_one's triple
    with the full result (plots included, as to_json's plain data) for the client to write."""
    from autograder.lab.discovery import load_lab

    # Unpinned (cores.py): the machine's other Dask workers are graders this one cannot see.
    with _ONE_AT_A_TIME, unpinned():
        here = lab_fingerprint(load_lab(lab_name))
        if here != fingerprint:
            raise LabVersionMismatch(
                f"a Dask worker has another version of lab {lab_name} (fingerprint {here}, the "
                f"client's is {fingerprint}): install the same robograde checkout on every worker")
        with tempfile.TemporaryDirectory(prefix="robograde-task-") as folder:
            archive = Path(folder, "submission.zip")
            archive.write_bytes(packed)
            name, result, skipped = grade_one(lab_name, archive, name, None, None, fingerprint, True, seeds=seeds)
            return name, result.to_json(), skipped


def connect(address):
    """A distributed.Client for the scheduler at `address`, or ClusterUnreachable (one line)."""
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - the cluster extra is part of [all]
        raise ClusterUnreachable("--scheduler needs dask.distributed: pip install 'robograde[cluster]'")
    try:
        return Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClusterUnreachable(f"cannot reach the Dask scheduler at {address}: {exc}") from None


def prepare(lab, name, source, out, secret, fingerprint, force):
    """Client side of one submission: ("done", triple) when nothing needs the cluster (an
    unreadable submission, or unchanged since the last run), else ("submit", (key, args))."""

    staged, key, finished = stage_or_finish(lab, source, name, Path(out) / outputs.submission_folder(name),
                                            fingerprint, force)
    if finished is not None:
        return "done", finished
    try:
        args = (lab.name, outputs.printable(name), pack_folder(staged.folder),
                submission_seeds(lab, staged.folder, secret), fingerprint)
        return "submit", (key, args)
    finally:
        staged.cleanup()


def grade_on_cluster(address, lab, tasks, out, secret, fingerprint, force, window=None):
    """Yield (name, result without plots, skipped) as submissions finish on the cluster.

    tasks: [(name, source)]. At most `window` submissions are in flight (default: twice the
    cluster's threads), so a MOOC-sized batch never sits in the scheduler's memory at once.
    A task that fails (a worker died, say) becomes an "error" result; a lab version mismatch
    stops the batch with LabVersionMismatch (what was written so far is kept)."""
    from distributed import as_completed

    client = connect(address)
    try:
        threads = sum(client.nthreads().values()) or 1
        window = window or max(2, 2 * threads)
        pending, keys, futures = deque(tasks), {}, as_completed(loop=client.loop)

        def refill():
            """Submit until `window` tasks are in flight; returns the submissions that needed
            no task (unreadable, or unchanged since the last run)."""
            finished = []
            while pending and futures.count() < window:
                name, source = pending.popleft()
                kind, value = prepare(lab, name, source, out, secret, fingerprint, force)
                if kind == "done":
                    finished.append(value)
                    continue
                key, args = value
                future = client.submit(grade_packed, *args, pure=False,
                                       key=f"robograde-{lab.name}-{outputs.submission_folder(name)}-{key[:12]}")
                keys[future.key] = (name, key)
                futures.add(future)
            return finished

        yield from refill()
        for future in futures:
            name, key = keys.pop(future.key)
            try:
                _, data, _ = future.result()
                result = SubmissionResult.from_json(data)
            except LabVersionMismatch:
                raise
            except Exception as exc:  # the worker died or the task failed: the grader's fault
                result = SubmissionResult.grader_error(lab, name, f"{type(exc).__name__}: {exc}",
                                                       where="on the cluster")
                key = f"retry:{key}"  # not the content's key: the next run grades it again
            finally:
                future.release()
            write_submission(Path(out) / outputs.submission_folder(name), result, key)
            yield name, outputs.without_plots(result), False
            yield from refill()
    finally:
        client.close()
