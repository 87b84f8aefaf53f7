"""Hidden scenarios of lab potential: the public checks on forces, obstacle fields and traps
drawn from the submission's hidden seed (course secret + submission name). Never shipped.

A random field is kept only when the grader's own descents (several step rules, nudged
starts) all end the same way with room to spare, so its expected outcome is fair to every
honest solution; otherwise another is drawn (deterministically, from the same rng).
"""
import numpy as np

from autograder.scenario import Verdict, scenario

from .fields import (EPUCK_RADIUS, Field, reliably_reached, reliably_trapped,
                     segment_point_distance, trap_obstacles, wall_with_gap)
from .scenarios import CLUTTER, NARROW, TRAPS, check_drive, check_plans, check_repulsive, check_total


def crosses(obstacle, a, b, slack=0.02):
    """Does the segment a-b pass within `slack` of the grown obstacle?"""
    cx, cy, r = obstacle
    distance = segment_point_distance(np.array([a], dtype=float), np.array([b], dtype=float),
                                      np.array([cx, cy]))[0]
    return distance < r + slack


def import_first(ctx):
    """Wait for the student's module before drawing fields: the engine counts the import
    deadline from the worker's start, so grader work done first could be billed to it."""
    ctx.student.has("plan_path")


def random_clutter(rng, name, attempts=300):
    """4-6 obstacles between a start near x = 0 and a goal near x = 1 m, at least two of them
    in the straight line's way, the physical cylinders apart from each other."""
    for _ in range(attempts):
        start = (0.0, float(rng.uniform(-0.2, 0.2)))
        goal = (float(rng.uniform(0.95, 1.1)), float(rng.uniform(-0.2, 0.2)))
        obstacles = []
        for _ in range(int(rng.integers(4, 7))):
            r = float(rng.uniform(0.06, 0.1))
            c = (float(rng.uniform(0.2, 0.85)), float(rng.uniform(-0.3, 0.3)))
            far_from_ends = all(np.hypot(c[0] - e[0], c[1] - e[1]) > r + 0.12 for e in (start, goal))
            apart = all(np.hypot(c[0] - o[0], c[1] - o[1]) > r + o[2] - 2 * EPUCK_RADIUS + 0.01
                        for o in obstacles)
            if far_from_ends and apart:
                obstacles.append((c[0], c[1], r))
        if len(obstacles) < 4 or sum(crosses(o, start, goal) for o in obstacles) < 2:
            continue
        if rng.uniform() < 0.5:   # half the fields are driven the other way round
            start, goal = goal, start
        f = Field(name, start, goal, obstacles, step_size=float(rng.choice([0.005, 0.01, 0.02])))
        if reliably_reached(f):
            return f
    return CLUTTER[0]


def random_passage(rng, name, attempts=100):
    for _ in range(attempts):
        angle = float(rng.uniform(1.1, 2.0))
        half_gap = float(rng.uniform(0.115, 0.13))
        normal = np.array([np.sin(angle), -np.cos(angle)])   # across the wall
        along = np.array([np.cos(angle), np.sin(angle)])
        centre = np.array([0.45, 0.0])
        start = centre - float(rng.uniform(0.35, 0.5)) * normal + float(rng.uniform(-0.25, 0.25)) * along
        goal = centre + float(rng.uniform(0.35, 0.5)) * normal + float(rng.uniform(-0.15, 0.15)) * along
        f = Field(name, tuple(start.tolist()), tuple(goal.tolist()), wall_with_gap(centre, angle, half_gap))
        if reliably_reached(f):
            return f
    return NARROW[0]


def random_trap(rng, name, attempts=100):
    """A U of circles in a random orientation, its bottom between the start and the goal."""
    for _ in range(attempts):
        heading = float(rng.uniform(-np.pi, np.pi))
        forward = np.array([np.cos(heading), np.sin(heading)])
        left = np.array([-forward[1], forward[0]])
        mouth = rng.uniform(-0.1, 0.1, 2)
        width, depth = float(rng.uniform(0.26, 0.36)), float(rng.uniform(0.2, 0.3))
        start = mouth - float(rng.uniform(0.25, 0.4)) * forward + float(rng.uniform(-0.02, 0.02)) * left
        goal = mouth + (depth + float(rng.uniform(0.2, 0.4))) * forward
        f = Field(name, tuple(start.tolist()), tuple(goal.tolist()),
                  trap_obstacles(mouth, heading, width, depth), expect="stuck")
        if reliably_trapped(f):
            return f
    return TRAPS[0]


def random_repulsive_cases(rng, count=10):
    k_rep, rho0 = float(rng.uniform(1e-4, 1e-3)), float(rng.uniform(0.08, 0.2))
    obstacles = [(float(x), float(y), float(r)) for x, y, r in
                 zip(rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, 3), rng.uniform(0.04, 0.12, 3))]
    cases = []
    while len(cases) < count:
        base = obstacles[int(rng.integers(len(obstacles)))]
        within = len(cases) % 3 != 2        # two in three inside the cut-off, one beyond it
        bearing = rng.uniform(-np.pi, np.pi)
        rho = (rng.uniform(0.2, 0.95) if within else rng.uniform(1.05, 1.6)) * rho0
        p = np.array(base[:2]) + (base[2] + rho) * np.array([np.cos(bearing), np.sin(bearing)])
        if all(np.hypot(*(p - o[:2])) - o[2] > 0.15 * rho0 for o in obstacles):
            label = "rho < rho0" if rho <= rho0 else "rho > rho0"
            cases.append((label, p, obstacles, k_rep, rho0))
    return cases


@scenario(points=10)
def hidden_forces(ctx):
    """repulsive_force and total_force on hidden obstacles, goals and constants"""
    import_first(ctx)
    repulsive = check_repulsive(ctx, random_repulsive_cases(ctx.rng))
    params = {"k_att": float(ctx.rng.uniform(0.3, 3.0)), "k_rep": float(ctx.rng.uniform(1e-4, 1e-3)),
              "rho0": float(ctx.rng.uniform(0.08, 0.2))}
    goal = ctx.rng.uniform(-0.5, 0.5, 2)
    both = check_total(ctx, [(p, goal, obstacles, params)
                             for _, p, obstacles, _, _ in random_repulsive_cases(ctx.rng, count=6)])
    return Verdict(0.6 * repulsive.score + 0.4 * both.score,
                   f"repulsive_force: {repulsive.reason}; total_force: {both.reason}",
                   figures=repulsive.figures)


@scenario(points=14)
def hidden_plan_fields(ctx):
    """plan_path through hidden obstacle fields and a hidden narrow passage"""
    import_first(ctx)
    fields = [random_clutter(ctx.rng, f"hidden clutter {k + 1}") for k in range(3)]
    fields.append(random_passage(ctx.rng, "hidden narrow passage"))
    return check_plans(ctx, fields, "plan_path on hidden fields")


@scenario(points=8)
def hidden_trap(ctx):
    """plan_path in hidden U-shaped traps reports 'stuck' before max_steps"""
    import_first(ctx)
    return check_plans(ctx, [random_trap(ctx.rng, f"hidden trap {k + 1}") for k in range(2)],
                       "plan_path into hidden U-shaped traps")


@scenario(points=10)
def hidden_epuck_drive(ctx):
    """The e-puck drives your paths through hidden obstacle fields without contact"""
    import_first(ctx)
    return check_drive(ctx, [random_clutter(ctx.rng, f"hidden field {k + 1}") for k in range(2)])

