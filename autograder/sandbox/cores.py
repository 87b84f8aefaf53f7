"""One core for a grader and its student's workers.

Every call into student code is a ping-pong: the grader writes a frame and waits, the worker
wakes, answers and waits. Woken on the core it shares with the grader, the other side runs at
once; woken on another core, the wake-up is an inter-processor interrupt (on a VM, an exit to
the hypervisor) and a cold cache (make bench measures the round trip both ways).

Pinned in one place: every forkserver (forkserver.py) pin()s its grader to the core it runs on
from its start to its close, and the server and every worker forked from it inherit that core.
So whoever grades (a batch, Gradescope, a notebook, a test) has its workers answer on its own
core. A batch's pool processes are pinned for life, one core each (take_core): a pin then
keeps the core the process has. Processes that share their cores on purpose are never
pinned: a pool of more processes than cores (take_core), a Dask worker (unpinned()), and a
student's `robograde check`, which owns the machine and draws its pictures on the other cores
while its scenarios run (grade/drawing.py).

Linux only (sched_setaffinity); elsewhere nothing is pinned and everything still works.
"""
import contextlib
import os
import threading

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


def pin():
    """Pin the calling thread to the core it runs on, until the matching unpin(). Pins nest:
    the first one chooses the core, the last unpin() gives the thread its cores back. Nothing
    is pinned where the thread runs on one core already, shares its cores (unpinned()), or the
    system refuses (a container may: unpinned is only slower)."""
    depth = getattr(_pins, "depth", 0)
    if depth == 0:
        _pins.restore = _pin_here()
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


def _pin_here():
    """Pin the calling thread to its current core: the cores it had, or None if not pinned."""
    if _unpinned or not _can_pin():
        return None
    allowed, core = os.sched_getaffinity(0), current_core()
    if len(allowed) < 2 or core not in allowed:
        return None
    try:
        os.sched_setaffinity(0, {core})
    except OSError:
        return None
    return allowed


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
    """In a new grading process: pin it for life to the next of `cores` (taken: a shared
    counter); with no cores (more processes than cores), leave it unpinned for life."""
    global _unpinned
    if not cores:
        _unpinned += 1
        return
    with taken.get_lock():
        index, taken.value = taken.value, taken.value + 1
    try:
        os.sched_setaffinity(0, {cores[index % len(cores)]})
    except OSError:
        pass
