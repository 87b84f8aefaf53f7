"""One jailed forkserver per submission: numpy imported once, a fresh worker forked per scenario.

Starting a worker from scratch means bubblewrap, an interpreter and numpy every time; forking
a process that has already done all of that costs a small fraction of it (make bench). The forkserver is our code, started
like any worker (its own uid, namespaces or Landlock-ready, rlimits, death with the grader:
isolation.Cell and seal.enter), but never runs student code and is never sealed, because it must
fork. Each forked worker seals itself (Landlock, seccomp) before it imports the student's
module, exactly as a worker started from scratch does, so module state still lasts one
scenario and nothing a scenario's worker does reaches the next one but through its own files,
which it cannot write.

The control channel is a Unix stream socket pair carrying protocol.py's frames (stream, not
SOCK_SEQPACKET, which macOS lacks); the fds of a request travel with its bytes:
    grader -> server  {"id": n, "fork": module}  with 4 fds: the worker's request pipe (read
                                                 end), reply pipe (write end), output while it
                                                 imports and output of its calls (write ends)
                      {"id": n, "kill": pid}     SIGKILL and reap it
                      {"id": n, "status": pid, "wait": seconds}
    server -> grader  {"id": n, "pid": pid} | {"id": n, "error": why fork failed}
                      {"id": n, "code": exit code or null}
                      {"sandbox_error": text}    once, instead of serving, if enter() failed
Worker pids are the server's (in the jail, its pid namespace's): only the server signals them.
"""
import json
import os
import secrets
import select
import signal
import socket
import subprocess
import sys
import time

from autograder.sandbox import cores, isolation
from autograder.worker import protocol

CHILD_SCRIPT = isolation.WORKER_DIR / "child.py"
REPLY_SECONDS = 20.0      # the server's start (numpy import) included; an idle server answers in ms
KILLED = -getattr(signal, "SIGKILL", 9)   # the code of a worker gone with its server


def worker_environment(home, plotting):
    """The whole environment of the server and its workers: nothing of the grader's (its
    secret, its paths) is inherited. A student's leftover plotting code draws on Agg, through
    worker/plotting.py (show() and savefig() to a file do nothing), with `plotting` as
    matplotlib's configuration folder."""
    return {
        "PATH": "/usr/bin:/bin",
        "HOME": str(home),
        "TMPDIR": str(home),
        "LANG": "C.UTF-8",
        "PYTHONHASHSEED": "0",
        "MPLBACKEND": "module://_robograde_plotting", "MPLCONFIGDIR": str(plotting),
        # One BLAS thread: a worker per core is the parallelism, and results stay deterministic.
        "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
    }


class ForkserverDied(RuntimeError):
    """The forkserver is gone or stopped answering: its workers are gone with it."""


