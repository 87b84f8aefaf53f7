"""The grader's own geometry for lab cspace, independent of the reference solution.

Expected grids come with a "flexible" mask: the cells whose answer changes somewhere inside
the cell (the C-obstacle boundary crosses it), where either answer is accepted. Outside it the
student's grid must agree exactly, since there the answer at the cell centre is unambiguous.

* Translating robot: the separating-axis test (SAT) on the robot placed at each cell centre.
  For convex polygons the largest gap over the edge normals of both polygons is a signed
  distance s(c): s < 0 is minus the exact penetration depth, s > 0 a lower bound of the true
  distance. A cell (half-diagonal h / sqrt 2) is flexible when |s| <= h / sqrt 2.
* Arm: exact segment-to-centre distances, minus the radius, give each (link, circle) pair's
  clearance. A cell is flexible when the answer at its corners or edge midpoints differs from
  the one at its centre. Between two neighbouring cell centres the clearance drops by at most
  (l1 + 2 l2) pi / n (every point of link 2 moves at most l1 |dq1| + l2 (|dq1| + |dq2|)),
  the margin the pybullet runs add to the circles.
* Planning: Dijkstra for the optimal cost, and a validator for any submitted path.
"""
import heapq
import math

import numpy as np

from autograder.scenario import Memo

SQRT2 = math.sqrt(2.0)


# --- polygons ---------------------------------------------------------------------------
def edge_normals(polygon):
    """Outward unit normals of a counter-clockwise polygon's edges, (k, 2)."""
    polygon = np.asarray(polygon, dtype=float)
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


def signed_area(polygon):
    p = np.asarray(polygon, dtype=float)
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))


def offset_polygon(polygon, distance):
    """Move every edge of a convex CCW polygon outward by `distance` (inward if negative).

    The outward offset contains the polygon grown by a disc of that radius."""
    polygon = np.asarray(polygon, dtype=float)
    normals = edge_normals(polygon)
    before = np.roll(normals, 1, axis=0)          # normal of the edge ending at vertex i
    bisector = (before + normals) / (1.0 + np.sum(before * normals, axis=1, keepdims=True))
    return polygon + distance * bisector


def regular_polygon(center, radius, sides, phase=0.0):
    angles = phase + np.arange(sides) * 2 * np.pi / sides
    return np.stack([center[0] + radius * np.cos(angles), center[1] + radius * np.sin(angles)], axis=1)


def random_convex_polygon(rng, center, radius, sides_range=(3, 7), squash=1.0):
    """A random convex CCW polygon: points on an ellipse at sorted random angles."""
    while True:
        k = int(rng.integers(*sides_range))
        angles = np.sort(rng.uniform(0, 2 * np.pi, k))
        gaps = np.diff(np.concatenate([angles, [angles[0] + 2 * np.pi]]))
        if gaps.max() < 0.8 * np.pi and gaps.min() > 0.3:
            break
    turn = rng.uniform(0, np.pi)
    c, s = np.cos(turn), np.sin(turn)
    local = np.stack([radius * np.cos(angles), squash * radius * np.sin(angles)], axis=1)
    return np.asarray(center, dtype=float) + local @ np.array([[c, s], [-s, c]])


# --- translating robot ------------------------------------------------------------------
def grid_shape(bounds, resolution):
    xmin, xmax, ymin, ymax = bounds
    return int(round((ymax - ymin) / resolution)), int(round((xmax - xmin) / resolution))


def cell_centres(bounds, resolution):
    """(x, y) arrays of shape (ny, nx): x_j = xmin + (j + 0.5) res, y_i = ymin + (i + 0.5) res."""
    ny, nx = grid_shape(bounds, resolution)
    x = bounds[0] + (np.arange(nx) + 0.5) * resolution
    y = bounds[2] + (np.arange(ny) + 0.5) * resolution
    return np.meshgrid(x, y)


def sat_signed_distance(robot, obstacle, px, py):
    """s(c) for the robot (vertices relative to its reference point) placed at every (px, py)."""
    robot, obstacle = np.asarray(robot, dtype=float), np.asarray(obstacle, dtype=float)
    s = np.full(np.shape(px), -np.inf)
    for n in np.vstack([edge_normals(robot), edge_normals(obstacle)]):
        r = robot @ n
        o = obstacle @ n
        c = px * n[0] + py * n[1]
        gap = np.maximum(o.min() - (r.max() + c), (r.min() + c) - o.max())
        s = np.maximum(s, gap)
    return s


