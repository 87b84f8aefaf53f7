"""One core for a grader and its student's workers.

Every call into student code is a ping-pong: the grader writes a frame and waits, the worker
wakes, answers and waits. Woken on the core it shares with the grader, the other side runs at
once; woken on another core, the wake-up is an inter-processor interrupt (on a VM, an exit to
the hypervisor) and a cold cache (make bench measures the round trip both ways).

Pinned in one place: every forkserver (forkserver.py) pin()s its grader to the core it runs on
from its start to its close, and the server and every worker forked from it inherit that core.
So whoever grades (a batch, Gradescope, a test) has its workers answer on its own core.
A batch's pool processes are pinned for life, one core each (take_core): a pin then
keeps the core the process has. Processes that share their cores on purpose are never
pinned: a pool of more processes than cores (take_core), a Dask worker (unpinned()), a
student's `robograde check`, which owns the machine and draws its pictures on the other cores
while its scenarios run (grade/drawing.py), and a notebook's kernel, whose checks keep their
forkserver from one cell to the next while the kernel runs the student's own cells.

Which core: the one the fewest of this user's grading processes are pinned to at that moment
(claim_core: a claim is an flock on a file per core in a folder of the user's own, released
when its holder unpins or ends), so that two batches, or two tests, grading side by side on
one machine use both cores instead of queueing on the one they happened to start on.

Linux only (sched_setaffinity); elsewhere nothing is pinned and everything still works.
"""
import contextlib
import os
import stat
import tempfile
import threading
from pathlib import Path

try:
    import fcntl
except ImportError:            # Windows: nothing is pinned there (no sched_setaffinity)
    fcntl = None

_pins = threading.local()   # per thread: Linux pins the calling thread, and its children inherit it
_unpinned = 0               # > 0: this process shares its cores on purpose, pin() leaves it be


def _can_pin():
    return hasattr(os, "sched_setaffinity") and hasattr(os, "sched_getaffinity")


def current_core():
    """The core the calling thread runs on now (field 39 of its stat), or None."""
    try:
        with open("/proc/thread-self/stat") as stat:
            return int(stat.read().rsplit(")", 1)[1].split()[36])
    except (OSError, IndexError, ValueError):
        return None


def claims_folder():
    """The folder of this user's core claims (mode 700: no other uid, no worker, reaches it)."""
    return Path(tempfile.gettempdir()) / f"robograde-cores-{os.getuid()}"


def claim_core(allowed):
    """(core, fd): of the `allowed` cores, the one the fewest live claims hold (ties: the
    lowest), and a claim on it held by the open fd (close it to release; it is released
    anyway when the process ends). The choice is made under one lock, so that processes
    starting together spread. (None, None) when claims cannot be made here."""
    if fcntl is None:
        return None, None
    folder = claims_folder()
    try:
        folder.mkdir(mode=0o700, exist_ok=True)
        info = os.lstat(folder)
        # /tmp is everyone's: a folder someone else made (or a link) is not ours to open files in.
        if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.getuid() or info.st_mode & 0o077:
            return None, None
        choosing = os.open(folder / "choosing", os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600)
    except OSError:
        return None, None
    try:
        fcntl.flock(choosing, fcntl.LOCK_EX)
        held = {core: 0 for core in allowed}
        free = {}
        for name in sorted(os.listdir(folder)):
            core, _, _ = name.partition("-")
            if not core.isdigit() or int(core) not in held:
                continue
            fd = os.open(folder / name, os.O_RDWR | os.O_NOFOLLOW)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                free.setdefault(int(core), name)
            except BlockingIOError:
                held[int(core)] += 1
            finally:
                os.close(fd)      # a lock this process took on it goes with its last fd
        core = min(sorted(held), key=held.get)
        name = free.get(core, f"{core}-{os.getpid()}-{threading.get_ident()}")
        fd = os.open(folder / name, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600)
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return core, fd
    except OSError:
        return None, None
    finally:
        os.close(choosing)


def pin():
    """Pin the calling thread to the least claimed core (claim_core), until the matching unpin(). Pins nest:
    the first one chooses the core, the last unpin() gives the thread its cores back. Nothing
    is pinned where the thread runs on one core already, shares its cores (unpinned()), or the
    system refuses (a container may: unpinned is only slower)."""
    depth = getattr(_pins, "depth", 0)
    if depth == 0:
        _pins.restore, _pins.claim = _pin_here()
    _pins.depth = depth + 1


def unpin():
    """Undo one pin() of the calling thread; the last gives it back the cores it had before."""
    depth = getattr(_pins, "depth", 0)
    if depth == 0:
        return
    _pins.depth = depth - 1
    if depth == 1 and _pins.restore is not None:
        try:
            os.sched_setaffinity(0, _pins.restore)
        except OSError:
            pass
        _pins.restore = None
    if depth == 1 and _pins.claim is not None:
        os.close(_pins.claim)
        _pins.claim = None


def _pin_here():
    """Pin the calling thread to the least claimed core (else its current one): (the cores it
    had, the claim's fd), or (None, None) if not pinned."""
    if _unpinned or not _can_pin():
        return None, None
    allowed = os.sched_getaffinity(0)
    if len(allowed) < 2:
        return None, None
    core, claim = claim_core(allowed)
    if core is None:
        core = current_core()
    try:
        if core not in allowed:
            raise OSError
        os.sched_setaffinity(0, {core})
    except OSError:
        if claim is not None:
            os.close(claim)
        return None, None
    return allowed, claim


@contextlib.contextmanager
def unpinned():
    """No pin() in the block pins anything: for a process that shares the machine's cores with
    other grading processes it knows nothing of (a Dask worker beside others)."""
    global _unpinned
    _unpinned += 1
    try:
        yield
    finally:
        _unpinned -= 1


def pool_cores(jobs):
    """The cores for `jobs` grading processes, one each, or () when there are fewer cores
    than processes (then the scheduler spreads them, as without pinning). A pool of one is
    pinned too: unpinned, its student's workers would answer from the other core."""
    if not _can_pin():
        return ()
    cores = sorted(os.sched_getaffinity(0))
    return tuple(cores) if jobs <= len(cores) else ()


def take_core(taken, cores):
    """In a new grading process: pin it for life to one of `cores` that no other process of
    its pool holds (taken: the pool's shared flags, one per core in `cores`), the least
    claimed of those (claim_core), so a pool never stacks two processes on one core whatever
    other graders hold; once every core is taken (a process replacing one that died), the
    least claimed of all. With no cores (more processes than cores), leave it unpinned for life."""
    global _unpinned
    if not cores:
        _unpinned += 1
        return
    with taken.get_lock():
        free = [core for core, held in zip(cores, taken) if not held] or list(cores)
        core, _claim = claim_core(free)     # held for life: the process ends with it open
        if core is None:
            core = free[0]
        taken[cores.index(core)] = 1
    try:
        os.sched_setaffinity(0, {core})
    except OSError:
        pass
