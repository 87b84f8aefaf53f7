"""Checks of rrt(): a returned path is judged on its own merits (start, goal, step size, every
edge collision free by exact geometry and in pybullet), whatever tree produced it. The problems
are recorded (public) or drawn by oracle.py (hidden), each proven to be what it claims."""
from functools import partial

import numpy as np

from autograder.lab.scenario import CASE_FAILURES, BadReturnValue, Tally, angle_gap, expect_array

from . import figures
from .answers import END_TOLERANCE, TURN_TOLERANCE, as_input, fmt, wrap_hint, wrapped
from .collision_checks import bullet_clearance
from .geometry import path_configurations

GRADER_STEP = 0.002           # rad between configurations the grader checks along an edge
PENETRATION_TOLERANCE = 0.005  # m: what an edge checked every `resolution` = 0.02 rad can miss
BULLET_STEP = 0.01            # rad between configurations pybullet checks along a path
ATTEMPTS = 3                  # rrt() calls with different seeds before "no path" counts


def judge_path(ctx, problem, path):
    """(ok, reason, bad edge indices, metrics) for a non-empty path of the problem."""
    metrics = {"configurations": len(path)}
    if not wrapped(path):
        return False, "the path holds angles that are not wrapped to (-pi, pi]" + wrap_hint(path), [], metrics
    start_gap = float(np.linalg.norm(angle_gap(path[0], problem.start)))
    goal_gap = float(np.linalg.norm(angle_gap(path[-1], problem.goal)))
    if start_gap > END_TOLERANCE:
        return False, f"the path starts at {fmt(path[0])}, {start_gap:.3f} rad from the start", [], metrics
    if goal_gap > END_TOLERANCE:
        return (False, f"the path ends at {fmt(path[-1])}, {goal_gap:.3f} rad from the goal (does the goal "
                       "join the tree?)", [], metrics)
    steps = np.linalg.norm(angle_gap(path[:-1], path[1:]), axis=-1) if len(path) > 1 else np.zeros(0)
    metrics["longest step (rad)"] = float(steps.max()) if len(steps) else 0.0
    long_steps = np.flatnonzero(steps > problem.step_size + TURN_TOLERANCE)
    if len(long_steps):
        k = int(long_steps[0])
        return (False, f"step {k} is {steps[k]:.3f} rad, more than step_size {problem.step_size:g} "
                       f"({len(long_steps)} such steps)", list(long_steps), metrics)
    # every edge's configurations in one clearance call, then the minimum edge by edge
    dense = [path_configurations(path[k:k + 2], GRADER_STEP) for k in range(len(path) - 1)]
    edge_low = []
    if dense:
        low = problem.scene.clearance(np.concatenate(dense))
        starts = np.cumsum([0] + [len(d) for d in dense[:-1]])
        edge_low = [float(v) for v in np.minimum.reduceat(low, starts)]
    metrics["smallest clearance (m)"] = min(edge_low, default=float(problem.scene.clearance(path[0])))
    bad = [k for k, low in enumerate(edge_low) if low < -PENETRATION_TOLERANCE]
    if bad:
        k = bad[0]
        ends_free = min(float(problem.scene.clearance(path[k])), float(problem.scene.clearance(path[k + 1]))) >= 0
        hint = (": both its ends are free, so the edge jumps the circle (is every new edge checked with "
                "collision_free_segment, not only the new node?)") if ends_free else ""
        return (False, f"edge {k} ({fmt(path[k])} -> {fmt(path[k + 1])}) passes "
                       f"{-edge_low[k]:.3f} m deep through a circle ({len(bad)} such edges){hint}", bad, metrics)
    bullet = bullet_clearance(ctx.world, problem.scene, path_configurations(path, BULLET_STEP))
    metrics["pybullet smallest clearance (m)"] = float(bullet.min())
    if bullet.min() < -PENETRATION_TOLERANCE:
        return False, f"in pybullet the arm enters a cylinder by {-bullet.min():.3f} m", [], metrics
    return True, "", [], metrics


