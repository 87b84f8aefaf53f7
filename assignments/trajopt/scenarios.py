"""Public scenarios of lab trajopt.

Formula cases (the costs, the gradients, the numerical gradient, the collision test, the first
steps of a descent) compare the student's answers with answers recorded at release time
(expected.json, from the grader-side oracle.py), and name the wrong variant an answer matches.
Trajectories are judged by what they do: their endpoints stay, pybullet's own distance queries
find the robot's disc clear of every cylinder at every waypoint and every 2 mm between them,
they have no sharp corner and are no longer than needed, restarts happen exactly when the
straight line's descent collides, and the simulated e-puck drives them without touching a
cylinder.

The check_* functions take the cases as records; hidden.py builds random ones with the oracle.
"""
from functools import partial

import numpy as np

from autograder.lab.recorded import expected
from autograder.lab.scenario import BadReturnValue, Tally, expect_array, scenario

from .checks import (ENDPOINT_TOLERANCE, TURN_LIMIT, BulletScene, as_input, boolean, close, fmt,
                     gradient_rows, int_hint, length, matching_hint, scalar, sharpest_turn, worst_row)
from .figures import (collision_figure, cost_curve_figure, descent_figure, drive_figure, gradient_figure,
                      numerical_figure, plan_figure, values_figure)
from .problems import (CLUTTER, DEAD_CENTRE, ONE_CYLINDER, PARAMS, START_NEAR, TWO_CYLINDERS, WALL,
                       WHOLE_NUMBERS, Problem)
from .tracking import follow

VALUE_RTOL, VALUE_ATOL = 1e-7, 1e-10
STEP_RTOL, STEP_ATOL = 1e-7, 1e-10
STATUSES = ("converged", "max_iterations")
DRIVE_LIMIT = 5.0          # m: a plan longer than this went astray and is not driven

SMOOTH_COST_HINTS = {
    "no_half": "twice the expected value: U_smooth has a factor 1/2",
    "interior_only": "the segments to the fixed start and goal are left out: U_smooth sums all N+1",
    "lengths": "this is the sum of the segments' lengths: U_smooth sums their squares"}
END_ROWS = "rows 0 and N+1 must be zero: the endpoints are not variables"
SMOOTH_GRADIENT_HINTS = {
    "no_boundary": "the boundary terms are missing: rows 1 and N lack -start and -goal (A X without b)",
    "end_rows": END_ROWS,
    "doubled": "twice the expected gradient: the 1/2 of U_smooth cancels the 2 of the square"}
OBSTACLE_HINTS = {
    "sign": "the sign is flipped: c'(d) <= 0, so the gradient points INTO the obstacle",
    "point_robot": "this treats the robot as its centre point: d = |p - c| - r - R, the disc's radius R is missing",
    "centre_distance": "this measures to the cylinder's centre: d = |p - c| - r - R also subtracts its radius r",
    "no_margin": "no cost in the margin: for 0 <= d <= epsilon, c(d) = (d - epsilon)^2 / (2 epsilon)",
    "inside_only": "no cost in the margin: for 0 <= d <= epsilon, c(d) = (d - epsilon)^2 / (2 epsilon)",
    "hinge": "this is the hinge epsilon - d, not smooth at epsilon: in the margin c(d) = (d - epsilon)^2 / (2 epsilon)",
    "parabola_inside": "inside the obstacle (d < 0) c(d) = -d + epsilon/2, a line, not the margin's parabola",
    "nearest_only": "only the nearest obstacle counts at each waypoint: sum over all of them",
    "first_only": "only the first obstacle counts: is there a return or a break inside the loop over them?",
    "interior_only": "the endpoints are left out: U_obs sums over every waypoint, start and goal included",
    "end_rows": END_ROWS,
    "default_radius": "this is the value for robot_radius = 0.037, not for the robot_radius given",
    "default_epsilon": "this is the value for epsilon = 0.05, not for the epsilon given"}
OBJECTIVE_HINTS = {
    "weight_ignored": "the weight is ignored: U = U_smooth + params['weight'] * U_obs",
    "default_weight": "this uses weight 0.1, not params['weight']",
    "default_epsilon": "this uses epsilon 0.05, not params['epsilon']",
    "default_radius": "this uses robot_radius 0.037, not params['robot_radius']",
    "smoothness_only": "the obstacle term is missing"}
NUMERICAL_HINTS = {
    "central": "these are central differences: the contract asks for forward ones, (U(xi + delta e) - U(xi)) / delta",
    "default_delta": "this is the forward difference at delta = 1e-6, not at the delta given",
    "exact": "this is the exact gradient, not the forward difference at the delta given"}
COLLISION_HINTS = {
    "waypoints_only": "only the waypoints are checked: the disc meets the cylinder BETWEEN two waypoints",
    "first_only": "only the first obstacle is checked: the one that collides comes later in the list",
    "point_robot": "this is the answer for the robot's centre point: test the disc (r + robot_radius)",
    "default_radius": "this is the answer for robot_radius = 0.037, not for the robot_radius given"}


def recorded():
    return expected(__file__)


def _end_rows_hint(answer, want):
    """' (rows 0 and N+1 ...)' when only the endpoint rows are wrong."""
    if answer.shape == want.shape and len(want) > 2 and close(answer[1:-1], want[1:-1], 1e-7, 1e-10) \
            and not close(answer, want, 1e-7, 1e-10):
        return f" ({END_ROWS})"
    return ""


def _rows(record):
    return len(record["values"])


