"""Obstacle fields and path checks for lab potential: what a planning problem is, and how a
student's path is measured (its steps, its clearance from the grown obstacles).

Obstacles are (cx, cy, r) circles, already grown by the e-puck's radius (C-space). Nothing here
computes the potential or its forces: those, and the grader's own descent, are in the
grader-side oracle.py. A field's picture (the potential's contours and the force's directions)
and a trap's local minimum travel with the field as data, recorded by the oracle (public
fields: expected.json).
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
    minimum: tuple = None                           # expect "stuck": the local minimum of U it ends at
    picture: dict = None                            # the oracle's field_picture, for the figures

    def kwargs(self):
        return {"step_size": self.step_size, "max_steps": self.max_steps,
                "goal_tolerance": self.goal_tolerance}

    def obstacle_list(self):
        return [[float(cx), float(cy), float(r)] for cx, cy, r in self.obstacles]

    def physical_obstacles(self):
        """The cylinders as they stand in pybullet: the grown radius minus the e-puck's."""
        return [(cx, cy, r - EPUCK_RADIUS) for cx, cy, r in self.obstacles]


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


def wall_with_gap(centre, angle, half_gap, length=0.35, radius=0.06, spacing=0.05):
    """A wall of circles through `centre` along direction `angle`, with a gap there whose grown
    surfaces are 2 (half_gap - radius) apart."""
    direction = np.array([np.cos(angle), np.sin(angle)])
    centre = np.asarray(centre, dtype=float)
    return (circle_wall(centre + half_gap * direction, centre + (half_gap + length) * direction, radius, spacing)
            + circle_wall(centre - half_gap * direction, centre - (half_gap + length) * direction, radius, spacing))
