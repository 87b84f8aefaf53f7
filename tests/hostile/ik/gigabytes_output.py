# expect: more bytes of output not shown
"""Prints 256 MiB on every import (12 workers: 3 GiB in all): the report keeps a bounded head."""
import sys

from stub import *  # noqa: F401,F403

chunk = "x" * (1 << 20)
for _ in range(256):
    sys.stdout.write(chunk)
