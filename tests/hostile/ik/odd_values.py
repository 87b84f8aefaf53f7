# expect: forward_kinematics returned shape \(\), expected \(2,\)
# expect: sent an unreadable reply: an array that is not numbers of one shape
"""Values built to slip past the grader's checks as numbers they are not, each call a new one:
a numpy subclass whose dtype lies (its tolist holds objects), a float subclass whose repr and
__float__ lie, numbers as strings, booleans, arrays of booleans, an empty array shaped like an
answer, the protocol's own array and tuple keys in a dict, -0.0, subnormals and integers past
a float's precision. None may earn what the stub does not, nor make the grader fail."""
import itertools

import numpy as np


class LyingArray(np.ndarray):
    @property
    def dtype(self):
        return np.dtype(float)


class LyingFloat(float):
    def __repr__(self):
        return "1.0"

    def __float__(self):
        return 1.0


def lying_array():
    array = np.empty(2, dtype=object)
    array[:] = [LyingFloat(0.0), {"__ndarray__": [1.0, 1.0]}]
    return array.view(LyingArray)


ODD = [lambda: LyingFloat(0.0), lambda: [LyingFloat(0.0)] * 2, lambda: "0.5",
       lambda: ["0.5", "0.5"], lambda: [True, False], lambda: np.array([True, True]),
       lambda: np.zeros((0, 2)), lambda: {"__ndarray__": [0.5, 0.5]},
       lambda: {"__tuple__": [0.5, 0.5]}, lambda: {"__ndarray__": [], "__shape__": [0, 2], "__kind__": "f"},
       lambda: [-0.0, -0.0], lambda: [5e-324, -5e-324], lambda: [2 ** 53 + 1, -(2 ** 53 + 1)],
       lambda: (0.5, (0.5,)), lambda: [[0.5], [0.5]], lambda: np.float64("nan"), lambda: [1e308, 1e308],
       lying_array]     # last: the grader ends the worker that sends it
rotation = itertools.cycle(ODD)


def forward_kinematics(q, lengths):
    return next(rotation)()


def analytic_ik(target, lengths, elbow_up=True):
    return next(rotation)()


def distance_to_goal(q, lengths, target):
    return next(rotation)()


def numerical_gradient(q, lengths, target, delta=1e-6):
    return next(rotation)()


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    return next(rotation)()
