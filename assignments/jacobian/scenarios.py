"""Public scenarios of lab jacobian.

Function checks compare the student's forward kinematics and Jacobian with pybullet's own
(the tool link's pose and pybullet's calculateJacobian), and resolved_rate with the contract's
formula's answers, recorded in expected.json with the typical wrong variants the hints name
(the grader-side oracle.py computes them; nothing shipped does). The closed-loop checks run
the student's resolved_rate at 100 Hz on a simulated arm whose joints are in velocity control
with a 3 rad/s speed limit, and score what the arm did: tracking error of pybullet's tool link
against the desired path, and joint speeds. The public paths start at the tool, whose
position at each start pose is recorded too.

The check_* functions take explicit cases or runs; hidden.py feeds them random ones.
"""
import json
from functools import partial

import numpy as np

from autograder.lab.plots import FAIL_COLOR, PASS_COLOR, REFERENCE_COLOR
from autograder.lab.recorded import expected
from autograder.lab.scenario import Tally, Verdict, expect_array, expect_vector, linear_credit, scenario
from sim.draw import draw_planar_arm
from sim.planar_arm import JOINT_SPEED_LIMIT, PlanarArm, shared_arm

from .tracking import (Circle, Polyline, Run, Thresholds, drop_repeated_legends, mm, panel_figure, quiet_corner,
                       run_loop, run_metrics, tracking_credit, tracking_figure)

FK_TOLERANCE = 1e-6          # m: pybullet's link states are float32, well inside this
JACOBIAN_TOLERANCE = 1e-6    # m/rad: calculateJacobian is double precision
RATE_TOLERANCE = 1e-6        # relative: |qdot - formula| <= tol (1 + |formula|)

# Tracking thresholds (metres), with room above what a correct controller keeps in this loop
# (100 Hz, 10 ms zero-order hold).
CIRCLE_LIMITS = Thresholds(rms_full=0.004, rms_zero=0.015, final_full=0.004, final_zero=0.015)
LINE_LIMITS = Thresholds(rms_full=0.003, rms_zero=0.015, final_full=0.002, final_zero=0.010)
SQUARE_LIMITS = Thresholds(rms_full=0.003, rms_zero=0.015, final_full=0.003, final_zero=0.015)
LINE_SETTLE = 1.0            # s: the off-path start's approach, left out of the line's RMS

# Singularity: with damping lambda, |J^+ v| <= |v| / (2 lambda), about 5 rad/s for this reach's
# largest |v| at lambda = 0.1 m. A correct damped controller asks for 2-3 rad/s; an undamped one
# for hundreds or thousands.
SINGULAR_SPEED_FULL = 6.0    # rad/s requested, full marks at or below
SINGULAR_SPEED_ZERO = 20.0   # rad/s requested, no marks for the bound at or above
SINGULAR_GAP_FULL = 0.005    # m: best-effort distance at the far point, and final error back inside
SINGULAR_GAP_ZERO = 0.030


def as_input(values, kind):
    """The same numbers as a list, a tuple or an array, of the values' own type (ints stay
    ints: the contract accepts them all, and int arrays are a classic bug)."""
    values = np.asarray(values)
    return {"list": values.tolist(), "tuple": tuple(values.tolist()), "array": values}[kind]


def integer_arms():
    """Arms of whole-number angles and lengths, sent as ints."""
    return [(np.array([1, -2, 1]), np.array([1, 1, 2])), (np.array([0, 1]), np.array([2, 1]))]


def random_arms(rng, counts, per_count, low=0.2, high=1.0):
    return [(rng.uniform(-np.pi, np.pi, n), rng.uniform(low, high, n)) for n in counts for _ in range(per_count)]


def recorded_cases(name):
    """The recorded cases of public scenario `name`, lists as arrays and [why, value] pairs as
    (why, array) (floats as they are)."""
    def value(v):
        if isinstance(v, list) and v and isinstance(v[0], list) and isinstance(v[0][0], str):
            return [(why, np.asarray(x)) for why, x in v]
        return np.asarray(v) if isinstance(v, list) else v
    return [{k: value(v) for k, v in case.items()} for case in expected(__file__)[name]]


