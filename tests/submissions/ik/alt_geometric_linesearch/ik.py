# expect: full
# Another honest solution: geometric IK (angles of the triangle) and descent with a line search.
import numpy as np


def forward_kinematics(q, lengths):
    q, lengths = np.asarray(q, float), np.asarray(lengths, float)
    angles = np.cumsum(q)
    return np.array([lengths @ np.cos(angles), lengths @ np.sin(angles)])


def _wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


def analytic_ik(target, lengths, elbow_up=True):
    x, y = map(float, target)
    a, b = map(float, lengths)
    c = np.hypot(x, y)
    if not abs(a - b) <= c <= a + b:
        raise ValueError(f"{target} is out of reach")
    # interior angle at the base (alpha) and at the elbow (gamma) of the triangle a, b, c
    alpha = np.arccos(np.clip((a * a + c * c - b * b) / (2 * a * c), -1, 1)) if c > 0 else 0.0
    gamma = np.arccos(np.clip((a * a + b * b - c * c) / (2 * a * b), -1, 1))
    bearing = np.arctan2(y, x)
    if elbow_up:     # elbow counter-clockwise of the line, so the forearm turns clockwise
        q = [bearing + alpha, -(np.pi - gamma)]
    else:
        q = [bearing - alpha, np.pi - gamma]
    out = _wrap(np.array(q))
    if out[1] == -np.pi:
        out[1] = np.pi
    return out


def distance_to_goal(q, lengths, target):
    return float(np.linalg.norm(forward_kinematics(q, lengths) - np.asarray(target, float)))


def numerical_gradient(q, lengths, target, delta=1e-6):
    q = np.asarray(q, float)
    f = distance_to_goal(q, lengths, target)
    steps = q + delta * np.eye(len(q))
    return np.array([(distance_to_goal(s, lengths, target) - f) / delta for s in steps])


def gradient_descent_ik(target, lengths, q0, joint_limits=None, learning_rate=0.1,
                        tolerance=1e-4, max_iterations=5000):
    lo, hi = (np.full(len(q0), -np.inf), np.full(len(q0), np.inf)) if joint_limits is None \
        else np.asarray(joint_limits, float).T
    q = np.clip(np.asarray(q0, float), lo, hi)
    f = distance_to_goal(q, lengths, target)
    for _ in range(max_iterations):
        if f <= tolerance:
            break
        g = numerical_gradient(q, lengths, target)
        step = learning_rate * 4
        while step > 1e-10:   # backtracking: halve until the distance decreases
            trial = np.clip(q - step * g, lo, hi)
            f_trial = distance_to_goal(trial, lengths, target)
            if f_trial < f:
                q, f = trial, f_trial
                break
            step /= 2
        else:
            break
    return _wrap(q)
