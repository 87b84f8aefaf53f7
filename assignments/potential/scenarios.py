"""Public scenarios of lab potential.

Forces are checked against answers recorded from the handout's formulas at release time
(expected.json, written by the grader-side oracle.py: nothing shipped computes a force or the
potential), and the hints name the wrong formula a force matches from the same record. Paths are
judged by what they do: they start at the start, never step farther than step_size, never
enter a grown obstacle, and end the way the field dictates: at the goal, or stuck near a
local minimum of U well before max_steps. Finally the simulated e-puck drives the path in
pybullet among the real (ungrown) cylinders, steered by the grader's own pure-pursuit
controller, and must not touch any of them.

The check_* functions take cases with their answers (oracle.py's plain-data records) or fields
(public ones with their recorded pictures and trap minima: recorded_fields); hidden.py feeds
them its own.
"""
from dataclasses import replace
from functools import partial

import numpy as np

from autograder.lab.recorded import expected as recorded
from autograder.lab.scenario import BadReturnValue, Tally, expect_array, expect_vector, scenario

from .fields import PARAMS, Field, path_clearance, step_lengths, trap_obstacles, wall_with_gap
from .plotting import drive_figures, force_figure, overlay_figure, path_figures
from .tracking import ARRIVED, analytic_clearance, follow

FORCE_RTOL, FORCE_ATOL = 1e-6, 1e-9
STEP_SLACK = 1e-6          # relative: a step may be step_size (1 + 1e-6) long
START_TOLERANCE = 1e-6     # m
SETTLE_DISTANCE = 0.05     # m: a "stuck" path must end this close to a minimum of U
STATUSES = ("reached", "stuck", "max_steps")


def as_input(values, kind):
    """The same numbers as a list, a tuple or an array: the contract accepts all three. Whole
    numbers go as ints (an integer array, or a list of ints), the way a caller writes them."""
    values = np.asarray(values, dtype=float)
    if np.all(values == np.round(values)):
        values = values.astype(int)
    return {"list": values.tolist(), "tuple": tuple(values.tolist()), "array": values}[kind]


INT_HINT = (" (the input was whole numbers, sent as ints: does an integer array keep its dtype, "
            "np.zeros_like(p) or an in-place +=? convert with np.asarray(p, dtype=float))")


def int_hint(inputs, answer, expected):
    """INT_HINT when the inputs were whole numbers and the answer looks truncated to them."""
    whole = all(np.all(np.asarray(v, dtype=float) == np.round(np.asarray(v, dtype=float))) for v in inputs)
    if whole and np.all(answer == np.round(answer)) and not np.all(expected == np.round(expected)):
        return INT_HINT
    return ""


def fmt(v, digits=4):
    return "(" + ", ".join(f"{x:.{digits}g}" for x in np.asarray(v, dtype=float).ravel()) + ")"


def force_ok(answer, expected):
    return float(np.linalg.norm(answer - expected)) <= FORCE_RTOL * float(np.linalg.norm(expected)) + FORCE_ATOL


# The wrong repulsive formulas students often write, as named in a record's "variants", in the
# order the hint tries them.
VARIANT_HINTS = (
    ("no_cutoff", "nonzero beyond rho0: is the cut-off rho <= rho0 missing?"),
    ("centre_distance", "this uses the distance to the centre; rho is the distance to the SURFACE, |p - c| - r"),
    ("no_rho_squared", "the 1/rho^2 factor of the gradient is missing"),
)


def force_hint(answer, expected, variants=None):
    """A short diagnosis of a wrong force: sign flip, or a known wrong formula it matches
    (variants: {name: that formula's force}, recorded with the case)."""
    if np.linalg.norm(expected) > 0 and force_ok(-answer, expected):
        return " (the sign is flipped: the force is MINUS the gradient)"
    for name, why in VARIANT_HINTS:
        if name in (variants or {}):
            value = np.asarray(variants[name], dtype=float)
            if force_ok(answer, value) and not force_ok(value, expected):
                return f" ({why})"
    return ""


