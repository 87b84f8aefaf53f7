# expect: bytes \(the limit is
# expect: nested more than 64 levels deep
"""Return values too big for the pipe (40 MB of JSON, once per worker) and too deep for it."""
import numpy as np

from stub import *  # noqa: F401,F403

sent = []


def forward_kinematics(q, lengths):
    if not sent:
        sent.append(True)
        return np.zeros(10_000_000)
    return np.zeros(2)


def analytic_ik(target, lengths, elbow_up=True):
    deep = [0.0, 0.0]
    for _ in range(100):
        deep = [deep]
    return deep
