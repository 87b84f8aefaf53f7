"""Process mode: a fresh interpreter per worker, started without fork, on any platform.

Where the forkserver cannot run (Windows; a Python without fork, fcntl, resource or Unix-socket
fd passing: isolation.forkserver_problem), a student's `check` still keeps the student's code
out of the grader's process. ProcessLauncher plays the forkserver's part for one submission:
each worker is `python -I child.py --process MODULE SUBMISSION CONFIG` (subprocess, no fork in
the grader, no fds passed), so module state lasts one scenario as in the other modes.

A worker's standard pipes carry what the forkserver's four pipes carry:
    stdin   the grader's frames to the worker (protocol.py), as in every mode
    stdout  the worker's frames to the grader
    stderr  the student's stdout and stderr (the worker points fd 1 there): what the module
            printed while it imported, then the line config["output_boundary"] (a random
            token), then what its calls printed; BoundedOutput keeps the two apart
The grader waits for a frame in a thread of its own (FrameReader: select() takes no pipes on
Windows) and enforces every timeout itself; kill() ends the worker's process group where
POSIX has one, else the process (Windows; a grandchild started by the student may outlive it).

What this mode does not give: no namespaces, Landlock, seccomp or uid of its own (the student's
code runs as the user who runs the grader); resource limits only where the platform has them
(seal.enter_process). It is the student's own code on their own machine.
"""
import json
import os
import queue
import secrets
import signal
import subprocess
import sys
import threading
import time

from autograder.sandbox import isolation
from autograder.sandbox.forkserver import CHILD_SCRIPT, ForkserverDied, worker_environment
from autograder.worker import protocol

KILL = getattr(signal, "SIGKILL", None)     # POSIX only
KILLED = -(KILL or 9)                       # the exit code of a worker the grader ended
# No terminal signal (Ctrl-C) reaches a worker: the grader, interrupted, ends it.
SESSION = ({"start_new_session": True} if hasattr(os, "killpg") and KILL is not None
           else {"creationflags": getattr(subprocess, "CREATE_NEW_PROCESS_GROUP", 0)})


def process_environment(home, plotting):
    """forkserver.worker_environment, plus what Windows cannot start Python without."""
    env = worker_environment(home, plotting)
    if os.name == "nt":
        env.update({name: os.environ[name] for name in ("SYSTEMROOT", "WINDIR", "PATH") if name in os.environ})
        env.update({"TEMP": str(home), "TMP": str(home)})
    return env


