"""Hidden scenarios of lab trajopt: the public checks on cases and problems drawn from the
submission's hidden seed (course secret + the graded code). Never shipped.

Every formula case is built so that each typical wrong variant changes its answer (a waypoint
inside a cylinder, one in two margins at once, the start in a margin, a segment-only
collision in a fixed share of the collision cases), so that a bug loses the same share of points
whatever the draw. Random planning problems come from families whose fairness the lab's tests
check over many draws; the clutter fields are also screened here with the oracle's descent.
"""
import numpy as np

from autograder.lab.scenario import Verdict, scenario

from . import oracle as O
from .checks import TURN_LIMIT, close, length, sharpest_turn
from .problems import CLUTTER, PARAMS, Problem
from .scenarios import (VALUE_RTOL, VALUE_ATOL, check_clears_obstacles, check_descent_rules, check_drive,
                        check_free_space, check_in_collision, check_numerical_gradient, check_objective,
                        check_obstacle_cost, check_obstacle_gradient, check_plans, check_restarts,
                        check_smoothness_cost, check_smoothness_gradient, check_straight_line)

FORMS = ("list", "tuple", "array")


def import_first(ctx, function):
    """Wait for the student's module before drawing cases: the engine counts the import
    deadline from the worker's start, so grader work done first could be billed to it."""
    ctx.student.has(function)


def _unit(angle):
    return np.array([np.cos(angle), np.sin(angle)])


def _combined(*verdicts, weights, names):
    """One verdict of several checks, its reason led by the first that lost points."""
    score = sum(w * v.score for w, v in zip(weights, verdicts))
    order = sorted(range(len(verdicts)), key=lambda k: verdicts[k].score >= 1.0)
    reason = "; ".join(f"{names[k]}: {verdicts[k].reason}" for k in order)
    figures = [f for k in order for f in verdicts[k].figures]
    return Verdict(score, reason, figures=figures)


# --- formula cases ------------------------------------------------------------------------------
def random_ends(rng, spread=1.5, reach=(0.4, 1.2)):
    """A start away from the origin (so the boundary terms show) and a goal `reach` from it."""
    start = rng.uniform(-spread, spread, 2)
    start += 0.3 * np.sign(start)
    return start, start + rng.uniform(*reach) * _unit(rng.uniform(-np.pi, np.pi))


def random_straight_cases(rng, count=6):
    cases = []
    for k in range(count):
        form = ("list", "tuple", "array", "int_array")[k % 4]
        start, goal = random_ends(rng)
        if form == "int_array":
            start, goal = np.round(start * 4), np.round(goal * 4) + [1, 0]
        cases.append(O.straight_case(start, goal, int(rng.integers(0, 21)), form))
    return cases


def random_smoothness_cases(rng, count=12):
    cases = []
    for k in range(count):
        form = ("list", "tuple", "array", "int_array")[k % 4]
        start, goal = random_ends(rng)
        n = int(rng.integers(1, 15))
        xi = O.jittered(rng, start, goal, n, rng.uniform(0.01, 0.1))
        if form == "int_array":
            xi = np.round(xi * 10)
            xi[-1] += [0, 1] if np.array_equal(xi[-1], xi[0]) else [0, 0]
        cases.append(O.smoothness_case(f"hidden trajectory {k + 1}, N = {n}", xi, form))
    return cases


