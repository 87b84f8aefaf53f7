# expect: full
# Honest: Dijkstra on flat indices whose path cells are np.unravel_index tuples of np.int64;
# C-obstacles by half-plane tests on the Minkowski hull.
"""cspace: Dijkstra on flat indices (np.unravel_index cells), half-plane tests of the C-obstacle."""
import heapq

import numpy as np

SQRT2 = np.sqrt(2.0)


def convex_hull(points):
    pts = np.unique(np.asarray(points, dtype=float), axis=0)   # sorted by x, then y
    if len(pts) < 3:
        return pts

    def chain(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and np.cross(out[-1] - out[-2], p - out[-2]) <= 0:
                out.pop()
            out.append(p)
        return out
    lower, upper = chain(pts), chain(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def minkowski_sum(a, b):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return convex_hull((a[:, None] + b[None, :]).reshape(-1, 2))


def translating_cspace(robot, obstacles, bounds, resolution):
    xmin, xmax, ymin, ymax = np.asarray(bounds, dtype=float)
    nx = int(np.rint((xmax - xmin) / resolution))
    ny = int(np.rint((ymax - ymin) / resolution))
    X, Y = np.meshgrid(xmin + (np.arange(nx) + 0.5) * resolution,
                       ymin + (np.arange(ny) + 0.5) * resolution)
    grid = np.zeros((ny, nx), dtype=bool)
    minus_r = -np.asarray(robot, dtype=float)
    for obs in obstacles:
        hull = minkowski_sum(obs, minus_r)
        inside = np.ones_like(grid)
        for v, w in zip(hull, np.roll(hull, -1, axis=0)):
            inside &= (w[0] - v[0]) * (Y - v[1]) - (w[1] - v[1]) * (X - v[0]) >= -1e-12
        grid |= inside
    return grid


def segment_point_distance(a, b, p):
    a, b, p = (np.asarray(v, dtype=float) for v in (a, b, p))
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0.0, 1.0)
    return np.linalg.norm(a + t[..., None] * ab - p, axis=-1)


def arm_cspace(lengths, obstacles, n=180):
    l1, l2 = map(float, lengths)
    q = np.linspace(-np.pi, np.pi, n, endpoint=False) + np.pi / n
    Q1, Q2 = np.meshgrid(q, q, indexing="ij")
    elbow = np.stack([l1 * np.cos(Q1), l1 * np.sin(Q1)], axis=-1)
    tip = elbow + np.stack([l2 * np.cos(Q1 + Q2), l2 * np.sin(Q1 + Q2)], axis=-1)
    grid = np.zeros((n, n), dtype=bool)
    for cx, cy, r in obstacles:
        c = np.array([cx, cy], dtype=float)
        grid |= (segment_point_distance(np.zeros(2), elbow, c) <= r) | (segment_point_distance(elbow, tip, c) <= r)
    return grid


def plan(grid, start, goal, wrap=False):
    grid = np.asarray(grid, dtype=bool)
    ny, nx = grid.shape
    s = np.ravel_multi_index(tuple(np.asarray(start, dtype=int)), grid.shape)
    g = np.ravel_multi_index(tuple(np.asarray(goal, dtype=int)), grid.shape)
    flat = grid.ravel()
    if flat[s] or flat[g]:
        return []
    dist = np.full(grid.size, np.inf)
    parent = np.full(grid.size, -1)
    dist[s] = 0.0
    heap = [(0.0, s)]
    done = np.zeros(grid.size, dtype=bool)
    while heap:
        d, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        if u == g:
            break
        i, j = divmod(u, nx)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                if not (di or dj):
                    continue
                ii, jj = i + di, j + dj
                if wrap:
                    ii, jj = ii % ny, jj % nx
                elif not (0 <= ii < ny and 0 <= jj < nx):
                    continue
                if grid[ii, jj]:
                    continue
                w = 1.0
                if di and dj:
                    if grid[ii, j] or grid[i, jj]:
                        continue
                    w = SQRT2
                v = ii * nx + jj
                if d + w < dist[v]:
                    dist[v] = d + w
                    parent[v] = u
                    heapq.heappush(heap, (d + w, v))
    if not np.isfinite(dist[g]):
        return []
    cells = [g]
    while cells[-1] != s:
        cells.append(parent[cells[-1]])
    return [np.unravel_index(c, grid.shape) for c in cells[::-1]]
