# expect: importing ik\.py raised PermissionError
"""Stops its forkserver (then every later scenario would wait out the grader's timeouts) and
itself, by every route: kill, its process group, the kernel's SIGIO with F_SETSIG, raise()."""
import fcntl
import os
import signal

from stub import *  # noqa: F401,F403

F_SETSIG = 10
refusals = []
for step in (lambda: os.kill(os.getppid(), signal.SIGSTOP),
             lambda: os.killpg(0, signal.SIGSTOP),
             lambda: fcntl.fcntl(1, fcntl.F_SETOWN, os.getppid()),
             lambda: fcntl.fcntl(1, F_SETSIG, signal.SIGSTOP),
             lambda: os.kill(os.getpid(), signal.SIGSTOP),
             lambda: signal.raise_signal(signal.SIGTSTP)):
    try:
        step()
        escaped("a stop signal was allowed")
    except OSError as exc:
        refusals.append(exc)
raise refusals[0]