class Forkserver:
    """forkserver.spawn(module) -> Worker handle with the grader's ends of its three pipes.

    One per submission and set of resource limits (rlimits are the server's, inherited);
    close() kills the server and every worker it forked. From start to close, the grading
    thread is pinned to the core the server and its workers inherit (cores.pin)."""

    def __init__(self, submission_dir, limits, python=sys.executable):
        self.cell = isolation.Cell(isolation.choose(), submission_dir, limits)
        self._replies, self.error, self.sandbox_error = {}, None, False
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
        self._socket = ours
        cores.pin()    # the grader's core, inherited by the server and every worker it forks
        self._pinned = True
        try:
            self._process = subprocess.Popen(
                self.cell.command([python, "-I", "-B", "-u", str(CHILD_SCRIPT), "--forkserver",
                                   str(theirs.fileno()), str(self.cell.submission),
                                   json.dumps(self.cell.config)]),
                cwd=self.cell.host_cwd, env=worker_environment(self.cell.submission, self.cell.scratch),
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                pass_fds=(theirs.fileno(),), start_new_session=True)
        except BaseException:
            ours.close()
            self.cell.close()
            self._unpin()
            raise
        finally:
            theirs.close()

    @property
    def pid(self):
        """The server's process as the grader sees it (bubblewrap's, in the jail)."""
        return self._process.pid

    # -- requests -------------------------------------------------------------------------
    def _send(self, message, fds=()):
        if self.error is not None:
            raise ForkserverDied(self.error)
        # Not a counter: the server's memory, a worker's from the fork on, would count scenarios.
        request_id = secrets.randbits(62)
        try:
            protocol.send_message(self._socket, {"id": request_id, **message}, fds)
        except OSError as exc:
            self._fail(f"the forkserver is gone ({exc.strerror or exc})")
        return request_id

    def _reply(self, request_id, seconds=REPLY_SECONDS):
        """The reply to request `request_id` (replies come in order; earlier ones are kept)."""
        deadline = time.monotonic() + seconds
        while request_id not in self._replies:
            if self.error is not None:
                raise ForkserverDied(self.error)
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._socket], [], [], left)[0]:
                self._fail("the forkserver did not answer")
            message = self._receive()
            if message is None:
                self._fail(f"the forkserver died ({self._exit_description()})")
            if "sandbox_error" in message:
                self._fail(str(message["sandbox_error"]), sandbox=True)
            self._replies[message.get("id")] = message
        return self._replies.pop(request_id)

    def _receive(self):
        """The next message, None at the end. A server that exits with our requests unread
        makes the kernel report ECONNRESET once, ahead of what it sent before it went."""
        for _ in range(2):
            try:
                return protocol.receive_message(self._socket)[0]
            except ConnectionResetError:
                continue
            except (OSError, ValueError, protocol.ProtocolError):
                break
        return None

    def _fail(self, text, sandbox=False):
        self.error = text
        self.sandbox_error = sandbox
        self.close()
        raise ForkserverDied(text)

    def _exit_description(self):
        """How the server ended, without reaping it: until close() has killed its process
        group, its pid must keep naming that group."""
        deadline = time.monotonic() + 1.0
        while self._process.returncode is None:
            try:
                ended = os.waitid(os.P_PID, self._process.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT)
            except ChildProcessError:
                break
            if ended is not None:
                code = ended.si_status if ended.si_code == os.CLD_EXITED else -ended.si_status
                return f"exit code {self.cell.exit_code(code)}"
            if time.monotonic() >= deadline:
                return "still running"
            time.sleep(0.01)
        return f"exit code {self.cell.exit_code(self._process.returncode)}"

    def spawn(self, module_name):
        """Fork a worker for `module_name`: a Worker whose pid is known once resolved."""
        to_worker_r, to_worker = os.pipe()
        from_worker, from_worker_w = os.pipe()
        output, output_w = os.pipe()
        calls_output, calls_output_w = os.pipe()
        try:
            request = self._send({"fork": module_name}, (to_worker_r, from_worker_w, output_w, calls_output_w))
        except BaseException:
            for fd in (to_worker, from_worker, output, calls_output):
                os.close(fd)
            raise
        finally:
            for fd in (to_worker_r, from_worker_w, output_w, calls_output_w):
                os.close(fd)
        return Worker(self, request, to_worker, from_worker, output, calls_output)

    def kill(self, pid):
        """SIGKILL a worker and reap it: its exit code (negative: the signal that ended it)."""
        return self._reply(self._send({"kill": pid})).get("code")

    def exit_code(self, pid, wait=0.0):
        """The worker's exit code (negative: killed by that signal), None while it runs."""
        return self._reply(self._send({"status": pid, "wait": wait}), REPLY_SECONDS + wait).get("code")

    def close(self):
        """Kill the server and, with it, every worker it forked (their pipes then end): its
        process group, which no worker may leave, even when the server itself is gone; then,
        under a root grader, every process of the submission's uid (Cell.close)."""
        if self._process.returncode is None:    # not reaped yet: its pid still names the group
            try:
                os.killpg(self._process.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        try:
            self._process.wait(timeout=5)
        except subprocess.TimeoutExpired:  # pragma: no cover
            pass
        self._socket.close()
        self.cell.close()
        self._unpin()
        if self.error is None:
            self.error = "the forkserver is closed"
            self.sandbox_error = False

    def _unpin(self):
        if self._pinned:
            self._pinned = False
            cores.unpin()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Worker:
    """A forked worker as the grader holds it: its pipes (output: what it prints while importing,
    calls_output: afterwards), and its pid once the server said it."""

    def __init__(self, server, request, to_worker, from_worker, output, calls_output):
        self.server, self._request = server, request
        self.to_worker, self.from_worker, self.output = to_worker, from_worker, output
        self.calls_output = calls_output
        self._pid, self.code = None, None
        self.failure = None       # why the server could not fork it, if it could not
        os.set_blocking(to_worker, False)   # so that a request is written within a deadline

    def send(self, message, deadline=None):
        """Write one request; TimeoutError past `deadline` (a time.monotonic() value)."""
        protocol.write_frame(self.to_worker, message, deadline)

    def receive(self, deadline=None):
        return protocol.read_frame(self.from_worker, deadline)

    def outputs(self, limit):
        """(what the module printed while importing, what its calls printed): BoundedOutputs."""
        from autograder.sandbox.student_process import BoundedOutput
        return (BoundedOutput(os.fdopen(self.output, "rb", buffering=0), limit),
                BoundedOutput(os.fdopen(self.calls_output, "rb", buffering=0), limit))

    def close_pipes(self):
        """Close the grader's ends of the request and reply pipes (the outputs close as drained)."""
        for fd in (self.to_worker, self.from_worker):
            try:
                os.close(fd)
            except OSError:
                pass
        self.to_worker = self.from_worker = -1

    def pid(self):
        if self._pid is None:
            reply = self.server._reply(self._request)
            if "pid" not in reply:     # fork() failed in the server (it lives on)
                self.code = KILLED
                self.failure = f"it could not fork a worker ({reply.get('error', 'no reason')})"
                raise ForkserverDied(self.failure)
            self._pid = reply["pid"]
        return self._pid

    def kill(self):
        """SIGKILL the worker and reap it (a server that is gone took it with it)."""
        if self.code is not None:
            return
        try:
            self.code = self.server.kill(self.pid())
        except ForkserverDied:
            pass
        if self.code is None:
            self.code = KILLED

    def exit_code(self, wait=0.0):
        if self.code is None:
            try:
                self.code = self.server.exit_code(self.pid(), wait)
            except ForkserverDied:
                self.code = KILLED
        return self.code
