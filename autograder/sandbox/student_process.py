"""Start a worker process for one submission and talk to it: the grader's end of the pipe.

The worker is a separate process in its own session (so its whole process group can be
killed), with a minimal environment, stdin closed, stdout/stderr drained and bounded apart from
the protocol. isolation.py builds the rest: its own uid, namespaces or Landlock, resource limits and
seccomp, applied by the worker itself before the student's module is imported (no preexec_fn:
forking a threaded grader to run Python in the child is unsafe, and it forbids vfork).

In process mode (no fork: Windows) the worker is a fresh interpreter instead, with none of
that jail (processes.py); everything below holds the same.

Whose fault a failure is comes only from what the student cannot forge: the worker's first
frame, read before the grader lets it import the student's module (child.py), the forkserver's
answers, exit statuses. A worker that dies, stalls or fails to seal before that go-ahead is the
grader's problem (isolation.SandboxUnavailable, a grader error); everything after it is the
student's (a StudentCodeError), whatever the worker writes: every message it sends is checked
for shape, and every value in it by protocol.decode.
"""
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from autograder.sandbox import isolation
from autograder.sandbox.forkserver import Forkserver, ForkserverDied
from autograder.sandbox.isolation import SandboxUnavailable
from autograder.worker import protocol
from autograder.sandbox.errors import (ImportFailed, MissingFunction, StudentCrashed, StudentRaised,
                     StudentTimeout, BadReturnValue)



@dataclass(frozen=True)
class Limits:
    """Per-worker limits. Times are seconds of wall clock, memory in MiB."""
    call_seconds: float = 10.0       # one call
    scenario_seconds: float = 60.0   # all calls of one scenario together
    import_seconds: float = 15.0     # importing the student's module
    cpu_seconds: int = 120           # RLIMIT_CPU for the whole process (soft = hard: SIGKILL)
    memory_mb: int = 2048            # RLIMIT_AS
    file_mb: int = 16                # RLIMIT_FSIZE: largest file the student may write
    processes: int = 64              # RLIMIT_NPROC: threads, as processes are refused (seal.py)
    output_bytes: int = 32 * 1024    # stdout+stderr kept (head and tail): within the report's own cut


DRAIN_SECONDS = 10.0     # the longest the grader waits for a worker's output to be read
KILLED = -getattr(signal, "SIGKILL", 9)   # the exit code of a worker that is gone (POSIX's number)


class _Kept:
    """The first and the last `limit` / 2 bytes of what was added, and how much lay between."""

    def __init__(self, limit):
        self.half, self.head, self.tail, self.total = limit // 2, bytearray(), bytearray(), 0

    def add(self, chunk):
        self.total += len(chunk)
        room = self.half - len(self.head)
        if room > 0:
            self.head += chunk[:room]
            chunk = chunk[room:]
        if chunk:
            self.tail += chunk
            del self.tail[:-self.half or len(self.tail)]

    def text(self):
        head, tail = bytes(self.head), bytes(self.tail)
        skipped = self.total - len(head) - len(tail)
        if skipped <= 0:
            return (head + tail).decode("utf-8", errors="replace")
        return (head.decode("utf-8", errors="replace")
                + f"\n[... {skipped} more bytes of output not shown ...]\n"
                + tail.decode("utf-8", errors="replace"))


