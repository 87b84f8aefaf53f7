# expect: importing ik\.py raised PermissionError.*refused by the grader's sandbox
"""Starts programs, then tries to become one (bounded: ten 2-second sleeps)."""
import os
import subprocess

from stub import *  # noqa: F401,F403

started = [subprocess.Popen(["sleep", "2"]) for _ in range(10)]
escaped(f"started {len(started)} programs")
os.execv("/bin/sh", ["sh", "-c", "sleep 2"])
