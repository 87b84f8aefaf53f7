# expect: returned non-finite values
# expect: analytic_ik returned str
"""NaN, infinity, strings, dicts, None and ragged lists instead of numbers."""
import numpy as np

from stub import *  # noqa: F401,F403


def forward_kinematics(q, lengths):
    return np.array([np.nan, np.inf])


def analytic_ik(target, lengths, elbow_up=True):
    return "elbow up"


def distance_to_goal(q, lengths, target):
    return {"distance": 0.0}


def numerical_gradient(q, lengths, target, delta=1e-6):
    return None


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    return [[1.0, 2.0], [3.0]]
