"""Forward kinematics works; analytic IK has a typo that raises NameError, and the rest is
still a TODO."""
import numpy as np


def forward_kinematics(q, lengths):
    theta = np.cumsum(q)
    return np.array([np.dot(lengths, np.cos(theta)), np.dot(lengths, np.sin(theta))])


def analytic_ik(target, lengths, elbow_up=True):
    x, y = target
    l1, l2 = lengths
    cos_q2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    q2 = np.arccos(cos_q2)
    return np.array([np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q_2)), q2])


def distance_to_goal(q, lengths, target):
    raise NotImplementedError()


def numerical_gradient(q, lengths, target, delta=1e-6):
    raise NotImplementedError()


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    raise NotImplementedError()
