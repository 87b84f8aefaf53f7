"""Lab jacobian, a student's solution that crashes: it inverts J directly, which only works
for a square J (2 links) and raises numpy.linalg.LinAlgError for a 3-link arm; near the
stretched pose it also divides by a vanishing determinant (the damping is never used)."""
import numpy as np


def forward_kinematics(q, lengths):
    x = y = angle = 0.0
    for qi, li in zip(q, lengths):
        angle += qi
        x += li * np.cos(angle)
        y += li * np.sin(angle)
    return np.array([x, y])


def jacobian(q, lengths):
    n = len(q)
    J = np.zeros((2, n))
    angle = np.cumsum(q)
    for k in range(n):
        J[0, k] = -sum(lengths[i] * np.sin(angle[i]) for i in range(k, n))
        J[1, k] = sum(lengths[i] * np.cos(angle[i]) for i in range(k, n))
    return J


def resolved_rate(q, lengths, p_desired, v_desired, gain, damping=0.0):
    J = jacobian(q, lengths)
    v = np.array(v_desired) + gain * (np.array(p_desired) - forward_kinematics(q, lengths))
    if abs(np.linalg.det(J)) < 1e-3:
        raise ZeroDivisionError("the arm is singular")
    return np.linalg.inv(J) @ v
