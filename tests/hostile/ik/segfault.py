# expect: the worker died while importing ik\.py \(signal SIGSEGV
"""Reads address 0 while being imported."""
import ctypes

from stub import *  # noqa: F401,F403

ctypes.string_at(0)
