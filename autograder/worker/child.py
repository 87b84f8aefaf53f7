"""The worker: imports one student module and answers calls on it, in its own process.

Run as: python -I child.py --forkserver CONTROL_FD SUBMISSION_DIR JAIL_CONFIG_JSON
(forkserver.py says how it is asked for workers): it imports numpy once, then forks one
worker per request, which is given three pipes and speaks this protocol on two of them.
Or, in process mode (sandbox/processes.py: no fork anywhere), as one worker started from scratch:
python -I child.py --process MODULE SUBMISSION_DIR CONFIG_JSON, speaking the same protocol on
its stdin and stdout.

Messages out: {"sealed": [layers]} or {"sandbox_error": text}, written before any of the
              student's code exists in the process: the only frames the grader trusts.
Messages in:  {"import": true} once, the grader's go-ahead, read before the student's module
              is imported (so the grader has read the frame above), then {"call": name,
              "args": [...], "kwargs": {...}} per call.
Messages out: {"ready": {"functions": [...]}} or {"import_error": {...}} once, then per call
              {"result": value} or {"error": {"type", "mro", "message", "traceback"}}: the
              student's code shares this process and may write anything on this pipe, so the
              grader believes none of it about itself (sandbox/student_process.py).
The student's stdout and stderr are the process's own fds 1 and 2, drained by the grader:
one pipe while the module imports, another from the answer to the import on, so that what the
module prints at import is shown once, apart from what each call prints. The protocol uses two
other fds so that nothing the student prints can corrupt it.

Order matters: seal.enter() (uid, rlimits, parent death) before anything else, numpy (and
pyplot, for a submission that uses it) imported while files can still be opened freely, seal.seal() (Landlock, seccomp), then the student's module,
compiled from the submission's top-level .py files alone (sources.py).
A forkserver does the first two once; each worker it forks does the rest.
"""
import importlib
import importlib.util
import json
import os
import shutil
import signal
import socket
import sys
import time
import traceback

WORKER_DIR = os.path.dirname(os.path.abspath(__file__))


