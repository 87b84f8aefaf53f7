# expect: full
# Alternative correct: plain loops with math, left form (J^T J + lambda^2 I)^-1 J^T when damped, lstsq (minimum norm) when not.
import math

import numpy as np


def forward_kinematics(q, lengths):
    x = y = angle = 0.0
    for qi, li in zip(q, lengths):
        angle += float(qi)
        x += float(li) * math.cos(angle)
        y += float(li) * math.sin(angle)
    return np.array([x, y])


def jacobian(q, lengths):
    n = len(q)
    angles = []
    total = 0.0
    for qi in q:
        total += float(qi)
        angles.append(total)
    J = np.zeros((2, n))
    for k in range(n):
        for i in range(k, n):
            J[0][k] -= float(lengths[i]) * math.sin(angles[i])
            J[1][k] += float(lengths[i]) * math.cos(angles[i])
    return J


def resolved_rate(q, lengths, p_desired, v_desired, gain, damping=0.0):
    J = jacobian(q, lengths)
    p = forward_kinematics(q, lengths)
    v = np.array([float(v_desired[i]) + gain * (float(p_desired[i]) - p[i]) for i in range(2)])
    if damping > 0:
        n = J.shape[1]
        return np.linalg.solve(J.T @ J + damping ** 2 * np.eye(n), J.T @ v)
    qdot, *_ = np.linalg.lstsq(J, v, rcond=None)
    return qdot
