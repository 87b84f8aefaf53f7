# expect: fails translating_cspace_matches translating_path_in_pybullet
# bug: one extra column and corner samples instead of cell centres
import heapq
import math

import numpy as np


def _normals(polygon):
    edges = np.roll(polygon, -1, axis=0) - polygon
    return np.stack([edges[:, 1], -edges[:, 0]], axis=1)


def _overlap(robot, obstacle, px, py):
    """Separating-axis test of the robot placed at every (px, py) against one obstacle."""
    separated = np.zeros(px.shape, dtype=bool)
    for n in np.vstack([_normals(robot), _normals(obstacle)]):
        r, o = robot @ n, obstacle @ n
        shift = px * n[0] + py * n[1]
        separated |= (r.max() + shift < o.min()) | (r.min() + shift > o.max())
    return ~separated


def translating_cspace(robot, obstacles, bounds, resolution):
    xmin, xmax, ymin, ymax = bounds
    nx = int((xmax - xmin) / resolution) + 1   # BUG: one cell too many
    ny = int(round((ymax - ymin) / resolution))
    px, py = np.meshgrid(xmin + resolution * np.arange(nx), ymin + resolution * np.arange(ny))   # BUG: cell corners
    robot = np.asarray(robot, dtype=float)
    grid = np.zeros((ny, nx), dtype=bool)
    for obstacle in obstacles:
        grid |= _overlap(robot, np.asarray(obstacle, dtype=float), px, py)
    return grid


def _hits(ax, ay, bx, by, cx, cy, r):
    dx, dy = bx - ax, by - ay
    t = ((cx - ax) * dx + (cy - ay) * dy) / (dx * dx + dy * dy)
    t = min(1.0, max(0.0, t))
    return math.hypot(ax + t * dx - cx, ay + t * dy - cy) <= r


def arm_cspace(lengths, obstacles, n=180):
    l1, l2 = lengths
    step = 2 * math.pi / n
    grid = np.zeros((n, n), dtype=bool)
    for i in range(n):
        q1 = -math.pi + (i + 0.5) * step
        ex, ey = l1 * math.cos(q1), l1 * math.sin(q1)
        link1 = any(_hits(0.0, 0.0, ex, ey, cx, cy, r) for cx, cy, r in obstacles)
        for j in range(n):
            if link1:
                grid[i, j] = True
                continue
            q2 = -math.pi + (j + 0.5) * step
            tx, ty = ex + l2 * math.cos(q1 + q2), ey + l2 * math.sin(q1 + q2)
            grid[i, j] = any(_hits(ex, ey, tx, ty, cx, cy, r) for cx, cy, r in obstacles)
    return grid


def plan(grid, start, goal, wrap=False):
    grid = np.asarray(grid, dtype=bool)
    rows, cols = grid.shape
    start, goal = (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))
    if grid[start] or grid[goal]:
        return []

    def delta(a, b, size):
        d = abs(a - b)
        return min(d, size - d) if wrap else d

    def h(c):   # octile distance: never more than the true cost
        di, dj = delta(c[0], goal[0], rows), delta(c[1], goal[1], cols)
        return max(di, dj) + (math.sqrt(2) - 1) * min(di, dj)

    def blocked(i, j):
        if wrap:
            return grid[i % rows, j % cols]
        return not (0 <= i < rows and 0 <= j < cols) or grid[i, j]

    g = {start: 0.0}
    came = {}
    heap = [(h(start), 0, start)]
    counter = 1
    closed = set()
    while heap:
        _, _, c = heapq.heappop(heap)
        if c in closed:
            continue
        if c == goal:
            path = [c]
            while path[-1] in came:
                path.append(came[path[-1]])
            return path[::-1]
        closed.add(c)
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
            i, j = c[0] + di, c[1] + dj
            if blocked(i, j):
                continue
            if di and dj and (blocked(c[0] + di, c[1]) or blocked(c[0], c[1] + dj)):
                continue
            nxt = (i % rows, j % cols)
            cost = g[c] + (math.sqrt(2) if di and dj else 1.0)
            if cost < g.get(nxt, math.inf):
                g[nxt] = cost
                came[nxt] = c
                heapq.heappush(heap, (cost + h(nxt), counter, nxt))
                counter += 1
    return []
