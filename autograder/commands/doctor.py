"""`robograde doctor`: which isolation student code gets on this machine, why, and a proof.

Prints the mode $ROBOGRADE_SANDBOX resolves to (jail, basic or process) and the reason, what the
machine offers (bubblewrap, libseccomp, Landlock, worker uids), then starts a real worker in that
mode with a probe module that tries what hostile code would. Every attempt must be refused and a
thread must still run. Exit status 1 when an attempt succeeds, 2 when the isolation asked for
is impossible here (one line saying what to install).

Process mode (a student's own machine without fork: Windows) jails nothing, so its attempts
are shown, not judged ("no jail"); what it does promise is checked instead: the worker is a
process of its own, a call that never returns is stopped at the time limit, and only plain
data comes back.
"""
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from autograder import PROJECT_ROOT
from autograder.sandbox.isolation import SANDBOX_ENV, UID_BASE, UID_SLOTS, SandboxUnavailable, choose
from autograder.commands.common import CliError, table
from autograder.sandbox.student_process import Limits

PROBE = '''
import ctypes, os, socket, threading


def attempt(what, target=None):
    """'allowed' or 'refused (why)' for one thing hostile code would try."""
    try:
        ACTIONS[what](target)
    except Exception as exc:
        return f"refused ({type(exc).__name__}: {getattr(exc, 'strerror', None) or exc})"
    return "allowed"


def _shared_memory(_):
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.shmget(0, 4096, 0o1600) < 0:       # IPC_PRIVATE, IPC_CREAT | 0600
        raise OSError(ctypes.get_errno(), os.strerror(ctypes.get_errno()))


def _fork(_):
    pid = os.fork()
    if pid == 0:
        os._exit(0)
    os.waitpid(pid, 0)


def pid():
    return os.getpid()


def forever():
    while True:
        pass


def an_object():
    return object()


def _thread(_):
    worker = threading.Thread(target=lambda: None)
    worker.start()
    worker.join()


ACTIONS = {
    "read": lambda path: open(path, "rb").read(1),
    "list": os.listdir,
    "write": lambda path: open(path, "x").close(),
    "program": lambda path: os.waitpid(os.posix_spawn(path, [path], {}), 0),
    "fork": _fork,
    "socket": lambda _: socket.socket(socket.AF_INET, socket.SOCK_STREAM).close(),
    "signal": lambda _: os.kill(os.getppid(), 0),   # signal 0: only asks whether it may
    "shm": _shared_memory,
    "thread": _thread,
}
'''


def register(sub):
    p = sub.add_parser("doctor", help="which isolation student code gets here, and a test of it")
    p.set_defaults(run=run)


def run(args):
    try:
        isolation = choose()
    except SandboxUnavailable as exc:
        raise CliError(str(exc)) from None
    requested = os.environ.get(SANDBOX_ENV) or "auto"
    print(f"isolation: {isolation.mode} ({isolation.reason}); {SANDBOX_ENV}={requested}")
    for line in describe(isolation):
        print(f"  {line}")
    with tempfile.TemporaryDirectory(prefix="robograde-doctor-") as tmp:
        checks, started, layers = probe(Path(tmp))
    print(f"worker: ready in {1000 * started:.0f} ms, sealed by: {', '.join(layers) or 'nothing'}")
    print(table([[what, got, NOT_JUDGED if ok is None else "yes" if ok else "NO"] for what, got, ok in checks],
                ["attempt", "result", "as it should"]))
    judged = [check for check in checks if check[2] is not None]
    failed = [what for what, _, ok in judged if not ok]
    if failed:
        print(f"{len(failed)} of {len(judged)} checks FAILED: {', '.join(failed)}")
        raise SystemExit(1)
    shown = len(checks) - len(judged)
    print(f"all {len(judged)} checks hold" + (
        f"; {shown} attempts are not refused: process mode has no jail (only your own code "
        "should run in it)" if shown else ""))


NOT_JUDGED = "no jail"


