# expect: fails angles_wrap_around nearest_uses_the_torus steer_moves_one_step rrt_goes_round_the_back
# Bug: angles are treated as plain numbers: the C-space is a square with walls at +-pi.
import math

import numpy as np


def wrap_angle(a):
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2 * np.pi)


def angle_difference(q_from, q_to):
    return np.asarray(q_to, dtype=float) - np.asarray(q_from, dtype=float)


def configuration_distance(q_a, q_b):
    return float(np.linalg.norm(angle_difference(q_a, q_b)))


def sample_configuration(rng, goal, goal_bias):
    rng = np.random.default_rng(rng)
    if rng.random() < goal_bias:
        return np.array(goal, dtype=float)
    return rng.uniform(-np.pi, np.pi, 2)


def nearest(tree, q):
    d = np.asarray(tree, dtype=float) - np.asarray(q, dtype=float)
    return int(np.argmin((d ** 2).sum(axis=1)))


def steer(q_from, q_to, step_size):
    d = angle_difference(q_from, q_to)
    n = np.linalg.norm(d)
    if n <= step_size:
        return wrap_angle(q_to)
    return wrap_angle(np.asarray(q_from, dtype=float) + d * step_size / n)


def _segment_distance(a, b, c):
    ab = b - a
    t = np.clip(np.dot(c - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return np.linalg.norm(a + t * ab - c)


def collision_free(q, lengths, obstacles):
    l1, l2 = lengths
    elbow = l1 * np.array([np.cos(q[0]), np.sin(q[0])])
    tip = elbow + l2 * np.array([np.cos(q[0] + q[1]), np.sin(q[0] + q[1])])
    for cx, cy, r in obstacles:
        c = np.array([cx, cy])
        if _segment_distance(np.zeros(2), elbow, c) <= r or _segment_distance(elbow, tip, c) <= r:
            return False
    return True


def _point_segment_distance(ax, ay, bx, by, cx, cy):
    abx, aby = bx - ax, by - ay
    t = min(1.0, max(0.0, ((cx - ax) * abx + (cy - ay) * aby) / (abx * abx + aby * aby)))
    return math.hypot(ax + t * abx - cx, ay + t * aby - cy)


def collision_free_segment(q_a, q_b, lengths, obstacles, resolution=0.02):
    # Plain floats, pose by pose: with walls at +-pi this RRT often runs all its iterations.
    (a0, a1), (d0, d1) = (float(v) for v in q_a), (float(v) for v in angle_difference(q_a, q_b))
    k = max(1, math.ceil(math.hypot(d0, d1) / resolution))
    l1, l2 = (float(v) for v in lengths)
    circles = [(float(cx), float(cy), float(r)) for cx, cy, r in obstacles]
    for i in range(k + 1):
        q0, q1 = a0 + i / k * d0, a1 + i / k * d1
        ex, ey = l1 * math.cos(q0), l1 * math.sin(q0)
        tx, ty = ex + l2 * math.cos(q0 + q1), ey + l2 * math.sin(q0 + q1)
        for cx, cy, r in circles:
            if _point_segment_distance(0.0, 0.0, ex, ey, cx, cy) <= r or \
                    _point_segment_distance(ex, ey, tx, ty, cx, cy) <= r:
                return False
    return True


def rrt(start, goal, obstacles, lengths, rng_seed=0, step_size=0.2, goal_bias=0.1, max_iterations=5000,
        resolution=0.02):
    start, goal = wrap_angle(start), wrap_angle(goal)
    if not collision_free(start, lengths, obstacles) or not collision_free(goal, lengths, obstacles):
        return np.empty((0, 2))
    rng = np.random.default_rng(rng_seed)
    tree, parent, n = np.zeros((max_iterations + 2, 2)), [-1], 1
    tree[0] = start
    for _ in range(max_iterations):
        q_rand = sample_configuration(rng, goal, goal_bias)
        k = nearest(tree[:n], q_rand)
        q_new = steer(tree[k], q_rand, step_size)
        if not collision_free_segment(tree[k], q_new, lengths, obstacles, resolution):
            continue
        tree[n], n = q_new, n + 1
        parent.append(k)
        near_goal = configuration_distance(q_new, goal)
        if near_goal <= step_size and collision_free_segment(q_new, goal, lengths, obstacles, resolution):
            if near_goal > 0:
                tree[n], n = goal, n + 1
                parent.append(n - 2)
            path, i = [], n - 1
            while i >= 0:
                path.append(tree[i])
                i = parent[i]
            return np.array(path[::-1])
    return np.empty((0, 2))
