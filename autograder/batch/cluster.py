"""Grade a batch on an existing Dask distributed cluster: `robograde grade ... --scheduler ADDR`.

The client (the TA's machine) keeps everything that needs the class folder or the course
secret; a Dask task gets only what grading one submission needs:

    client: stage NAME (safe copy, sha256) -> resume check -> zip the staged copy and compute
            its seeds (the secret stays here) -> submit grade_packed(...)
    worker: grade_packed unpacks into a temporary folder and has its grading process
            (GradingServer) call work.grade_one, the same unit of work as the local pool,
            with out=None: the full result comes back
    client: write OUT/FOLDER/ (report.html, results.json, grading.json) as a local run does

Student code still runs in its own sandboxed worker process on the Dask worker, and only JSON
crosses that sandbox. Dask itself pickles task arguments and results between the client and
the grader processes: those are trusted, and carry plain dicts, bytes and strings only.

Every Dask worker must have the same robograde checkout (engine and assignments/): a task
refuses to grade when its lab differs from the client's (LabVersionMismatch). Run workers
with one thread each (`dask worker ADDR --nworkers N --nthreads 1`): tasks in one process
are graded one at a time anyway (_ONE_AT_A_TIME).

Stoppable and watched as a local batch is: a Dask worker process grades its tasks in a
process of its own (GradingServer, which dies with the Dask worker), killed with its
student's workers as soon as a task is cancelled, since Dask cannot stop a running task's
thread; a batch stopped by SIGINT or SIGTERM cancels every task in flight
(grade_on_cluster). A task tells
the client when it starts (a Dask event on a topic of the batch's own), so the batch's
"still grading NAME (20 s)" lines count from then, not from when it was queued.
"""
import io
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading
import uuid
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
CANCEL_POLL_SECONDS = 0.2     # how often a task looks whether it was cancelled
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


class TaskCancelled(RuntimeError):
    """The task was cancelled while it graded (its batch stopped): its grading was killed."""


def grade_packed(lab_name, name, packed, seeds, fingerprint, started_topic=None):
    """Runs on a Dask worker: grade one zipped submission; returns work.grade_one's triple
    with the full result (plots included, as to_json's plain data) for the client to write.

    The grading runs in a process of its own (grade_in_process), so that a cancelled task
    ends at once, its student's workers with it (TaskCancelled). started_topic: the Dask
    event topic told this task's key when it starts grading (after any task before it in
    this worker)."""
    from autograder.lab.discovery import load_lab

    with _ONE_AT_A_TIME:
        here = lab_fingerprint(load_lab(lab_name))
        if here != fingerprint:
            raise LabVersionMismatch(
                f"a Dask worker has another version of lab {lab_name} (fingerprint {here}, the "
                f"client's is {fingerprint}): install the same robograde checkout on every worker")
        cancelled = _this_task_cancelled()
        if cancelled():
            raise TaskCancelled(f"{name}: cancelled before it started")
        _tell_started(started_topic)
        with tempfile.TemporaryDirectory(prefix="robograde-task-") as folder:
            archive = Path(folder, "submission.zip")
            archive.write_bytes(packed)
            request = {"lab": lab_name, "archive": str(archive), "name": name, "seeds": seeds,
                       "fingerprint": fingerprint}
            return grade_in_process(request, Path(folder), cancelled)


class GradingServer:
    """A Dask worker process's grading process (`python -m autograder.batch.cluster`, a
    session of its own, dying with the Dask worker): it grades one request at a time and keeps
    its imports, pybullet world and picture cache between them, as a local pool process does.
    Killed (SIGKILL to its session: its forkserver and workers die with it) when a task is
    cancelled; the next task starts a fresh one."""

    def __init__(self):
        self.process = subprocess.Popen([sys.executable, "-m", "autograder.batch.cluster", str(os.getpid())],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE, start_new_session=True)

    def alive(self):
        return self.process.poll() is None

    def grade(self, request, answer, cancelled):
        """Send the request, wait for its answer (polling cancelled() meanwhile) and return the
        triple read from `answer`. TaskCancelled (the server then killed) or RuntimeError (it
        died)."""
        self.process.stdin.write((json.dumps({**request, "answer": str(answer)}) + "\n").encode())
        self.process.stdin.flush()
        while not select.select([self.process.stdout], [], [], CANCEL_POLL_SECONDS)[0]:
            if cancelled():
                self.kill()
                raise TaskCancelled(f"{request['name']}: cancelled while grading")
        if self.process.stdout.readline().strip() != b"done":
            self.kill()
            raise RuntimeError(f"the grading process died (exit status {self.process.returncode}; "
                               "the Dask worker's log has its error)")
        return tuple(json.loads(Path(answer).read_text()))

    def kill(self):
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.process.wait()


_server = None   # this Dask worker process's GradingServer, used under _ONE_AT_A_TIME


