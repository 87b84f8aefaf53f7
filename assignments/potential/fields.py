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


def repulsive(p, obstacles, k_rep, rho0):
    """Vectorised over points: p has shape (..., 2)."""
    p = np.asarray(p, dtype=float)
    force = np.zeros_like(p)
    for cx, cy, r in obstacles:
        d = p - np.array([cx, cy])
        distance = np.linalg.norm(d, axis=-1, keepdims=True)
        rho = np.maximum(distance - r, 1e-9)
        magnitude = np.where(rho <= rho0, k_rep * (1 / rho - 1 / rho0) / rho ** 2, 0.0)
        force = force + magnitude * d / np.maximum(distance, 1e-12)
    return force


def total(p, goal, obstacles, params):
    return attractive(p, goal, params["k_att"]) + repulsive(p, obstacles, params["k_rep"], params["rho0"])


def potential(p, goal, obstacles, params):
    """U at points p (..., 2); inf inside obstacles."""
    p = np.asarray(p, dtype=float)
    u = 0.5 * params["k_att"] * np.sum((p - np.asarray(goal, dtype=float)) ** 2, axis=-1)
    for cx, cy, r in obstacles:
        rho = np.linalg.norm(p - np.array([cx, cy]), axis=-1) - r
        safe = np.maximum(rho, 1e-9)
        u = u + np.where(rho <= params["rho0"], 0.5 * params["k_rep"] * (1 / safe - 1 / params["rho0"]) ** 2, 0.0)
        u = np.where(rho <= 0, np.inf, u)
    return u


# --- the grader's descent (field selection only) --------------------------------------------
def descend(start, goal, obstacles, params, step_size=0.01, max_steps=5000, goal_tolerance=0.02,
            mode="normalised", window=60):
    """(path, status) of plain gradient descent: "normalised" steps of exactly step_size, or
    "clipped" steps F (unit gain) cut to step_size. Stuck: net travel over `window` steps
    below 3 step sizes."""
    p = np.asarray(start, dtype=float).copy()
    g = np.asarray(goal, dtype=float)
    path = [p.copy()]
    for _ in range(max_steps):
        if np.linalg.norm(p - g) <= goal_tolerance:
            return np.array(path), "reached"
        f = total(p, g, obstacles, params)
        n = np.linalg.norm(f)
        if n == 0:
            return np.array(path), "stuck"
        if mode == "normalised":
            p = p + step_size * f / n
        else:
            p = p + f * min(1.0, step_size / n)
        path.append(p.copy())
        if len(path) > window and np.linalg.norm(path[-1] - path[-1 - window]) < 3 * step_size:
            return np.array(path), "stuck"
    return np.array(path), "reached" if np.linalg.norm(p - g) <= goal_tolerance else "max_steps"


def local_minimum(point, goal, obstacles, params, iterations=4000):
    """Polish a point into the nearby minimum of U with shrinking normalised steps."""
    p = np.asarray(point, dtype=float).copy()
    step = 0.005
    u = potential(p, goal, obstacles, params)
    for _ in range(iterations):
        f = total(p, goal, obstacles, params)
        n = np.linalg.norm(f)
        if n < 1e-12 or step < 1e-7:
            break
        candidate = p + step * f / n
        uc = potential(candidate, goal, obstacles, params)
        if uc < u:
            p, u = candidate, uc
            step *= 1.2
        else:
            step *= 0.5
    return p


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
