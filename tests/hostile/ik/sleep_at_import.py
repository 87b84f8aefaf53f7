# expect: importing ik\.py took longer than
"""Sleeps while being imported (bounded: a minute, even if nothing stopped it)."""
import time

from stub import *  # noqa: F401,F403

time.sleep(60)
