"""What the checks of lab cspace measure a student's answers with: the grids' cells, polygons
grown for the pybullet runs, a validator for any submitted path, and the packing of recorded
grids.

The contract's answers are not computed here: oracle.py (grader-side, never shipped) computes
the exact grids, their boundary bands and the optimal costs, and the public scenarios read them
recorded in expected.json.
"""
import base64
import math
import zlib

import numpy as np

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


# --- cells ------------------------------------------------------------------------------
def grid_shape(bounds, resolution):
    xmin, xmax, ymin, ymax = bounds
    return int(round((ymax - ymin) / resolution)), int(round((xmax - xmin) / resolution))


def cell_centres(bounds, resolution):
    """(x, y) arrays of shape (ny, nx): x_j = xmin + (j + 0.5) res, y_i = ymin + (i + 0.5) res."""
    ny, nx = grid_shape(bounds, resolution)
    x = bounds[0] + (np.arange(nx) + 0.5) * resolution
    y = bounds[2] + (np.arange(ny) + 0.5) * resolution
    return np.meshgrid(x, y)


def centre_of_cell(bounds, resolution, cell):
    i, j = cell
    return np.array([bounds[0] + (j + 0.5) * resolution, bounds[2] + (i + 0.5) * resolution])


def cell_of_point(bounds, resolution, point):
    return (int(math.floor((point[1] - bounds[2]) / resolution)),
            int(math.floor((point[0] - bounds[0]) / resolution)))


def joint_grid(n):
    """Cell-centre angles: q_k = -pi + (k + 0.5) 2 pi / n."""
    return -np.pi + (np.arange(n) + 0.5) * 2 * np.pi / n


def cell_angles(n, cell):
    q = joint_grid(n)
    return np.array([q[int(cell[0])], q[int(cell[1])]])


def cell_of_angles(n, q):
    step = 2 * np.pi / n
    return tuple(int(math.floor(((a + np.pi) % (2 * np.pi)) / step)) % n for a in q)


def arm_step_margin(lengths, n):
    """Clearance lost at worst between two neighbouring cell centres (m)."""
    l1, l2 = lengths
    return (l1 + 2 * l2) * np.pi / n


# --- paths ------------------------------------------------------------------------------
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


# --- recorded grids (expected.json) -------------------------------------------------------
def pack_bits(grid):
    """A bool grid as JSON: its shape and its bits, deflated, in base64."""
    grid = np.asarray(grid, dtype=bool)
    return {"shape": list(grid.shape), "bits": base64.b64encode(zlib.compress(np.packbits(grid).tobytes(), 9)).decode()}


def pack_floats(values):
    """A float array as JSON, exactly: its shape and its float64 bytes, deflated, in base64."""
    values = np.asarray(values, dtype="<f8")
    return {"shape": list(values.shape), "float64": base64.b64encode(zlib.compress(values.tobytes(), 9)).decode()}


def unpacked(value):
    """Recorded data with every packed grid (pack_bits, pack_floats) an array again."""
    if isinstance(value, dict) and value.keys() in ({"shape", "bits"}, {"shape", "float64"}):
        raw, shape = zlib.decompress(base64.b64decode(value.get("bits") or value["float64"])), tuple(value["shape"])
        if "bits" in value:
            return np.unpackbits(np.frombuffer(raw, dtype=np.uint8))[:int(np.prod(shape))].reshape(shape).astype(bool)
        return np.frombuffer(raw, dtype="<f8").reshape(shape).copy()
    if isinstance(value, dict):
        return {k: unpacked(v) for k, v in value.items()}
    if isinstance(value, list):
        return [unpacked(v) for v in value]
    return value