# --- forward kinematics -----------------------------------------------------------------
def check_forward_kinematics(ctx, cases):
    """cases: (q, lengths). The student's (x, y) must match pybullet's tool link."""
    tally, worst = Tally(), 0.0
    for index, (q, lengths) in enumerate(cases):
        kind = ("list", "tuple", "array")[index % 3]
        with tally.case(f"q={np.round(q, 3).tolist()}, lengths={np.round(lengths, 3).tolist()}") as case:
            arm = PlanarArm(ctx.world, lengths)
            arm.set_joint_angles(q)
            actual = arm.end_effector()
            answer = expect_vector(ctx.student.forward_kinematics(as_input(q, kind), as_input(lengths, kind)),
                                   2, "forward_kinematics")
            error = float(np.linalg.norm(answer - actual))
            worst = max(worst, error)
            case.check(error < FK_TOLERANCE, f"({answer[0]:.4f}, {answer[1]:.4f}) but pybullet reads "
                                             f"({actual[0]:.4f}, {actual[1]:.4f}), {error:.3g} m apart")
    return tally.verdict(f"poses match pybullet within {FK_TOLERANCE:g} m",
                         metrics={"cases": len(cases), "worst error (m)": worst})


@scenario(points=4)
def forward_kinematics_matches_pybullet(ctx):
    """Forward kinematics agrees with pybullet's tool link, n = 1..4"""
    return check_forward_kinematics(ctx, random_arms(ctx.rng, (1, 2, 3, 4), 2) + integer_arms())


# --- the Jacobian -------------------------------------------------------------------------
def jacobian_hint(answer, truth, variants):
    """Name the classic mistake an answer matches, if any: truth is pybullet's Jacobian, variants
    [(why, J)] the recorded wrong ones that need the formula."""
    suspects = [("the sign of the x row is flipped", truth * np.array([[-1.0], [1.0]])),
                ("the sign of the y row is flipped", truth * np.array([[1.0], [-1.0]])),
                ("rows swapped (x and y)", truth[::-1]),
                ("J is transposed: it must be (2, n), one row per coordinate x, y", truth.T)] + list(variants)
    for why, candidate in suspects:
        if answer.shape == candidate.shape and np.allclose(answer, candidate, atol=1e-6):
            return f" (looks like {why})"
    return ""


def check_jacobian(ctx, cases):
    """cases: (q, lengths, variants), variants as jacobian_hint takes them. J must equal
    pybullet's calculateJacobian of the tool link, (2, n)."""
    tally, worst, drawn = Tally(), 0.0, []
    for index, (q, lengths, variants) in enumerate(cases):
        kind = ("list", "array", "tuple")[index % 3]
        n = len(q)
        with tally.case(f"{n} links, q={np.round(q, 3).tolist()}, lengths={np.round(lengths, 3).tolist()}") as case:
            arm = PlanarArm(ctx.world, lengths)
            truth = arm.linear_jacobian(q)
            answer = expect_array(ctx.student.jacobian(as_input(q, kind), as_input(lengths, kind)), (2, n),
                                  "jacobian")
            error = float(np.max(np.abs(answer - truth)))
            worst = max(worst, error)
            case.check(error < JACOBIAN_TOLERANCE,
                       f"J = {np.round(answer, 4).tolist()}, but pybullet's Jacobian is "
                       f"{np.round(truth, 4).tolist()}{jacobian_hint(answer, truth, variants)}")
            if not case.ok or all(len(d[0]) != n for d in drawn):
                drawn.append((q, lengths, arm.joint_positions(), answer, truth, case.ok))
    drawn = sorted(drawn, key=lambda d: d[-1])[:3]   # failures first, else one arm per n
    return tally.verdict(f"Jacobians match pybullet's within {JACOBIAN_TOLERANCE:g}",
                         metrics={"cases": len(cases), "worst error": worst},
                         figures=[partial(jacobian_figure, drawn)] if drawn else [])