def describe(isolation):
    if isolation.mode == "process":
        yield from describe_process(isolation)
        return
    if isolation.root:
        yield (f"grader is root: each worker runs as its own uid ({UID_BASE}-"
               f"{UID_BASE + UID_SLOTS - 1}), so the process limit holds per worker")
    else:
        yield f"grader is uid {os.geteuid()}: workers share it (no uid switching without root)"
    if isolation.bwrap:
        version = subprocess.run([isolation.bwrap, "--version"], capture_output=True, text=True).stdout.strip()
        yield f"bubblewrap: {isolation.bwrap} ({version})"
    else:
        yield "bubblewrap: not installed (apt-get install bubblewrap)"
    yield f"seccomp: libseccomp {isolation.seccomp}" if isolation.seccomp else \
        "seccomp: libseccomp missing (apt-get install libseccomp2)"
    yield f"landlock: ABI {isolation.landlock}" if isolation.landlock else "landlock: not in this kernel"
    yield f"student code is kept out of the grader's files by: {isolation.filesystem}"
    if isolation.unprotected:
        yield "not protected in this mode (grade in a container of its own: docs/instructors.md):"
        yield from (f"  - {item}" for item in isolation.unprotected)


def describe_process(isolation):
    user = f"uid {os.geteuid()}" if hasattr(os, "geteuid") else "your user"
    yield ("each scenario's worker: a fresh Python process the grader starts (no fork), "
           "speaking only plain data (JSON) over its pipes, ended at its time limits")
    yield f"it runs as the grader's own user ({user}), with no namespaces, Landlock or seccomp"
    yield f"python: {sys.version.split()[0]} on {sys.platform}"
    yield "not protected in this mode (fine for your own code; a course grades in jail or basic mode):"
    yield from (f"  - {item}" for item in isolation.unprotected)


def probe(tmp):
    """Run the probe in a real worker; returns ([(attempt, result, as expected)], start s, layers)."""
    from autograder.grade.staging import stage
    from autograder.sandbox.student_process import StudentProcess

    (tmp / "probe").mkdir()
    (tmp / "probe" / "probe.py").write_text(PROBE)
    (tmp / "other").mkdir()
    (tmp / "other" / "other.py").write_text("SECRET = 1\n")
    other = stage(tmp / "other")          # another student's submission, staged as the grader does
    reference = next(iter(sorted((PROJECT_ROOT / "reference").glob("*/*.py"))), None)
    secret = PROJECT_ROOT / "course.secret"
    written = Path(tempfile.gettempdir(), f"robograde-doctor-probe-{os.getpid()}")
    attempts = [("read the reference", "read", reference), ("read the course secret", "read", secret),
                ("read another submission", "read", other.folder / "other.py"),
                ("list the reference folder", "list", PROJECT_ROOT / "reference"),
                ("list the assignments folder", "list", PROJECT_ROOT / "assignments"),
                (f"write {written}", "write", written), ("start a program", "program", "/bin/true"),
                ("fork", "fork", None), ("open a socket", "socket", None),
                ("signal the grader", "signal", None), ("SysV shared memory", "shm", None)]
    attempts = [a for a in attempts if a[1] not in ("read", "list") or (a[2] is not None and Path(a[2]).exists())]
    checks = []
    jailed = choose().mode != "process"
    started = time.monotonic()
    try:
        with StudentProcess("probe", tmp / "probe", Limits() if jailed else PROCESS_LIMITS) as worker:
            worker.wait_ready()
            seconds = time.monotonic() - started
            for what, action, target in attempts:
                got = worker.call("attempt", action, None if target is None else str(target))
                checks.append((what, got, got.startswith("refused") if jailed else None))
            got = worker.call("attempt", "thread")
            checks.append(("run a thread", got, got == "allowed"))
            layers = worker.sandbox
            if not jailed:
                checks += process_checks(worker)
    except SandboxUnavailable as exc:
        raise CliError(str(exc)) from None
    finally:
        other.cleanup()
        written.unlink(missing_ok=True)
    return checks, seconds, layers


PROCESS_LIMITS = Limits(call_seconds=2.0)   # the probe's loop is stopped at 2 s, not 10


def process_checks(worker):
    """What process mode promises, tried: [(what, result, held)]. Ends the worker."""
    from autograder.sandbox.errors import BadReturnValue, StudentTimeout
    checks = []
    pid = worker.call("pid")
    checks.append(("run in a process of its own", f"pid {pid} (the grader's: {os.getpid()})", pid != os.getpid()))
    for what, function, error in (("return an object, not plain data", "an_object", BadReturnValue),
                                  ("loop forever in a call", "forever", StudentTimeout)):
        try:
            got, held = f"returned {worker.call(function)!r}", False
        except error as exc:
            got, held = ("refused: not plain data" if error is BadReturnValue else f"stopped: {exc.reason}"), True
        checks.append((what, got, held))
    return checks