def expected_translating(robot, obstacles, bounds, resolution):
    """(occupied, flexible, signed distance) grids, each (ny, nx)."""
    px, py = cell_centres(bounds, resolution)
    s = np.full(px.shape, np.inf)
    for obstacle in obstacles:
        s = np.minimum(s, sat_signed_distance(robot, obstacle, px, py))
    occupied = s <= 0.0
    flexible = np.abs(s) <= resolution / SQRT2 + 1e-9
    return occupied, flexible, s


def robot_clearance(robot, obstacles, point):
    """Signed SAT distance of the robot at one point to the nearest obstacle (m)."""
    x, y = np.array([[point[0]]]), np.array([[point[1]]])
    return min(float(sat_signed_distance(robot, o, x, y)[0, 0]) for o in obstacles)


def centre_of_cell(bounds, resolution, cell):
    i, j = cell
    return np.array([bounds[0] + (j + 0.5) * resolution, bounds[2] + (i + 0.5) * resolution])


def cell_of_point(bounds, resolution, point):
    return (int(math.floor((point[1] - bounds[2]) / resolution)),
            int(math.floor((point[0] - bounds[0]) / resolution)))


# --- arm --------------------------------------------------------------------------------
def joint_grid(n):
    """Cell-centre angles: q_k = -pi + (k + 0.5) 2 pi / n."""
    return -np.pi + (np.arange(n) + 0.5) * 2 * np.pi / n


def cell_angles(n, cell):
    q = joint_grid(n)
    return np.array([q[int(cell[0])], q[int(cell[1])]])


def cell_of_angles(n, q):
    step = 2 * np.pi / n
    return tuple(int(math.floor(((a + np.pi) % (2 * np.pi)) / step)) % n for a in q)