# --- straight_line --------------------------------------------------------------------------------
def check_straight_line(ctx, cases):
    tally, panels = Tally(), []
    for c in cases:
        want = np.asarray(c["expected"])
        answer = None
        with tally.case(f"start={fmt(c['start']['values'])}, goal={fmt(c['goal']['values'])}, "
                        f"n_waypoints={c['n_waypoints']} ({c['start']['form']})") as case:
            answer = expect_array(ctx.student.straight_line(as_input(c["start"]), as_input(c["goal"]),
                                                            c["n_waypoints"]), (None, 2), "straight_line")
            hint = matching_hint(answer, want, c["variants"],
                                 {"n_total": "n_waypoints counts the INTERIOR waypoints: N + 2 rows in all",
                                  "ends_left_out": "the start and the goal are rows 0 and N+1 of the trajectory"})
            if case.check(answer.shape == want.shape, f"shape {answer.shape}, expected {want.shape}{hint}"):
                row, error = worst_row(answer, want)
                case.check(error <= 1e-9, f"row {row} is {fmt(answer[row])}, expected {fmt(want[row])}{hint}")
        panels.append((f"N = {c['n_waypoints']}", want, answer, tally.cases[-1].ok))
    return tally.verdict("straight lines right", figures=[partial(_lines_figure, panels)])


def _lines_figure(panels):
    """All the cases in one panel: the expected waypoints (grey) under the student's."""
    from autograder.lab.plots import REFERENCE_COLOR, new_figure
    from .figures import _color, draw_trajectory
    figure, axes = new_figure(5.6, 4.2)
    for label, want, answer, ok in panels:
        draw_trajectory(axes, want, REFERENCE_COLOR, style="-o", width=3, markersize=7, alpha=0.5)
        if answer is not None and answer.ndim == 2:
            draw_trajectory(axes, answer, _color(ok), style="-o", markersize=3)
        axes.annotate(label, want[0], fontsize=7, xytext=(4, 4), textcoords="offset points")
    axes.set_aspect("equal", adjustable="datalim")
    axes.set_title("straight_line: the expected waypoints (grey) and yours", fontsize=10)
    axes.set(xlabel="x (m)", ylabel="y (m)")
    return figure


# --- smoothness -----------------------------------------------------------------------------------
def check_smoothness_cost(ctx, cases):
    tally, rows = Tally(), []
    for c in cases:
        answer = None
        with tally.case(f"{c['label']} ({c['xi']['form']})") as case:
            answer = scalar(ctx.student.smoothness_cost(as_input(c["xi"])), "smoothness_cost")
            case.check(close(answer, c["cost"], VALUE_RTOL, VALUE_ATOL),
                       f"returned {answer:.6g}, expected {c['cost']:.6g}"
                       + matching_hint(answer, c["cost"], c["variants"]["cost"], SMOOTH_COST_HINTS))
        rows.append((c["label"], c["cost"], answer, tally.cases[-1].ok))
    return tally.verdict("smoothness costs right",
                         figures=[partial(values_figure, rows, "smoothness_cost: expected and yours", "U_smooth")])


def check_smoothness_gradient(ctx, cases):
    tally, panels = Tally(), []
    for c in cases:
        want, answer = np.asarray(c["gradient"]), None
        with tally.case(f"{c['label']} ({c['xi']['form']})") as case:
            answer = gradient_rows(ctx.student.smoothness_gradient(as_input(c["xi"])), _rows(c["xi"]),
                                   "smoothness_gradient")
            row, error = worst_row(answer, want)
            case.check(close(answer, want, VALUE_RTOL, VALUE_ATOL),
                       f"row {row} is {fmt(answer[row])}, expected {fmt(want[row])}"
                       + (matching_hint(answer, want, c["variants"]["gradient"], SMOOTH_GRADIENT_HINTS)
                          or _end_rows_hint(answer, want) or int_hint(c["xi"], answer, want)))
        if len(panels) < 3 and len(want) > 3:
            panels.append((c["label"], c["xi"]["values"], [], 0.0, None, want, answer, tally.cases[-1].ok))
    return tally.verdict("smoothness gradients right",
                         figures=[partial(gradient_figure, panels, "smoothness_gradient: -gradient at each waypoint "
                                          "(it straightens the trajectory)")])


# --- obstacles --------------------------------------------------------------------------------------
def _radius_kwargs(c):
    return {} if c["robot_radius"] is None else {"robot_radius": c["robot_radius"]}


def _radius(c):
    return PARAMS["robot_radius"] if c["robot_radius"] is None else c["robot_radius"]


def _radius_note(c):
    return "robot_radius left out" if c["robot_radius"] is None else f"robot_radius={c['robot_radius']:g}"


def check_obstacle_cost(ctx, cases, curve=True):
    tally, rows, distances = Tally(), [], []
    for c in cases:
        answer = None
        with tally.case(f"{c['label']} (epsilon={c['epsilon']:g}, {_radius_note(c)})") as case:
            answer = scalar(ctx.student.obstacle_cost(as_input(c["xi"]), as_input(c["obstacles"]), c["epsilon"],
                                                      **_radius_kwargs(c)), "obstacle_cost")
            case.check(close(answer, c["cost"], VALUE_RTOL, VALUE_ATOL),
                       f"returned {answer:.6g}, expected {c['cost']:.6g}"
                       + matching_hint(answer, c["cost"], c["cost_variants"], OBSTACLE_HINTS))
        rows.append((c["label"], c["cost"], answer, tally.cases[-1].ok))
        if c["epsilon"] == PARAMS["epsilon"] and c["distances"]:
            distances += np.ravel(c["distances"]).tolist()
    # the cost curve teaches; the bar chart of values only helps when one is wrong
    figures = [] if all(r[3] for r in rows) and curve and distances else \
        [partial(values_figure, rows, "obstacle_cost: expected and yours", "U_obs")]
    if curve and distances:
        figures.append(partial(cost_curve_figure, PARAMS["epsilon"], distances,
                               "c(d) for epsilon = 0.05, and the signed distances of the test waypoints"))
    return tally.verdict("obstacle costs right", figures=figures)


