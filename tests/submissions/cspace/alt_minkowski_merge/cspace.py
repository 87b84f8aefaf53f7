# expect: full
# alternative correct: Minkowski sum by merging edges by angle, complex numbers, heap-free Dijkstra, diagonals first
import math

import numpy as np


def _edges_by_angle(polygon):
    """Start at the lowest (then leftmost) vertex; edges of a CCW polygon then turn by increasing angle."""
    p = [tuple(map(float, v)) for v in polygon]
    k = min(range(len(p)), key=lambda i: (p[i][1], p[i][0]))
    p = p[k:] + p[:k]
    return p[0], [(p[(i + 1) % len(p)][0] - p[i][0], p[(i + 1) % len(p)][1] - p[i][1]) for i in range(len(p))]


def minkowski(a, b):
    (ax, ay), ea = _edges_by_angle(a)
    (bx, by), eb = _edges_by_angle(b)
    angle = lambda e: math.atan2(e[1], e[0]) % (2 * math.pi)
    edges = sorted(ea + eb, key=angle)
    x, y = ax + bx, ay + by
    out = []
    for dx, dy in edges:
        out.append((x, y))
        x, y = x + dx, y + dy
    return out


def _inside(polygon, px, py):
    """Convex polygon, CCW: on the left of (or on) every edge."""
    result = np.ones(px.shape, dtype=bool)
    k = len(polygon)
    for i in range(k):
        (x0, y0), (x1, y1) = polygon[i], polygon[(i + 1) % k]
        result &= (x1 - x0) * (py - y0) - (y1 - y0) * (px - x0) >= -1e-12
    return result


def translating_cspace(robot, obstacles, bounds, resolution):
    xmin, xmax, ymin, ymax = bounds
    nx, ny = round((xmax - xmin) / resolution), round((ymax - ymin) / resolution)
    j, i = np.arange(nx), np.arange(ny)
    px = np.tile(xmin + (j + 0.5) * resolution, (ny, 1))
    py = np.tile((ymin + (i + 0.5) * resolution)[:, None], (1, nx))
    flipped = [(-x, -y) for x, y in robot]
    grid = np.full((ny, nx), False)
    for obstacle in obstacles:
        grid = grid | _inside(minkowski(obstacle, flipped), px, py)
    return grid


def arm_cspace(lengths, obstacles, n=180):
    l1, l2 = lengths
    angles = np.linspace(-math.pi, math.pi, n, endpoint=False) + math.pi / n
    z1 = l1 * np.exp(1j * angles)[:, None] * np.ones((1, n))              # elbow, rows q1
    z2 = z1 + l2 * np.exp(1j * (angles[:, None] + angles[None, :]))       # tip
    occupied = np.zeros((n, n), dtype=bool)

    def distance(a, b, c):
        t = np.real((c - a) * np.conj(b - a)) / np.abs(b - a) ** 2
        return np.abs(a + np.clip(t, 0, 1) * (b - a) - c)

    for cx, cy, r in obstacles:
        c = complex(cx, cy)
        occupied |= (distance(0 * z1, z1, c) <= r) | (distance(z1, z2, c) <= r)
    return occupied


def plan(grid, start, goal, wrap=False):
    grid = np.asarray(grid)
    rows, cols = grid.shape
    s, g = (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))
    if grid[s] or grid[g]:
        return []
    moves = [(1, 1, math.sqrt(2)), (-1, -1, math.sqrt(2)), (1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)),
             (0, 1, 1.0), (1, 0, 1.0), (0, -1, 1.0), (-1, 0, 1.0)]

    def ok(i, j):
        if wrap:
            i, j = i % rows, j % cols
        elif not (0 <= i < rows and 0 <= j < cols):
            return None
        return None if grid[i, j] else (i, j)

    dist = {s: 0.0}
    back = {s: None}
    open_set = {s}
    while open_set:
        u = min(open_set, key=lambda c: (dist[c], c))      # no heap: a plain minimum each time
        open_set.remove(u)
        if u == g:
            break
        for di, dj, w in moves:
            v = ok(u[0] + di, u[1] + dj)
            if v is None or (di and dj and (ok(u[0] + di, u[1]) is None or ok(u[0], u[1] + dj) is None)):
                continue
            if dist[u] + w < dist.get(v, math.inf) - 1e-12:
                dist[v] = dist[u] + w
                back[v] = u
                open_set.add(v)
    if g not in back:
        return []
    out = [g]
    while back[out[-1]] is not None:
        out.append(back[out[-1]])
    return list(reversed(out))