def run_planner(ctx, problem, seed):
    path = ctx.student.rrt(as_input(problem.start, seed), as_input(problem.goal, seed + 1),
                           as_input(problem.circles, seed), as_input(problem.lengths, seed + 2),
                           rng_seed=int(seed), **problem.kwargs())
    try:
        array = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise BadReturnValue(f"rrt returned {type(path).__name__}, expected a (k, 2) array") from None
    if array.size == 0:
        return np.empty((0, 2))
    return expect_array(array, (None, 2), "rrt")


def attempt(ctx, problem, attempts=ATTEMPTS):
    """Up to `attempts` rrt() calls with different seeds until a path comes back; that path
    must be valid (an RRT may miss a hard problem once; three misses in a row count).
    Returns (ok, reason, path, bad edge indices, metrics)."""
    tried, path = [], np.empty((0, 2))
    for seed in ctx.rng.integers(0, 2 ** 31, attempts):
        tried.append(int(seed))
        path = run_planner(ctx, problem, int(seed))
        if len(path):
            ok, why, bad, metrics = judge_path(ctx, problem, path)
            return ok, f"{why} (rng_seed {tried[-1]})", path, bad, metrics
    return (False, f"no path found in {attempts} tries (rng_seed {', '.join(map(str, tried))}), though the "
                   "grader's grid search finds one", path, [], {})


def check_planning(ctx, cases, title):
    tally, drawn, metrics = Tally(), [], {}
    for problem in cases:
        path, bad = np.empty((0, 2)), []
        with tally.case(problem.label) as case:
            ok, why, path, bad, found = attempt(ctx, problem)
            case.check(ok, why)
            metrics.update({f"{problem.label}: {k}": v for k, v in found.items()})
        drawn.append((problem, path, tally.cases[-1].ok, bad))
    return tally.verdict("paths valid: start to goal, steps within step_size, collision free (exact and "
                         "pybullet)", metrics=metrics, figures=[partial(planning_figure, drawn, title)])


def planning_figure(drawn, title, legend=True):
    """Each (problem, path, ok, bad edges) in a column: the C-space on top, the workspace beneath."""
    figure, axes = figures.grid_of_axes(len(drawn), rows=2, title=title)
    for index, (problem, path, ok, bad) in enumerate(drawn):
        figures.draw_problem(axes[0, index], axes[1, index], problem, path, ok, bad)
    if legend:
        figures.path_legend(figure)
    return figure


def check_failures(ctx, cases, control):
    """Problems without a path: rrt() must return an empty path, not a made-up one. Credit
    only when rrt() does find the path of a solvable control problem: returning nothing at all
    proves nothing."""
    tally, drawn = Tally(), []
    for problem in cases:
        path = np.empty((0, 2))
        with tally.case(problem.label) as case:
            path = run_planner(ctx, problem, int(ctx.rng.integers(0, 2 ** 31)))
            if len(path):
                ok, why, _, _ = judge_path(ctx, problem, path)
                case.check(False, f"returned a path of {len(path)} configurations" + (f": {why}" if why else ""))
        drawn.append((problem, path, tally.cases[-1].ok, ()))
    figure = partial(planning_figure, drawn, "No path exists: rrt() should return an empty array", legend=False)
    seed = int(ctx.rng.integers(0, 2 ** 31))
    with tally.case(f"{control.label}, twice with rng_seed {seed}") as case:
        first, again = run_planner(ctx, control, seed), run_planner(ctx, control, seed)
        case.check(first.shape == again.shape and np.array_equal(first, again),
                   f"the same rng_seed gave two different paths ({len(first)} and {len(again)} configurations): "
                   "make the generator once from it, np.random.default_rng(rng_seed), and draw every sample from it")
    verdict = tally.verdict("problems without a path answered with an empty path, the same path for the same "
                            "rng_seed", figures=[figure])
    try:
        ok, why = attempt(ctx, control)[:2]
    except CASE_FAILURES as exc:
        ok, why = False, exc.reason
    if not ok:
        verdict = verdict.overruled(0.0, f"rrt() finds no valid path on the solvable problem '{control.label}' "
                                         f"({why}), so its empty answers prove nothing")
    return verdict