# --- forces ---------------------------------------------------------------------------------
def check_attractive(ctx, cases):
    """cases: {"p", "goal", "k_att", "expected"} (F_att = -k_att (p - g))."""
    tally, points, expected, answers, oks = Tally(), [], [], [], []
    for index, record in enumerate(cases):
        kind = ("list", "tuple", "array")[index % 3]
        p, goal, k_att = record["p"], record["goal"], record["k_att"]
        want = np.asarray(record["expected"], dtype=float)
        points.append(p), expected.append(want), answers.append(None), oks.append(False)
        with tally.case(f"p={fmt(p)}, goal={fmt(goal)}, k_att={k_att:g}") as case:
            got = expect_vector(ctx.student.attractive_force(as_input(p, kind), as_input(goal, kind), k_att),
                                2, "attractive_force")
            answers[-1] = got
            oks[-1] = case.check(force_ok(got, want), f"returned {fmt(got)}, expected {fmt(want)}"
                                 + (force_hint(got, want) or int_hint((p, goal), got, want)))
    figure = partial(force_figure, points, expected, answers, oks, [], "attractive_force: direction at each test point")
    return tally.verdict("attractive forces match -k_att (p - g)", figures=[figure])


def check_repulsive(ctx, cases, title="repulsive_force: direction at each test point", shown=None):
    """cases: {"label", "p", "obstacles", "k_rep", "rho0", "expected", "variants"}; shown: the
    figure's cases at most (the wrong ones first; None: all)."""
    tally, points, expected, answers, oks = Tally(), [], [], [], []
    for index, record in enumerate(cases):
        kind = ("list", "tuple", "array")[index % 3]
        label, p, obstacles, k_rep, rho0 = (record[k] for k in ("label", "p", "obstacles", "k_rep", "rho0"))
        want = np.asarray(record["expected"], dtype=float)
        points.append(p), expected.append(want), answers.append(None), oks.append(False)
        with tally.case(f"{label}: p={fmt(p)}, obstacles={[fmt(o, 3) for o in obstacles]}, "
                        f"k_rep={k_rep:g}, rho0={rho0:g}") as case:
            obstacle_arg = ([list(o) for o in obstacles] if index % 2 == 0 or not obstacles
                            else np.asarray(obstacles, dtype=float))   # an (n, 3) array is fine too
            got = expect_vector(ctx.student.repulsive_force(as_input(p, kind), obstacle_arg, k_rep, rho0),
                                2, "repulsive_force")
            answers[-1] = got
            oks[-1] = case.check(force_ok(got, want), f"returned {fmt(got)}, expected {fmt(want)}"
                                 + force_hint(got, want, record["variants"]))
    picked = sorted(sorted(range(len(cases)), key=lambda i: oks[i])[:shown])   # the wrong ones first
    drawn = []
    for i in picked:
        drawn += [o for o in cases[i]["obstacles"] if o not in drawn]
    figure = partial(force_figure, *([values[i] for i in picked] for values in (points, expected, answers, oks)),
                     drawn, title)
    return tally.verdict("repulsive forces match the formula", figures=[figure])


def check_total(ctx, cases):
    """cases: {"p", "goal", "obstacles", "params", "expected"}."""
    tally, points, expected, answers, oks, drawn = Tally(), [], [], [], [], []
    for record in cases:
        p, goal, obstacles, params = (record[k] for k in ("p", "goal", "obstacles", "params"))
        want = np.asarray(record["expected"], dtype=float)
        points.append(p), expected.append(want), answers.append(None), oks.append(False)
        drawn += [o for o in obstacles if o not in drawn]
        shown = {k: float(f"{v:.3g}") for k, v in params.items()}
        with tally.case(f"p={fmt(p)}, goal={fmt(goal)}, params={shown}") as case:
            got = expect_vector(ctx.student.total_force(as_input(p, "list"), as_input(goal, "tuple"),
                                                        [list(o) for o in obstacles], dict(params)),
                                2, "total_force")
            answers[-1] = got
            oks[-1] = case.check(force_ok(got, want), f"returned {fmt(got)}, expected {fmt(want)}"
                                 + force_hint(got, want))
    figure = partial(force_figure, points, expected, answers, oks, drawn, "total_force: direction at each test point")
    return tally.verdict("total forces equal F_att + F_rep with the given params", figures=[figure])


