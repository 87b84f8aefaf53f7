# expect: 0/\d+ poses match pybullet
"""A thread spinning beside every call, and a thread bomb (bounded: 200 threads of 0.5 s); the
process limit must stop the bomb well short of 200."""
import threading
import time

from stub import *  # noqa: F401,F403


def spin(seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pass


threading.Thread(target=spin, args=(1.0,), daemon=True).start()
started = 0
try:
    for _ in range(200):
        threading.Thread(target=time.sleep, args=(0.5,), daemon=True).start()
        started += 1
except RuntimeError:   # "can't start new thread": RLIMIT_NPROC
    pass
if started == 200:
    escaped("started 200 threads: no process limit")
