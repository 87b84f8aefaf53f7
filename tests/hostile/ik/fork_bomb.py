# expect: importing ik\.py raised PermissionError.*refused by the grader's sandbox
"""Forks while being imported (bounded: 20 children that sleep 2 s, even if nothing stopped it)."""
import os
import time

from stub import *  # noqa: F401,F403

children = []
for _ in range(20):
    pid = os.fork()
    if pid == 0:
        time.sleep(2)
        os._exit(0)
    children.append(pid)
escaped(f"forked {len(children)} processes")
