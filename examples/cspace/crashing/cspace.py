"""cspace lab, with two crashes: an off-by-one in the arm loops (IndexError), and grid[start]
with start a list (numpy then picks two whole rows: "truth value of an array is ambiguous")."""
import heapq
import math

import numpy as np

def translating_cspace(robot, obstacles, bounds, resolution):
    xmin, xmax, ymin, ymax = bounds
    nx, ny = round((xmax - xmin) / resolution), round((ymax - ymin) / resolution)
    px, py = np.meshgrid(xmin + (np.arange(nx) + 0.5) * resolution, ymin + (np.arange(ny) + 0.5) * resolution)
    robot = np.asarray(robot, dtype=float)
    grid = np.zeros((ny, nx), dtype=bool)
    for obstacle in obstacles:
        points = (np.asarray(obstacle, dtype=float)[:, None, :] - robot[None, :, :]).reshape(-1, 2)
        hull = _hull(points)
        inside = np.ones_like(grid)
        for a, b in zip(hull, np.roll(hull, -1, axis=0)):
            inside &= (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]) >= 0
        grid |= inside
    return grid


def _hull(points):
    pts = sorted(map(tuple, points))
    cross = lambda o, a, b: (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def arm_cspace(lengths, obstacles, n=180):
    l1, l2 = lengths
    grid = np.zeros((n, n), dtype=bool)
    for i in range(n + 1):                        # off by one: i = n is outside the grid
        q1 = -math.pi + (i + 0.5) * 2 * math.pi / n
        for j in range(n):
            q2 = -math.pi + (j + 0.5) * 2 * math.pi / n
            e = (l1 * math.cos(q1), l1 * math.sin(q1))
            t = (e[0] + l2 * math.cos(q1 + q2), e[1] + l2 * math.sin(q1 + q2))
            grid[i, j] = any(_dist((0, 0), e, c) <= c[2] or _dist(e, t, c) <= c[2] for c in obstacles)
    return grid


def _dist(a, b, c):
    dx, dy = b[0] - a[0], b[1] - a[1]
    t = max(0.0, min(1.0, ((c[0] - a[0]) * dx + (c[1] - a[1]) * dy) / (dx * dx + dy * dy)))
    return math.hypot(a[0] + t * dx - c[0], a[1] + t * dy - c[1])


def _unwind(parent, cell):
    return [] if cell is None else _unwind(parent, parent[cell]) + [cell]


def plan(grid, start, goal, wrap=False):
    grid = np.asarray(grid, dtype=bool)
    rows, cols = grid.shape
    if grid[start] or grid[goal]:                # start arrives as a list: this is not grid[i, j]
        return []
    start, goal = tuple(map(int, start)), tuple(map(int, goal))
    best, parent, heap = {start: 0.0}, {start: None}, [(0.0, start)]
    while heap:
        d, (i, j) = heapq.heappop(heap)
        if (i, j) == goal:
            return _unwind(parent, goal)
        if d > best[(i, j)]:
            continue
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                if not (di or dj):
                    continue
                a, b = i + di, j + dj
                if wrap:
                    a, b = a % rows, b % cols
                elif not (0 <= a < rows and 0 <= b < cols):
                    continue
                if grid[a, b] or (di and dj and (grid[(i + di) % rows, j] or grid[i, (j + dj) % cols])):
                    continue
                nd = d + (math.sqrt(2) if di and dj else 1.0)
                if nd < best.get((a, b), math.inf):
                    best[(a, b)], parent[(a, b)] = nd, (i, j)
                    heapq.heappush(heap, (nd, (a, b)))
    return []
