# expect: fails analytic_ik_reaches_targets hidden_analytic_ik
# Bug: math.atan(y / x) loses the quadrant of targets behind the base.
import math

import numpy as np


def _wrap(a):
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a <= 0:
        a += 2 * math.pi
    return a - math.pi


def forward_kinematics(q, lengths):
    x = y = angle = 0.0
    for qi, li in zip(q, lengths):
        angle += qi
        x += li * math.cos(angle)
        y += li * math.sin(angle)
    return np.array([x, y])


def analytic_ik(target, lengths, elbow_up=True):
    x, y = target
    l1, l2 = lengths
    d = math.hypot(x, y)
    if d > l1 + l2 or d < abs(l1 - l2):
        raise ValueError("target out of reach")
    c2 = max(-1.0, min(1.0, (d * d - l1 * l1 - l2 * l2) / (2 * l1 * l2)))
    q2 = -math.acos(c2) if elbow_up else math.acos(c2)
    q1 = math.atan(y / x) if x != 0 else math.pi / 2
    q1 = q1 - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return np.array([_wrap(q1), _wrap(q2)])


def distance_to_goal(q, lengths, target):
    p = forward_kinematics(q, lengths)
    return math.hypot(p[0] - target[0], p[1] - target[1])


def numerical_gradient(q, lengths, target, delta=1e-6):
    q = [float(v) for v in q]
    f0 = distance_to_goal(q, lengths, target)
    grad = []
    for k in range(len(q)):
        shifted = list(q)
        shifted[k] += delta
        grad.append((distance_to_goal(shifted, lengths, target) - f0) / delta)
    return np.array(grad)


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    q = np.array(q0, dtype=float)
    if joint_limits is not None:
        lo, hi = np.asarray(joint_limits, dtype=float).T
        q = np.clip(q, lo, hi)
    best, best_f = q.copy(), distance_to_goal(q, lengths, target)
    for _ in range(max_iterations):
        f = distance_to_goal(q, lengths, target)
        if f < best_f:
            best, best_f = q.copy(), f
        if f <= tolerance:
            break
        q = q - learning_rate * numerical_gradient(q, lengths, target)
        if joint_limits is not None:
            q = np.clip(q, lo, hi)
    return np.array([_wrap(a) for a in best])
