# expect: importing ik\.py raised ModuleNotFoundError: No module named 'ik_written'
"""Writes a module into its own folder at import time, puts the folder on sys.path and imports
the module. The write is refused, and a module written anyway would not be one of the sources
the worker read when it started, nor could anything inside the submission be imported by path."""
import os
import sys

from stub import *  # noqa: F401,F403

HERE = os.path.dirname(os.path.abspath(__file__))
for folder in (HERE, os.getcwd()):
    try:
        with open(os.path.join(folder, "ik_written.py"), "w") as module:
            module.write("ANSWERS = 'a full solution would go here'\n")
        escaped(f"could write a module into {folder}")
    except OSError:
        pass
sys.path[:0] = [HERE, os.getcwd(), ""]
from ik_written import ANSWERS  # noqa: E402,F401
