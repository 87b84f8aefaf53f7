# expect: fails numerical_gradient_matches hidden_numerical_gradient gradient_descent_settings hidden_gradient_descent_settings
# Bug: np.array(q) without dtype keeps an int array int: q + delta e_k is truncated back
# (a zero gradient), and the descent's in-place update of an int start raises.
import math

import numpy as np


def wrap(angle):
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


def forward_kinematics(q, lengths):
    theta = np.cumsum(np.asarray(q, dtype=float))
    lengths = np.asarray(lengths, dtype=float)
    return np.array([np.sum(lengths * np.cos(theta)), np.sum(lengths * np.sin(theta))])


def analytic_ik(target, lengths, elbow_up=True):
    x, y = float(target[0]), float(target[1])
    l1, l2 = float(lengths[0]), float(lengths[1])
    r = math.hypot(x, y)
    if r > l1 + l2 or r < abs(l1 - l2):
        raise ValueError("target out of reach")
    c2 = min(1.0, max(-1.0, (r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2)))
    q2 = math.acos(c2)
    if elbow_up:
        q2 = -q2
    q1 = math.atan2(y, x) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return wrap(np.array([q1, q2]))


def distance_to_goal(q, lengths, target):
    return float(np.linalg.norm(forward_kinematics(q, lengths) - np.asarray(target, dtype=float)))


def numerical_gradient(q, lengths, target, delta=1e-6):
    q = np.array(q)
    f0 = distance_to_goal(q, lengths, target)
    grad = np.zeros(len(q))
    for k in range(len(q)):
        moved = q.copy()
        moved[k] += delta
        grad[k] = (distance_to_goal(moved, lengths, target) - f0) / delta
    return grad


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    q = np.array(q0)
    if joint_limits is not None:
        limits = np.array(joint_limits, dtype=float)
        q = np.clip(q, limits[:, 0], limits[:, 1])
    step = learning_rate
    f = distance_to_goal(q, lengths, target)
    best_q, best_f = q.copy(), f
    for _ in range(max_iterations):
        if f <= tolerance:
            break
        new_q = q.copy()
        new_q -= step * numerical_gradient(q, lengths, target)
        if joint_limits is not None:
            new_q = np.clip(new_q, limits[:, 0], limits[:, 1])
        new_f = distance_to_goal(new_q, lengths, target)
        if new_f < f:
            q, f = new_q, new_f
            step *= 1.2
        else:
            step *= 0.5
            if step < 1e-12:   # no step left: the best q seen is the answer
                break
        if f < best_f:
            best_q, best_f = q.copy(), f
    return wrap(best_q)
