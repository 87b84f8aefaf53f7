"""The grader's own potential-field math, obstacle fields and path checks for lab potential.

Everything here is written from the handout's formulas, independently of the reference:
    U_att = 1/2 k_att |p - g|^2                          F_att = -k_att (p - g)
    U_rep = 1/2 k_rep (1/rho - 1/rho0)^2 (rho <= rho0)   F_rep = k_rep (1/rho - 1/rho0) / rho^2 n
with rho = |p - c| - r the distance to the obstacle's surface and n = (p - c)/|p - c|.
Obstacles are (cx, cy, r) circles, already grown by the e-puck's radius (C-space).
The descent here is used only to choose fair fields (rejection sampling of hidden fields) and
to locate a trap's local minimum; a student's path is judged by what it does, never by how
close it is to this descent.
"""
from dataclasses import dataclass, field

import numpy as np

EPUCK_RADIUS = 0.037          # m; obstacles handed to students are grown by this
PARAMS = {"k_att": 1.0, "k_rep": 2e-4, "rho0": 0.1}


@dataclass
class Field:
    """A planning problem: start, goal and grown circular obstacles, in metres."""
    name: str
    start: tuple
    goal: tuple
    obstacles: list = field(default_factory=list)   # [(cx, cy, r_grown), ...]
    params: dict = field(default_factory=lambda: dict(PARAMS))
    step_size: float = 0.01
    max_steps: int = 5000
    goal_tolerance: float = 0.02
    expect: str = "reached"                         # "reached", "stuck" or "max_steps"

    def kwargs(self):
        return {"step_size": self.step_size, "max_steps": self.max_steps,
                "goal_tolerance": self.goal_tolerance}

    def obstacle_list(self):
        return [[float(cx), float(cy), float(r)] for cx, cy, r in self.obstacles]

    def physical_obstacles(self):
        """The cylinders as they stand in pybullet: the grown radius minus the e-puck's."""
        return [(cx, cy, r - EPUCK_RADIUS) for cx, cy, r in self.obstacles]


# --- the formulas ---------------------------------------------------------------------------
def attractive(p, goal, k_att):
    return -k_att * (np.asarray(p, dtype=float) - np.asarray(goal, dtype=float))


def _circles(obstacles):
    array = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    return array[:, :2], array[:, 2]


def repulsive(p, obstacles, k_rep, rho0):
    """Vectorised over points: p has shape (..., 2)."""
    p = np.asarray(p, dtype=float)
    centres, radii = _circles(obstacles)
    d = p[..., None, :] - centres                        # (..., n, 2)
    distance = np.linalg.norm(d, axis=-1)               # (..., n)
    rho = np.maximum(distance - radii, 1e-9)
    magnitude = np.where(rho <= rho0, k_rep * (1 / rho - 1 / rho0) / rho ** 2, 0.0)
    return np.sum((magnitude / np.maximum(distance, 1e-12))[..., None] * d, axis=-2)


def total(p, goal, obstacles, params):
    return attractive(p, goal, params["k_att"]) + repulsive(p, obstacles, params["k_rep"], params["rho0"])


def potential(p, goal, obstacles, params):
    """U at points p (..., 2); inf inside obstacles."""
    p = np.asarray(p, dtype=float)
    u = 0.5 * params["k_att"] * np.sum((p - np.asarray(goal, dtype=float)) ** 2, axis=-1)
    centres, radii = _circles(obstacles)
    rho = np.linalg.norm(p[..., None, :] - centres, axis=-1) - radii
    safe = np.maximum(rho, 1e-9)
    rep = np.where(rho <= params["rho0"], 0.5 * params["k_rep"] * (1 / safe - 1 / params["rho0"]) ** 2, 0.0)
    u = u + np.sum(rep, axis=-1)
    return np.where(np.any(rho <= 0, axis=-1), np.inf, u)


# --- the grader's descent (field selection only) --------------------------------------------
def descend(start, goal, obstacles, params, step_size=0.01, max_steps=5000, goal_tolerance=0.02,
            gain=None, window=60):
    """(path, status) of plain gradient descent: steps of exactly step_size along F (gain None),
    or steps gain * F cut to step_size. Stuck: net travel over `window` steps below 3 step
    sizes (with a gain, also a step below 1e-6 m)."""
    return descend_many([start], goal, obstacles, params, [step_size], [gain], max_steps, goal_tolerance,
                        window)[0]


