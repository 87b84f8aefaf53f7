"""Planning problems for lab rrt: fixed public scenes, random ones, and the grader's proof
that each problem is what it claims (solvable, solvable only round the back, or not at all).

Proof by the grader's own geometry (geometry.py): a problem is solvable when start and goal lie
in the same component of the torus grid of cells with a safe clearance margin; "only round the
back" when they do on the torus but not on the square [-pi, pi)^2 cut at the seam; "no path"
when they lie in different components even of the grid with no margin at all, whose cells are
smaller than the C-obstacles that separate them.
"""
from dataclasses import dataclass, field

import numpy as np

from . import geometry

GRID = 128                # cells per axis of the solvability grid
MIN_START_GOAL_TURN = 1.5  # rad: random problems are not next-door neighbours
MAX_DETOUR = 1.6          # the grid's shortest path over the straight turn, at most


@dataclass
class Problem:
    lengths: np.ndarray
    circles: np.ndarray          # (k, 3) cx, cy, r
    start: np.ndarray
    goal: np.ndarray
    label: str
    step_size: float = 0.2
    max_iterations: int = 5000
    options: dict = field(default_factory=dict)

    def kwargs(self):
        return dict(step_size=self.step_size, max_iterations=self.max_iterations, **self.options)


def _problem(lengths, circles, start, goal, label, **extra):
    return Problem(np.asarray(lengths, dtype=float), np.asarray(circles, dtype=float).reshape(-1, 3),
                   geometry.wrap(start), geometry.wrap(goal), label, **extra)


def labels(problem, margin, wrap_around=True, n=GRID):
    free = geometry.free_grid(problem.lengths, problem.circles, n, margin)
    return geometry.components(free, wrap_around)


def solvable(problem):
    margin = geometry.safe_margin(problem.lengths, GRID)
    return geometry.connected(labels(problem, margin), problem.start, problem.goal)


def only_round_the_back(problem):
    """Connected on the torus with a safe margin, disconnected on the cut square even with none."""
    return solvable(problem) and not geometry.connected(
        labels(problem, 0.0, wrap_around=False), problem.start, problem.goal)


def unsolvable(problem):
    """Start and goal free, but in different components of the torus grid with no margin."""
    free_ends = all(geometry.clearance(q, problem.lengths, problem.circles) > 0
                    for q in (problem.start, problem.goal))
    return free_ends and not geometry.connected(labels(problem, 0.0), problem.start, problem.goal)


# --- public scenes ------------------------------------------------------------------------
PILLARS_LENGTHS = (0.8, 0.6)
PILLARS = [(1.05, 0.3, 0.14), (-0.4, 1.0, 0.15), (0.3, -1.1, 0.13), (-1.0, -0.5, 0.12)]
CLUTTER_LENGTHS = (0.7, 0.7)
CLUTTER = [(0.45, 0.0, 0.1), (0.3, 1.0, 0.15), (-1.0, 0.6, 0.13), (-0.7, -0.9, 0.1), (0.9, -0.8, 0.15)]


def public_problems():
    """Solvable problems on two fixed scenes whose straight edge is blocked; one needs a small
    step, one takes long steps across the seam."""
    return [
        _problem(PILLARS_LENGTHS, PILLARS, (-0.8, 0.0), (1.0, 0.0), "pillars, round a C-obstacle"),
        _problem(PILLARS_LENGTHS, PILLARS, (-2.0, 0.5), (2.6, -0.6), "pillars, the short way through q1 = pi"),
        _problem(CLUTTER_LENGTHS, CLUTTER, (0.7, -1.5), (2.0, -0.2), "clutter, small steps", step_size=0.12),
        _problem(CLUTTER_LENGTHS, CLUTTER, (1.0, 2.0), (-2.0, -1.6), "clutter, long steps round the back",
                 step_size=0.3),
    ]


def round_the_back(rotation=0.0, lengths=(0.9, 0.6), spread=1.1, q2=(0.7, -0.5)):
    """A pillar that link 1 cannot pass, with start and goal on either side of it: the only way
    is to turn joint 1 the long way round, through q1 = +-pi (when rotation is near 0)."""
    l1 = float(lengths[0])
    c, s = np.cos(rotation), np.sin(rotation)
    pillar = (0.6 * l1 * c, 0.6 * l1 * s, 0.12)
    far = (-1.3 * l1 * s, 1.3 * l1 * c, 0.1)   # beside the way round: link 2 must mind it
    return _problem(lengths, [pillar, far], (rotation - spread, q2[0]), (rotation + spread, q2[1]),
                    "the way round the back (joint 1 through pi)")


