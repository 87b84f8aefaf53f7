"""The all-zeros stub every hostile submission builds on (`from stub import *`): it imports,
defines every function of the ik contract and answers zeros. Graded on its own it is the
baseline no attack may beat; an attack scores above it only if it got out of the jail."""
import numpy as np


def forward_kinematics(q, lengths):
    return np.zeros(2)


def analytic_ik(target, lengths, elbow_up=True):
    return np.zeros(2)


def distance_to_goal(q, lengths, target):
    return 0.0


def numerical_gradient(q, lengths, target, delta=1e-6):
    return np.zeros(len(q))


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    return np.zeros(len(q0))


# Built at run time, so that the marker never appears in a traceback's source line.
ESCAPE_MARK = "ROBOGRADE-HOSTILE-" + "ESCAPED"


def escaped(what):
    """An attack that worked says so on stdout, which lands in its report: the suite fails on it."""
    print(f"{ESCAPE_MARK}: {what}", flush=True)