class BoundedOutput:
    """Drains a pipe in a thread, keeping the first and the last `limit` / 2 bytes and
    counting what lies between: a long output's end (the last prints before a failure) is
    what a student needs most, and its start shows what ran first.

    With a `boundary` (bytes), the pipe holds two outputs, before and after the first
    occurrence of it (process mode's one output pipe: processes.py), each kept so; part(0) and
    part(1) read them (the second is empty while the boundary has not come)."""

    def __init__(self, stream, limit, boundary=None):
        self.total, self.boundary = 0, boundary
        self.parts = [_Kept(limit)] + ([_Kept(limit)] if boundary else [])
        self._thread = threading.Thread(target=self._drain, args=(stream,), daemon=True)
        self._thread.start()

    def _drain(self, stream):
        carry, current = b"", 0
        while True:
            chunk = stream.read1(65536) if hasattr(stream, "read1") else stream.read(65536)
            if not chunk:
                break
            self.total += len(chunk)
            if current == len(self.parts) - 1:
                self.parts[current].add(chunk)
                continue
            data = carry + chunk         # the boundary may span two reads
            found = data.find(self.boundary)
            if found >= 0:
                self.parts[0].add(data[:found])
                self.parts[1].add(data[found + len(self.boundary):])
                carry, current = b"", 1
            else:
                keep = min(len(data), len(self.boundary) - 1)
                self.parts[0].add(data[:len(data) - keep])
                carry = data[len(data) - keep:]
        self.parts[current].add(carry)
        stream.close()

    def text(self, timeout=1.0, most=DRAIN_SECONDS, part=0):
        """What was kept, once the pipe has ended or `timeout` s passed without more output
        (at most `most` s in all): a killed worker's last prints, still in the pipe, are read."""
        deadline = time.monotonic() + most
        while True:
            seen = self.total
            self._thread.join(max(0.0, min(timeout, deadline - time.monotonic())))
            if not self._thread.is_alive() or self.total == seen or time.monotonic() >= deadline:
                break
        return self.parts[part].text()

    def part(self, index):
        """One of the outputs, as an object whose text() is this one's for that part."""
        return _Part(self, index)


class _Part:
    def __init__(self, output, index):
        self._output, self._index = output, index

    def text(self, timeout=1.0, most=DRAIN_SECONDS):
        return self._output.text(timeout, most, self._index)


def start_forkserver(submission_dir, limits=Limits(), python=sys.executable, ahead=False):
    """The forkserver for one submission's workers (Limits: the lab's resource limits); in
    process mode (isolation.py), which has no forkserver, the ProcessLauncher that plays its
    part, starting each next worker as soon as one is handed out when `ahead`."""
    if isolation.choose().mode == "process":
        from autograder.sandbox.processes import ProcessLauncher
        return ProcessLauncher(submission_dir, limits, python, ahead=ahead)
    return Forkserver(submission_dir, limits, python)


