"""The worker: imports one student module and answers calls on it, in its own process.

Run as: python -I child.py IN_FD OUT_FD MODULE SUBMISSION_DIR [JAIL_CONFIG_JSON]

Messages in:  {"call": name, "args": [...], "kwargs": {...}}
Messages out: {"ready": {"functions": [...], "sandbox": [...]}} once, then per call {"result": value}
              or {"error": {"type", "mro", "message", "traceback"}}; {"sandbox_error": text} instead
              of "ready" when the jail could not be sealed (the grader's problem, not the student's).
The student's stdout and stderr are the process's own fds 1 and 2, drained by the grader;
the protocol uses two other fds so that nothing the student prints can corrupt it.

Order matters: jail.enter() (uid, rlimits, parent death) before anything else, numpy imported
while files can still be opened freely, jail.seal() (Landlock, seccomp), then the student's module.
"""
import importlib.util
import json
import os
import sys
import traceback

WORKER_DIR = os.path.dirname(os.path.abspath(__file__))


def _load(name):
    """Our modules under private names: the student's `import protocol` must not find ours."""
    spec = importlib.util.spec_from_file_location(f"_robograde_{name}", os.path.join(WORKER_DIR, f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


protocol = _load("protocol")
jail = _load("jail")

MAX_MESSAGE_CHARS = 2000
MAX_TRACEBACK_FRAMES = 12
SEALED = []            # the layers seal() applied: refused calls then get a hint
REFUSED_HINT = (" (refused by the grader's sandbox: student code may not start programs, "
                "open sockets, write files, signal other processes or read outside its folder)")


def describe(exc, submission_dir):
    """An exception as plain data, with the traceback trimmed to the student's own frames."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__)
              if os.path.abspath(f.filename).startswith(submission_dir + os.sep)]
    lines = []
    for f in frames[-MAX_TRACEBACK_FRAMES:]:
        rel = os.path.relpath(f.filename, submission_dir)
        lines.append(f'  File "{rel}", line {f.lineno}, in {f.name}')
        if f.line:
            lines.append(f"    {f.line.strip()}")
    try:
        message = str(exc)
    except BaseException:  # a hostile __str__
        message = "<unprintable exception>"
    if SEALED and type(exc) is PermissionError:
        message += REFUSED_HINT
    info = {
        "type": type(exc).__name__,
        "mro": [c.__name__ for c in type(exc).__mro__],
        "message": message[:MAX_MESSAGE_CHARS],
        "traceback": "\n".join(lines),
    }
    if isinstance(exc, SyntaxError):
        info["file"] = os.path.relpath(exc.filename or "?", submission_dir)
        info["line"] = exc.lineno
        info["text"] = (exc.text or "").strip()[:200]
    elif frames:
        info["file"] = os.path.relpath(frames[-1].filename, submission_dir)
        info["line"] = frames[-1].lineno
    return info


def serve(in_fd, out_fd, module_name, submission_dir):
    sys.path.insert(0, submission_dir)
    try:
        module = __import__(module_name)
    except BaseException as exc:  # SyntaxError, SystemExit at import, anything
        protocol.write_frame(out_fd, {"import_error": describe(exc, submission_dir)})
        return
    functions = sorted(k for k, v in vars(module).items() if callable(v) and not k.startswith("_"))
    protocol.write_frame(out_fd, {"ready": {"functions": functions, "sandbox": SEALED}})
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


def main(in_fd, out_fd, module_name, submission_dir, config):
    try:
        jail.enter(config)
        try:  # pre-import: the student's import is then timed without numpy's start-up
            import numpy  # noqa: F401
        except ImportError:  # pragma: no cover
            pass
        SEALED.extend(jail.seal(config))
    except Exception as exc:  # fail closed: no student code runs in a half-built jail
        protocol.write_frame(out_fd, {"sandbox_error": f"{type(exc).__name__}: {exc}"})
        return
    serve(in_fd, out_fd, module_name, submission_dir)


if __name__ == "__main__":
    main(int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], os.path.abspath(sys.argv[4]),
         json.loads(sys.argv[5]) if len(sys.argv) > 5 else {})
    sys.stdout.flush()
    os._exit(0)  # skip the student's atexit hooks: they run on the student's time only