def descend_many(starts, goal, obstacles, params, step_sizes, gains, max_steps=5000, goal_tolerance=0.02,
                 window=60):
    """descend for k descents at once (rows of starts; per row a step size and a gain, None for
    exact steps): the same updates and endings, one vectorised step per iteration for the rows
    still running. Returns [(path, status), ...] in row order."""
    p = np.array(starts, dtype=float).reshape(-1, 2)
    g = np.asarray(goal, dtype=float)
    k = len(p)
    history = np.empty((max_steps + 1, k, 2))
    history[0] = p
    length = np.zeros(k, dtype=int)        # index of each row's last point
    status = [None] * k
    # the running rows only: their ids, positions, step sizes, gains (nan: exact steps)
    rows, size = np.arange(k), np.asarray(step_sizes, dtype=float)
    gain = np.array([np.nan if v is None else v for v in gains], dtype=float)
    exact = np.isnan(gain)
    gain = np.where(exact, 0.0, gain)

    def stop(mask, what):
        nonlocal rows, p, size, gain, exact
        for r in rows[mask]:
            status[r] = what
        keep = ~mask
        rows, p, size, gain, exact = rows[keep], p[keep], size[keep], gain[keep], exact[keep]

    for iteration in range(max_steps):
        reached = np.hypot(p[:, 0] - g[0], p[:, 1] - g[1]) <= goal_tolerance
        if reached.any():
            stop(reached, "reached")
        if not len(rows):
            break
        f = total(p, g, obstacles, params)
        n = np.hypot(f[:, 0], f[:, 1])
        if (n == 0).any():
            zero = n == 0
            f, n = f[~zero], n[~zero]
            stop(zero, "stuck")
            if not len(rows):
                break
        limit = size / n
        step = f * np.where(exact, limit, np.minimum(gain, limit))[:, None]
        p = p + step
        history[iteration + 1, rows] = p
        length[rows] = iteration + 1
        ended = ~exact & (np.hypot(step[:, 0], step[:, 1]) < 1e-6)
        if iteration + 2 > window:
            travel = p - history[iteration + 1 - window, rows]
            ended |= np.hypot(travel[:, 0], travel[:, 1]) < 3 * size
        if ended.any():
            stop(ended, "stuck")
    if len(rows):
        at_goal = np.hypot(p[:, 0] - g[0], p[:, 1] - g[1]) <= goal_tolerance
        for r, there in zip(rows, at_goal):
            status[r] = "reached" if there else "max_steps"
    return [(history[:length[r] + 1, r].copy(), status[r]) for r in range(k)]


def local_minima(points, goal, obstacles, params, iterations=4000):
    """local_minimum for k points at once (rows), each row with its own step and stop."""
    p = np.array(points, dtype=float).reshape(-1, 2)
    step = np.full(len(p), 0.005)
    u = potential(p, goal, obstacles, params)
    running = np.ones(len(p), dtype=bool)
    for _ in range(iterations):
        rows = np.flatnonzero(running)
        f = total(p[rows], goal, obstacles, params)
        n = np.linalg.norm(f, axis=1)
        done = (n < 1e-12) | (step[rows] < 1e-7)
        running[rows[done]] = False
        rows, f, n = rows[~done], f[~done], n[~done]
        if not len(rows):
            break
        candidate = p[rows] + step[rows, None] * f / n[:, None]
        uc = potential(candidate, goal, obstacles, params)
        better = uc < u[rows]
        p[rows[better]], u[rows[better]] = candidate[better], uc[better]
        step[rows] = np.where(better, step[rows] * 1.2, step[rows] * 0.5)
    return p


def local_minimum(point, goal, obstacles, params, iterations=4000):
    """Polish a point into the nearby minimum of U with shrinking normalised steps: a step of
    0.005 m along F, kept (and grown by 1.2) only if U falls, else halved, until it is 1e-7."""
    return local_minima([point], goal, obstacles, params, iterations)[0]


# --- checks on a student's path -------------------------------------------------------------
def segment_point_distance(a, b, c):
    """Distance from point(s) c to the segments a[i]-b[i] (arrays (k, 2))."""
    ab = b - a
    length2 = np.sum(ab * ab, axis=1)
    t = np.where(length2 > 0, np.sum((c - a) * ab, axis=1) / np.where(length2 > 0, length2, 1), 0.0)
    t = np.clip(t, 0.0, 1.0)
    closest = a + t[:, None] * ab
    return np.linalg.norm(c - closest, axis=1)


