# expect: full
# Alternative correct: geometric Jacobian (z x (tool - joint_k)) and an SVD damped inverse sigma/(sigma^2+lambda^2).
import numpy as np


def _joint_points(q, lengths):
    """Base, every joint, and the tool: (n + 1, 2)."""
    points = [np.zeros(2)]
    heading = 0.0
    for angle, length in zip(q, lengths):
        heading += angle
        points.append(points[-1] + length * np.array([np.cos(heading), np.sin(heading)]))
    return np.array(points)


def forward_kinematics(q, lengths):
    return _joint_points(np.asarray(q, dtype=float), np.asarray(lengths, dtype=float))[-1]


def jacobian(q, lengths):
    points = _joint_points(np.asarray(q, dtype=float), np.asarray(lengths, dtype=float))
    arms = points[-1] - points[:-1]            # from joint k to the tool
    return np.vstack([-arms[:, 1], arms[:, 0]])   # z x r = (-r_y, r_x)


def resolved_rate(q, lengths, p_desired, v_desired, gain, damping=0.0):
    J = jacobian(q, lengths)
    v = np.asarray(v_desired, dtype=float) + gain * (np.asarray(p_desired, dtype=float)
                                                      - forward_kinematics(q, lengths))
    U, sigma, Vt = np.linalg.svd(J, full_matrices=False)
    inverse_sigma = sigma / (sigma ** 2 + damping ** 2)
    return Vt.T @ (inverse_sigma * (U.T @ v))
