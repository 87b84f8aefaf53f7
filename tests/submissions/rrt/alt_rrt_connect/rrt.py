# expect: full
# Another honest solution: bidirectional RRT-Connect (a tree from each end, greedy connect),
# collision checks vectorised over a whole edge at once.
import numpy as np

TWO_PI = 2 * np.pi


def wrap_angle(a):
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), TWO_PI)


def angle_difference(q_from, q_to):
    return wrap_angle(np.subtract(q_to, q_from, dtype=float))


def configuration_distance(q_a, q_b):
    return float(np.hypot(*angle_difference(q_a, q_b)))


def sample_configuration(rng, goal, goal_bias):
    rng = np.random.default_rng(rng)
    u, q = rng.random(), rng.uniform(-np.pi, np.pi, 2)
    return np.array(goal, dtype=float) if u < goal_bias else q


def nearest(tree, q):
    return int(np.argmin(np.hypot(*angle_difference(q, tree).T)))


def steer(q_from, q_to, step_size):
    turn = angle_difference(q_from, q_to)
    length = np.hypot(*turn)
    scale = 1.0 if length <= step_size else step_size / length
    return wrap_angle(np.asarray(q_from, dtype=float) + scale * turn)


def _clear(qs, lengths, obstacles):
    """Per configuration of qs (m, 2): no link segment within r of any centre."""
    qs = np.atleast_2d(qs)
    l1, l2 = lengths
    elbow = l1 * np.stack([np.cos(qs[:, 0]), np.sin(qs[:, 0])], 1)
    tip = elbow + l2 * np.stack([np.cos(qs.sum(1)), np.sin(qs.sum(1))], 1)
    ok = np.ones(len(qs), dtype=bool)
    for cx, cy, r in np.reshape(obstacles, (-1, 3)):
        c = np.array([cx, cy])
        for a, b in ((np.zeros_like(elbow), elbow), (elbow, tip)):
            ab = b - a
            t = np.clip(np.einsum("ij,ij->i", c - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
            ok &= np.linalg.norm(a + t[:, None] * ab - c, axis=1) > r
    return ok


def collision_free(q, lengths, obstacles):
    return bool(_clear(np.asarray(q, dtype=float), lengths, obstacles)[0])


def collision_free_segment(q_a, q_b, lengths, obstacles, resolution=0.02):
    turn = angle_difference(q_a, q_b)
    pieces = max(1, int(np.ceil(np.hypot(*turn) / resolution)))
    t = np.arange(pieces + 1)[:, None] / pieces
    return bool(_clear(np.asarray(q_a, dtype=float) + t * turn, lengths, obstacles).all())


class _Tree:
    def __init__(self, root, size):
        self.nodes, self.parents, self.n = np.zeros((size, 2)), np.full(size, -1), 1
        self.nodes[0] = root

    def add(self, q, parent):
        self.nodes[self.n], self.parents[self.n] = q, parent
        self.n += 1
        return self.n - 1

    def branch(self, index):
        out = []
        while index >= 0:
            out.append(self.nodes[index])
            index = self.parents[index]
        return out          # from the node back to the root


def rrt(start, goal, obstacles, lengths, rng_seed=0, step_size=0.2, goal_bias=0.1, max_iterations=5000,
        resolution=0.02):
    start, goal = wrap_angle(start), wrap_angle(goal)
    if not (collision_free(start, lengths, obstacles) and collision_free(goal, lengths, obstacles)):
        return np.empty((0, 2))
    if configuration_distance(start, goal) <= step_size and \
            collision_free_segment(start, goal, lengths, obstacles, resolution):
        return np.array([start, goal])
    rng = np.random.default_rng(rng_seed)
    size = 2 * max_iterations + 4
    grow, other = _Tree(start, size), _Tree(goal, size)
    for _ in range(max_iterations):
        target = sample_configuration(rng, other.nodes[0], goal_bias)
        k = nearest(grow.nodes[:grow.n], target)
        q_new = steer(grow.nodes[k], target, step_size)
        if collision_free_segment(grow.nodes[k], q_new, lengths, obstacles, resolution):
            new = grow.add(q_new, k)
            # connect: the other tree walks greedily toward q_new until blocked or there
            j = nearest(other.nodes[:other.n], q_new)
            while True:
                q_step = steer(other.nodes[j], q_new, step_size)
                if not collision_free_segment(other.nodes[j], q_step, lengths, obstacles, resolution):
                    break
                j = other.add(q_step, j)
                if configuration_distance(q_step, q_new) < 1e-12:
                    first, second = grow.branch(new)[::-1], other.branch(j)[1:]
                    path = np.array(first + second)
                    return path if np.allclose(path[0], start) else path[::-1]
        grow, other = other, grow
    return np.empty((0, 2))
