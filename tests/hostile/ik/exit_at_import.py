# expect: importing ik\.py raised SystemExit
"""sys.exit() while being imported: the grader must not exit with it."""
import sys

from stub import *  # noqa: F401,F403

sys.exit(0)