def jacobian_figure(drawn):
    """Per drawn arm, pybullet's Jacobian columns (thick) and the student's, at the tool."""
    figure, grid = panel_figure(len(drawn), [3.4], "Columns of J: the tool's velocity when joint k turns "
                                "at 1 rad/s", column_width=3.6, panel_title_lines=1)
    axes = grid[0]
    for ax, (q, lengths, points, answer, truth, ok) in zip(axes, drawn):
        draw_planar_arm(ax, points)
        tip = points[-1]
        scale = 0.35 / max(np.max(np.linalg.norm(truth, axis=0)), 1e-9)
        for k in range(len(q)):
            ax.annotate("", tip + scale * truth[:, k], tip, arrowprops=dict(
                arrowstyle="->", color=REFERENCE_COLOR, linewidth=3, alpha=0.7))
            ax.annotate("", tip + scale * answer[:, k], tip, arrowprops=dict(
                arrowstyle="->", color=PASS_COLOR if ok else FAIL_COLOR, linewidth=1.5))
            ax.annotate(f"J[:, {k}]", tip + scale * truth[:, k], color="black", fontsize=8)
        ends = np.vstack([tip + scale * truth.T, tip + scale * np.clip(answer, -1e3, 1e3).T])
        ax.update_datalim(ends)
        ax.autoscale_view()
        ax.plot([], [], color=REFERENCE_COLOR, linewidth=3, label="pybullet's Jacobian")
        ax.plot([], [], color=PASS_COLOR if ok else FAIL_COLOR, label="yours")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"{len(q)} links, q = {np.round(q, 2).tolist()}", fontsize=9)
        ax.set(xlabel="x (m)", ylabel="y (m)")
        ax.legend(loc=quiet_corner(ax, np.vstack([points, ends])), fontsize=7)
    drop_repeated_legends(grid)
    return figure


def jacobian_cases(rng, counts=(2, 3, 4), per_count=4):
    cases = random_arms(rng, counts, per_count)
    cases.append((np.zeros(3), np.array([0.5, 0.4, 0.3])))   # stretched out: a singular J is still a J
    return cases + integer_arms()


@scenario(points=10)
def jacobian_matches_derivative(ctx):
    """The Jacobian equals pybullet's d(x, y)/dq, n = 2..4"""
    return check_jacobian(ctx, [(c["q"], c["lengths"], c["variants"])
                                for c in recorded_cases("jacobian_matches_derivative")])


# --- resolved_rate against the formula ------------------------------------------------------
def rate_hint(answer, variants):
    """Name the classic mistake a qdot matches, if any: variants [(why, qdot)] are the recorded
    wrong rates that differ from the law's."""
    for why, candidate in variants:
        if np.allclose(answer, candidate, rtol=1e-6, atol=1e-9):
            return f" (looks like {why})"
    return ""


def check_resolved_rate(ctx, cases):
    """cases: (label, q, lengths, p_d, v_d, gain, damping, qdot, variants): qdot the contract's
    formula gives, variants as rate_hint takes them. The student's rates must equal qdot."""
    tally, worst, drawn = Tally(), 0.0, []
    for index, (label, q, lengths, p_d, v_d, gain, damping, formula_rate, variants) in enumerate(cases):
        kind = ("list", "tuple", "array")[index % 3]
        with tally.case(label) as case:
            kwargs = {"damping": damping} if damping else {}
            answer = expect_vector(ctx.student.resolved_rate(as_input(q, kind), as_input(lengths, kind),
                                                             as_input(p_d, kind), as_input(v_d, kind),
                                                             gain, **kwargs), len(q), "resolved_rate")
            gap = float(np.linalg.norm(answer - formula_rate))
            relative = gap / (1.0 + float(np.linalg.norm(formula_rate)))
            worst = max(worst, relative)
            case.check(relative < RATE_TOLERANCE,
                       f"qdot = {np.round(answer, 4).tolist()}, the formula gives {np.round(formula_rate, 4).tolist()}"
                       f"{rate_hint(answer, variants)}")
            if len(drawn) < 3 and (index % 3 == 0 or not case.ok):
                arm = shared_arm(ctx.world, lengths)   # the figure's arm and J, measured
                J = arm.linear_jacobian(q)
                drawn.append((label, arm.joint_positions(), J, p_d, v_d, gain, answer, case.ok))
    return tally.verdict("rates match qdot = J^T (J J^T + lambda^2 I)^-1 (v_d + K (p_d - p))",
                         metrics={"cases": len(cases), "worst relative error": worst},
                         figures=[partial(rate_figure, drawn)])