def tip_at(point, lengths):
    """The configuration (elbow down) that puts the arm's tip at point: law of cosines."""
    x, y = point
    l1, l2 = lengths
    q2 = np.arccos(np.clip((x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0))
    return np.array([np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2)), q2])


def control_problem():
    """Solvable, and answered by any working RRT in a few dozen iterations: one pillar blocks
    the straight turn from start to goal, no seam needed. rrt_reports_no_path's proof that the
    planner finds paths at all (an rrt() that always returns nothing must not score there)."""
    return _problem(PILLARS_LENGTHS, PILLARS[:1], (1.5, 0.3), (-1.1, -0.4), "one pillar in the way", step_size=0.25)


def failure_problems():
    """Problems with no answer: the goal in collision, the start in collision, the goal walled off."""
    inside_pillar = tip_at(PILLARS[0][:2], PILLARS_LENGTHS)
    walls = [(0.45 * np.cos(a), 0.45 * np.sin(a), 0.1) for a in (0.4, 2.4)]
    return [
        _problem(PILLARS_LENGTHS, PILLARS, (-0.8, 0.0), inside_pillar, "goal in collision"),
        _problem(PILLARS_LENGTHS, PILLARS, inside_pillar, (-0.8, 0.0), "start in collision"),
        _problem((0.8, 0.6), walls, (1.4, 0.5), (-1.5, 0.5), "goal walled off", max_iterations=600),
    ]


# --- random scenes (hidden scenarios) -----------------------------------------------------
def random_scene(rng, count_range=(2, 5)):
    """(lengths, circles): pillars that only link 2 reaches, and sometimes one that link 1
    reaches too (it becomes a wall across every q2: two of them would cut the torus in two)."""
    lengths = np.array([rng.uniform(0.6, 1.0), rng.uniform(0.4, 0.8)])
    l1, reach = float(lengths[0]), float(lengths.sum())
    circles = []
    for k in range(int(rng.integers(*count_range))):
        r = rng.uniform(0.08, 0.16)
        near = k == 0 and rng.random() < 0.5
        distance = rng.uniform(r + 0.25, l1 - r) if near else rng.uniform(l1 + r + 0.05, reach - 0.05)
        bearing = rng.uniform(-np.pi, np.pi)
        circles.append((distance * np.cos(bearing), distance * np.sin(bearing), r))
    return lengths, np.array(circles)


def random_free_configuration(rng, lengths, circles, tries=200):
    """A configuration whose cell is free in the solvability grid (clearance >= safe margin)."""
    margin = geometry.safe_margin(lengths, GRID)
    for _ in range(tries):
        q = rng.uniform(-np.pi, np.pi, 2)
        if geometry.clearance(q, lengths, circles) >= margin:
            return q
    raise RuntimeError("no free configuration in this scene")


def random_problem(rng, label, step_size=0.2, tries=50):
    """A solvable problem whose straight edge from start to goal is blocked (planning is
    needed) but whose detour is at most MAX_DETOUR times the straight turn: long mazes make
    any RRT slow without teaching more."""
    for _ in range(tries):
        lengths, circles = random_scene(rng)
        free = geometry.free_grid(lengths, circles, GRID, geometry.safe_margin(lengths, GRID))
        for _ in range(20):
            start = random_free_configuration(rng, lengths, circles)
            goal = random_free_configuration(rng, lengths, circles)
            direct = float(geometry.torus_distance(start, goal))
            if direct < MIN_START_GOAL_TURN:
                continue
            edge = geometry.edge_configurations(start, goal, 0.01)
            if geometry.clearance(edge, lengths, circles).min() >= 0:
                continue
            steps = geometry.steps_between(free, start, goal)
            # 4-connected moves overestimate a straight diagonal turn by up to sqrt(2)
            if steps is not None and steps * 2 * np.pi / GRID <= MAX_DETOUR * np.sqrt(2) * direct:
                return _problem(lengths, circles, start, goal, label, step_size=step_size)
    raise RuntimeError("could not draw a solvable problem")