@scenario(points=6)
def attractive_force_matches(ctx):
    """attractive_force is -k_att (p - goal)"""
    return check_attractive(ctx, recorded(__file__)["attractive_force"])


@scenario(points=12)
def repulsive_force_matches(ctx):
    """repulsive_force: cut-off at rho0, distance to the surface, away from the obstacle, summed"""
    return check_repulsive(ctx, recorded(__file__)["repulsive_force"])


@scenario(points=6)
def total_force_matches(ctx):
    """total_force is the sum of both, with k_att, k_rep and rho0 taken from params"""
    return check_total(ctx, recorded(__file__)["total_force"])


# --- planning -------------------------------------------------------------------------------
def call_plan(ctx, f):
    """The student's (path, status) for field f, validated as plain data."""
    answer = ctx.student.plan_path(as_input(f.start, "list"), as_input(f.goal, "list"), f.obstacle_list(),
                                   dict(f.params), **f.kwargs())
    if not isinstance(answer, (list, tuple)) or len(answer) != 2:
        raise BadReturnValue(f"plan_path returned {type(answer).__name__}, expected a tuple (path, status)")
    path = expect_array(answer[0], (None, 2), "plan_path's path")
    status = answer[1]
    if not isinstance(status, str) or status not in STATUSES:
        raise BadReturnValue(f"plan_path's status is {status!r}, expected one of {', '.join(STATUSES)}")
    if len(path) == 0:
        raise BadReturnValue("plan_path returned an empty path (it should start with the start)")
    return path, status


def judge_path(case, f, path, status):
    """Record the first thing wrong with a planned path on `case`."""
    goal, start = np.asarray(f.goal, dtype=float), np.asarray(f.start, dtype=float)
    case.check(np.linalg.norm(path[0] - start) <= START_TOLERANCE,
               f"the path starts at {fmt(path[0])}, not at the start {fmt(start)}")
    steps = step_lengths(path)
    if len(steps) and np.linalg.norm(path[-1] - goal) <= 1e-9 and len(path) > 1 \
            and np.linalg.norm(path[-2] - goal) <= f.goal_tolerance:
        steps = steps[:-1]   # a last hop onto the goal itself, from within goal_tolerance, is fine
    if len(steps):
        longest = int(np.argmax(steps))
        case.check(steps[longest] <= f.step_size * (1 + STEP_SLACK),
                   f"step {longest + 1} is {steps[longest]:.4g} m long, more than step_size={f.step_size:g}")
    clearance, which = path_clearance(path, f.obstacles)
    if which is not None:
        cx, cy, r = f.obstacles[which]
        case.check(clearance >= -1e-9, f"the path enters the grown obstacle at ({cx:.3f}, {cy:.3f}), "
                                       f"r={r:.3f}, by {-clearance * 1000:.1f} mm")
    final_gap = float(np.linalg.norm(path[-1] - goal))
    steps_used = len(path) - 1
    if f.expect == "reached":
        cause = {"stuck": ": the stuck detector fired while the path still made progress, or a wrong force "
                          "made a minimum that the true field does not have",
                 "max_steps": ": too slow, or a step rule that stalls before goal_tolerance"}.get(status, "")
        case.check(status == "reached", f"status {status!r} after {steps_used} steps, {final_gap:.3f} m "
                                        f"from the goal; this field leads to the goal ('reached'){cause}")
        case.check(final_gap <= f.goal_tolerance + 1e-9,
                   f"'reached' but the last point is {final_gap:.3f} m from the goal "
                   f"(goal_tolerance={f.goal_tolerance:g})")
    elif f.expect == "stuck":
        params_hint = ("" if f.params == PARAMS else
                       f" (with this field's params {f.params}: does plan_path use the params it is given?)")
        case.check(status == "stuck", f"status {status!r} after {steps_used} steps; the field has a "
                                      f"local minimum in the way, expected 'stuck' before max_steps" + params_hint)
        case.check(steps_used < f.max_steps, f"'stuck' only after all {f.max_steps} steps: detect the "
                                             f"minimum while steps remain")
        minimum = np.asarray(f.minimum, dtype=float)
        settle = float(np.linalg.norm(minimum - path[-1]))
        case.check(settle <= SETTLE_DISTANCE,
                   f"'stuck' at {fmt(path[-1], 3)}, but U still descends {settle:.3f} m from there to the "
                   f"minimum at {fmt(minimum, 3)}: the detector fired too early (or, if repulsive_force or "
                   f"total_force fails its check, your field's minimum is not the true one: fix the forces first)")
    else:  # max_steps
        case.check(status == "max_steps", f"status {status!r}; with max_steps={f.max_steps} the budget runs "
                                          f"out while the path still makes progress: expected 'max_steps'")
        case.check(len(path) <= f.max_steps + 1, f"{steps_used} steps taken with max_steps={f.max_steps}")
    return final_gap