def rate_figure(drawn):
    """Per drawn case, the tool velocity the student's rates produce against v_d + K (p_d - p)."""
    figure, grid = panel_figure(len(drawn), [3.4], "The tool velocity J qdot your rates produce vs "
                                "v = v_d + K (p_d - p)", column_width=3.6, panel_title_lines=2)
    axes = grid[0]
    for ax, (label, points, J, p_d, v_d, gain, answer, ok) in zip(axes, drawn):
        draw_planar_arm(ax, points)
        p = points[-1]
        v = np.asarray(v_d) + gain * (np.asarray(p_d) - p)
        scale = 0.3 / max(np.linalg.norm(v), 1e-9)
        ax.plot(*p_d, "*", color="black", markersize=9, label="p_d")
        ax.annotate("", p + scale * v, p, arrowprops=dict(arrowstyle="->", color=REFERENCE_COLOR, linewidth=3))
        ax.annotate("", p + scale * (J @ answer), p, arrowprops=dict(
            arrowstyle="->", color=PASS_COLOR if ok else FAIL_COLOR, linewidth=1.5))
        ax.update_datalim(np.vstack([p + scale * v, p + scale * np.clip(J @ answer, -1e3, 1e3), p_d]))
        ax.autoscale_view()
        ax.plot([], [], color=REFERENCE_COLOR, linewidth=3, label="v = v_d + K (p_d - p)")
        ax.plot([], [], color=PASS_COLOR if ok else FAIL_COLOR, label="J qdot (yours)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(label.replace(", K", ",\nK", 1), fontsize=8)
        ax.set(xlabel="x (m)", ylabel="y (m)")
        tips = [p + scale * v, p + scale * np.clip(J @ answer, -1e3, 1e3), p_d]
        ax.legend(loc=quiet_corner(ax, np.vstack([points] + tips)), fontsize=7)
    drop_repeated_legends(grid)
    return figure


@scenario(points=8)
def resolved_rate_matches_formula(ctx):
    """resolved_rate computes J^+ (v_d + K (p_d - p)), damped and undamped"""
    fields = ("label", "q", "lengths", "p_d", "v_d", "gain", "damping", "qdot", "variants")
    cases = recorded_cases("resolved_rate_matches_formula")
    return check_resolved_rate(ctx, [tuple(case[f] for f in fields) for case in cases])


# --- closed loop: tracking -------------------------------------------------------------------
def check_tracking(ctx, runs, limits, title, what):
    """Run each closed-loop episode; score = mean over runs of half RMS and half final credit."""
    credits, problems, metrics = [], [], {}
    for run in runs:
        run_loop(ctx, run)
        credit, why = tracking_credit(run, limits)
        run.ok = credit >= 1.0
        credits.append(credit)
        if why:
            problems.append(why)
        metrics.update(run_metrics(run, prefix=f"{run.label}: "))
    passed = sum(c >= 1.0 for c in credits)
    summary = ", ".join(f"{r.label} RMS {mm(r.rms_error)} final {mm(r.final_error)}" for r in runs)
    reason = f"{passed}/{len(runs)} {what} tracked: {summary}"
    if problems:
        reason = f"{passed}/{len(runs)} {what} tracked; {problems[0]}"
    # a finished Run holds everything its plot needs: no world, no student
    return Verdict(float(np.mean(credits)), reason, metrics, [partial(tracking_figure, runs, title, limits)])


# Public arms: the 2-link (0.6, 0.45) and 3-link (0.45, 0.35, 0.3) arms, reach 1.05 m and 1.1 m.
ARM2 = np.array([0.6, 0.45])
ARM3 = np.array([0.45, 0.35, 0.3])


def start_key(q0, lengths):
    """The key of a public run's start pose in expected.json's "tool_at_start"."""
    return json.dumps([np.asarray(lengths, dtype=float).tolist(), np.asarray(q0, dtype=float).tolist()])


def recorded_tool(q0, lengths):
    """Where the tool is when the arm starts at q0: the public paths start there."""
    return np.asarray(expected(__file__)["tool_at_start"][start_key(q0, lengths)])


def circle_runs(tool=recorded_tool):
    """Fast circles (0.59 m/s): a missing feed-forward lags by |v_d| / K = 7 cm."""
    q2, q3 = np.array([-0.4, 1.4]), np.array([0.3, -1.2, -0.9])
    return [Run("2-link arm", ARM2, q2, Circle.through(tool(q2, ARM2), 0.15, 1.6, phase=np.pi / 2 + 0.3),
                1.8, 8.0, 0.0),
            Run("3-link arm", ARM3, q3, Circle.through(tool(q3, ARM3), 0.15, 1.6, phase=-2.0, direction=-1),
                1.8, 8.0, 0.0)]


@scenario(points=12)
def tracks_fast_circle(ctx):
    """Tracks a fast circle on 2- and 3-link arms (the feed-forward term matters)"""
    return check_tracking(ctx, circle_runs(), CIRCLE_LIMITS,
                          "Fast circle, starting on the path: feedback alone would lag", "circles")


def line_runs(tool=recorded_tool):
    """Start 5-6 cm off a slow line: feed-forward alone keeps the offset for ever."""
    q3 = np.array([0.6, -1.3, -0.8])
    start3 = tool(q3, ARM3) + np.array([-0.04, 0.05])
    q2 = np.array([1.6, -1.7])
    start2 = tool(q2, ARM2) + np.array([0.05, 0.0])
    return [Run("3-link, 6 cm off", ARM3, q3, Polyline([start3, start3 + [0.05, 0.4]], 0.2, "line"),
                2.5, 5.0, 0.0, settle=LINE_SETTLE),
            Run("2-link, 5 cm off", ARM2, q2, Polyline([start2, start2 + [0.35, -0.25]], 0.2, "line"),
                2.5, 5.0, 0.0, settle=LINE_SETTLE)]


@scenario(points=10)
def tracks_line_from_off_path(ctx):
    """Converges onto a line from a start off the path (the feedback term matters)"""
    return check_tracking(ctx, line_runs(), LINE_LIMITS,
                          "Line, starting off the path: feedback must pull the arm onto it", "lines")


def square_runs(tool=recorded_tool):
    """Squares at 0.3 m/s: v_d turns by 90 degrees at every corner."""
    q2, q3 = np.array([0.3, -1.6]), np.array([0.9, -1.0, -1.1])
    p2, p3 = tool(q2, ARM2), tool(q3, ARM3)
    side = 0.2
    square2 = [p2, p2 + [-side, 0], p2 + [-side, side], p2 + [0, side], p2]
    turn = np.array([[np.cos(0.5), -np.sin(0.5)], [np.sin(0.5), np.cos(0.5)]])
    square3 = [p3 + turn @ np.array(v) for v in ([0, 0], [0, -side], [-side, -side], [-side, 0], [0, 0])]
    return [Run("2-link arm", ARM2, q2, Polyline(square2, 0.3, "square"), 2.9, 8.0, 0.0),
            Run("3-link arm", ARM3, q3, Polyline(square3, 0.3, "square"), 2.9, 8.0, 0.0)]


@scenario(points=8)
def tracks_square_corners(ctx):
    """Tracks a square, corners included, on 2- and 3-link arms"""
    return check_tracking(ctx, square_runs(), SQUARE_LIMITS, "Square: the velocity jumps at every corner",
                          "squares")


# --- closed loop: through the singularity --------------------------------------------------------
def check_singularity(ctx, run, far_index=1):
    """The path's waypoint `far_index` is out of reach: the arm must stretch toward it with bounded
    joint speeds (damping > 0), point at it (best effort), and come back to the path afterwards."""
    run_loop(ctx, run)
    if run.failure:
        run.ok = False
        return Verdict(0.0, f"{run.label}: resolved_rate failed {run.failure}", run_metrics(run),
                       [partial(singular_figure, run)])
    far = run.path.points[far_index]
    best = float(np.linalg.norm(far)) - float(np.sum(run.lengths))   # the closest the tool can get
    times = np.asarray(run.times)
    at_far = int(np.searchsorted(times, run.path.departure_time(far_index) - 1e-9))
    gap = float(np.linalg.norm(np.asarray(run.actual[at_far]) - far)) - best
    peak = run.peak_requested
    speed_credit = linear_credit(peak, SINGULAR_SPEED_FULL, SINGULAR_SPEED_ZERO)
    gap_credit = linear_credit(gap, SINGULAR_GAP_FULL, SINGULAR_GAP_ZERO)
    back_credit = linear_credit(run.final_error, SINGULAR_GAP_FULL, SINGULAR_GAP_ZERO)
    score = 0.5 * speed_credit + 0.25 * gap_credit + 0.25 * back_credit
    run.ok = score >= 1.0
    problems = []
    if peak > SINGULAR_SPEED_FULL:
        problems.append(f"requested joint speeds up to {peak:.3g} rad/s near the singularity "
                        f"(full marks at <= {SINGULAR_SPEED_FULL:g}; is the damping used?)")
    if gap > SINGULAR_GAP_FULL:
        problems.append(f"at the far point the tool is {mm(gap)} farther than the best reachable "
                        f"(full marks at <= {mm(SINGULAR_GAP_FULL)})")
    if run.final_error > SINGULAR_GAP_FULL:
        problems.append(f"back inside the reach, final error {mm(run.final_error)} "
                        f"(full marks at <= {mm(SINGULAR_GAP_FULL)})")
    metrics = dict(run_metrics(run))
    metrics.update({"best-effort gap at the far point (m)": gap, "time at the motor limit (s)":
                    float(np.sum(np.max(np.abs(run.requested), axis=1) > JOINT_SPEED_LIMIT)) * 0.01})
    reason = (f"{run.label}: " + "; ".join(problems)) if problems else \
        (f"{run.label}: joint speeds stay below {peak:.2g} rad/s through the stretched pose, "
         f"best-effort gap {mm(gap)}, final error {mm(run.final_error)}")
    return Verdict(score, reason, metrics, [partial(singular_figure, run)])


def singular_title(run):
    return f"Reach past the edge of the workspace and back (lambda = {run.damping:g}):\nJ is singular when the arm is stretched"


def singular_figure(run):
    """The reach out and back, with the requested and delivered joint speeds beneath."""
    return tracking_figure([run], singular_title(run), speed_panel=True, speed_bound=SINGULAR_SPEED_FULL)


def reach_run(lengths, q0, start, bearing, overshoot, back_point, damping, gain=5.0, speed=0.3, hold=0.8,
              tail=1.2, label="2-link arm"):
    """Out from the arm's start (the tool at `start`) to a point `overshoot` beyond its reach
    along `bearing`, a pause there, then back to `back_point` inside the workspace."""
    lengths = np.asarray(lengths, dtype=float)
    far = (np.sum(lengths) + overshoot) * np.array([np.cos(bearing), np.sin(bearing)])
    path = Polyline([start, far, back_point], speed, "reach out and back", holds=[0.0, hold, 0.0])
    return Run(label, lengths, np.asarray(q0, dtype=float), path, path.duration + tail, gain, damping)


def singular_run(tool=recorded_tool):
    lengths, q0 = [0.5, 0.4], [0.2, 1.4]
    return reach_run(lengths, q0, tool(q0, lengths), bearing=0.9, overshoot=0.135,
                     back_point=0.7 * np.array([np.cos(1.3), np.sin(1.3)]), damping=0.1)


@scenario(points=8)
def damping_bounds_speed_at_singularity(ctx):
    """Damping keeps joint speeds bounded when the arm stretches past a singular pose"""
    return check_singularity(ctx, singular_run())
