# expect: full
# Honest: nearest returns np.argmin's np.int64, collision checks return np.bool_, distances
# np.float64 (numpy scalars must cross to the grader as plain numbers); paths shortcut-smoothed.
"""rrt: vectorised nearest on a preallocated tree, shortcut smoothing re-split into steps."""
import math

import numpy as np


def wrap_angle(angle):
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


def angle_difference(q_from, q_to):
    return wrap_angle(np.asarray(q_to, dtype=float) - np.asarray(q_from, dtype=float))


def configuration_distance(q_a, q_b):
    return np.linalg.norm(angle_difference(q_a, q_b))


def sample_configuration(rng, goal, goal_bias):
    rng = np.random.default_rng(rng)
    u = rng.random()
    q = rng.uniform(-np.pi, np.pi, size=2)
    if u < goal_bias:
        return np.asarray(goal, dtype=float).copy()
    return q


def nearest(tree, q):
    tree = np.asarray(tree, dtype=float).reshape(-1, 2)
    d = wrap_angle(np.asarray(q, dtype=float)[None, :] - tree)
    return np.argmin(np.sum(d * d, axis=1))


def steer(q_from, q_to, step_size):
    diff = angle_difference(q_from, q_to)
    d = float(np.linalg.norm(diff))
    if d <= step_size:
        return wrap_angle(np.asarray(q_to, dtype=float))
    return wrap_angle(np.asarray(q_from, dtype=float) + diff * (step_size / d))


def _link_points(q, lengths):
    q = np.atleast_2d(np.asarray(q, dtype=float))
    l1, l2 = float(lengths[0]), float(lengths[1])
    elbow = np.stack([l1 * np.cos(q[:, 0]), l1 * np.sin(q[:, 0])], axis=1)
    tip = elbow + np.stack([l2 * np.cos(q[:, 0] + q[:, 1]), l2 * np.sin(q[:, 0] + q[:, 1])], axis=1)
    return elbow, tip


def _seg_dist(a, b, c):
    ab = b - a
    L2 = np.sum(ab * ab, axis=1)
    t = np.clip(np.sum((c - a) * ab, axis=1) / np.maximum(L2, 1e-300), 0, 1)
    return np.linalg.norm(a + t[:, None] * ab - c, axis=1)


def _free_many(qs, lengths, obstacles):
    elbow, tip = _link_points(qs, lengths)
    base = np.zeros_like(elbow)
    free = np.ones(len(elbow), dtype=bool)
    for cx, cy, r in np.asarray(obstacles, dtype=float).reshape(-1, 3):
        c = np.array([cx, cy])
        free &= _seg_dist(base, elbow, c) > r
        free &= _seg_dist(elbow, tip, c) > r
    return free


def collision_free(q, lengths, obstacles):
    return _free_many(q, lengths, obstacles)[0]


def collision_free_segment(q_a, q_b, lengths, obstacles, resolution=0.02):
    qa = np.asarray(q_a, dtype=float)
    diff = angle_difference(qa, q_b)
    k = max(1, int(math.ceil(np.linalg.norm(diff) / resolution)))
    qs = qa[None, :] + np.arange(k + 1)[:, None] / k * diff[None, :]
    return np.all(_free_many(qs, lengths, obstacles))


def _resplit(a, b, step_size):
    diff = angle_difference(a, b)
    k = max(1, int(math.ceil(np.linalg.norm(diff) / step_size * (1 + 1e-9))))
    return [wrap_angle(a + i / k * diff) for i in range(1, k + 1)]


def _smooth(path, lengths, obstacles, step_size, resolution):
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not collision_free_segment(path[i], path[j], lengths, obstacles, resolution):
            j -= 1
        if j == i + 1:
            out.append(path[j])
        else:
            out.extend(_resplit(path[i], path[j], step_size))
        i = j
    out[-1] = path[-1]
    return np.array(out)


def rrt(start, goal, obstacles, lengths, rng_seed=0, step_size=0.2, goal_bias=0.1,
        max_iterations=5000, resolution=0.02):
    start = wrap_angle(np.asarray(start, dtype=float))
    goal = wrap_angle(np.asarray(goal, dtype=float))
    if not collision_free(start, lengths, obstacles) or not collision_free(goal, lengths, obstacles):
        return np.empty((0, 2))
    rng = np.random.default_rng(rng_seed)
    tree = np.empty((max_iterations + 2, 2))
    parent = np.full(max_iterations + 2, -1, dtype=int)
    tree[0] = start
    n = 1
    for _ in range(max_iterations):
        q_rand = sample_configuration(rng, goal, goal_bias)
        k = nearest(tree[:n], q_rand)
        q_new = steer(tree[k], q_rand, step_size)
        if not collision_free_segment(tree[k], q_new, lengths, obstacles, resolution):
            continue
        tree[n], parent[n] = q_new, k
        n += 1
        if configuration_distance(q_new, goal) <= step_size and \
                collision_free_segment(q_new, goal, lengths, obstacles, resolution):
            tree[n], parent[n] = goal, n - 1
            idx = n
            n += 1
            path = []
            while idx >= 0:
                path.append(tree[idx].copy())
                idx = parent[idx]
            path = path[::-1]
            return _smooth(path, lengths, obstacles, step_size, resolution)
    return np.empty((0, 2))