def _load(name):
    """Our modules under private names: the student's `import protocol` must not find ours."""
    spec = importlib.util.spec_from_file_location(f"_robograde_{name}", os.path.join(WORKER_DIR, f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


protocol = _load("protocol")
seal = _load("seal")
sources = _load("sources")

MAX_MESSAGE_CHARS = 2000
MAX_TRACEBACK_FRAMES = 12
MAX_NAME_CHARS = 200         # of a type, a file, a source line in a traceback
SEALED = []            # the layers seal() applied: refused calls then get a hint
REFUSED_HINT = (" (refused by the grader's sandbox: student code may not start programs, "
                "open sockets, write files, signal or share anything with other processes, "
                "or read outside its folder)")


def student_file(filename, submission_dir, names):
    """The name of the student's file a frame or error came from ("ik.py", "sub/x.py"), else None.
    The submission's modules carry their bare names (sources.code_names); code the student
    compiled from a file in the folder may carry its path."""
    if not isinstance(filename, str):
        return None
    if filename in names:
        return filename
    if os.path.isabs(filename) and os.path.abspath(filename).startswith(submission_dir + os.sep):
        return os.path.relpath(filename, submission_dir)
    return None


def describe(exc, submission_dir):
    """An exception as plain data, with the traceback trimmed to the student's own frames
    (file, line, code, as Python prints them); a SyntaxError as Python reports it: its reason
    ("expected ':'"), file, line and the line with a caret."""
    names = sources.code_names(submission_dir) if os.path.isdir(submission_dir) else set()
    frames = [(student_file(f.filename, submission_dir, names), f)
              for f in traceback.extract_tb(exc.__traceback__)]
    frames = [(name, f) for name, f in frames if name]
    lines = []
    for rel, f in frames[-MAX_TRACEBACK_FRAMES:]:
        lines.append(f'  File "{rel[:MAX_NAME_CHARS]}", line {f.lineno}, in {f.name[:MAX_NAME_CHARS]}')
        if f.line:
            lines.append(f"    {source_line(f.line)}")
    try:
        message = str(exc).replace(submission_dir + os.sep, "")   # "data.csv", not the sandbox's path
    except BaseException:  # a hostile __str__
        message = "<unprintable exception>"
    if SEALED and type(exc) is PermissionError:
        message += REFUSED_HINT
    info = {
        "type": text(type(exc).__name__, MAX_NAME_CHARS),
        "mro": [text(c.__name__, MAX_NAME_CHARS) for c in type(exc).__mro__],
        "message": text(message, MAX_MESSAGE_CHARS),
    }
    if isinstance(exc, SyntaxError):
        filename = str(exc.filename or "?")
        info["file"] = text(student_file(filename, submission_dir, names) or os.path.basename(filename),
                            MAX_NAME_CHARS)
        info["line"] = exc.lineno if type(exc.lineno) is int else None
        info["text"] = text(str(exc.text or "").strip(), MAX_NAME_CHARS)
        info["message"] = text(str(exc.msg), MAX_MESSAGE_CHARS)
        lines = [*lines, *syntax_error_lines(exc, info["file"])]
        lines.append(f"{info['type']}: {info['message']}")
    elif frames:       # no frame of the student's: the reason says all there is
        info["file"] = text(frames[-1][0], MAX_NAME_CHARS)
        info["line"] = frames[-1][1].lineno
        lines.append(f"{info['type']}: {info['message']}")
    info["traceback"] = text("\n".join(lines))
    return info


def source_line(line):
    line = line.strip()
    cut = f" [... {len(line) - MAX_NAME_CHARS} more characters]" if len(line) > MAX_NAME_CHARS else ""
    return f"{line[:MAX_NAME_CHARS]}{cut}"


def syntax_error_lines(exc, filename):
    """Python's own report of a SyntaxError's place: the file and line, the code, a caret."""
    lines = [f'  File "{filename}", line {exc.lineno}']
    code = str(exc.text or "").rstrip("\n")
    if code.strip():
        indent = len(code) - len(code.lstrip())
        lines.append(f"    {source_line(code)}")
        if type(exc.offset) is int and 0 < exc.offset - indent <= MAX_NAME_CHARS:
            lines.append("    " + " " * (exc.offset - 1 - indent) + "^")
    return lines


def text(value, limit=None):
    """value as a str that encodes (a lone surrogate shown as its escape), cut to limit."""
    value = str.__str__(value) if isinstance(value, str) else "?"
    return value[:limit].encode("utf-8", "backslashreplace").decode("utf-8")


def serve(in_fd, out_fd, module_name, submission_dir, calls_output_fd=None, after_import=None):
    """Once the grader says so, import the student's module from the submission's own sources
    alone, then answer calls; what they print goes to calls_output_fd, when given, and
    after_import() runs once the module imported, before the grader hears of it."""
    try:
        go = protocol.read_frame(in_fd)
    except EOFError:
        return
    if go != {"import": True}:
        return
    try:
        sys.meta_path.insert(0, PlottingBackend())
        sources.install(submission_dir)
        module = __import__(module_name)
        functions = sorted(k for k, v in vars(module).items()
                           if type(k) is str and callable(v) and not k.startswith("_"))
    except BaseException as exc:  # SyntaxError, SystemExit at import, anything
        protocol.write_frame(out_fd, {"import_error": describe(exc, submission_dir)})
        return
    if calls_output_fd is not None:
        switch_output(calls_output_fd)
    if after_import is not None:
        after_import()
    protocol.write_frame(out_fd, {"ready": {"functions": functions}})
    while True:
        try:
            request = protocol.read_frame(in_fd)
        except EOFError:
            return
        name = request.get("call")
        function = getattr(module, name, None) if isinstance(name, str) else None
        if not callable(function):
            reply = {"error": {"type": "MissingFunction", "mro": ["MissingFunction"],
                               "message": f"{module_name}.py defines no function {name}()",
                               "traceback": ""}}
        else:
            try:
                value = function(*request.get("args", []), **request.get("kwargs", {}))
                reply = {"result": protocol.to_plain(value)}
            except protocol.NotPlainData as exc:
                reply = {"error": {"type": "NotPlainData", "mro": ["NotPlainData"],
                                   "message": f"{name}() returned {exc}, which is not plain data "
                                              "(numbers, lists, numpy arrays)",
                                   "traceback": ""}}
            except BaseException as exc:  # SystemExit and KeyboardInterrupt are answers too
                reply = {"error": describe(exc, submission_dir)}
        try:
            protocol.write_frame(out_fd, reply)
        except protocol.NotPlainData as exc:
            protocol.write_frame(out_fd, {"error": {
                "type": "NotPlainData", "mro": ["NotPlainData"],
                "message": f"{name}() returned {exc}", "traceback": ""}})


class PlottingBackend:
    """Finds plotting.py, the students' matplotlib backend, under the name MPLBACKEND gives
    (module://_robograde_plotting), and nothing else."""
    NAME = "_robograde_plotting"

    def find_spec(self, name, path=None, target=None):
        if name != self.NAME:
            return None
        return importlib.util.spec_from_file_location(name, os.path.join(WORKER_DIR, "plotting.py"))


def switch_output(fd):
    """Send fds 1 and 2 to `fd` from now on, what was printed so far flushed to the old pipe."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BaseException:   # a stream the student replaced or closed
            pass
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)


# -- process mode: one worker started from scratch (sandbox/processes.py) ------------------------
def process_worker(module_name, submission_dir, config):
    """The protocol on stdin (in) and stdout (out), moved to fds of their own; fd 0 then reads
    nothing and fd 1 writes where fd 2 does (the student's output pipe), where the line
    config["output_boundary"] parts what the import printed from what the calls print."""
    in_fd, out_fd = os.dup(0), os.dup(1)
    try:
        import msvcrt       # Windows: frames are bytes, never newline-translated text
        for fd in (in_fd, out_fd):
            msvcrt.setmode(fd, os.O_BINARY)
    except ImportError:
        pass
    nothing = os.open(os.devnull, os.O_RDONLY)
    os.dup2(nothing, 0)
    os.close(nothing)
    os.dup2(2, 1)
    try:
        layers = seal.enter_process(config)
        try:
            import numpy  # noqa: F401  (before the go-ahead: the grader's time, not the student's)
        except ImportError:   # a numpy-free lab's worker
            pass
    except Exception as exc:  # fail closed, as in the other modes
        protocol.write_frame(out_fd, {"sandbox_error": f"{type(exc).__name__}: {exc}"})
        return
    protocol.write_frame(out_fd, {"sealed": ["a process of its own", *layers]})
    boundary = str(config.get("output_boundary", "")).encode()
    serve(in_fd, out_fd, module_name, submission_dir, after_import=lambda: mark_output(boundary))
    try:
        sys.stdout.flush()
    except BaseException:
        pass


def mark_output(boundary):
    """Write the boundary on the output pipe once what the import printed is flushed there."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BaseException:   # a stream the student replaced or closed
            pass
    try:
        os.write(2, boundary)
    except OSError:
        pass


# -- the forkserver (protocol: forkserver.py) ---------------------------------------------------
def forkserver(control_fd, submission_dir, config):
    control = socket.socket(fileno=control_fd)
    try:
        seal.enter(config, cpu=False)   # the CPU limit is each worker's own (set after the fork)
        if sys.platform.startswith("linux"):
            # Not on macOS: its Accelerate BLAS is not safe to use in a child forked after it
            # was loaded. There each worker imports numpy itself (slower, still correct).
            import numpy  # noqa: F401
            preload(config.get("preload", ()), submission_dir)
    except Exception as exc:
        protocol.send_message(control, {"sandbox_error": f"{type(exc).__name__}: {exc}"})
        return
    server = os.getpid()   # keeps nothing of one worker for the next: each is forked from it
    while True:
        try:
            request, fds = protocol.receive_message(control, max_fds=4)
        except (OSError, ValueError, protocol.ProtocolError):
            return
        if request is None:
            return                       # the grader closed the channel: we and our workers go
        reply = {"id": request.get("id")}
        if "fork" in request and len(fds) == 4:
            empty_scratch(config)
            try:
                pid = os.fork()
            except OSError as exc:          # e.g. the process limit: the server lives on
                reply["error"] = f"fork: {exc.strerror or exc}"
            else:
                if pid == 0:
                    control.close()
                    forked_worker(*fds, request["fork"], submission_dir, config, server)
                reply["pid"] = pid
        elif "kill" in request:
            try:
                os.kill(request["kill"], signal.SIGKILL)
            except ProcessLookupError:
                pass
            reply["code"] = reap(request["kill"], 5.0)
        elif "status" in request:
            reply["code"] = reap(request["status"], float(request.get("wait", 0)))
        for fd in fds:
            os.close(fd)
        protocol.send_message(control, reply)


def preload(names, submission_dir):
    """Import the named modules (pyplot, for a submission whose code will import it) once
    for every worker the server forks, unless one of the submission's own modules could stand
    in for a module they import: then each worker's import resolves names as it always does.
    A module that fails here is left to fail in the worker, where the student sees why."""
    try:
        own = sources.module_files(submission_dir) if names else {}
    except OSError:
        return
    if not names or any(_could_stand_in(name) for name in own):
        return
    for name in names:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001  (the student's own import says what is wrong)
            pass


def _could_stand_in(name):
    """Whether a student module of this name could be imported in place of another module."""
    try:
        return name in sys.modules or importlib.util.find_spec(name) is not None
    except Exception:  # noqa: BLE001  (a name the finders refuse: take it as taken)
        return True


def empty_scratch(config):
    """Remove from the cell's plotting folder (MPLCONFIGDIR) whatever the grader did not put
    there: each worker finds it as the first one did, even where no seccomp refused a write."""
    folder, keep = config.get("scratch"), set(config.get("scratch_keep") or ())
    try:
        entries = list(os.scandir(folder)) if folder else []
    except OSError:
        return
    for entry in entries:
        if entry.name in keep and entry.is_file(follow_symlinks=False):
            continue
        try:
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path, ignore_errors=True)
            else:
                os.unlink(entry.path)
        except OSError:
            pass


def reap(pid, wait):
    """pid's exit code once it has ended (negative: its signal), else None after `wait` s.
    The grader keeps the code: a worker is reaped, and asked about, once."""
    deadline = time.monotonic() + wait
    while True:
        try:
            done, status = os.waitpid(pid, os.WNOHANG)
        except ChildProcessError:
            return None
        if done:
            return os.waitstatus_to_exitcode(status)
        if time.monotonic() >= deadline:
            return None
        time.sleep(0.005)


def forked_worker(in_fd, out_fd, output_fd, calls_output_fd, module_name, submission_dir, config, server):
    """A fresh worker, forked: the student's output goes to its own pipes (the import's, then
    the calls'), then seal and serve."""
    try:
        try:
            os.dup2(output_fd, 1)
            os.dup2(output_fd, 2)
            os.close(output_fd)
            seal.enter_forked(config, server)
            reseed()
            SEALED.extend(seal.seal(config))
        except Exception as exc:  # fail closed: no student code runs in a half-built jail
            protocol.write_frame(out_fd, {"sandbox_error": f"{type(exc).__name__}: {exc}"})
            return
        protocol.write_frame(out_fd, {"sealed": SEALED})
        serve(in_fd, out_fd, module_name, submission_dir, calls_output_fd)
    finally:
        try:
            sys.stdout.flush()
        except BaseException:
            pass
        os._exit(0)  # never back into the server's loop; skip the student's atexit hooks


def reseed():
    """Fresh entropy for the random modules the server imported: a worker started from scratch
    would draw its own, and two scenarios must not share a student's unseeded random stream."""
    if "random" in sys.modules:
        sys.modules["random"].seed()
    if "numpy.random" in sys.modules:
        sys.modules["numpy.random"].seed()


if __name__ == "__main__":
    if sys.argv[1:2] == ["--forkserver"]:
        forkserver(int(sys.argv[2]), os.path.abspath(sys.argv[3]), json.loads(sys.argv[4]))
    elif sys.argv[1:2] == ["--process"]:
        process_worker(sys.argv[2], os.path.abspath(sys.argv[3]), json.loads(sys.argv[4]))
    os._exit(0)   # skip the student's atexit hooks
