"""Lab jacobian, a student's solution with two realistic bugs:
- the feed-forward v_d is forgotten (only the feedback K (p_d - p) drives the arm), so fast
  paths lag behind by about |v_d| / K;
- the damping enters as lambda instead of lambda^2.
"""
import numpy as np


def forward_kinematics(q, lengths):
    angles = np.cumsum(q)
    return np.array([np.dot(lengths, np.cos(angles)), np.dot(lengths, np.sin(angles))])


def jacobian(q, lengths):
    angles = np.cumsum(q)
    n = len(q)
    J = np.zeros((2, n))
    for k in range(n):
        for i in range(k, n):
            J[0, k] += -lengths[i] * np.sin(angles[i])
            J[1, k] += lengths[i] * np.cos(angles[i])
    return J


def resolved_rate(q, lengths, p_desired, v_desired, gain, damping=0.0):
    J = jacobian(q, lengths)
    error = np.array(p_desired) - forward_kinematics(q, lengths)
    v = gain * error                                   # BUG: + v_desired is missing
    J_plus = J.T @ np.linalg.inv(J @ J.T + damping * np.eye(2))   # BUG: damping ** 2
    return J_plus @ v