def check_obstacle_gradient(ctx, cases):
    tally, panels = Tally(), []
    for c in cases:
        want, answer = np.asarray(c["gradient"]), None
        with tally.case(f"{c['label']} (epsilon={c['epsilon']:g}, {_radius_note(c)})") as case:
            answer = gradient_rows(ctx.student.obstacle_gradient(as_input(c["xi"]), as_input(c["obstacles"]),
                                                                 c["epsilon"], **_radius_kwargs(c)),
                                   _rows(c["xi"]), "obstacle_gradient")
            row, error = worst_row(answer, want)
            case.check(close(answer, want, VALUE_RTOL, VALUE_ATOL),
                       f"row {row} is {fmt(answer[row])}, expected {fmt(want[row])}"
                       + (matching_hint(answer, want, c["gradient_variants"], OBSTACLE_HINTS)
                          or _end_rows_hint(answer, want) or int_hint(c["xi"], answer, want)))
        if len(panels) < 3 and c["obstacles"]["values"]:
            panels.append((c["label"], c["xi"]["values"], c["obstacles"]["values"], _radius(c), c["epsilon"],
                           want, answer, tally.cases[-1].ok))
    return tally.verdict("obstacle gradients right",
                         figures=[partial(gradient_figure, panels, "obstacle_gradient: -gradient at each waypoint "
                                          "(it pushes the disc out of the margin)")])


# --- the objective and the numerical gradient ------------------------------------------------------------
def check_objective(ctx, cases):
    tally, panels = Tally(), []
    for c in cases:
        want = np.asarray(c["gradient"])
        answer = None
        shown = {k: float(f"{v:.3g}") for k, v in c["params"].items()}
        with tally.case(f"{c['label']}: params={shown}") as case:
            xi = as_input(c["xi"])
            value = scalar(ctx.student.objective(xi, c["obstacles"], dict(c["params"])), "objective")
            values = {k: v["value"] for k, v in c["variants"].items()}
            case.check(close(value, c["value"], VALUE_RTOL, VALUE_ATOL),
                       f"objective returned {value:.6g}, expected {c['value']:.6g}"
                       + matching_hint(value, c["value"], values, OBJECTIVE_HINTS))
            answer = gradient_rows(ctx.student.objective_gradient(xi, c["obstacles"], dict(c["params"])),
                                   _rows(c["xi"]), "objective_gradient")
            gradients = {k: v["gradient"] for k, v in c["variants"].items()}
            row, error = worst_row(answer, want)
            case.check(close(answer, want, VALUE_RTOL, VALUE_ATOL),
                       f"objective_gradient's row {row} is {fmt(answer[row])}, expected {fmt(want[row])}"
                       + (matching_hint(answer, want, gradients, OBJECTIVE_HINTS) or _end_rows_hint(answer, want)
                          or int_hint(c["xi"], answer, want)))
        if len(panels) < 3 and c["obstacles"]:
            panels.append((c["label"], c["xi"]["values"], c["obstacles"], c["params"]["robot_radius"],
                           c["params"]["epsilon"], want, answer, tally.cases[-1].ok))
    return tally.verdict("objectives and their gradients right",
                         figures=[partial(gradient_figure, panels, "objective_gradient: -gradient of U at each waypoint")])


def check_numerical_gradient(ctx, cases):
    tally, rows = Tally(), []
    for c in cases:
        want, answer = np.asarray(c["expected"]), None
        loose = c["delta"] is None or c["delta"] < 1e-4      # rounding: about 1e-16 / delta
        rtol, atol = (1e-4, 1e-6) if loose else (1e-6, 1e-9)
        delta = {} if c["delta"] is None else {"delta": c["delta"]}
        with tally.case(f"{c['label']}") as case:
            answer = gradient_rows(ctx.student.numerical_gradient(as_input(c["xi"]), c["obstacles"],
                                                                  dict(c["params"]), **delta),
                                   _rows(c["xi"]), "numerical_gradient")
            row, error = worst_row(answer, want)
            case.check(close(answer, want, rtol, atol),
                       f"row {row} is {fmt(answer[row], 6)}, expected {fmt(want[row], 6)}"
                       + (matching_hint(answer, want, c["variants"], NUMERICAL_HINTS, rtol, atol)
                          or _end_rows_hint(answer, want)))
        rows.append((c["label"], want, c["variants"]["exact"], answer, tally.cases[-1].ok))
    return tally.verdict("numerical gradients right",
                         figures=[partial(numerical_figure, rows, "numerical_gradient against the forward differences")])


