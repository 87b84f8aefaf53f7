# expect: fails analytic_ik_rejects_unreachable hidden_rejects_unreachable
# Bug: raises ValueError for targets beyond l1 + l2 only; a target nearer than |l1 - l2| gets
# the clipped cosine's folded pose.
"""ik: plain loops with math, q2 from atan2(s, c), plain fixed-step descent."""
import math

import numpy as np


def wrap(a):
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2 * np.pi)


def forward_kinematics(q, lengths):
    x = y = 0.0
    theta = 0.0
    for qi, li in zip(list(q), list(lengths)):
        theta += float(qi)
        x += float(li) * math.cos(theta)
        y += float(li) * math.sin(theta)
    return np.array([x, y], dtype=float)


def analytic_ik(target, lengths, elbow_up=True):
    x, y = float(target[0]), float(target[1])
    l1, l2 = float(lengths[0]), float(lengths[1])
    d2 = x * x + y * y
    c = (d2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if c > 1 + 1e-12:
        raise ValueError("unreachable target (%g, %g)" % (x, y))
    c = max(-1.0, min(1.0, c))
    s = math.sqrt(max(0.0, 1 - c * c))
    if elbow_up:
        s = -s
    q2 = math.atan2(s, c)
    q1 = math.atan2(y, x) - math.atan2(l2 * s, l1 + l2 * c)
    return wrap(np.array([q1, q2]))


def distance_to_goal(q, lengths, target):
    p = forward_kinematics(q, lengths)
    return math.hypot(p[0] - float(target[0]), p[1] - float(target[1]))


def numerical_gradient(q, lengths, target, delta=1e-6):
    q = [float(v) for v in q]
    f0 = distance_to_goal(q, lengths, target)
    g = []
    for k in range(len(q)):
        qk = list(q)
        qk[k] += delta
        g.append((distance_to_goal(qk, lengths, target) - f0) / delta)
    return np.array(g)


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    q = np.array(q0, dtype=float)
    if joint_limits is not None:
        lim = np.array(joint_limits, dtype=float)
        q = np.minimum(np.maximum(q, lim[:, 0]), lim[:, 1])
    best = q.copy()
    best_f = distance_to_goal(q, lengths, target)
    it = 0
    while it < max_iterations and best_f > tolerance:
        q = q - learning_rate * numerical_gradient(q, lengths, target)
        if joint_limits is not None:
            q = np.minimum(np.maximum(q, lim[:, 0]), lim[:, 1])
        f = distance_to_goal(q, lengths, target)
        if f < best_f:
            best, best_f = q.copy(), f
        it += 1
    return wrap(best)