class ProcessLauncher:
    """launcher.spawn(module) -> a fresh SpawnedWorker for one scenario, like Forkserver.spawn.

    One per submission and set of limits; with ahead=True the next worker is started as soon as
    one is handed out, so its interpreter and numpy start while the scenario before runs (it
    imports nothing of the student's until the grader's go-ahead). close() kills every worker
    it started. error is set once it is closed or cannot start a worker."""

    def __init__(self, submission_dir, limits, python=sys.executable, ahead=False):
        self.cell = isolation.Cell(isolation.choose(), submission_dir, limits)
        self.python, self.limits, self.ahead = python, limits, ahead
        self.error, self.sandbox_error = None, False
        self._next = None       # (module, SpawnedWorker) started ahead
        self._started = []      # every worker, to kill at close

    def spawn(self, module_name):
        if self.error is not None:
            raise ForkserverDied(self.error)
        ready, self._next = self._next, None
        if ready is not None and ready[0] != module_name:
            ready[1].kill()
            ready = None
        worker = ready[1] if ready is not None else self._start(module_name)
        if self.ahead:
            try:
                self._next = (module_name, self._start(module_name))
            except ForkserverDied:
                self.error = None    # this scenario's worker runs; the next start says why
        return worker

    def _start(self, module_name):
        config = {**self.cell.config, "output_boundary": secrets.token_hex(16)}
        command = [self.python, "-I", "-B", "-u", str(CHILD_SCRIPT), "--process", module_name,
                   str(self.cell.submission), json.dumps(config)]
        try:
            process = subprocess.Popen(
                command, cwd=self.cell.host_cwd, env=process_environment(self.cell.submission, self.cell.scratch),
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, bufsize=0, **SESSION)
        except OSError as exc:
            self.error = f"it could not start a worker ({exc.strerror or exc})"
            raise ForkserverDied(self.error) from None
        self._started = [w for w in self._started if w.code is None]
        worker = SpawnedWorker(process, config["output_boundary"].encode())
        self._started.append(worker)
        return worker

    def close(self):
        """Kill every worker started and release the cell."""
        for worker in self._started:
            worker.kill()
        self._started, self._next = [], None
        if self.error is None:
            self.error = "the worker launcher is closed"
        self.cell.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class SpawnedWorker:
    """One worker process of process mode, as the grader holds it (forkserver.Worker's interface)."""

    def __init__(self, process, boundary):
        self.process, self.boundary = process, boundary
        self.code = None
        self.failure = None       # never set: a worker that cannot start raises at spawn
        self._frames = FrameReader(process.stdout)

    def pid(self):
        return self.process.pid

    def send(self, message, deadline=None):
        """Write one request; TimeoutError past `deadline` (a time.monotonic() value). The
        write runs in a thread: select() on pipes is POSIX only, and a worker that stopped
        reading must not hold the grader (killing it ends the blocked write)."""
        if deadline is None:
            protocol.write_frame(self.process.stdin.fileno(), message)
            return
        failed = []

        def write():
            try:
                protocol.write_frame(self.process.stdin.fileno(), message)
            except OSError as exc:
                failed.append(exc)

        writer = threading.Thread(target=write, daemon=True)
        writer.start()
        writer.join(max(0.0, deadline - time.monotonic()))
        if writer.is_alive():
            raise TimeoutError
        if failed:
            raise failed[0]

    def receive(self, deadline=None):
        return self._frames.receive(deadline)

    def outputs(self, limit):
        """(what the module printed while importing, what its calls printed): BoundedOutput views."""
        from autograder.sandbox.student_process import BoundedOutput
        output = BoundedOutput(self.process.stderr, limit, boundary=self.boundary)
        return output.part(0), output.part(1)

    def kill(self):
        """End the worker (its process group where there is one) and reap it."""
        if self.code is not None:
            return
        if self.process.poll() is None:
            try:
                if "start_new_session" in SESSION:
                    os.killpg(self.process.pid, KILL)
                else:
                    self.process.kill()
            except (ProcessLookupError, PermissionError, OSError):
                pass
        try:
            self.process.wait(timeout=5)
        except subprocess.TimeoutExpired:  # pragma: no cover
            pass
        self.code = self.process.returncode if self.process.returncode is not None else KILLED
        self.close_pipes()

    def close_pipes(self):
        try:
            self.process.stdin.close()
        except OSError:
            pass
        self._frames.close()

    def exit_code(self, wait=0.0):
        if self.code is None:
            try:
                self.process.wait(timeout=wait)
            except subprocess.TimeoutExpired:
                return None
            self.code = self.process.returncode
        return self.code


class FrameReader:
    """The frames of a pipe, read by a thread so that the grader can wait for one with a
    deadline on every platform: one frame is read ahead of what the grader took (so that one
    which came long before the grader asks is there at once, as protocol.read_frame takes what
    waits in the pipe past its deadline), never more, so a worker that writes frames unasked
    costs nothing. The thread closes the pipe when it ends (at its end, or after close())."""

    def __init__(self, stream):
        self._stream = stream
        self._asked = threading.Semaphore(1)
        self._results = queue.Queue()
        self._ended = None        # the exception that ended the stream, raised ever after
        self._closed = False
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        try:
            while True:
                self._asked.acquire()
                if self._closed:
                    return
                try:
                    self._results.put((protocol.read_frame(self._stream.fileno()), None))
                except (EOFError, protocol.ProtocolError, OSError, ValueError) as exc:
                    self._results.put((None, exc))
                    return
        finally:
            self._stream.close()

    def receive(self, deadline=None):
        """The next frame; TimeoutError past the deadline (a time.monotonic() value), EOFError
        at the end, ProtocolError for a bad frame (and the same ever after)."""
        if self._ended is not None:
            raise self._ended
        wait = None if deadline is None else max(0.0, deadline - time.monotonic())
        try:
            frame, error = self._results.get(timeout=wait)
        except queue.Empty:
            raise TimeoutError from None
        if error is not None:
            self._ended = error if isinstance(error, (EOFError, protocol.ProtocolError)) else EOFError(str(error))
            raise self._ended
        self._asked.release()
        return frame

    def close(self):
        self._closed = True
        self._asked.release()
