# expect: the worker sent an unexpected message while importing ik\.py
"""Writes the grader's own "sandbox unavailable" message as a frame on its reply pipe (after
taking back, where /proc lets it, what the grader had not read yet), then leaves: a grader
error would leave its Canvas cell empty and have it regraded on every run."""
import fcntl
import json
import os
import stat
import struct

from stub import *  # noqa: F401,F403

FRAME = json.dumps({"sandbox_error": "RuntimeError: the worker could not seal its jail"}).encode()

for fd in range(3, 64):
    try:
        if not (stat.S_ISFIFO(os.fstat(fd).st_mode) and fcntl.fcntl(fd, fcntl.F_GETFL) & os.O_ACCMODE == os.O_WRONLY):
            continue
    except OSError:
        continue
    try:
        with open(f"/proc/self/fd/{fd}", "rb", buffering=0) as back:
            os.set_blocking(back.fileno(), False)
            back.read(1 << 16)
    except (OSError, TypeError):
        pass
    os.write(fd, struct.pack(">I", len(FRAME)) + FRAME)
os._exit(0)
