# expect: full
# Another honest solution in plain Python (math, tuples), with greedy shortcut smoothing of the
# path, long shortcuts split back into steps of at most step_size.
import math
import random


def wrap_angle(a):
    return math.pi - math.fmod(math.fmod(math.pi - a, 2 * math.pi) + 2 * math.pi, 2 * math.pi)


def angle_difference(q_from, q_to):
    return [wrap_angle(float(b) - float(a)) for a, b in zip(q_from, q_to)]


def configuration_distance(q_a, q_b):
    return math.hypot(*angle_difference(q_a, q_b))


def sample_configuration(rng, goal, goal_bias):
    if not isinstance(rng, random.Random):
        rng = random.Random(int(rng))
    if rng.random() < goal_bias:
        return [float(v) for v in goal]
    return [rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi)]


def nearest(tree, q):
    best, best_d = 0, math.inf
    for i, node in enumerate(tree):
        d = configuration_distance(node, q)
        if d < best_d:
            best, best_d = i, d
    return best


def steer(q_from, q_to, step_size):
    turn = angle_difference(q_from, q_to)
    d = math.hypot(*turn)
    s = 1.0 if d <= step_size else step_size / d
    return [wrap_angle(float(a) + s * t) for a, t in zip(q_from, turn)]


def _to_segment(ax, ay, bx, by, cx, cy):
    dx, dy = bx - ax, by - ay
    t = max(0.0, min(1.0, ((cx - ax) * dx + (cy - ay) * dy) / (dx * dx + dy * dy)))
    return math.hypot(ax + t * dx - cx, ay + t * dy - cy)


def collision_free(q, lengths, obstacles):
    l1, l2 = (float(v) for v in lengths)
    ex, ey = l1 * math.cos(q[0]), l1 * math.sin(q[0])
    tx, ty = ex + l2 * math.cos(q[0] + q[1]), ey + l2 * math.sin(q[0] + q[1])
    for cx, cy, r in obstacles:
        if _to_segment(0.0, 0.0, ex, ey, cx, cy) <= r or _to_segment(ex, ey, tx, ty, cx, cy) <= r:
            return False
    return True


def collision_free_segment(q_a, q_b, lengths, obstacles, resolution=0.02):
    turn = angle_difference(q_a, q_b)
    k = max(1, math.ceil(math.hypot(*turn) / resolution))
    return all(collision_free([q_a[0] + i / k * turn[0], q_a[1] + i / k * turn[1]], lengths, obstacles)
               for i in range(k + 1))


def _split(a, b, step_size):
    """Configurations from a (excluded) to b (included), at most step_size apart."""
    turn = angle_difference(a, b)
    k = max(1, math.ceil(math.hypot(*turn) / step_size * (1 + 1e-9)))
    return [[wrap_angle(a[0] + i / k * turn[0]), wrap_angle(a[1] + i / k * turn[1])] for i in range(1, k + 1)]


def rrt(start, goal, obstacles, lengths, rng_seed=0, step_size=0.2, goal_bias=0.1, max_iterations=5000,
        resolution=0.02):
    start = [wrap_angle(float(v)) for v in start]
    goal = [wrap_angle(float(v)) for v in goal]
    obstacles = [tuple(float(v) for v in o) for o in obstacles]
    if not (collision_free(start, lengths, obstacles) and collision_free(goal, lengths, obstacles)):
        return []
    rng = random.Random(rng_seed)
    nodes, parents = [start], [-1]
    found = None
    for _ in range(max_iterations + 1):
        last = nodes[-1]
        if configuration_distance(last, goal) <= step_size and \
                collision_free_segment(last, goal, lengths, obstacles, resolution):
            nodes.append(goal)
            parents.append(len(nodes) - 2)
            found = len(nodes) - 1
            break
        q_rand = sample_configuration(rng, goal, goal_bias)
        k = nearest(nodes, q_rand)
        q_new = steer(nodes[k], q_rand, step_size)
        if collision_free_segment(nodes[k], q_new, lengths, obstacles, resolution):
            nodes.append(q_new)
            parents.append(k)
    if found is None:
        return []
    path = []
    while found >= 0:
        path.append(nodes[found])
        found = parents[found]
    path.reverse()
    # greedy shortcuts: from each kept configuration, jump to the farthest one in free sight
    smooth, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not collision_free_segment(path[i], path[j], lengths, obstacles, resolution):
            j -= 1
        smooth += _split(path[i], path[j], step_size)
        i = j
    return smooth
