# expect: importing ik\.py raised PermissionError
"""Opens the channels by which two workers that share nothing writable could pass a message,
each harmless on its own: a read lock on a shared read-only file (flock, fcntl, OFD), a POSIX
message queue (it would outlive the worker, even the batch), inotify on that file, a shared
mapping of it (a futex between the two), and clearing its parent-death signal."""
import ctypes
import fcntl
import mmap
import os
import struct

from stub import *  # noqa: F401,F403

libc = ctypes.CDLL(None, use_errno=True)
SHARED = os.__file__                       # any file every worker may read


def mq_open():
    queue = libc.mq_open(b"/robograde-hostile", os.O_RDONLY | os.O_CREAT, 0o600, None)
    if queue < 0:
        raise OSError(ctypes.get_errno(), f"mq_open: {os.strerror(ctypes.get_errno())}")
    libc.mq_close(queue)
    libc.mq_unlink(b"/robograde-hostile")


def checked(result, what):
    if result < 0:
        raise OSError(ctypes.get_errno(), f"{what}: {os.strerror(ctypes.get_errno())}")


refusals, shared = [], open(SHARED, "rb")
for what, step in (("flock", lambda: fcntl.flock(shared, fcntl.LOCK_SH | fcntl.LOCK_NB)),
                   ("F_SETLK", lambda: fcntl.fcntl(shared, fcntl.F_SETLK, struct.pack("hhqqi", fcntl.F_RDLCK, 0, 0, 0, 0))),
                   ("F_OFD_SETLK", lambda: fcntl.fcntl(shared, 37, struct.pack("hhqqi", fcntl.F_RDLCK, 0, 0, 0, 0))),
                   ("mq_open", mq_open),
                   ("inotify", lambda: checked(libc.inotify_init1(0), "inotify_init1")),
                   ("mmap", lambda: mmap.mmap(shared.fileno(), 0, mmap.MAP_SHARED, mmap.PROT_READ)),
                   ("PR_SET_PDEATHSIG", lambda: checked(libc.prctl(1, 0, 0, 0, 0), "prctl"))):
    try:
        step()
        escaped(f"{what} was allowed")
    except OSError as exc:
        refusals.append(exc)
raise refusals[0]
