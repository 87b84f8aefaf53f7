# expect: fails rrt_goes_round_the_back hidden_rrt_paths
# Bug: rrt() adds a node when the node itself is free (collision_free), not the edge to it
# (collision_free_segment, which is right): the tree jumps thin pillars.
"""rrt with plain lists and loops."""
import math

import numpy as np


def wrap_angle(angle):
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


def angle_difference(q_from, q_to):
    return np.array([float(wrap_angle(float(b) - float(a))) for a, b in zip(q_from, q_to)])


def configuration_distance(q_a, q_b):
    d = angle_difference(q_a, q_b)
    return math.hypot(d[0], d[1])


def sample_configuration(rng, goal, goal_bias):
    rng = np.random.default_rng(rng)
    if rng.random() < goal_bias:
        return np.array([float(goal[0]), float(goal[1])])
    return np.array([rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi)])


def nearest(tree, q):
    best, best_d = 0, float("inf")
    for i, node in enumerate(tree):
        d = configuration_distance(node, q)
        if d < best_d:
            best, best_d = i, d
    return best


def steer(q_from, q_to, step_size):
    diff = angle_difference(q_from, q_to)
    d = math.hypot(diff[0], diff[1])
    f = 1.0 if d <= step_size else step_size / d
    return wrap_angle(np.array([float(q_from[0]), float(q_from[1])]) + f * diff)


def _dist_point_segment(ax, ay, bx, by, cx, cy):
    dx, dy = bx - ax, by - ay
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((cx - ax) * dx + (cy - ay) * dy) / L2))
    return math.hypot(ax + t * dx - cx, ay + t * dy - cy)


def collision_free(q, lengths, obstacles):
    q1, q2 = float(q[0]), float(q[1])
    l1, l2 = float(lengths[0]), float(lengths[1])
    ex, ey = l1 * math.cos(q1), l1 * math.sin(q1)
    tx, ty = ex + l2 * math.cos(q1 + q2), ey + l2 * math.sin(q1 + q2)
    for cx, cy, r in obstacles:
        cx, cy, r = float(cx), float(cy), float(r)
        if _dist_point_segment(0.0, 0.0, ex, ey, cx, cy) <= r:
            return False
        if _dist_point_segment(ex, ey, tx, ty, cx, cy) <= r:
            return False
    return True


def collision_free_segment(q_a, q_b, lengths, obstacles, resolution=0.02):
    diff = angle_difference(q_a, q_b)
    d = math.hypot(diff[0], diff[1])
    k = max(1, math.ceil(d / resolution))
    for i in range(k + 1):
        q = [float(q_a[0]) + i / k * diff[0], float(q_a[1]) + i / k * diff[1]]
        if not collision_free(q, lengths, obstacles):
            return False
    return True


def rrt(start, goal, obstacles, lengths, rng_seed=0, step_size=0.2, goal_bias=0.1,
        max_iterations=5000, resolution=0.02):
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    if not (collision_free(start, lengths, obstacles) and collision_free(goal, lengths, obstacles)):
        return np.empty((0, 2))
    rng = np.random.default_rng(rng_seed)
    nodes = [wrap_angle(start)]
    parents = [None]
    for _ in range(max_iterations):
        q_rand = sample_configuration(rng, goal, goal_bias)
        i = nearest(nodes, q_rand)
        q_new = steer(nodes[i], q_rand, step_size)
        if collision_free(q_new, lengths, obstacles):
            nodes.append(q_new)
            parents.append(i)
            if configuration_distance(q_new, goal) <= step_size and collision_free_segment(
                    q_new, goal, lengths, obstacles, resolution):
                nodes.append(wrap_angle(goal))
                parents.append(len(nodes) - 2)
                path, j = [], len(nodes) - 1
                while j is not None:
                    path.append(nodes[j])
                    j = parents[j]
                return np.array(path[::-1])
    return np.empty((0, 2))
