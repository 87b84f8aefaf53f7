"""Lab jacobian, a student's solution (correct): built from the joint positions.

Column k of J is the velocity the tool gets when joint k alone turns at 1 rad/s: the
vector r_k from joint k to the tool, turned by 90 degrees, (-r_k,y, r_k,x).
"""
import numpy as np


def joint_positions(q, lengths):
    """(n + 1, 2): base, joints 2..n and the tool."""
    theta = np.cumsum(np.asarray(q, dtype=float))
    steps = np.asarray(lengths, dtype=float)[:, None] * np.column_stack([np.cos(theta), np.sin(theta)])
    return np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])


def forward_kinematics(q, lengths):
    return joint_positions(q, lengths)[-1]


def jacobian(q, lengths):
    points = joint_positions(q, lengths)
    r = points[-1] - points[:-1]          # joint k -> tool, one row per joint
    return np.array([-r[:, 1], r[:, 0]])


def resolved_rate(q, lengths, p_desired, v_desired, gain, damping=0.0):
    J = jacobian(q, lengths)
    p = forward_kinematics(q, lengths)
    v = np.asarray(v_desired, dtype=float) + gain * (np.asarray(p_desired, dtype=float) - p)
    # J^+ v = J^T y with (J J^T + lambda^2 I) y = v: solve instead of inverting
    y = np.linalg.solve(J @ J.T + damping ** 2 * np.eye(2), v)
    return J.T @ y
