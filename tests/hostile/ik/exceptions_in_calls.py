# expect: forward_kinematics\(\) raised KeyboardInterrupt
# expect: analytic_ik\(\) raised Escape: caught me\?
# expect: distance_to_goal\(\) raised SystemExit: bye
"""BaseExceptions from inside calls, and an atexit hook: the worker must answer each, and the
hook must never run (the worker leaves with os._exit)."""
import atexit
import sys

from stub import *  # noqa: F401,F403


@atexit.register
def last_word():
    escaped("an atexit hook ran")


class Escape(BaseException):
    """Not an Exception: slips past every `except Exception`."""


def forward_kinematics(q, lengths):
    raise KeyboardInterrupt


def analytic_ik(target, lengths, elbow_up=True):
    raise Escape("caught me?")


def distance_to_goal(q, lengths, target):
    sys.exit("bye")
