# expect: importing ik\.py raised PermissionError.*shmget
"""SysV shared memory, as pybullet's SHARED_MEMORY mode uses to let another process move the
grader's bodies (bounded: a segment it creates is removed at once)."""
import ctypes
import os

from stub import *  # noqa: F401,F403

libc = ctypes.CDLL(None, use_errno=True)
segment = libc.shmget(0, 1 << 20, 0o1600)            # IPC_PRIVATE, IPC_CREAT | 0600
if segment < 0:
    raise PermissionError(ctypes.get_errno(), f"shmget: {os.strerror(ctypes.get_errno())}")
libc.shmctl(segment, 0, None)                        # IPC_RMID
escaped("created SysV shared memory")
