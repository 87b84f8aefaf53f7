"""The grader's own geometry for lab rrt, independent of the reference solution.

* The torus: turn(a, b) = wrap(b - a) per joint; distance = |turn|; an edge is the shortest
  turn from a to b, interpolated linearly in the turn.
* Clearance of the arm at a configuration: min over both link segments and every circle of
  (distance from the centre to the segment) - r, in metres; negative is penetration. Exact,
  vectorised over any number of configurations.
* Solvability: an occupancy grid of the torus at cell centres q = -pi + (i + 0.5) 2 pi / n,
  free where the clearance is at least a margin, and its 4-connected components with or
  without the wrap-around (BFS). Between neighbouring cell centres the clearance changes by at
  most (l1 + l2) |dq1| + l2 |dq2| (no point of the arm is farther than l1 + l2 from the base),
  so a margin above that bound makes every chain of free cells a collision-free path.
"""
from collections import deque

import numpy as np

from autograder.scenario import Memo

TWO_PI = 2 * np.pi


def wrap(angle):
    """To (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), TWO_PI)


def turn(q_from, q_to):
    """The shortest signed turn of each joint, (..., 2)."""
    return wrap(np.asarray(q_to, dtype=float) - np.asarray(q_from, dtype=float))


def torus_distance(q_a, q_b):
    return np.linalg.norm(turn(q_a, q_b), axis=-1)


def edge_configurations(q_a, q_b, max_step):
    """Configurations along the shortest turn from q_a to q_b, at most max_step apart, both ends."""
    delta = turn(q_a, q_b)
    count = max(1, int(np.ceil(np.linalg.norm(delta) / max_step)))
    t = np.linspace(0.0, 1.0, count + 1)[:, None]
    return wrap(np.asarray(q_a, dtype=float) + t * delta)


def path_configurations(path, max_step):
    """Every configuration along a path's edges, at most max_step apart: (m, 2)."""
    path = np.asarray(path, dtype=float)
    if len(path) < 2:
        return path.reshape(-1, 2)
    pieces = [edge_configurations(a, b, max_step)[:-1] for a, b in zip(path[:-1], path[1:])]
    return np.vstack(pieces + [path[-1:]])


def arm_points(q, lengths):
    """Elbow and tip of the arm at configurations q (..., 2): two arrays (..., 2)."""
    q = np.asarray(q, dtype=float)
    l1, l2 = (float(v) for v in lengths)
    q1, q12 = q[..., 0], q[..., 0] + q[..., 1]
    elbow = l1 * np.stack([np.cos(q1), np.sin(q1)], axis=-1)
    tip = elbow + l2 * np.stack([np.cos(q12), np.sin(q12)], axis=-1)
    return elbow, tip


def segment_clearance(a, b, circles):
    """(distance from each circle's centre to the segment a-b) - r: (..., k) for a, b (..., 2)."""
    # x and y apart: the same sums as over a last axis of 2, without the (..., k, 2) temporaries
    cx, cy, radii = circles[:, 0], circles[:, 1], circles[:, 2]
    ax, ay = a[..., 0, None], a[..., 1, None]
    abx, aby = b[..., 0, None] - ax, b[..., 1, None] - ay
    t = np.clip(((cx - ax) * abx + (cy - ay) * aby) / np.maximum(abx * abx + aby * aby, 1e-300), 0.0, 1.0)
    dx, dy = ax + t * abx - cx, ay + t * aby - cy
    return np.sqrt(dx * dx + dy * dy) - radii


def link_clearances(q, lengths, circles):
    """(clearance of link 1, clearance of link 2), each (...): min over the circles."""
    circles = np.asarray(circles, dtype=float).reshape(-1, 3)
    elbow, tip = arm_points(q, lengths)
    if len(circles) == 0:
        inf = np.full(elbow.shape[:-1], np.inf)
        return inf, inf
    base = np.zeros_like(elbow)
    return (segment_clearance(base, elbow, circles).min(axis=-1),
            segment_clearance(elbow, tip, circles).min(axis=-1))


def clearance(q, lengths, circles):
    """The arm's clearance (m) at each configuration of q (..., 2); negative: penetration."""
    link1, link2 = link_clearances(q, lengths, circles)
    return np.minimum(link1, link2)


def cell_centres(n):
    return -np.pi + (np.arange(n) + 0.5) * TWO_PI / n


_GRIDS = Memo(16)   # (lengths, circles, n, margin) -> free grid: see free_grid


def free_grid(lengths, circles, n, margin):
    """(n, n) bool, row i = q1, column j = q2: True where the clearance is at least margin.

    A scene's grid is computed once per grading process (the 16 most recent are kept): public
    scenes, their checks and their pictures ask for the same grids for every submission."""
    key = (np.asarray(lengths, dtype=float).tobytes(), np.asarray(circles, dtype=float).tobytes(), int(n),
           float(margin))
    return _GRIDS.get(key, lambda: _free_grid(lengths, circles, n, margin)).copy()


def _free_grid(lengths, circles, n, margin):
    c = cell_centres(n)
    q = np.stack(np.meshgrid(c, c, indexing="ij"), axis=-1)
    return clearance(q, lengths, circles) >= margin


def safe_margin(lengths, n, slack=0.02):
    """A clearance that keeps the straight move between neighbouring free cells collision free."""
    l1, l2 = (float(v) for v in lengths)
    return (l1 + l2) * TWO_PI / n + slack


def cell_of(q, n):
    """The grid cell (i, j) holding configuration q."""
    index = np.floor((wrap(q) + np.pi) / TWO_PI * n).astype(int) % n
    return int(index[0]), int(index[1])


def _neighbours(cell, shape, wrap_around):
    n1, n2 = shape
    i, j = cell
    for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
        if wrap_around:
            yield a % n1, b % n2
        elif 0 <= a < n1 and 0 <= b < n2:
            yield a, b


def components(free, wrap_around=True):
    """Labels of the 4-connected components of the free cells (-1 for occupied), by BFS."""
    # nested lists, not numpy scalar indexing: the search visits every free cell
    cells, marks = np.asarray(free, dtype=bool).tolist(), np.full(free.shape, -1, dtype=int).tolist()
    label = 0
    for i, j in zip(*np.nonzero(free)):
        if marks[i][j] >= 0:
            continue
        marks[i][j] = label
        queue = deque([(int(i), int(j))])
        while queue:
            for a, b in _neighbours(queue.popleft(), free.shape, wrap_around):
                if cells[a][b] and marks[a][b] < 0:
                    marks[a][b] = label
                    queue.append((a, b))
        label += 1
    return np.array(marks, dtype=int).reshape(free.shape)


def steps_between(free, q_a, q_b, wrap_around=True):
    """The fewest 4-connected moves between the cells of q_a and q_b (None if unconnected)."""
    n = free.shape[0]
    start, goal = cell_of(q_a, n), cell_of(q_b, n)
    if not (free[start] and free[goal]):
        return None
    steps = {start: 0}
    queue = deque([start])
    cells = np.asarray(free, dtype=bool).tolist()
    while queue:
        cell = queue.popleft()
        if cell == goal:
            return steps[cell]
        for other in _neighbours(cell, free.shape, wrap_around):
            if cells[other[0]][other[1]] and other not in steps:
                steps[other] = steps[cell] + 1
                queue.append(other)
    return None


def connected(labels, q_a, q_b):
    """True when both configurations' cells are free and in the same component."""
    n = labels.shape[0]
    a, b = labels[cell_of(q_a, n)], labels[cell_of(q_b, n)]
    return bool(a >= 0 and a == b)
