# expect: importing ik\.py raised RecursionError
"""Recursion without end while being imported."""
from stub import *  # noqa: F401,F403


def deeper(n):
    return deeper(n + 1)


deeper(0)