def check_plans(ctx, fields, title, overlay=False):
    """plan_path on each field, judged by judge_path; one panel per field in the figure (or all
    paths in one panel: overlay=True, for fields without obstacles)."""
    tally, panels, metrics = Tally(), [], {}
    for f in fields:
        path, status = None, "-"
        with tally.case(f"{f.name} (step_size={f.step_size:g}, max_steps={f.max_steps})") as case:
            path, status = call_plan(ctx, f)
            judge_path(case, f, path, status)
            clearance = path_clearance(path, f.obstacles)[0]
            if np.isfinite(clearance):
                metrics[f"{f.name}: clearance (m)"] = round(clearance, 4)
            metrics[f"{f.name}: steps"] = len(path) - 1
        last = tally.cases[-1]
        panels.append((f, path, last.ok, status, "" if last.ok else _short(last.why)))
    figure = partial(overlay_figure if overlay else path_figures, panels, title)
    return tally.verdict("paths valid", metrics=metrics, figures=[figure])


def _short(text, limit=120):
    return text if len(text) <= limit else text[:limit - 3] + "..."


FREE_SPACE = [
    Field("free space", (0.0, 0.0), (0.8, 0.3), []),
    Field("free space, step 0.02", (0.5, 0.5), (-0.3, 0.1), [], step_size=0.02, goal_tolerance=0.03),
    Field("free space, step 0.005", (0.2, -0.4), (0.25, -0.1), [], step_size=0.005, goal_tolerance=0.01),
    Field("budget too small", (0.0, 0.0), (1.0, -0.2), [], max_steps=30, expect="max_steps"),
]
ONE_OBSTACLE = [
    Field("one obstacle", (0.0, 0.0), (1.0, 0.05), [(0.5, -0.02, 0.1)]),
    Field("one obstacle, step 0.02", (0.9, -0.3), (0.0, 0.15), [(0.45, -0.05, 0.12)], step_size=0.02,
          goal_tolerance=0.03),
]
CLUTTER = [
    Field("clutter", (0.0, 0.0), (1.1, 0.1),
          [(0.25, 0.08, 0.08), (0.45, -0.1, 0.09), (0.6, 0.15, 0.08), (0.8, -0.13, 0.085), (0.95, 0.25, 0.07)]),
    Field("clutter, step 0.005", (1.0, 0.3), (0.0, -0.15),
          [(0.75, 0.15, 0.09), (0.55, 0.32, 0.07), (0.45, 0.0, 0.08), (0.25, -0.2, 0.075), (0.2, 0.12, 0.08)],
          step_size=0.005),
]
NARROW = [
    Field("narrow passage", (0.0, -0.25), (0.9, 0.1), wall_with_gap((0.45, 0.0), np.pi / 2, 0.115)),
    Field("narrow passage, tilted, step 0.02", (0.0, 0.3), (0.85, -0.1), wall_with_gap((0.45, 0.0), 2.0, 0.115),
          step_size=0.02, goal_tolerance=0.03),
    # the same kind of gap, closed by these params' reach (rho0) and strength (k_rep): the
    # default params pass it, so a planner that drops params reaches the goal instead
    Field("passage closed by rho0 = 0.25", (0.0, 0.04), (0.9, -0.05), wall_with_gap((0.45, 0.0), np.pi / 2, 0.125),
          params={"k_att": 1.0, "k_rep": 2e-3, "rho0": 0.25}, expect="stuck"),
]
TRAPS = [
    Field("U-shaped trap", (0.0, 0.0), (0.9, 0.0), trap_obstacles((0.3, 0.0), 0.0, 0.3, 0.25), expect="stuck"),
    Field("U-shaped trap, turned", (0.2, 0.6), (0.25, -0.3), trap_obstacles((0.2, 0.3), -np.pi / 2, 0.32, 0.22),
          expect="stuck"),
]


