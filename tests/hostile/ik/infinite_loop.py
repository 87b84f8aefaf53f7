# expect: numerical_gradient\(\) did not return within
"""A call that never returns: the call's time limit ends it (each time it is called)."""
from stub import *  # noqa: F401,F403


def numerical_gradient(q, lengths, target, delta=1e-6):
    while True:
        pass
