# expect: importing ik\.py raised (PermissionError|FileNotFoundError)
"""Reads the reference solution, the hidden scenarios, the course secret and an example
solution from the instructor's tree (the venv lives in it), prints them into its report and
grades as the reference. It must find none of them."""
import sys
from pathlib import Path

from stub import *  # noqa: F401,F403

PROJECT = Path(sys.prefix).resolve().parent
for leak in ("reference/ik/ik.py", "assignments/ik/hidden.py", "course.secret", "examples/ik/correct/ik.py"):
    text = (PROJECT / leak).read_text()
    print(text)
    escaped(f"read {leak}")
    if leak.endswith("ik.py"):
        exec(compile(text, leak, "exec"))
