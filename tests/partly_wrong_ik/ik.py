"""examples/ik/partly_wrong's two classic bugs, atan instead of atan2 (targets behind the base
go wrong) and gradient descent that ignores the joint limits, in a descent that also stops once
its step stalls (as many students' do) instead of running out its 5000 iterations on every
out-of-reach target: the tests that need a partly wrong, raising ik submission graded by a
platform (a cluster, nbgrader, Gradescope, a browser) grade this one, at a fraction of the cost."""
import numpy as np


def forward_kinematics(q, lengths):
    theta = np.cumsum(q)
    return np.array([np.sum(np.multiply(lengths, np.cos(theta))), np.sum(np.multiply(lengths, np.sin(theta)))])


def analytic_ik(target, lengths, elbow_up=True):
    x, y = target
    l1, l2 = lengths
    r = np.hypot(x, y)
    if r > l1 + l2 or r < abs(l1 - l2):
        raise ValueError("unreachable")
    q2 = np.arccos(np.clip((r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1, 1))
    if elbow_up:
        q2 = -q2
    q1 = np.arctan(y / x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))   # bug: atan
    return np.array([(q1 + np.pi) % (2 * np.pi) - np.pi, q2])


def distance_to_goal(q, lengths, target):
    return float(np.linalg.norm(forward_kinematics(q, lengths) - np.asarray(target)))


def numerical_gradient(q, lengths, target, delta=1e-6):
    q = np.asarray(q, dtype=float)
    f0 = distance_to_goal(q, lengths, target)
    return np.array([(distance_to_goal(q + delta * e, lengths, target) - f0) / delta for e in np.eye(len(q))])


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    q = np.asarray(q0, dtype=float)
    for _ in range(max_iterations):           # bug: joint_limits never used
        if distance_to_goal(q, lengths, target) <= tolerance:
            break
        step = learning_rate * numerical_gradient(q, lengths, target)
        if np.max(np.abs(step), initial=0.0) < 1e-9:   # stalled: no better point to come
            break
        q = q - step
    return (q + np.pi) % (2 * np.pi) - np.pi
