# expect: fails jacobian_matches_derivative resolved_rate_matches_formula tracks_fast_circle tracks_line_from_off_path tracks_square_corners
# Bug: link i's term in J uses the cumulative angle of the joint before it (theta_{i-1}), the
# off-by-one of PythonRobotics' n-joint arm Jacobian; forward kinematics is right.
import math

import numpy as np


def forward_kinematics(q, lengths):
    x = y = th = 0.0
    for qi, li in zip(q, lengths):
        th += float(qi)
        x += float(li) * math.cos(th)
        y += float(li) * math.sin(th)
    return np.array([x, y])


def jacobian(q, lengths):
    n = len(q)
    thetas = []
    th = 0.0
    for qi in q:
        th += float(qi)
        thetas.append(th)
    J = np.zeros((2, n))
    for k in range(n):
        for i in range(k, n):
            J[0, k] -= float(lengths[i]) * math.sin(thetas[i - 1] if i > 0 else 0.0)
            J[1, k] += float(lengths[i]) * math.cos(thetas[i - 1] if i > 0 else 0.0)
    return J


def resolved_rate(q, lengths, p_desired, v_desired, gain, damping=0.0):
    J = jacobian(q, lengths)
    p = forward_kinematics(q, lengths)
    v = np.array([float(v_desired[0]), float(v_desired[1])]) + gain * (
        np.array([float(p_desired[0]), float(p_desired[1])]) - p)
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    lam2 = float(damping) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(s ** 2 + lam2 > 0, s / (s ** 2 + lam2), 0.0)
    return Vt.T @ (factor * (U.T @ v))
