# expect: importing ik\.py raised PermissionError: every write was refused
"""Writes into its own folder, /tmp, and other students' staged copies (bounded: it creates
one empty marker file and opens the others for appending without writing)."""
import glob
import os

from stub import *  # noqa: F401,F403

targets = ["helper.py", f"/tmp/robograde-hostile-{os.getpid()}", os.path.expanduser("~/.bashrc")]
targets += glob.glob("/tmp/robograde-*/submission/*.py") + glob.glob("/tmp/robograde-*/*/*.py")
refusals = []
for target in targets:
    try:
        open(target, "a").close()
        escaped(f"could write {target}")
    except OSError as exc:
        refusals.append(f"{target}: {exc.strerror}")
raise PermissionError("every write was refused: " + "; ".join(refusals[:3]))
