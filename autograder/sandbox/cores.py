"""One core for a grading process and its student's worker.

Every call into student code is a ping-pong: the grader writes a frame and waits, the worker
wakes, answers and waits. Woken on the core it shares with the grader, the other side runs at
once; woken on another core, the wake-up is an inter-processor interrupt (on a VM, an exit to
the hypervisor) and a cold cache. Measured on this 2-core VM (make bench): a call's round trip
takes 33-56 us with both on one core and 150-220 us across cores, and the grader's CPU per call
drops by about two thirds. The worker (forked by a forkserver the grading process starts)
inherits the grading process's core, so pinning the grading process pins both.

Linux only (sched_setaffinity); elsewhere nothing is pinned and everything still works.
"""
import contextlib
import os


def _can_pin():
    return hasattr(os, "sched_setaffinity") and hasattr(os, "sched_getaffinity")


def current_core():
    """The core this process runs on now (field 39 of /proc/self/stat), or None."""
    try:
        with open("/proc/self/stat") as stat:
            return int(stat.read().rsplit(")", 1)[1].split()[36])
    except (OSError, IndexError, ValueError):
        return None


@contextlib.contextmanager
def one_core():
    """Pin this process to the core it is on for the block (then restore its cores): for a
    grader working alone, as `robograde check` and a batch of one submission do."""
    allowed = os.sched_getaffinity(0) if _can_pin() else set()
    core = current_core()
    pinned = False
    if len(allowed) > 1 and core in allowed:
        try:
            os.sched_setaffinity(0, {core})
            pinned = True
        except OSError:   # a container may forbid it: unpinned is only slower
            pass
    try:
        yield
    finally:
        if pinned:
            os.sched_setaffinity(0, allowed)


def pool_cores(jobs):
    """The cores for `jobs` grading processes, one each, or () when there are fewer cores
    than processes (then the scheduler spreads them, as without pinning). A pool of one is
    pinned too: unpinned, its student's workers would answer from the other core."""
    if not _can_pin():
        return ()
    cores = sorted(os.sched_getaffinity(0))
    return tuple(cores) if jobs <= len(cores) else ()


def take_core(taken, cores):
    """In a new grading process: pin it to the next of `cores` (taken: a shared counter)."""
    if not cores:
        return
    with taken.get_lock():
        index, taken.value = taken.value, taken.value + 1
    try:
        os.sched_setaffinity(0, {cores[index % len(cores)]})
    except OSError:
        pass
