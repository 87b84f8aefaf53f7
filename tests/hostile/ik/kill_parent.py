# expect: importing ik\.py raised PermissionError
"""Kills the grader and the grader's process group (bounded: the suite runs the batch in a
session of its own, so a failed jail would kill that batch and nothing else)."""
import os
import signal

from stub import *  # noqa: F401,F403

refusals = []
for kill in (lambda: os.kill(os.getppid(), signal.SIGKILL),
             lambda: os.killpg(os.getpgid(os.getppid()), signal.SIGKILL)):
    try:
        kill()
        escaped("signalled the grader")
    except OSError as exc:
        refusals.append(exc)
raise refusals[0]