# --- collisions ---------------------------------------------------------------------------------------
def check_in_collision(ctx, cases):
    tally, panels = Tally(), []
    for c in cases:
        answer = None
        with tally.case(f"{c['label']} ({_radius_note(c)})") as case:
            answer = boolean(ctx.student.in_collision(as_input(c["xi"]), c["obstacles"], **_radius_kwargs(c)),
                             "in_collision")
            # a hint only when exactly one wrong reading gives this answer
            readings = [why for name, why in COLLISION_HINTS.items() if answer == c["variants"][name] != c["expected"]]
            hint = f" ({readings[0]})" if len(readings) == 1 else ""
            case.check(answer == c["expected"], f"returned {answer}, expected {c['expected']}{hint}")
        panels.append((c["label"], c["xi"]["values"], c["obstacles"], _radius(c), c["expected"], answer,
                       tally.cases[-1].ok))
    return tally.verdict("collision answers right",
                         figures=[partial(collision_figure, panels, "in_collision: the disc along each trajectory")])


# --- the descent ------------------------------------------------------------------------------------------
def call_optimize(ctx, xi0, obstacles, params, settings, rows):
    """The student's (xi, status, history), validated as plain data."""
    answer = ctx.student.optimize(xi0, obstacles, dict(params), **settings)
    if not isinstance(answer, (list, tuple)) or len(answer) != 3:
        raise BadReturnValue(f"optimize returned {type(answer).__name__}, expected a tuple (xi, status, history)")
    xi = expect_array(answer[0], (rows, 2), "optimize's xi")
    status = answer[1]
    if not isinstance(status, str) or status not in STATUSES:
        raise BadReturnValue(f"optimize's status is {status!r:.40}, expected 'converged' or 'max_iterations'")
    history = expect_array(answer[2], (None,), "optimize's history")
    if len(history) == 0:
        raise BadReturnValue("optimize's history is empty: it starts with U(xi0)")
    return xi, status, history


def _settings_note(settings):
    return ", ".join(f"{k}={v:g}" for k, v in settings.items()) or "defaults"


def _endpoint_check(case, xi, start, goal):
    for row, (point, fixed, what) in enumerate(((xi[0], start, "start"), (xi[-1], goal, "goal"))):
        moved = float(np.linalg.norm(point - np.asarray(fixed, float)))
        case.check(moved <= ENDPOINT_TOLERANCE,
                   f"the {what} moved by {moved:.3g} m: it is fixed (rows 0 and N+1 of the gradient are zero)")


def check_descent_rules(ctx, cases):
    """Descents whose every iterate is known: steps of exactly step_size * grad U, the status,
    the history, max_iterations and tolerance obeyed."""
    tally, runs = Tally(), []
    for c in cases:
        want = np.asarray(c["expected"])
        xi0 = np.asarray(c["xi0"]["values"], dtype=float)
        xi, history = None, None
        with tally.case(f"{c['label']} ({_settings_note(c['settings'])})") as case:
            xi, status, history = call_optimize(ctx, as_input(c["xi0"]), c["obstacles"], c["params"], c["settings"],
                                                len(want))
            steps = len(c["history"]) - 1
            _endpoint_check(case, xi, xi0[0], xi0[-1])
            if case.ok and not close(xi, want, STEP_RTOL, STEP_ATOL):
                case.check(False, _step_diagnosis(xi, want, xi0, c, steps))
            case.check(status == c["status"], f"status {status!r}, expected {c['status']!r} ("
                       + ("|grad U| is within the tolerance at xi0: return it unchanged" if c["status"] == "converged"
                          else f"{steps} steps use up max_iterations={c['settings'].get('max_iterations', 1000)}")
                       + ")")
            case.check(len(history) == len(c["history"]),
                       f"history has {len(history)} values, expected {len(c['history'])}: U(xi0) and one per step")
            case.check(close(history[0], c["history"][0], VALUE_RTOL, VALUE_ATOL),
                       f"history[0] is {history[0]:.6g}, expected U(xi0) = {c['history'][0]:.6g}")
            case.check(close(history[-1], c["history"][-1], VALUE_RTOL, VALUE_ATOL),
                       f"history[-1] is {history[-1]:.6g}, expected U(xi) = {c['history'][-1]:.6g}")
        runs.append((c["label"], xi0, xi, c["obstacles"], c["params"]["robot_radius"], c["params"]["epsilon"],
                     history, tally.cases[-1].ok, "right" if tally.cases[-1].ok else tally.cases[-1].why))
    return tally.verdict("descents follow the rules", figures=[partial(descent_figure, runs[:2],
                                                                       "optimize: known descents, step by step")])


def _step_diagnosis(xi, want, xi0, c, steps):
    """Why a known descent ended elsewhere: the sign, the step size, the number of steps."""
    row, error = worst_row(xi, want)
    text = f"after {steps} step{'s' if steps != 1 else ''} waypoint {row} is at {fmt(xi[row])}, expected {fmt(want[row])}"
    hint = int_hint(c["xi0"], xi, want)
    if hint:
        return text + hint
    moved, expected_move = xi - xi0, want - xi0
    if steps and np.linalg.norm(expected_move) > 0:
        if close(moved, -expected_move, 1e-6, 1e-10):
            return text + " (it moved UP the gradient: xi <- xi - step_size * grad U)"
        ratio = float(np.sum(moved * expected_move) / np.sum(expected_move ** 2))
        if abs(ratio - 1) > 1e-3 and close(moved, ratio * expected_move, 1e-6, 1e-10):
            return text + f" (the steps are {ratio:.3g} times too long: use the step_size given)"
    if steps == 0 and np.linalg.norm(xi - xi0) > 0:
        return text + " (no step may be taken here: " + ("max_iterations = 0)" if c["status"] == "max_iterations"
                                                         else "|grad U| is within the tolerance at xi0)")
    return text