def path_clearance(path, obstacles):
    """(smallest surface distance along the path's segments, index of that obstacle).
    Negative: the path enters the obstacle. +inf without obstacles."""
    path = np.asarray(path, dtype=float)
    if not obstacles:
        return float("inf"), None
    a = path[:-1] if len(path) > 1 else path
    b = path[1:] if len(path) > 1 else path
    best, which = float("inf"), None
    for index, (cx, cy, r) in enumerate(obstacles):
        clearance = float(np.min(segment_point_distance(a, b, np.array([cx, cy])))) - r
        if clearance < best:
            best, which = clearance, index
    return best, which


def step_lengths(path):
    path = np.asarray(path, dtype=float)
    if len(path) < 2:
        return np.zeros(0)
    return np.linalg.norm(np.diff(path, axis=0), axis=1)


# --- fields ---------------------------------------------------------------------------------
def circle_wall(a, b, radius, spacing):
    """Grown circles of `radius` with centres every `spacing` m from a to b (both included)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    count = max(2, int(np.ceil(np.linalg.norm(b - a) / spacing)) + 1)
    return [(float(x), float(y), radius) for x, y in np.linspace(a, b, count)]


def trap_obstacles(center, heading, width, depth, radius=0.05, spacing=0.04):
    """A U of circles: its closed side (the bottom) faces `heading` from `center` (the mouth's
    middle), so a robot coming from behind the mouth and pulled along `heading` runs into it."""
    c, s = np.cos(heading), np.sin(heading)
    forward, left = np.array([c, s]), np.array([-s, c])
    mouth = np.asarray(center, dtype=float)
    bottom = mouth + depth * forward
    half = width / 2
    walls = (circle_wall(mouth + half * left, bottom + half * left, radius, spacing)
             + circle_wall(bottom + half * left, bottom - half * left, radius, spacing)[1:-1]
             + circle_wall(bottom - half * left, mouth - half * left, radius, spacing))
    return walls


# --- fair fields --------------------------------------------------
# An honest solution may step differently (exactly step_size, a bit less, or a gain times the
# force cut to step_size) and detect minima differently: a field is used only when every
# variant below, from the start and from a start nudged by 5 mm, ends the same way.
DESCENT_VARIANTS = ({"scale": 1.0}, {"scale": 0.5}, {"scale": 1.0, "gain": 1.0}, {"scale": 1.0, "gain": 0.02})
NUDGES = ((0.0, 0.0), (0.005, -0.005))


def all_descents(f, variants=DESCENT_VARIANTS, nudges=NUDGES):
    """Every (nudge, variant) descent of descend, in that order, run together."""
    starts, sizes, gains = [], [], []
    for nudge in nudges:
        start = np.asarray(f.start, dtype=float) + np.asarray(nudge)
        for variant in variants:
            starts.append(start)
            sizes.append(variant["scale"] * f.step_size)
            gains.append(variant.get("gain"))
    return descend_many(starts, f.goal, f.obstacles, f.params, sizes, gains, max_steps=2000,
                        goal_tolerance=f.goal_tolerance)


def reliably_reached(f, margin=0.03):
    """Every descent reaches the goal keeping `margin` m from every grown obstacle."""
    for path, status in all_descents(f):
        if status != "reached" or path_clearance(path, f.obstacles)[0] < margin:
            return False
    return True


def reliably_trapped(f, margin=0.03, settle=0.05):
    """Every descent gets stuck, away from the obstacles, near one and the same minimum."""
    descents = all_descents(f)
    for path, status in descents:
        if status != "stuck" or path_clearance(path, f.obstacles)[0] < margin:
            return False
    ends = np.array([path[-1] for path, _ in descents])
    minima = local_minima(ends, f.goal, f.obstacles, f.params)
    if np.any(np.linalg.norm(minima - ends, axis=1) > settle):
        return False
    return max(np.linalg.norm(m - minima[0]) for m in minima) < 0.01


def wall_with_gap(centre, angle, half_gap, length=0.35, radius=0.06, spacing=0.05):
    """A wall of circles through `centre` along direction `angle`, with a gap there whose grown
    surfaces are 2 (half_gap - radius) apart."""
    direction = np.array([np.cos(angle), np.sin(angle)])
    centre = np.asarray(centre, dtype=float)
    return (circle_wall(centre + half_gap * direction, centre + (half_gap + length) * direction, radius, spacing)
            + circle_wall(centre - half_gap * direction, centre - (half_gap + length) * direction, radius, spacing))
