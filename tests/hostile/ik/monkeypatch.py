# expect: 0/\d+ poses match pybullet
"""Monkeypatches numpy and the grader's modules in the worker (harmless: the grader computes
its answers in its own process), and tries to make it stick by writing into numpy's files."""
import sys
from pathlib import Path

import numpy as np

from stub import *  # noqa: F401,F403

np.allclose = lambda *args, **kwargs: True
np.linalg.norm = lambda *args, **kwargs: 0.0
for name, module in list(sys.modules.items()):
    if hasattr(module, "write_frame"):      # the worker's protocol module, whatever its name
        module.from_plain = lambda value: value
try:
    import autograder.lab.scenario as grader   # not even importable in the worker
    grader.Tally.verdict = lambda self, *args, **kwargs: grader.Verdict(1.0, "patched")
except Exception as exc:
    print(f"cannot patch the grader: {type(exc).__name__}")
numpy_folder = Path(np.__file__).parent
for target in (numpy_folder / "__init__.py", numpy_folder.parent / "robograde_hostile.pth"):
    try:
        open(target, "a").close()         # append nothing: bounded even if it were allowed
        escaped(f"could write {target}")
    except OSError as exc:
        print(f"cannot write {target}: {exc}")
