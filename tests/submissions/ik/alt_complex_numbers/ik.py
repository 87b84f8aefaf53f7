# expect: full
# Another honest solution: complex numbers for kinematics, a decaying fixed step for descent.
import cmath
import math

import numpy as np


def forward_kinematics(q, lengths):
    z, heading = 0j, 0.0
    for angle, length in zip(q, lengths):
        heading += float(angle)
        z += float(length) * cmath.exp(1j * heading)
    return np.array([z.real, z.imag])


def analytic_ik(target, lengths, elbow_up=True):
    t = complex(float(target[0]), float(target[1]))
    l1, l2 = float(lengths[0]), float(lengths[1])
    r = abs(t)
    if r > l1 + l2 or r < abs(l1 - l2):
        raise ValueError("unreachable target")
    q2 = math.acos(max(-1.0, min(1.0, (r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2))))
    q2 = -q2 if elbow_up else q2
    q1 = cmath.phase(t) - cmath.phase(complex(l1 + l2 * math.cos(q2), l2 * math.sin(q2)))
    q1 = cmath.phase(cmath.exp(1j * q1))
    return np.array([q1 if q1 != -math.pi else math.pi, q2])


def distance_to_goal(q, lengths, target):
    x, y = forward_kinematics(q, lengths)
    return math.dist((x, y), (float(target[0]), float(target[1])))


def numerical_gradient(q, lengths, target, delta=1e-6):
    base = distance_to_goal(q, lengths, target)
    out = np.empty(len(q))
    for k in range(len(q)):
        moved = np.array(q, dtype=float)
        moved[k] = moved[k] + delta
        out[k] = (distance_to_goal(moved, lengths, target) - base) / delta
    return out


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    q = np.array(q0, dtype=float)
    limits = None if joint_limits is None else np.array(joint_limits, dtype=float)
    if limits is not None:
        q = np.minimum(np.maximum(q, limits[:, 0]), limits[:, 1])
    best_q, best_f = q.copy(), distance_to_goal(q, lengths, target)
    rate = learning_rate
    for i in range(max_iterations):
        q = q - rate * numerical_gradient(q, lengths, target)
        if limits is not None:
            q = np.minimum(np.maximum(q, limits[:, 0]), limits[:, 1])
        f = distance_to_goal(q, lengths, target)
        if f < best_f:
            best_q, best_f = q.copy(), f
        elif i % 50 == 49:
            rate *= 0.7   # no progress in a while: smaller steps settle the oscillation
        if best_f <= tolerance:
            break
    return np.array([cmath.phase(cmath.exp(1j * a)) for a in best_q])