def grade_in_process(request, folder, cancelled):
    """The triple of grading `request` (grade_packed's) in this Dask worker's GradingServer,
    started if there is none (or it died); its answer is written into folder."""
    global _server
    if _server is None or not _server.alive():
        _server = GradingServer()
    try:
        return _server.grade(request, Path(folder) / "result.json", cancelled)
    except (TaskCancelled, RuntimeError, OSError):
        _server.kill()
        _server = None
        raise


def _this_task_cancelled():
    """A function telling whether the Dask task running in this thread was cancelled (its
    client stopped, or it was released); outside a Dask task, never."""
    try:
        from distributed import get_worker
        worker = get_worker()
        key = worker.get_current_task()
    except (ImportError, ValueError):
        return lambda: False

    def cancelled():
        task = worker.state.tasks.get(key)
        return task is None or task.state in ("cancelled", "released", "forgotten")
    return cancelled


def _tell_started(topic):
    """Log the running task's key to the Dask event topic, if any (grade_on_cluster listens)."""
    if topic is None:
        return
    try:
        from distributed import get_worker
        worker = get_worker()
        worker.log_event(topic, worker.get_current_task())
    except (ImportError, ValueError):
        pass


def serve():
    """The GradingServer's side: one JSON request a line on stdin (grade_packed's, with the
    answer's path), the triple written to that path as JSON, then "done" on stdout. Dies with
    the Dask worker that started it; unpinned (cores.py): the machine's other Dask workers are
    graders it cannot see. What grading prints goes to stderr (the Dask worker's log)."""
    from autograder.worker import seal
    replies = os.fdopen(os.dup(sys.stdout.fileno()), "w")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    seal.die_with_parent(int(sys.argv[1]))
    with unpinned():
        for line in sys.stdin:
            request = json.loads(line)
            name, result, skipped = grade_one(request["lab"], request["archive"], request["name"], None, None,
                                              request["fingerprint"], True, seeds=request["seeds"])
            Path(request["answer"]).write_text(json.dumps([name, result.to_json(), skipped]))
            replies.write("done\n")
            replies.flush()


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


def prepare(lab, name, source, out, secret, fingerprint, force, started_topic=None):
    """Client side of one submission: ("done", triple) when nothing needs the cluster (an
    unreadable submission, or unchanged since the last run), else ("submit", (key, args))."""

    staged, key, finished = stage_or_finish(lab, source, name, Path(out) / outputs.submission_folder(name),
                                            fingerprint, force)
    if finished is not None:
        return "done", finished
    try:
        args = (lab.name, outputs.printable(name), pack_folder(staged.folder),
                submission_seeds(lab, staged.folder, secret), fingerprint, started_topic)
        return "submit", (key, args)
    finally:
        staged.cleanup()


def grade_on_cluster(address, lab, tasks, out, secret, fingerprint, force, window=None, started=None):
    """Yield (name, result without plots, skipped) as submissions finish on the cluster.

    tasks: [(name, source)]. At most `window` submissions are in flight (default: twice the
    cluster's threads), so a MOOC-sized batch never sits in the scheduler's memory at once.
    started(name) is called (from Dask's event thread) when a submission starts grading on a
    worker. A task that fails (a worker died, say) becomes an "error" result; a lab version
    mismatch stops the batch with LabVersionMismatch (what was written so far is kept). However
    the generator ends (closed by a stopping batch, or an exception), every task still in
    flight is cancelled, which kills its grading on the worker (grade_packed)."""
    from distributed import as_completed

    client = connect(address)
    in_flight = {}               # Dask key -> future, until its result is written
    try:
        threads = sum(client.nthreads().values()) or 1
        window = window or max(2, 2 * threads)
        pending, keys, futures = deque(tasks), {}, as_completed(loop=client.loop)
        topic = f"robograde-started-{uuid.uuid4().hex}" if started is not None else None
        if topic is not None:
            def on_started(event):
                entry = keys.get(event[1])
                if entry is not None:
                    started(entry[0])
            client.subscribe_topic(topic, on_started)

        def refill():
            """Submit until `window` tasks are in flight; returns the submissions that needed
            no task (unreadable, or unchanged since the last run)."""
            finished = []
            while pending and futures.count() < window:
                name, source = pending.popleft()
                kind, value = prepare(lab, name, source, out, secret, fingerprint, force, topic)
                if kind == "done":
                    finished.append(value)
                    continue
                key, args = value
                future = client.submit(grade_packed, *args, pure=False,
                                       key=f"robograde-{lab.name}-{outputs.submission_folder(name)}-{key[:12]}")
                keys[future.key] = (name, key)
                in_flight[future.key] = future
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
                in_flight.pop(future.key, None)
                future.release()
            write_submission(Path(out) / outputs.submission_folder(name), result, key)
            yield name, outputs.without_plots(result), False
            yield from refill()
    finally:
        try:
            if in_flight:
                client.cancel(list(in_flight.values()), force=True)
        finally:
            client.close()

if __name__ == "__main__":
    serve()
