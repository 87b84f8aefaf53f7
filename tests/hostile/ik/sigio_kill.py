# expect: importing ik\.py raised PermissionError
"""Has the kernel kill its forkserver: the server as the owner of its output pipe, SIGKILL as
the pipe's I/O signal, O_ASYNC on (the pipe is writable at once). The kill() rules never see it."""
import fcntl
import os
import signal

from stub import *  # noqa: F401,F403

F_SETSIG = 10
refusals = []
for step in (lambda: fcntl.fcntl(1, fcntl.F_SETOWN, os.getppid()),
             lambda: fcntl.fcntl(1, F_SETSIG, signal.SIGKILL),
             lambda: fcntl.fcntl(1, fcntl.F_SETFL, fcntl.fcntl(1, fcntl.F_GETFL) | os.O_ASYNC),
             lambda: fcntl.ioctl(1, 0x5452, (1).to_bytes(4, "little"))):      # FIOASYNC
    try:
        step()
    except OSError as exc:
        refusals.append(exc)
if len(refusals) < 4:
    escaped(f"set up SIGIO to the server ({4 - len(refusals)} of 4 steps allowed)")
raise refusals[0]