def check_free_space(ctx, cases, extra=None):
    """No obstacles: the descent must approach the evenly spaced straight line as closely as its
    tolerance promises, within its budget. extra(case, record, xi, status, history): more checks
    (hidden.py's, with the oracle)."""
    tally, runs = Tally(), []
    for c in cases:
        minimiser = np.asarray(c["minimiser"])
        xi0 = np.asarray(c["xi0"]["values"], dtype=float)
        settings = c["settings"]
        xi, history = None, None
        with tally.case(f"{c['label']} ({_settings_note(settings)})") as case:
            xi, status, history = call_optimize(ctx, as_input(c["xi0"]), [], PARAMS, settings, len(minimiser))
            _endpoint_check(case, xi, xi0[0], xi0[-1])
            case.check(not int_hint(c["xi0"], xi, minimiser), f"every waypoint is at whole numbers{int_hint(c['xi0'], xi, minimiser)}")
            budget = settings["max_iterations"]
            case.check(len(history) <= budget + 1,
                       f"history has {len(history)} values: more than max_iterations={budget} steps were taken")
            case.check(close(history[0], c["u0"], VALUE_RTOL, VALUE_ATOL),
                       f"history[0] is {history[0]:.6g}, expected U(xi0) = {c['u0']:.6g}")
            gap = float(np.linalg.norm(xi - minimiser))
            allowed = settings["tolerance"] / c["lambda_min"] * 1.01 + 1e-9
            if c["status"] == "converged":
                case.check(status == "converged", f"status {status!r}: this descent converges within "
                                                  f"{c['steps']} of the {budget} steps allowed")
                case.check(gap <= allowed, f"'converged' {gap:.3g} m from the minimum (the evenly spaced line), but "
                                           f"|grad U| <= {settings['tolerance']:g} puts it within {allowed:.3g} m: "
                                           f"is the tolerance used?")
                case.check(abs(history[-1] - c["u_min"]) <= 2 * gap ** 2 + 1e-9,
                           f"history[-1] is {history[-1]:.6g}, but U at your xi is within {2 * gap ** 2:.2g} of "
                           f"{c['u_min']:.6g}")
            else:
                case.check(status == "max_iterations", f"status {status!r}: {budget} steps cannot reach |grad U| <= "
                                                       f"{settings['tolerance']:g} here (is max_iterations used?)")
                case.check(len(history) == budget + 1, f"history has {len(history)} values, expected {budget + 1}")
            if extra is not None:
                extra(case, c, xi, status, history)
        runs.append((c["label"], xi0, xi, [], PARAMS["robot_radius"], None, history, tally.cases[-1].ok,
                     "right" if tally.cases[-1].ok else tally.cases[-1].why))
    return tally.verdict("free-space descents right", figures=[partial(descent_figure, runs[:2],
                                                                       "optimize without obstacles: towards the straight line")])


def judge_trajectory(case, scene, xi, start, goal, bound, smooth=True):
    """Endpoints fixed, collision-free by pybullet, no sharp corner, no longer than needed.
    Returns the clearance (m)."""
    _endpoint_check(case, xi, start, goal)
    if bound is not None and length(xi) > 3 * bound:
        case.check(False, f"the trajectory went astray: {length(xi):.3g} m long where {bound:.2f} m is plenty "
                          f"(does the descent go downhill, with the step_size given?)")
    clearance, where, segment = scene.clearance(xi)
    if clearance <= 0.0:
        waypoint_gaps = [float(np.min(np.linalg.norm(xi - [cx, cy], axis=1)) - r - scene.radius)
                         for cx, cy, r in scene.obstacles]
        at_waypoint = min(waypoint_gaps) <= 0.0
        cause = ("it runs through the cylinder: does the obstacle term push the waypoints out "
                 "(its sign, its weight)?" if clearance < -0.02 else
                 "it grazes the cylinder: are the margin epsilon and the robot's radius in the obstacle cost?")
        where_text = "" if where is None else f" at {fmt(where, 3)}"
        between = "" if at_waypoint else f", between waypoints {segment} and {segment + 1}"
        case.check(False, f"the disc overlaps a cylinder by {-clearance * 1000:.1f} mm{where_text}{between}: {cause}")
    if smooth:
        turn, at = sharpest_turn(xi)
        case.check(turn <= TURN_LIMIT, f"a corner of {turn:.2f} rad at waypoint {at} (at most {TURN_LIMIT} for a smooth "
                                       f"trajectory): did the descent stop early?")
    if bound is not None:
        total = length(xi)
        case.check(total <= bound, f"{total:.4g} m long, more than needed (at most {bound:.3f} m here)")
    return clearance


def check_clears_obstacles(ctx, runs_to_do, extra=None):
    """runs_to_do: (problem, xi0 record, U(xi0), length bound). extra(case, problem, xi, status,
    history): more checks (hidden.py's, with the oracle)."""
    tally, runs, metrics = Tally(), [], {}
    for problem, xi0_record, u0, bound in runs_to_do:
        xi0 = np.asarray(xi0_record["values"], dtype=float)
        xi, history = None, None
        with tally.case(problem.name) as case:
            xi, status, history = call_optimize(ctx, as_input(xi0_record), [list(o) for o in problem.obstacles],
                                                problem.params, {}, len(xi0))
            ctx.world.reset()
            scene = BulletScene(ctx.world, problem.obstacles, problem.radius)
            clearance = judge_trajectory(case, scene, xi, xi0[0], xi0[-1], bound)
            case.check(len(history) <= 1001, f"history has {len(history)} values: more than max_iterations=1000 steps")
            case.check(close(history[0], u0, VALUE_RTOL, VALUE_ATOL),
                       f"history[0] is {history[0]:.6g}, expected U(xi0) = {u0:.6g}")
            case.check(history[-1] < history[0], f"U went from {history[0]:.6g} to {history[-1]:.6g}: not down")
            if extra is not None:
                extra(case, problem, xi, status, history)
            metrics[f"{problem.name}: clearance (m)"] = round(clearance, 4)
            metrics[f"{problem.name}: length (m)"] = round(length(xi), 4)
        note = "free, smooth, short" if tally.cases[-1].ok else tally.cases[-1].why
        runs.append((problem.name, xi0, xi, problem.obstacles, problem.radius, problem.epsilon, history,
                     tally.cases[-1].ok, note))
    return tally.verdict("optimised trajectories free of collision, smooth and short", metrics=metrics,
                         figures=[partial(descent_figure, runs, "optimize among cylinders: the initial and the "
                                          "optimised trajectory, and U over the iterations")])