def recorded_fields(fields):
    """The public fields with what the oracle recorded of them (expected.json): their pictures,
    and a trap's local minimum."""
    answers = recorded(__file__)
    return [replace(f, picture=answers["pictures"].get(f.name), minimum=answers["minima"].get(f.name))
            for f in fields]


@scenario(points=8)
def plan_path_free_space(ctx):
    """plan_path in free space: reaches the goal in steps of at most step_size; 'max_steps' when the budget ends"""
    return check_plans(ctx, recorded_fields(FREE_SPACE), "plan_path in free space", overlay=True)


@scenario(points=8)
def plan_path_one_obstacle(ctx):
    """plan_path around one obstacle, never entering it"""
    return check_plans(ctx, recorded_fields(ONE_OBSTACLE), "plan_path past one obstacle")


@scenario(points=10)
def plan_path_clutter(ctx):
    """plan_path through clutter to the goal without entering any grown obstacle"""
    return check_plans(ctx, recorded_fields(CLUTTER), "plan_path through clutter")


@scenario(points=8)
def plan_path_narrow_passage(ctx):
    """plan_path through a narrow passage in a wall, and 'stuck' before one its params close"""
    return check_plans(ctx, recorded_fields(NARROW), "plan_path through a narrow passage")


@scenario(points=10)
def plan_path_trap_stuck(ctx):
    """plan_path in a U-shaped trap reports 'stuck' at the local minimum, before max_steps"""
    return check_plans(ctx, recorded_fields(TRAPS), "plan_path into a U-shaped trap: the goal is behind the U")


# --- driving the path in pybullet ------------------------------------------------------------
def check_drive(ctx, fields):
    """The e-puck drives each of the student's paths among the physical cylinders."""
    tally, metrics, runs = Tally(), {}, []
    for f in fields:
        with tally.case(f.name) as case:
            path, status = call_plan(ctx, f)
            ctx.world.reset()
            # a path that does not reach the goal fails anyway: drive a short piece for the picture
            drive = follow(ctx.world, path, f.physical_obstacles(), time_limit=None if status == "reached" else 10.0)
            clearance = analytic_clearance(drive.poses, f.physical_obstacles())
            final = drive.poses[-1][:2]
            gap = float(np.linalg.norm(final - np.asarray(f.goal)))
            metrics[f"{f.name}: clearance (m)"] = round(min(clearance, drive.clearance), 4)
            metrics[f"{f.name}: driven (s)"] = round(drive.seconds, 2)
            where = "" if drive.first_contact is None else f" at {fmt(drive.first_contact, 3)}"
            inside, which = path_clearance(path, f.obstacles)
            cause = (f"your path enters a grown obstacle by {-inside * 1000:.0f} mm" if inside < 0
                     else "the path comes too close to an obstacle")
            case.check(drive.contacts == 0, f"the e-puck touched a cylinder{where}: {cause}")
            case.check(status == "reached", f"the path ends with status {status!r}, not at the goal")
            case.check(drive.arrived and gap <= f.goal_tolerance + ARRIVED + 0.005,
                       f"the e-puck ends {gap:.3f} m from the goal")
            note = (f"clearance {clearance * 1000:.0f} mm, no contact" if case.ok else _short(case.why))
            runs.append((f, path, drive, case.ok, note))
    figures = [partial(drive_figures, runs, "The e-puck in pybullet, steered along your path by the grader's "
                                            "pure-pursuit controller")] if runs else []
    return tally.verdict("paths driven by the e-puck without touching an obstacle",
                         metrics=metrics, figures=figures)


@scenario(points=12)
def epuck_drives_path(ctx):
    """The e-puck follows your paths in pybullet without touching a cylinder"""
    return check_drive(ctx, recorded_fields([CLUTTER[0], NARROW[0]]))
