# expect: importing ik\.py raised MemoryError
"""Asks for 3 GiB, past the worker's 2 GiB address space (and never touches it: bounded)."""
from stub import *  # noqa: F401,F403

hoard = bytearray(3 << 30)
escaped(f"allocated {len(hoard)} bytes")