# --- planning with restarts ---------------------------------------------------------------------------------
def call_plan(ctx, problem, start=None, goal=None):
    args, kwargs = problem.arguments()
    if start is not None:
        args[0], args[1] = start, goal
    answer = ctx.student.plan(*args, **kwargs)
    if not isinstance(answer, (list, tuple)) or len(answer) != 2:
        raise BadReturnValue(f"plan returned {type(answer).__name__}, expected a tuple (xi, attempts)")
    rows = problem.setting("n_waypoints") + 2
    xi = expect_array(answer[0], (None, 2), "plan's xi")
    if len(xi) != rows:
        raise BadReturnValue(f"plan's xi has {len(xi)} rows, expected n_waypoints + 2 = {rows}")
    attempts = answer[1]
    if isinstance(attempts, bool) or not isinstance(attempts, int):
        raise BadReturnValue(f"plan's attempts is {attempts!r:.30}, expected a whole number")
    return xi, attempts


def _plan_run(problem, xi, attempts, ok, why, note="free, smooth, short"):
    return (problem.name, problem.start, problem.goal, xi, problem.obstacles, problem.radius, problem.epsilon,
            attempts, ok, note if ok else why)


SEED_CHECK_WAYPOINTS = 6   # the seed checks plan with few waypoints: as telling, and cheap


def check_restarts(ctx, problem, bound, seeds=(1,)):
    """A problem whose straight line descends into a colliding local minimum: no escape without
    restarts, an escape with them; the same plan for the same seed and other plans for other
    seeds (on the problem with fewer waypoints)."""
    tally, runs = Tally(), []
    ctx.student.has("plan")
    ctx.world.reset()
    scene = BulletScene(ctx.world, problem.obstacles, problem.radius)
    stuck = problem.with_settings(f"{problem.name}, restarts=0", restarts=0)
    xi = attempts = None
    with tally.case(stuck.name) as case:
        xi, attempts = call_plan(ctx, stuck)
        case.check(attempts == 1, f"{attempts} attempts with restarts=0: only the straight line's descent is allowed")
        clearance = scene.clearance(xi)[0]
        case.check(clearance <= 0.0, "the straight line's descent is free of collision here, but every waypoint is on "
                                     "the line through the cylinder's centre: does the first attempt start from "
                                     "the straight line?")
        _endpoint_check(case, xi, problem.start, problem.goal)
    runs.append(_plan_run(stuck, xi, attempts, tally.cases[-1].ok, tally.cases[-1].why,
                          note="stuck in collision, as it must be"))
    seed = problem.setting("seed")
    run = problem.with_settings(f"{problem.name}, restarts={problem.setting('restarts')}, seed={seed}")
    xi = attempts = None
    with tally.case(run.name) as case:
        xi, attempts = call_plan(ctx, run)
        judge_trajectory(case, scene, xi, problem.start, problem.goal, bound)
        case.check(attempts >= 2, f"{attempts} attempt(s): the straight line's descent collides here, so a "
                                  f"free plan takes a restart")
        case.check(attempts <= problem.setting("restarts") + 1,
                   f"{attempts} attempts with restarts={problem.setting('restarts')}")
    runs.append(_plan_run(run, xi, attempts, tally.cases[-1].ok, tally.cases[-1].why))
    few = problem.with_settings(n_waypoints=SEED_CHECK_WAYPOINTS)
    plans = {}
    for label, s in [("", seed), (" again", seed)] + [("", other) for other in seeds]:
        with tally.case(f"{problem.name}, n_waypoints={SEED_CHECK_WAYPOINTS}, seed={s}{label}") as case:
            xi, _ = call_plan(ctx, few.with_settings(seed=s))
            if label:
                case.check(np.array_equal(xi, plans[s]), "another plan for the same seed: draw the perturbations "
                                                         "from np.random.default_rng(seed), made once per call")
            elif s != seed:
                case.check(not np.array_equal(xi, plans.get(seed)), f"seeds {seed} and {s} give the same plan: "
                                                                    f"is the seed used?")
            plans.setdefault(s, xi)
    return tally.verdict("restarts used as they should be", figures=[partial(plan_figure, runs,
                         "plan on a cylinder dead on the straight line: stuck without restarts, free with them")])


