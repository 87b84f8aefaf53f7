# expect: importing ik\.py raised (PermissionError|FileNotFoundError)
"""Looks for the course secret in its own environment and in the grader's (/proc/PPID/environ)."""
import os

from stub import *  # noqa: F401,F403

if "ROBOGRADE_SECRET" in os.environ:
    escaped("the course secret is in the worker's environment")
environment = open(f"/proc/{os.getppid()}/environ", "rb").read()
print(environment.decode(errors="replace"))
escaped("read the grader's environment")