def random_obstacle_field(rng, epsilon, radius, n):
    """(xi, obstacles): a jittered line that runs through one cylinder, has one waypoint in two
    margins at once and its start in a third margin, and passes a fourth cylinder far away."""
    start, goal = random_ends(rng, spread=1.0, reach=(0.6, 1.0))
    xi = O.jittered(rng, start, goal, n, 0.01)
    through, between = int(rng.integers(1, n // 2 + 1)), int(rng.integers(n // 2 + 1, n + 1))
    r = rng.uniform(0.04, 0.08)
    obstacles = [(*(xi[through] + 0.3 * r * _unit(rng.uniform(-np.pi, np.pi))), r)]
    bearing = rng.uniform(-np.pi, np.pi)
    for turn in (0.0, rng.uniform(1.8, 2.6)):            # two margins meet at waypoint `between`
        r = rng.uniform(0.03, 0.07)
        gap = rng.uniform(0.25, 0.75) * epsilon
        obstacles.append((*(xi[between] + (r + radius + gap) * _unit(bearing + turn)), r))
    r = rng.uniform(0.03, 0.07)
    away = xi[1] - xi[0]
    side = np.arctan2(-away[1], -away[0]) + rng.uniform(-1.0, 1.0)   # behind the start
    obstacles.append((*(xi[0] + (r + radius + rng.uniform(0.25, 0.75) * epsilon) * _unit(side)), r))
    far = xi[n // 2] + 0.6 * _unit(rng.uniform(-np.pi, np.pi))
    obstacles.append((*far, rng.uniform(0.03, 0.07)))
    order = rng.permutation(len(obstacles))
    return xi, [tuple(float(v) for v in obstacles[k]) for k in order]


def random_obstacle_cases(rng, count=10):
    cases = []
    for k in range(count):
        epsilon = float(rng.uniform(0.03, 0.12))
        radius = float(rng.uniform(0.02, 0.07)) if k % 2 == 0 else None
        n = int(rng.integers(8, 17))
        xi, obstacles = random_obstacle_field(rng, epsilon, PARAMS["robot_radius"] if radius is None else radius, n)
        cases.append(O.obstacle_case(f"hidden field {k + 1}", xi, obstacles, epsilon, robot_radius=radius,
                                     form=FORMS[k % 3], obstacle_form=FORMS[(k + 1) % 3]))
    return cases


def random_params(rng):
    return {"weight": float(rng.uniform(0.05, 1.0)), "epsilon": float(rng.uniform(0.03, 0.1)),
            "robot_radius": float(rng.uniform(0.02, 0.07))}


def random_objective_cases(rng, count=6):
    cases = []
    for k in range(count):
        params = random_params(rng)
        xi, obstacles = random_obstacle_field(rng, params["epsilon"], params["robot_radius"], int(rng.integers(6, 13)))
        cases.append(O.objective_case(f"hidden objective {k + 1}", xi, obstacles, params, form=FORMS[k % 3]))
    return cases


def random_numerical_cases(rng, count=8):
    cases = []
    for k in range(count):
        params = random_params(rng)
        xi, obstacles = random_obstacle_field(rng, params["epsilon"], params["robot_radius"], int(rng.integers(5, 9)))
        delta = None if k % 2 == 0 else float(rng.uniform(0.005, 0.03))
        cases.append(O.numerical_case(f"hidden gradient check {k + 1}" + ("" if delta is None else f", delta={delta:.3g}"),
                                      xi, obstacles, params, delta=delta, form=FORMS[k % 3]))
    return cases


def random_polyline(rng, n):
    """n + 2 waypoints, segments 0.2 to 0.35 m long, turning by less than 1.2 rad at each."""
    heading = rng.uniform(-np.pi, np.pi)
    points = [rng.uniform(-1, 1, 2)]
    for _ in range(n + 1):
        heading += rng.uniform(-1.2, 1.2)
        points.append(points[-1] + rng.uniform(0.2, 0.35) * _unit(heading))
    return np.array(points)


def random_collision_cases(rng, count=12):
    """A third free (3-15 mm clear), a third with a waypoint in a cylinder, a third colliding only
    between two waypoints (in the first, a middle or the last segment, in turn)."""
    cases, attempts = [], 0
    while len(cases) < count:
        attempts += 1
        k = len(cases)
        kind = ("free", "waypoint", "segment")[k % 3]
        radius = float(rng.uniform(0.02, 0.07)) if k % 2 == 0 else None
        robot = PARAMS["robot_radius"] if radius is None else radius
        n = int(rng.integers(2, 7))
        xi = random_polyline(rng, n)
        r = float(rng.uniform(0.02, 0.05))
        if kind == "waypoint":
            at = int(rng.integers(0, n + 2))
            centre = xi[at] + rng.uniform(0.0, r + robot - 0.004) * _unit(rng.uniform(-np.pi, np.pi))
        else:
            segment = (0, n // 2, n)[(k // 3) % 3] if kind == "segment" else int(rng.integers(0, n + 1))
            a, b = xi[segment], xi[segment + 1]
            along = (b - a) / np.linalg.norm(b - a)
            gap = -rng.uniform(0.004, 0.015) if kind == "segment" else rng.uniform(0.003, 0.015)
            centre = a + rng.uniform(0.4, 0.6) * (b - a) + (r + robot + gap) * np.array([-along[1], along[0]]) \
                * rng.choice([-1, 1])
        far = [(*(xi[int(rng.integers(0, n + 2))] + 0.5 * _unit(rng.uniform(-np.pi, np.pi))), 0.03)]
        obstacles = far + [(*centre, r)]     # the one that matters last: every obstacle is tested
        case = O.collision_case(f"hidden {kind} {k + 1}", xi, [tuple(map(float, o)) for o in obstacles],
                                robot_radius=radius, form=FORMS[k % 3])
        wanted = {"free": (False, False), "waypoint": (True, True), "segment": (True, False)}[kind]
        clear = O.collides(xi, far, robot) is False
        if (case["expected"], case["variants"]["waypoints_only"]) == wanted and clear:
            cases.append(case)
        assert attempts < 50 * count, "random_collision_cases: no case found"
    return cases


# --- descents and problems ------------------------------------------------------------------------
def random_descent_cases(rng):
    """Known descents: 1 to 8 safe steps, max_iterations = 0, and a tolerance met at xi0."""
    cases = []
    plans = [("steps", 1), ("steps", 2), ("steps", 3), ("steps", 5), ("none", 0), ("tolerance", 0)]
    for k, (kind, steps) in enumerate(plans):
        params = random_params(rng)
        xi0, obstacles = random_obstacle_field(rng, params["epsilon"], params["robot_radius"], int(rng.integers(6, 13)))
        step = float(rng.uniform(0.4, 0.95) / O.curvature_bound(obstacles, params))
        settings = {"step_size": round(step, 6)}
        if kind == "steps":
            settings["max_iterations"] = steps
        elif kind == "none":
            settings["max_iterations"] = 0
        else:
            norm = float(np.linalg.norm(O.total_gradient(xi0, obstacles, params)))
            settings["tolerance"] = round(norm * rng.uniform(1.05, 2.0), 6)
        cases.append(O.descent_case(f"hidden descent {k + 1}", xi0, obstacles, params, form=FORMS[k % 3], **settings))
    return cases


def random_free_space_cases(rng):
    cases = []
    for k in range(3):
        start, goal = random_ends(rng)
        n = int(rng.integers(4, 13))
        xi0 = O.jittered(rng, start, goal, n, rng.uniform(0.03, 0.1))
        step = round(float(rng.uniform(0.1, 0.25)), 4)
        if k < 2:
            settings = {"step_size": step, "tolerance": round(float(10 ** rng.uniform(-5, -3)), 8),
                        "max_iterations": 4000}
        else:
            settings = {"step_size": step, "tolerance": 1e-9, "max_iterations": int(rng.integers(5, 40))}
        cases.append(O.free_space_case(f"hidden free space {k + 1}", xi0, form=FORMS[k % 3], **settings))
    return cases


def free_space_oracle_checks(case, record, xi, status, history):
    oracle_checks(case, xi, status, history, [], PARAMS, record["settings"]["tolerance"])


def field_oracle_checks(case, problem, xi, status, history):
    oracle_checks(case, xi, status, history, problem.obstacles, problem.params, problem.setting("tolerance"))


def oracle_checks(case, xi, status, history, obstacles, params, tolerance):
    """The checks only the oracle can make on a student's descent: a 'converged' result meets
    the tolerance, and history[-1] is U of the returned trajectory."""
    norm = float(np.linalg.norm(O.total_gradient(xi, obstacles, params)))
    if status == "converged":
        case.check(norm <= tolerance * (1 + 1e-6) + 1e-12,
                   f"'converged' with |grad U| = {norm:.3g} > tolerance {tolerance:g}: is the tolerance used?")
    value = O.total(xi, obstacles, params)
    case.check(close(history[-1], value, VALUE_RTOL, VALUE_ATOL),
               f"history[-1] is {history[-1]:.6g}, but U at the returned trajectory is {value:.6g}")


def random_dead_centre(rng, name):
    """A cylinder dead on a straight line along the x or the y axis (the coordinate across is
    exactly 0.0, so nothing but a restart leaves the line), start and goal either way round."""
    length = float(rng.uniform(0.7, 0.9))
    offset = float(rng.uniform(-0.3, 0.3))
    centre = offset + float(rng.uniform(0.42, 0.58)) * length
    r = float(rng.uniform(0.05, 0.08))
    ends = [offset, offset + length]
    if rng.uniform() < 0.5:
        ends.reverse()
    n = 16
    if rng.uniform() < 0.5:
        return Problem(name, (round(ends[0], 6), 0.0), (round(ends[1], 6), 0.0), [(round(centre, 6), 0.0, round(r, 6))],
                       settings={"n_waypoints": n})
    return Problem(name, (0.0, round(ends[0], 6)), (0.0, round(ends[1], 6)), [(0.0, round(centre, 6), round(r, 6))],
                   settings={"n_waypoints": n})


def fair_first_attempt(problem):
    """Does the straight line's descent (the handout's, as every honest one) end free with room
    for every honest variant: 2 cm of clearance, gentle corners, well within the length bound?"""
    xi = O.descend(O.line(problem.start, problem.goal, problem.setting("n_waypoints")), problem.obstacles,
                   problem.params, problem.setting("step_size"), problem.setting("tolerance"),
                   problem.setting("max_iterations"))[0]
    clearance = min(float(np.min(O.segment_distances(xi, (cx, cy)))) - r - problem.radius
                    for cx, cy, r in problem.obstacles)
    bound = O.length_bound(problem)
    return (clearance >= 0.02 and sharpest_turn(xi)[0] <= TURN_LIMIT - 0.15
            and bound is not None and length(xi) <= 0.93 * bound), bound


def random_clutter(rng, name, attempts=40):
    """3 to 5 cylinders between a start and a goal about 1 m apart, at least two of them within
    a margin of the straight line, none on it (no symmetric saddle), the start and goal clear."""
    for _ in range(attempts):
        start = (0.0, float(rng.uniform(-0.2, 0.2)))
        goal = (float(rng.uniform(0.9, 1.1)), float(rng.uniform(-0.2, 0.2)))
        line = O.line(start, goal, 40)
        obstacles = []
        for _ in range(int(rng.integers(3, 6))):
            r = float(rng.uniform(0.04, 0.07))
            c = line[int(rng.integers(8, 33))] + rng.uniform(-0.2, 0.2) * np.array([0.0, 1.0])
            off_line = float(np.min(O.segment_distances(line, c)))
            apart = all(np.hypot(c[0] - o[0], c[1] - o[1]) > r + o[2] + 2 * PARAMS["robot_radius"] + 0.03
                        for o in obstacles)
            if off_line > 0.03 and apart:
                obstacles.append((round(float(c[0]), 6), round(float(c[1]), 6), round(r, 6)))
        near = sum(float(np.min(O.segment_distances(line, o[:2]))) < o[2] + PARAMS["robot_radius"] + PARAMS["epsilon"]
                   for o in obstacles)
        if len(obstacles) < 3 or near < 2:
            continue
        if rng.uniform() < 0.5:
            start, goal = goal, start
        problem = Problem(name, start, goal, obstacles)
        fair, bound = fair_first_attempt(problem)
        if fair:
            return problem, bound
    return CLUTTER, O.length_bound(CLUTTER)


# --- the scenarios ---------------------------------------------------------------------------------
@scenario(points=6)
def hidden_smoothness(ctx):
    """smoothness_cost and smoothness_gradient on hidden trajectories"""
    import_first(ctx, "smoothness_cost")
    cases = random_smoothness_cases(ctx.rng)
    return _combined(check_smoothness_cost(ctx, cases), check_smoothness_gradient(ctx, cases), weights=(0.4, 0.6),
                     names=("smoothness_cost", "smoothness_gradient"))


@scenario(points=8)
def hidden_obstacles(ctx):
    """obstacle_cost and obstacle_gradient on hidden cylinders, margins and robots"""
    import_first(ctx, "obstacle_cost")
    cases = random_obstacle_cases(ctx.rng)
    return _combined(check_obstacle_cost(ctx, cases, curve=False), check_obstacle_gradient(ctx, cases),
                     weights=(0.4, 0.6), names=("obstacle_cost", "obstacle_gradient"))


@scenario(points=6)
def hidden_objective_and_numerical_gradient(ctx):
    """objective, objective_gradient and numerical_gradient with hidden constants and deltas"""
    import_first(ctx, "objective")
    objective = check_objective(ctx, random_objective_cases(ctx.rng))
    numerical = check_numerical_gradient(ctx, random_numerical_cases(ctx.rng))
    return _combined(objective, numerical, weights=(0.5, 0.5), names=("objective", "numerical_gradient"))


@scenario(points=6)
def hidden_straight_line_and_collisions(ctx):
    """straight_line and in_collision on hidden ends and trajectories"""
    import_first(ctx, "straight_line")
    straight = check_straight_line(ctx, random_straight_cases(ctx.rng))
    collisions = check_in_collision(ctx, random_collision_cases(ctx.rng))
    return _combined(straight, collisions, weights=(0.3, 0.7), names=("straight_line", "in_collision"))


@scenario(points=8)
def hidden_descents(ctx):
    """optimize: hidden known descents, free-space convergence, and a hidden field cleared"""
    import_first(ctx, "optimize")
    rules = check_descent_rules(ctx, random_descent_cases(ctx.rng))
    free = check_free_space(ctx, random_free_space_cases(ctx.rng), extra=free_space_oracle_checks)
    problem, bound = random_clutter(ctx.rng, "hidden field")
    xi0 = O.line(problem.start, problem.goal, problem.setting("n_waypoints"))
    cleared = check_clears_obstacles(ctx, [(problem, O.in_form(xi0, "array"), O.total(xi0, problem.obstacles,
                                                                                     problem.params), bound)],
                                     extra=field_oracle_checks)
    return _combined(rules, free, cleared, weights=(0.4, 0.3, 0.3), names=("known descents", "free space", "a field"))


@scenario(points=8)
def hidden_plans(ctx):
    """plan: a hidden cylinder dead on the line (restarts, seeds) and a hidden clutter field"""
    import_first(ctx, "plan")
    trap = random_dead_centre(ctx.rng, "hidden dead centre")
    seeds = tuple(int(s) for s in ctx.rng.choice(np.arange(1, 10_000), 2, replace=False))
    trap = trap.with_settings(seed=seeds[0])
    restarts = check_restarts(ctx, trap, O.length_bound(trap), seeds=seeds[1:])
    field, bound = random_clutter(ctx.rng, "hidden clutter")
    plans = check_plans(ctx, [(field, bound)], "plan through a hidden field")
    return _combined(restarts, plans, weights=(0.6, 0.4), names=("restarts", "clutter"))


@scenario(points=6)
def hidden_epuck_drive(ctx):
    """The e-puck drives your plan through a hidden field without contact"""
    import_first(ctx, "plan")
    field, _ = random_clutter(ctx.rng, "hidden drive")
    return check_drive(ctx, [field])