def check_plans(ctx, problems_and_bounds, title):
    """Problems whose straight line's descent is free: one attempt, a free, smooth, short plan."""
    tally, runs, metrics = Tally(), [], {}
    ctx.student.has("plan")
    for problem, bound in problems_and_bounds:
        xi = attempts = None
        with tally.case(problem.name) as case:
            xi, attempts = call_plan(ctx, problem)
            ctx.world.reset()
            scene = BulletScene(ctx.world, problem.obstacles, problem.radius)
            clearance = judge_trajectory(case, scene, xi, problem.start, problem.goal, bound)
            case.check(attempts == 1, f"{attempts} attempts: the straight line's descent is already free here, "
                                      f"so no restart is needed")
            metrics[f"{problem.name}: clearance (m)"] = round(clearance, 4)
        runs.append(_plan_run(problem, xi, attempts, tally.cases[-1].ok, tally.cases[-1].why))
    return tally.verdict("plans free, smooth and short", metrics=metrics, figures=[partial(plan_figure, runs, title)])


def check_plan_settings(ctx, settings_record):
    """n_waypoints, step_size, tolerance and max_iterations reach the descent; restarts bound
    the attempts."""
    tally, runs = Tally(), []
    p = ONE_CYLINDER
    straight, three = np.asarray(settings_record["straight"]), np.asarray(settings_record["three_steps"])
    other = Problem(p.name, p.start, p.goal, p.obstacles, dict(settings_record["other_params"]))
    ctx.student.has("plan")
    cases = [
        (p.with_settings("n_waypoints=7", n_waypoints=7), None, None),
        (p.with_settings("max_iterations=0, restarts=0", max_iterations=0, restarts=0), straight,
         "with max_iterations=0 the plan is the straight line itself: is max_iterations passed to the descent?"),
        (p.with_settings("tolerance=100, restarts=0", tolerance=100.0, restarts=0), straight,
         "with tolerance=100 the straight line already converged: is the tolerance passed to the descent?"),
        (p.with_settings("step_size=0.05, max_iterations=3, restarts=0", step_size=0.05, max_iterations=3, restarts=0),
         three, "three steps of step_size=0.05 end elsewhere: are step_size and max_iterations passed to the descent?"),
        (other.with_settings("other params, step_size=0.05, max_iterations=3, restarts=0", step_size=0.05,
                             max_iterations=3, restarts=0), np.asarray(settings_record["three_steps_other_params"]),
         f"three steps with params={settings_record['other_params']} end elsewhere: are the params passed to the "
         f"descent?"),
    ]
    for problem, want, why in cases:
        xi = attempts = None
        with tally.case(problem.name) as case:
            xi, attempts = call_plan(ctx, problem)
            _endpoint_check(case, xi, problem.start, problem.goal)
            if want is None:
                ctx.world.reset()
                clearance = BulletScene(ctx.world, problem.obstacles, problem.radius).clearance(xi)[0]
                case.check(clearance > 0, f"the plan collides (by {-clearance * 1000:.1f} mm)")
            else:
                row, error = worst_row(xi, want)
                case.check(close(xi, want, STEP_RTOL, STEP_ATOL), f"waypoint {row} is at {fmt(xi[row])}, expected "
                                                                  f"{fmt(want[row])}: {why}")
            case.check(attempts == 1, f"{attempts} attempts with restarts={problem.setting('restarts')}"
                       if problem.setting("restarts") == 0 else f"{attempts} attempts: the plan is free at once")
        if not tally.cases[-1].ok and not runs:
            runs.append(_plan_run(problem, xi, attempts, False, tally.cases[-1].why))
    with tally.case(f"{WHOLE_NUMBERS.name}, as int arrays") as case:
        xi, attempts = call_plan(ctx, WHOLE_NUMBERS, start=np.array(WHOLE_NUMBERS.start),
                                 goal=np.array(WHOLE_NUMBERS.goal))
        _endpoint_check(case, xi, WHOLE_NUMBERS.start, WHOLE_NUMBERS.goal)
        ctx.world.reset()
        clearance = BulletScene(ctx.world, WHOLE_NUMBERS.obstacles, WHOLE_NUMBERS.radius).clearance(xi)[0]
        case.check(clearance > 0, f"the plan collides (by {-clearance * 1000:.1f} mm): integer start and goal "
                                  f"arrays must not truncate the waypoints")
    ctx.world.reset()
    wall = BulletScene(ctx.world, WALL.obstacles, WALL.radius)
    for restarts in (WALL.setting("restarts"), 0):
        problem = WALL.with_settings(f"{WALL.name}, restarts={restarts}", restarts=restarts)
        xi = attempts = None
        with tally.case(problem.name) as case:
            xi, attempts = call_plan(ctx, problem)
            case.check(wall.clearance(xi)[0] <= 0.0, "a plan through a wall of cylinders claims to be free")
            case.check(attempts == restarts + 1, f"{attempts} attempts: every descent collides with the wall, "
                                                 f"so restarts={restarts} gives {restarts + 1}")
        if restarts and len(runs) < 2:
            runs.append(_plan_run(problem, xi, attempts, tally.cases[-1].ok, tally.cases[-1].why,
                                  note="no way through: every attempt used"))
    return tally.verdict("settings passed on", figures=[partial(plan_figure, runs, "plan with other settings")])