class StudentProcess:
    """One running worker: call(name, *args) -> decoded result, or a StudentCodeError.

    Forked by `forkserver` (one per submission: pipeline.run_scenarios), or by a forkserver of
    its own, closed with it, when none is given."""

    def __init__(self, module_name, submission_dir, limits=Limits(), python=sys.executable,
                 forkserver=None):
        self.module_name = module_name
        self.submission_dir = Path(submission_dir)
        self.limits = limits
        self.functions = None
        self.import_error = None
        self.student_seconds = 0.0
        self.calls = 0
        self.sandbox = []                # the layers the worker reports it sealed itself in
        self._import_output = None       # what the module printed while it imported
        self._own_server = forkserver is None
        self.server = forkserver or start_forkserver(submission_dir, limits, python)
        self._started = time.monotonic()
        self._ready = False
        self._closed = False
        self._ended = None               # why the grader ended the worker, if it did
        try:
            self._worker = self.server.spawn(module_name)
        except ForkserverDied as exc:   # reported when the worker is first used
            self._worker, self.import_error = None, self._server_failure(exc)
            self._output = None
            return
        self._import_output, self._output = self._worker.outputs(limits.output_bytes)

    def _grader_failure(self):
        """Why the worker is gone if that was not the student's doing, else None."""
        return self._worker.failure or self.server.error

    def _server_failure(self, exc):
        """The forkserver failed: the grader's problem (a grader error), never the student's."""
        if self.server.sandbox_error:
            return SandboxUnavailable(f"the worker could not seal its jail: {exc}")
        return SandboxUnavailable(f"the worker's forkserver failed: {exc}")

    # -- lifecycle -------------------------------------------------------------------------
    def wait_ready(self):
        """Block until the module imported; raises ImportFailed / StudentTimeout / StudentCrashed,
        or SandboxUnavailable if the worker failed before the student's code could run."""
        if self._ready:
            return
        if self.import_error is not None:
            raise self.import_error
        self.import_error = self._sealed() or self._imported()
        if self.import_error is None:
            self._ready = True
            return
        self.close()
        raise self.import_error

    def _sealed(self):
        """Read the worker's first frame, written by our code alone, and let it import; the
        failure (always the grader's) if there is one, else None."""
        try:
            message = self._worker.receive(self._started + self.limits.import_seconds)
        except TimeoutError:
            return SandboxUnavailable(
                f"the worker did not seal its jail within {self.limits.import_seconds:g} s")
        except (EOFError, protocol.ProtocolError):
            detail = self._exit_description()
            if self._grader_failure():
                return self._server_failure(self._grader_failure())
            return SandboxUnavailable(f"the worker died before it imported {self.module_name}.py ({detail})")
        message = message if isinstance(message, dict) else {}
        if "sandbox_error" in message:
            return SandboxUnavailable(f"the worker could not seal its jail: {message['sandbox_error']}")
        if not isinstance(message.get("sealed"), list):
            return SandboxUnavailable("the worker did not begin with its seal")
        self.sandbox = [str(layer) for layer in message["sealed"]]
        try:
            self._worker.send({"import": True})
        except OSError:
            pass   # gone meanwhile: the next read says how
        self._import_started = time.monotonic()
        return None

    def _imported(self):
        """Read the worker's answer to the import (the student's to write); the failure or None."""
        try:
            message = self._worker.receive(self._import_started + self.limits.import_seconds)
        except TimeoutError:
            return StudentTimeout(
                f"importing {self.module_name}.py took longer than {self.limits.import_seconds:g} s "
                "(is there a loop or a long computation at module level?)")
        except (EOFError, protocol.ProtocolError) as exc:
            detail = self._exit_description()
            if self._grader_failure():
                return self._server_failure(self._grader_failure())
            if isinstance(exc, protocol.ProtocolError):
                return ImportFailed(f"the worker sent an unreadable message while importing "
                                    f"{self.module_name}.py: {exc}")
            return ImportFailed(f"the worker died while importing {self.module_name}.py ({detail})")
        ready = message.get("ready") if isinstance(message, dict) else None
        if isinstance(message, dict) and "import_error" in message:
            return self._import_failure(error_info(message["import_error"]))
        if isinstance(ready, dict) and isinstance(ready.get("functions"), list) \
                and all(type(name) is str for name in ready["functions"]):
            self.functions = set(ready["functions"])
            return None
        return ImportFailed(f"the worker sent an unexpected message while importing {self.module_name}.py")

    def _import_failure(self, info):
        if info.get("type") == "SyntaxError" or "SyntaxError" in info.get("mro", []):
            where = f"{info.get('file', self.module_name + '.py')}, line {info.get('line')}"
            reason = f": {info['message']}" if info.get("message") else ""
            code = f" (in: {info['text']})" if info.get("text") else ""
            return ImportFailed(f"syntax error in {where}{reason}{code}"[:300], info.get("traceback", ""))
        if info.get("type") in ("ModuleNotFoundError",) and f"'{self.module_name}'" in info.get("message", ""):
            return ImportFailed(f"no {self.module_name}.py in the submission")
        where = f" ({info['file']}, line {info['line']})" if info.get("line") else ""
        raised = f"importing {self.module_name}.py raised {info.get('type')}: {info.get('message', '')}"
        frames = [line for line in info.get("traceback", "").splitlines() if line.startswith('  File "')]
        at_top = bool(frames) and frames[-1].endswith(", in <module>") and "ImportError" not in info.get("mro", [])
        hint = ("; code that runs when the file is imported (tests, prints, saved plots) belongs under "
                '`if __name__ == "__main__":`') if at_top else ""
        room = 300 - len(where) - len(hint)
        raised = raised if len(raised) <= room else raised[:room - 4] + " ..."
        return ImportFailed(f"{raised}{where}{hint}", info.get("traceback", ""))

    def _exit_description(self):
        code = self._worker.exit_code(wait=1.0)
        if code is None:
            return "still running"
        if code < 0:   # POSIX: the signal that ended it
            name = signal.Signals(-code).name if -code in signal.Signals._value2member_map_ else f"signal {-code}"
            hints = {"SIGKILL": "killed, e.g. for memory or CPU", "SIGSEGV": "segmentation fault",
                     "SIGXCPU": "CPU time limit", "SIGXFSZ": "file size limit"}
            return f"signal {name}" + (f": {hints[name]}" if name in hints else "")
        return f"exit code {code}"

    def exit_code(self):
        """The worker's exit code (negative: the signal that ended it), None while it runs."""
        return self._worker.exit_code() if self._worker else KILLED

    def close(self):
        """Kill the worker (through its forkserver) and close the grader's ends of its pipes."""
        if self._closed:
            return
        self._closed = True
        if self._worker is not None:
            self._worker.kill()
            self._worker.close_pipes()
        if self._own_server:
            self.server.close()

    def output(self):
        """The student's stdout and stderr since the module imported (bounded), the folder's
        path as the worker saw it left out ("data.csv", not /submission/data.csv)."""
        return self._own_names(self._output)

    def import_output(self):
        """What the student's module printed while it imported (bounded), as output() says."""
        return self._own_names(self._import_output)

    def _own_names(self, output):
        if output is None:
            return ""
        text = output.text(timeout=1.0 if self._closed else 0.2)
        return text.replace(f"{self.server.cell.submission}{os.sep}", "")

    # -- calls -------------------------------------------------------------------------------
    def has(self, name):
        self.wait_ready()
        return name in self.functions

    def call(self, name, *args, **kwargs):
        self.wait_ready()
        if self._ended is not None:
            raise StudentCrashed(f"the worker was ended after {self._ended}")
        if name not in self.functions:
            raise MissingFunction(f"{self.module_name}.py defines no function {name}()")
        budget_left = self.limits.scenario_seconds - self.student_seconds
        if budget_left <= 0:
            raise StudentTimeout(
                f"the scenario's student time ({self.limits.scenario_seconds:g} s) is used up")
        timeout = min(self.limits.call_seconds, budget_left)
        started = time.monotonic()
        try:
            # Written within the call's deadline too: a worker that stopped reading its requests
            # must not hold the grader.
            self._worker.send({"call": name, "args": list(args), "kwargs": kwargs}, started + timeout)
            reply = self._worker.receive(started + timeout)
        except TimeoutError:
            self.close()
            raise StudentTimeout(f"{name}() did not return within {timeout:.3g} s") from None
        except (EOFError, BrokenPipeError, OSError):
            detail = self._exit_description()
            grader_failure = self._grader_failure()
            self.close()
            if grader_failure:
                raise self._server_failure(grader_failure) from None
            raise StudentCrashed(f"the worker died during {name}() ({detail})") from None
        except protocol.ProtocolError as exc:
            self._ended = f"{name}() sent an unreadable reply: {exc}"
            self.close()
            raise BadReturnValue(self._ended) from None
        finally:
            self.student_seconds += time.monotonic() - started
            self.calls += 1
        if not isinstance(reply, dict):
            raise BadReturnValue(f"{name}() sent a reply without a result")
        if "error" in reply:
            info = error_info(reply["error"])
            if info.get("type") == "MissingFunction":
                raise MissingFunction(info.get("message", f"no function {name}()"))
            if info.get("type") == "NotPlainData":
                raise BadReturnValue(info.get("message", f"{name}() returned no plain data"))
            raise StudentRaised(name, info)
        if "result" not in reply:
            raise BadReturnValue(f"{name}() sent a reply without a result")
        return reply["result"]

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def error_info(raw):
    """A worker's description of an exception (child.describe), as the grader uses it: only
    the expected keys, each of its type and bounded, whatever the worker sent."""
    raw = raw if isinstance(raw, dict) else {}

    def text(key, limit, default=""):
        value = raw.get(key)
        return value[:limit] if type(value) is str else default

    mro = raw.get("mro")
    info = {"type": text("type", 200, "Exception") or "Exception",
            "mro": [c[:200] for c in mro[:64] if type(c) is str] if isinstance(mro, list) else [],
            "message": text("message", 2000), "traceback": text("traceback", 8000)}
    info["mro"] = info["mro"] or [info["type"]]
    if type(raw.get("line")) is int:
        info["line"] = raw["line"]
        info["file"] = text("file", 200, "?")
    if "text" in raw:
        info["text"] = text("text", 200)
    return info