def segment_distance(ax, ay, bx, by, cx, cy):
    """Distance from (cx, cy) to segments (ax, ay)-(bx, by), elementwise."""
    dx, dy = bx - ax, by - ay
    t = np.clip(((cx - ax) * dx + (cy - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
    return np.hypot(ax + t * dx - cx, ay + t * dy - cy)


def arm_points(lengths, q1, q2):
    """Elbow and tip coordinates for arrays of joint angles."""
    l1, l2 = lengths
    ex, ey = l1 * np.cos(q1), l1 * np.sin(q1)
    return ex, ey, ex + l2 * np.cos(q1 + q2), ey + l2 * np.sin(q1 + q2)


def arm_clearances(lengths, circles, q1, q2):
    """(link-1 clearance, link-2 clearance) arrays, each the min over circles of distance - r."""
    ex, ey, tx, ty = arm_points(lengths, q1, q2)
    zero = np.zeros_like(ex)
    c1 = np.full(np.shape(q1), np.inf)
    c2 = np.full(np.shape(q1), np.inf)
    for cx, cy, r in circles:
        c1 = np.minimum(c1, segment_distance(zero, zero, ex, ey, cx, cy) - r)
        c2 = np.minimum(c2, segment_distance(ex, ey, tx, ty, cx, cy) - r)
    return c1, c2


def expected_arm(lengths, circles, n):
    """(occupied, flexible, clearance) grids, each (n, n), rows q1 and columns q2.

    A cell is flexible when the answer at one of its corners or edge midpoints (q +- pi / n)
    differs from the answer at its centre: the C-obstacle boundary crosses it there. (The
    boundary is smooth at the scale of a cell; any straight boundary crossing the cell leaves
    at least one corner on the other side.)"""
    q = joint_grid(n)
    q1, q2 = np.meshgrid(q, q, indexing="ij")
    c1, c2 = arm_clearances(lengths, circles, q1, q2)
    clearance = np.minimum(c1, c2)
    occupied = clearance <= 0.0
    flexible = np.abs(clearance) <= 1e-9
    half = np.pi / n
    for d1 in (-half, 0.0, half):
        for d2 in (-half, 0.0, half):
            if d1 or d2:
                e1, e2 = arm_clearances(lengths, circles, q1 + d1, q2 + d2)
                flexible |= (np.minimum(e1, e2) <= 0.0) != occupied
    return occupied, flexible, clearance


def arm_lipschitz_band(lengths, circles, n):
    """Cells where the answer could change within half a cell by the Lipschitz bound: link 1's
    clearance changes by at most l1 pi / n, link 2's by (l1 + 2 l2) pi / n. A superset of
    expected_arm's flexible cells, used by the tests to check that one."""
    q = joint_grid(n)
    q1, q2 = np.meshgrid(q, q, indexing="ij")
    c1, c2 = arm_clearances(lengths, circles, q1, q2)
    half = np.pi / n
    l1, l2 = lengths
    bound1, bound2 = l1 * half, (l1 + 2 * l2) * half
    must_be_free = np.minimum(c1 - bound1, c2 - bound2) > 1e-12
    must_be_occupied = np.minimum(c1 + bound1, c2 + bound2) < -1e-12
    return ~(must_be_free | must_be_occupied)


def arm_step_margin(lengths, n):
    """Clearance lost at worst between two neighbouring cell centres (m)."""
    l1, l2 = lengths
    return (l1 + 2 * l2) * np.pi / n


# --- planning ---------------------------------------------------------------------------
STEPS = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj]


def neighbours(grid, cell, wrap):
    """Free 8-connected neighbours (cell, step cost), diagonals only past two free sides."""
    rows, cols = grid.shape
    i, j = cell

    def at(a, b):
        if wrap:
            return a % rows, b % cols
        return (a, b) if 0 <= a < rows and 0 <= b < cols else None

    for di, dj in STEPS:
        target = at(i + di, j + dj)
        if target is None or grid[target]:
            continue
        if di and dj:
            side_a, side_b = at(i + di, j), at(i, j + dj)
            if grid[side_a] or grid[side_b]:
                continue
            yield target, SQRT2
        else:
            yield target, 1.0


def _free_neighbours(occupied, rows, cols, cell, wrap):
    """neighbours() on the grid as nested lists (occupied[i][j]): the same cells, order and
    costs, without numpy scalar indexing (the grader's searches visit every free cell)."""
    i, j = cell
    for di, dj in STEPS:
        a, b = i + di, j + dj
        if wrap:
            a, b = a % rows, b % cols
        elif not (0 <= a < rows and 0 <= b < cols):
            continue
        if occupied[a][b]:
            continue
        if di and dj:
            # the side cells are inside the grid whenever the diagonal target is
            if occupied[a][j] or occupied[i][b]:
                continue
            yield (a, b), SQRT2
        else:
            yield (a, b), 1.0


_SEARCHED = Memo(32)   # (search, grid, ends, wrap) -> answer: public grids repeat per submission


def dijkstra(grid, start, goal, wrap=False):
    """(optimal cost, one optimal path) or (inf, []) with the contract's rules."""
    grid = np.asarray(grid, dtype=bool)
    start, goal = tuple(int(v) for v in start), tuple(int(v) for v in goal)
    key = ("dijkstra", grid.shape, grid.tobytes(), start, goal, bool(wrap))
    cost, path = _SEARCHED.get(key, lambda: _dijkstra(grid, start, goal, wrap))
    return cost, list(path)


def _dijkstra(grid, start, goal, wrap):
    if grid[start] or grid[goal]:
        return math.inf, []
    best, parent, heap = {start: 0.0}, {start: None}, [(0.0, start)]
    done = set()
    occupied, (rows, cols) = grid.tolist(), grid.shape
    while heap:
        g, cell = heapq.heappop(heap)
        if cell in done:
            continue
        done.add(cell)
        if cell == goal:
            break
        for nxt, step in _free_neighbours(occupied, rows, cols, cell, wrap):
            if g + step < best.get(nxt, math.inf) - 1e-12:
                best[nxt], parent[nxt] = g + step, cell
                heapq.heappush(heap, (g + step, nxt))
    if goal not in done:
        return math.inf, []
    path, cell = [], goal
    while cell is not None:
        path.append(cell)
        cell = parent[cell]
    return best[goal], path[::-1]


def reachable(grid, start, wrap=False):
    """Boolean mask of the cells reachable from start (8-connected, corner rule)."""
    grid = np.asarray(grid, dtype=bool)
    start = tuple(int(v) for v in start)
    key = ("reachable", grid.shape, grid.tobytes(), start, bool(wrap))
    return _SEARCHED.get(key, lambda: _reachable(grid, start, wrap)).copy()


def _reachable(grid, start, wrap):
    seen = np.zeros(grid.shape, dtype=bool)
    if grid[start]:
        return seen
    seen[start] = True
    stack = [start]
    occupied, (rows, cols) = grid.tolist(), grid.shape
    marked = seen.tolist()
    while stack:
        for (a, b), _ in _free_neighbours(occupied, rows, cols, stack.pop(), wrap):
            if not marked[a][b]:
                marked[a][b] = True
                stack.append((a, b))
    return np.array(marked, dtype=bool).reshape(grid.shape)


def as_cells(value, what="plan"):
    """The student's path as a list of integer (i, j) tuples, or ValueError saying why not."""
    if value is None:
        raise ValueError(f"{what} returned None, expected a list of (i, j) cells ([] for no path)")
    try:
        if len(value) == 0:
            return []
    except TypeError:
        raise ValueError(f"{what} returned {type(value).__name__}, expected a list of (i, j) cells") from None
    try:
        numbers = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} returned something that is not a list of (i, j) pairs") from None
    if numbers.ndim != 2 or numbers.shape[1] != 2:
        raise ValueError(f"{what} returned shape {numbers.shape}, expected (k, 2) cells")
    if not np.all(np.isfinite(numbers)) or not np.all(numbers == np.round(numbers)):
        raise ValueError(f"{what} returned cells that are not whole numbers")
    return [(int(i), int(j)) for i, j in numbers]


def step_between(grid, a, b, wrap):
    """(di, dj) of the move a -> b, shortest way round when wrap; None if a and b are not
    8-neighbours."""
    rows, cols = grid.shape
    di, dj = b[0] - a[0], b[1] - a[1]
    if wrap:
        di = (di + 1) % rows - 1 if rows > 2 else di
        dj = (dj + 1) % cols - 1 if cols > 2 else dj
    if (di, dj) == (0, 0) or abs(di) > 1 or abs(dj) > 1:
        return None
    return di, dj


def validate_path(grid, path, start, goal, wrap):
    """(cost, None) for a valid path, (inf, why) otherwise. path: list of (i, j) tuples."""
    grid = np.asarray(grid, dtype=bool)
    rows, cols = grid.shape
    start, goal = tuple(start), tuple(goal)
    if path[0] != start:
        return math.inf, f"the path starts at {path[0]}, not at the start cell {start}"
    if path[-1] != goal:
        return math.inf, f"the path ends at {path[-1]}, not at the goal cell {goal}"
    cost = 0.0
    for index, cell in enumerate(path):
        if not (0 <= cell[0] < rows and 0 <= cell[1] < cols):
            return math.inf, f"step {index}: cell {cell} is outside the {rows}x{cols} grid"
        if grid[cell]:
            return math.inf, f"step {index}: cell {cell} is occupied"
        if index == 0:
            continue
        previous = path[index - 1]
        step = step_between(grid, previous, cell, wrap)
        if step is None:
            how = "" if wrap else " (wrap=False: no jumping across the edge)"
            return math.inf, f"step {index}: {previous} -> {cell} is not a move to an 8-neighbour{how}"
        di, dj = step
        if di and dj:
            side_a = ((previous[0] + di) % rows, previous[1])
            side_b = (previous[0], (previous[1] + dj) % cols)
            if grid[side_a] or grid[side_b]:
                blocked = side_a if grid[side_a] else side_b
                return math.inf, f"step {index}: diagonal {previous} -> {cell} cuts the corner of occupied {blocked}"
            cost += SQRT2
        else:
            cost += 1.0
    return cost, None


def split_at_wraps(cells, rows, cols):
    """Polyline pieces of a path for drawing: a new piece wherever it jumps across an edge."""
    pieces, current = [], []
    for cell in cells:
        if current and (abs(cell[0] - current[-1][0]) > 1 or abs(cell[1] - current[-1][1]) > 1):
            pieces.append(current)
            current = []
        current.append(cell)
    if current:
        pieces.append(current)
    return pieces