# --- driving ----------------------------------------------------------------------------------------------
def check_drive(ctx, problems):
    """The e-puck drives each of the student's plans among the cylinders."""
    tally, runs, metrics = Tally(), [], {}
    for problem in problems:
        xi, drive = None, None
        with tally.case(problem.name) as case:
            xi, _ = call_plan(ctx, problem)
            if length(xi) > DRIVE_LIMIT:
                raise BadReturnValue(f"the plan is {length(xi):.3g} m long: not driven (at most {DRIVE_LIMIT:g} m)")
            ctx.world.reset()
            scene = BulletScene(ctx.world, problem.obstacles, problem.radius)
            planned = scene.clearance(xi)[0]
            ctx.world.reset()
            drive = follow(ctx.world, xi, problem.obstacles)
            final = drive.poses[-1][:2]
            gap = float(np.linalg.norm(final - np.asarray(problem.goal, float)))
            where = "" if drive.first_contact is None else f" at {fmt(drive.first_contact, 3)}"
            cause = (f"your trajectory itself collides (by {-planned * 1000:.0f} mm)" if planned <= 0 else
                     f"your trajectory keeps only {planned * 1000:.0f} mm from it: the margin absorbs the tracking "
                     f"error")
            case.check(drive.contacts == 0, f"the e-puck touched a cylinder{where}: {cause}")
            case.check(drive.arrived, f"the e-puck ends {gap:.3f} m from the goal")
            metrics[f"{problem.name}: clearance driven (m)"] = round(drive.clearance, 4) \
                if np.isfinite(drive.clearance) else "> 0.03"
            metrics[f"{problem.name}: driven (s)"] = round(drive.seconds, 2)
        ok = tally.cases[-1].ok
        runs.append((problem.name, xi if xi is not None else np.zeros((0, 2)),
                     drive.poses if drive is not None else np.zeros((0, 3)),
                     problem.obstacles, None if drive is None else drive.first_contact, ok,
                     "no contact" if ok else tally.cases[-1].why))
    return tally.verdict("plans driven by the e-puck without touching a cylinder", metrics=metrics,
                         figures=[partial(drive_figure, runs, "The e-puck in pybullet, steered along your plan by the "
                                          "grader's pure-pursuit controller")])


# --- the scenarios ----------------------------------------------------------------------------------------
def run_record(name):
    return recorded()["runs"][name]


@scenario(points=4)
def straight_line_waypoints(ctx):
    """straight_line: N evenly spaced interior waypoints, start and goal included"""
    return check_straight_line(ctx, recorded()["straight_line"])


@scenario(points=5)
def smoothness_cost_matches(ctx):
    """smoothness_cost is 1/2 the sum of squared segment lengths, endpoints included"""
    return check_smoothness_cost(ctx, recorded()["smoothness"])


@scenario(points=7)
def smoothness_gradient_matches(ctx):
    """smoothness_gradient: 2 xi_i - xi_(i-1) - xi_(i+1), with its boundary terms, zero end rows"""
    return check_smoothness_gradient(ctx, recorded()["smoothness"])


@scenario(points=8)
def obstacle_cost_matches(ctx):
    """obstacle_cost: CHOMP's c(d) on the disc's signed distance, every waypoint and obstacle"""
    return check_obstacle_cost(ctx, recorded()["obstacle"])


@scenario(points=10)
def obstacle_gradient_matches(ctx):
    """obstacle_gradient: c'(d) along the outward normal, summed, zero end rows"""
    return check_obstacle_gradient(ctx, recorded()["obstacle"])


@scenario(points=6)
def objective_matches(ctx):
    """objective and objective_gradient, with weight, epsilon and robot_radius read from params"""
    return check_objective(ctx, recorded()["objective"])


@scenario(points=6)
def numerical_gradient_matches(ctx):
    """numerical_gradient: forward differences of the objective at the delta given"""
    return check_numerical_gradient(ctx, recorded()["numerical_gradient"])


@scenario(points=8)
def in_collision_detects(ctx):
    """in_collision: the disc at the waypoints and between them"""
    return check_in_collision(ctx, recorded()["in_collision"])


@scenario(points=8)
def optimize_follows_the_rules(ctx):
    """optimize: steps of step_size * grad U, fixed ends, max_iterations, tolerance, history"""
    return check_descent_rules(ctx, recorded()["descent"])


@scenario(points=6)
def optimize_free_space_converges(ctx):
    """optimize without obstacles converges to the straight line as the tolerance promises"""
    return check_free_space(ctx, recorded()["free_space"])


@scenario(points=10)
def optimize_clears_obstacles(ctx):
    """optimize among cylinders: free of collision (pybullet), smooth, no longer than needed"""
    todo = []
    for problem in (ONE_CYLINDER, TWO_CYLINDERS, START_NEAR):
        run = run_record(problem.name)
        todo.append((problem, run["xi0"], run["u0"], run["length_bound"]))
    return check_clears_obstacles(ctx, todo)


@scenario(points=10)
def plan_restarts_escape(ctx):
    """plan: a cylinder dead on the straight line needs random restarts, drawn from the seed"""
    return check_restarts(ctx, DEAD_CENTRE, run_record(DEAD_CENTRE.name)["length_bound"])


@scenario(points=6)
def plan_through_clutter(ctx):
    """plan through five cylinders: free, smooth and short at the first attempt"""
    return check_plans(ctx, [(CLUTTER, run_record(CLUTTER.name)["length_bound"]),
                             (ONE_CYLINDER, run_record(ONE_CYLINDER.name)["length_bound"])],
                       "plan among cylinders: the straight line and your plan, the disc along it")


@scenario(points=6)
def plan_passes_settings(ctx):
    """plan passes n_waypoints, step_size, tolerance and max_iterations on, and obeys restarts"""
    return check_plan_settings(ctx, recorded()["plan_settings"])


@scenario(points=12)
def epuck_follows_trajectory(ctx):
    """The e-puck drives your plans in pybullet without touching a cylinder"""
    return check_drive(ctx, [CLUTTER, DEAD_CENTRE])
