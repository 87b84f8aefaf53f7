"""Public scenarios of lab ik. Every answer is verified in pybullet: the grader sets the
student's joint angles on a simulated arm and reads the end-effector link, so any valid
solution passes, not only the reference's. The gradient's answers and the screened
gradient-descent problems are recorded in expected.json (oracle.py, grader-side, makes them).

The check_* functions take explicit cases; hidden.py feeds them random ones. They collect
what their figures show as plain numbers and hand the verdict a partial of a *_figure
function: the report draws it only when it shows it (never for a hidden scenario at full
marks), after the student's worker and the pybullet world are gone.
"""
from functools import partial

import numpy as np

from autograder.lab.plots import FAIL_COLOR, PASS_COLOR, blank_figure, legend_below, new_figure
from autograder.lab.recorded import expected
from autograder.lab.scenario import (CASE_FAILURES, StudentRaised, Tally, expect_scalar, expect_vector,
                                     scenario)
from sim.draw import draw_planar_arm
from sim.planar_arm import shared_arm

FK_TOLERANCE = 1e-6          # m: pybullet's kinematics are float32, well inside this
ANALYTIC_TOLERANCE = 1e-6    # m
NUMERIC_TOLERANCE = 1e-3     # m
GRADIENT_TOLERANCE = 1e-4    # forward differences at delta = 1e-6 are this close
ANGLE_SLACK = 1e-9           # above pi only: -pi itself is outside (-pi, pi]
LARGE_DELTA = 0.05           # the delta that shows whether numerical_gradient uses its argument
STOP_SLACK = 0.01            # m the tool may move in a descent that must stop at once (one small step)


def as_input(values, kind):
    """The same numbers as a list, a tuple or an array, of the values' own type (ints stay
    ints: the contract accepts them all, and int arrays are a classic bug)."""
    values = np.asarray(values)
    return {"list": values.tolist(), "tuple": tuple(values.tolist()), "array": values}[kind]


def wrapped(q):
    """Is every angle of q in (-pi, pi]? (-pi is not: the convention makes it pi.)"""
    q = np.asarray(q, dtype=float)
    return bool(np.all(q > -np.pi) and np.all(q <= np.pi + ANGLE_SLACK))


def reaches(ctx, lengths, q, target, tolerance):
    """Does the arm set to q put its tool within tolerance of target (pybullet)?"""
    tool, _ = pybullet_pose(ctx, lengths, q)
    return float(np.linalg.norm(tool - np.asarray(target, dtype=float))) < tolerance


def degrees_hint(ctx, lengths, q, target, tolerance):
    """' (looks like degrees...)' when q read as degrees reaches the target, else ''."""
    if np.all(np.isfinite(q)) and reaches(ctx, lengths, np.radians(q), target, tolerance):
        return " (these angles reach the target read as degrees: return radians)"
    return ""


def pybullet_pose(ctx, lengths, q):
    """(tool position, joint points) of the simulated arm set to q."""
    arm = shared_arm(ctx.world, lengths)
    arm.set_joint_angles(q)
    return arm.end_effector(), arm.joint_positions()


def _arm_axes(figure_title, count=1):
    """count panels of the arm's plane, in metres, under one suptitle, at most two a row
    (a report shows a wider figure scaled down, its text too small to read)."""
    if count == 1:
        figure, axes = new_figure(4.2, 4.2)
        panels = [axes]
    else:
        columns, rows = min(count, 2), -(-count // 2)
        figure = blank_figure(4.2 * columns, 4.2 * rows)
        axes = panels = [figure.add_subplot(rows, columns, i + 1) for i in range(count)]
    for a in panels:
        a.grid(True, alpha=0.3)
        a.set(xlabel="x (m)", ylabel="y (m)")
    figure.suptitle(figure_title)
    return figure, axes


def _plane_axes(figure, axes, title):
    """A single plot of the arm's plane: metres on both axes, the title."""
    axes.set(xlabel="x (m)", ylabel="y (m)")
    axes.set_title(title, fontsize=10)
    return figure, axes


def _outcome_legend(figure, extra=()):
    """The colours' meaning, under the figure's axes (legend_below: it covers no arm)."""
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=PASS_COLOR, linewidth=2, label="your answer: right"),
               Line2D([], [], color=FAIL_COLOR, linewidth=2, label="your answer: wrong"),
               Line2D([], [], marker="*", color="black", linestyle="", markersize=9, label="target")]
    handles += [Line2D([], [], label=label, **style) for label, style in extra]
    legend_below(figure, handles)


# --- forward kinematics -----------------------------------------------------------------
def check_forward_kinematics(ctx, cases):
    """cases: (q, lengths). The student's (x, y) must match pybullet's tool link."""
    tally, worst = Tally(), 0.0
    shown = {}  # one panel per number of links: the first case of each
    for index, (q, _) in enumerate(cases):
        if len(shown) < 4 and len(q) not in shown:
            shown[len(q)] = index
    panel_of = {index: panel for panel, index in enumerate(shown.values())}
    drawn = []
    for index, (q, lengths) in enumerate(cases):
        kind = ("list", "tuple", "array")[index % 3]
        with tally.case(f"q={np.round(q, 3).tolist()}, lengths={np.round(lengths, 3).tolist()}") as case:
            actual, points = pybullet_pose(ctx, lengths, q)
            answer = expect_vector(ctx.student.forward_kinematics(as_input(q, kind), as_input(lengths, kind)),
                                   2, "forward_kinematics")
            error = float(np.linalg.norm(answer - actual))
            worst = max(worst, error)
            hint = ""
            if error >= FK_TOLERANCE:
                as_degrees, _ = pybullet_pose(ctx, lengths, np.radians(np.asarray(q, dtype=float)))
                if np.linalg.norm(answer - as_degrees) < FK_TOLERANCE:
                    hint = " (that is the pose for q read as degrees: q is in radians)"
            case.check(error < FK_TOLERANCE, f"({answer[0]:.4f}, {answer[1]:.4f}) but pybullet reads "
                                             f"({actual[0]:.4f}, {actual[1]:.4f}), {error:.3g} m apart{hint}")
            if index in panel_of:
                drawn.append((panel_of[index], len(q), points, answer, case.ok))
    return tally.verdict(f"poses match pybullet within {FK_TOLERANCE:g} m",
                         metrics={"cases": len(cases), "worst error (m)": worst},
                         figures=[partial(fk_figure, len(shown), drawn)])


def fk_figure(count, drawn):
    """count panels; drawn: (panel, links, pybullet's joint points, the student's tool, ok)."""
    figure, axes = _arm_axes("Your forward kinematics (x) vs pybullet's arm and tool link (o)", count=count)
    axes = np.atleast_1d(axes)
    for panel, links, points, answer, ok in drawn:
        ax = axes[panel]
        draw_planar_arm(ax, points, label="pybullet")
        ax.plot(*answer, "x", color=PASS_COLOR if ok else FAIL_COLOR, markersize=12, mew=3, label="your FK")
        ax.set_title(f"{links} link{'s' if links > 1 else ''}")
    legend_below(figure)
    return figure


def random_fk_cases(rng, counts=(1, 2, 3, 4), per_count=4, max_length=1.0):
    return [(rng.uniform(-np.pi, np.pi, n), rng.uniform(0.2, max_length, n))
            for n in counts for _ in range(per_count)]


def integer_fk_cases(rng, count=2):
    """Integer joint angles and lengths (int arrays and lists of ints reach the student as such)."""
    return [(rng.integers(-3, 4, n), rng.integers(1, 3, n)) for n in rng.integers(2, 5, count)]


@scenario(points=10)
def forward_kinematics_matches_pybullet(ctx):
    """Forward kinematics agrees with pybullet, n = 1..4 links"""
    return check_forward_kinematics(ctx, random_fk_cases(ctx.rng) + integer_fk_cases(ctx.rng))


# --- analytic IK ------------------------------------------------------------------------
def reachable_targets(rng, lengths, count, margin=0.02, sectors=False):
    """count targets inside the arm's reach; sectors: target i at a random bearing in the i-th
    of count equal sectors around the base (from -pi), so that every draw puts the same share
    of targets in each quadrant when count is a multiple of 4."""
    l1, l2 = lengths
    low, high = abs(l1 - l2) + margin * (l1 + l2), (l1 + l2) * (1 - margin)
    radius = rng.uniform(low, high, count)
    bearing = rng.uniform(-np.pi, np.pi, count)
    if sectors:
        bearing = -np.pi + 2 * np.pi * (np.arange(count) + (bearing + np.pi) / (2 * np.pi)) / count
    return np.stack([radius * np.cos(bearing), radius * np.sin(bearing)], axis=1)


def check_analytic_ik(ctx, problems):
    """problems: (target, lengths, elbow_up). Reached in pybullet, right elbow, wrapped angles."""
    tally, worst, drawn = Tally(), 0.0, []
    for target, lengths, elbow_up in problems:
        label = f"target ({target[0]:.3f}, {target[1]:.3f}), lengths {np.round(lengths, 3).tolist()}, elbow_up={elbow_up}"
        given_target, given_lengths = as_input(target, "list"), as_input(lengths, "list")
        target, lengths = np.asarray(target, dtype=float), np.asarray(lengths, dtype=float)
        with tally.case(label) as case:
            q = expect_vector(ctx.student.analytic_ik(given_target, given_lengths, elbow_up=elbow_up),
                              2, "analytic_ik")
            reached, points = pybullet_pose(ctx, lengths, q)
            error = float(np.linalg.norm(reached - target))
            worst = max(worst, error)
            hint = ""
            if error >= ANALYTIC_TOLERANCE:
                hint = degrees_hint(ctx, lengths, q, target, ANALYTIC_TOLERANCE)
                if not hint and np.linalg.norm(reached + target) < ANALYTIC_TOLERANCE:
                    hint = (" (the point opposite the target through the base: atan(y / x) loses the "
                            "quadrant, use atan2(y, x))")
            case.check(error < ANALYTIC_TOLERANCE, f"the arm reaches ({reached[0]:.4f}, {reached[1]:.4f}), "
                                                   f"{error:.3g} m from the target{hint}")
            elbow = points[1]
            side = target[0] * elbow[1] - target[1] * elbow[0]  # > 0: elbow counter-clockwise of the base-target line
            case.check(side >= -1e-9 if elbow_up else side <= 1e-9,
                       f"wrong elbow: q2 = {q[1]:.3f} for elbow_up={elbow_up} (elbow_up=True is the solution "
                       "with q2 <= 0, the elbow counter-clockwise of the base-to-target line; "
                       "elbow_up=False the mirror one, q2 >= 0)")
            case.check(wrapped(q), f"angles {np.round(q, 6).tolist()} are not wrapped to (-pi, pi] "
                                   "(pi stays pi, -pi becomes pi)")
            drawn.append((elbow_up, points, target, case.ok))
    return tally.verdict(f"targets reached within {ANALYTIC_TOLERANCE:g} m with the right elbow",
                         metrics={"cases": len(problems), "worst error (m)": worst},
                         figures=[partial(analytic_figure, drawn)])


def analytic_figure(drawn):
    """drawn: (elbow_up, pybullet's joint points, target, ok); one panel per elbow."""
    figure, axes = _arm_axes("Your analytic IK in pybullet: elbow up (q2 <= 0) and elbow down", 2)
    for elbow_up, points, target, ok in drawn:
        ax = axes[0 if elbow_up else 1]
        draw_planar_arm(ax, points, color=PASS_COLOR if ok else FAIL_COLOR, alpha=0.6, linewidth=2)
        ax.plot(*target, "*", color="black", markersize=9)
    for ax, title in zip(axes, ("elbow_up=True", "elbow_up=False")):
        ax.set_title(title)
    _outcome_legend(figure)
    return figure


def analytic_problems(rng, arms=3, per_arm=4, sectors=False):
    problems = []
    for _ in range(arms):
        lengths = rng.uniform(0.3, 1.2, 2)
        for target in reachable_targets(rng, lengths, per_arm, sectors=sectors):
            problems += [(target, lengths, True), (target, lengths, False)]
    return problems


@scenario(points=12)
def analytic_ik_reaches_targets(ctx):
    """Analytic IK reaches targets all around the base, with the requested elbow"""
    problems = analytic_problems(ctx.rng)
    lengths = np.array([0.8, 0.5])  # targets behind the base: atan instead of atan2 fails here
    problems += [(np.array([-0.9, 0.3]), lengths, True), (np.array([-0.6, -0.7]), lengths, False),
                 (np.array([0.0, -1.1]), lengths, True), (np.array([-1.2, 0.0]), lengths, False)]
    problems += [(np.array([-1, 1]), np.array([1, 1]), True), (np.array([1, -1]), np.array([1, 1]), False)]  # ints
    return check_analytic_ik(ctx, problems)


def unreachable_targets(rng, arms):
    """(target, lengths) out of reach of each arm: too far (30% and 2% beyond l1 + l2) and,
    for unequal links, too near (half of |l1 - l2|), at random bearings."""
    cases = []
    for lengths in arms:
        l1, l2 = lengths
        radii = [1.3 * (l1 + l2), 1.02 * (l1 + l2)]
        if abs(l1 - l2) > 1e-9:
            radii.append(0.5 * abs(l1 - l2))
        for r in radii:
            bearing = rng.uniform(-np.pi, np.pi)
            cases.append(([r * np.cos(bearing), r * np.sin(bearing)], list(lengths)))
    return cases


def check_rejects_unreachable(ctx, cases, pictured=None):
    """cases: (target, lengths) out of reach; analytic_ik must raise ValueError. pictured: the
    lengths whose targets the figure shows (None: no figure)."""
    tally, marks = Tally(), []
    for target, lengths in cases:
        r = float(np.hypot(*target))
        with tally.case(f"target at {r:.3f} m, lengths {np.round(lengths, 3).tolist()}") as case:
            try:
                answer = ctx.student.analytic_ik(target, lengths)
            except StudentRaised as exc:
                case.check(exc.is_a("ValueError"), f"raised {exc.exc_type}, expected ValueError")
            else:
                l1, l2 = (float(v) for v in lengths)
                side = (f"nearer than |l1 - l2| = {abs(l1 - l2):.3f} m" if r < abs(l1 - l2)
                        else f"farther than l1 + l2 = {l1 + l2:.3f} m")
                case.check(False, f"returned {answer!r:.60} instead of raising ValueError (the target is "
                                  f"{side}: out of reach)")
        if lengths == pictured:
            marks.append((target, tally.cases[-1].ok))
    figures = [partial(unreachable_figure, marks)] if pictured is not None else []
    return tally.verdict("unreachable targets rejected with ValueError", figures=figures)


@scenario(points=6)
def analytic_ik_rejects_unreachable(ctx):
    """Analytic IK raises ValueError for targets out of reach"""
    cases = unreachable_targets(ctx.rng, ([0.8, 0.5], [0.6, 0.6], [0.4, 1.0]))
    return check_rejects_unreachable(ctx, cases, pictured=[0.8, 0.5])


def unreachable_figure(marks):
    """marks: (target, ok) for the (0.8, 0.5) arm, inside its reach's two circles."""
    figure, axes = new_figure(5, 5)
    for target, ok in marks:
        axes.plot(*target, "o", color=PASS_COLOR if ok else FAIL_COLOR)
    t = np.linspace(0, 2 * np.pi, 200)
    for r in (1.3, 0.3):
        axes.plot(r * np.cos(t), r * np.sin(t), "--", color="grey")
    axes.set_aspect("equal")
    _plane_axes(figure, axes, "Reach of the (0.8, 0.5) arm and the unreachable targets")
    from matplotlib.lines import Line2D
    legend_below(figure, [Line2D([], [], marker="o", linestyle="", color=PASS_COLOR, label="target: ValueError raised (right)"),
                          Line2D([], [], marker="o", linestyle="", color=FAIL_COLOR, label="target: no ValueError (wrong)"),
                          Line2D([], [], linestyle="--", color="grey", label="inner and outer reach")])
    return figure


# --- distance and gradient --------------------------------------------------------------
def distance_cases(rng, counts=(1, 2, 3, 3, 4)):
    return [(rng.uniform(-np.pi, np.pi, n), rng.uniform(0.2, 1.0, n), rng.uniform(-1.5, 1.5, 2)) for n in counts]


@scenario(points=4)
def distance_matches_pybullet(ctx):
    """distance_to_goal is the distance from pybullet's end effector to the target"""
    return check_distance(ctx, distance_cases(ctx.rng))


def check_distance(ctx, cases):
    """cases: (q, lengths, target); the answer must be pybullet's tool-to-target distance."""
    tally, drawn = Tally(), []
    for q, lengths, target in cases:
        n = len(q)
        with tally.case(f"{n} links") as case:
            tool, points = pybullet_pose(ctx, lengths, q)
            actual = float(np.linalg.norm(tool - target))
            answer = expect_scalar(ctx.student.distance_to_goal(q.tolist(), lengths.tolist(), target.tolist()),
                                   "distance_to_goal")
            case.check(abs(answer - actual) < FK_TOLERANCE, f"{answer:.6f} m, expected {actual:.6f} m")
            drawn.append((points, tool, target, answer, case.ok))
    return tally.verdict("distances right", figures=[partial(distance_figure, drawn)])


def distance_figure(drawn):
    """drawn: (pybullet's joint points, its tool, target, the student's distance, ok)."""
    figure, axes = new_figure(5.5, 5)
    for points, tool, target, answer, ok in drawn:
        color = PASS_COLOR if ok else FAIL_COLOR
        draw_planar_arm(axes, points, color=color, alpha=0.7, linewidth=2)
        axes.plot(*zip(tool, target), ":", color=color)
        axes.plot(*target, "*", color="black", markersize=9)
        axes.annotate(f"{answer:.3f} m", (tool + target) / 2, color=color, fontsize=8)
    _plane_axes(figure, axes, "Your distance_to_goal along each dotted line")
    return figure


def check_gradient(ctx, cases):
    """cases: (q, lengths, target, true gradient, forward difference with delta = LARGE_DELTA).
    Default delta: close to the true gradient. LARGE_DELTA: equal to the forward difference
    with that delta (the argument must be used)."""
    tally, errors = Tally(), []
    for index, (q, lengths, target, truth, _) in enumerate(cases):
        kind = ("array", "list", "tuple")[index % 3]
        ints = np.asarray(q).dtype.kind == "i"
        with tally.case(f"q={np.round(q, 3).tolist()}{f' ({kind} of ints)' if ints else ''}, delta=1e-6") as case:
            g = expect_vector(ctx.student.numerical_gradient(as_input(q, kind), lengths.tolist(), target.tolist()),
                              len(q), "numerical_gradient")
            error = float(np.max(np.abs(g - truth)))
            errors.append(error)
            hint = ""
            if ints and error >= GRADIENT_TOLERANCE:
                hint = " (q came as ints: q + delta e_k stays an int array, truncated, unless you convert q to float)"
            case.check(error < GRADIENT_TOLERANCE, f"{np.round(g, 5).tolist()}, true gradient "
                       f"{np.round(truth, 5).tolist()}{hint}")
    for q, lengths, target, _, difference in cases[: max(1, len(cases) // 2)]:
        with tally.case(f"q={np.round(q, 3).tolist()}, delta={LARGE_DELTA}") as case:
            g = expect_vector(ctx.student.numerical_gradient(q.tolist(), lengths.tolist(), target.tolist(),
                                                             delta=LARGE_DELTA), len(q), "numerical_gradient")
            case.check(np.max(np.abs(g - difference)) < 1e-8,
                       f"{np.round(g, 5).tolist()}, but forward differences with delta={LARGE_DELTA} give "
                       f"{np.round(difference, 5).tolist()} (is delta used? forward, not central?)")
    return tally.verdict("gradients right", figures=[partial(gradient_figure, errors)],
                         metrics={"worst error (delta=1e-6)": max(errors) if errors else float("nan")})


def gradient_figure(errors):
    """One bar per default-delta case: its error, against the tolerance."""
    figure, axes = new_figure(6, 3.6)
    axes.bar(range(len(errors)), np.maximum(errors, 1e-16), color=[PASS_COLOR if e < GRADIENT_TOLERANCE
                                                                    else FAIL_COLOR for e in errors])
    axes.axhline(GRADIENT_TOLERANCE, color="black", linestyle="--", label="tolerance")
    axes.set_yscale("log")
    axes.set_xlabel("case")
    axes.set_ylabel("max |g - true gradient| (m/rad)")
    axes.set_title("Your numerical_gradient's error, delta = 1e-6", fontsize=10)
    legend_below(figure)
    return figure


def recorded_cases(name, fields):
    """The recorded cases of public scenario `name`: per case, its `fields` as arrays (floats
    as they are)."""
    return [tuple(np.asarray(case[f]) if isinstance(case[f], list) else case[f] for f in fields)
            for case in expected(__file__)[name]]


@scenario(points=10)
def numerical_gradient_matches(ctx):
    """numerical_gradient matches the true gradient and uses forward differences of delta"""
    return check_gradient(ctx, recorded_cases("numerical_gradient_matches",
                                        ("q", "lengths", "target", "gradient", "forward_difference")))


# --- gradient descent -------------------------------------------------------------------
def start_as_given(q0, index):
    """The first problem's start goes as a list of ints when its angles are whole numbers (a
    straight arm): int inputs are part of the contract."""
    q0 = np.asarray(q0)
    if index == 0 and np.all(q0 == np.round(q0)):
        return q0.astype(int).tolist()
    return q0.tolist()


def descent_hint(ctx, lengths, q, target, limits):
    """Why a descent's answer may miss the target, as ' (...)', or ''."""
    hint = degrees_hint(ctx, lengths, q, target, NUMERIC_TOLERANCE)
    if not hint and limits is not None and np.any(np.isclose(q, limits[:, 0], atol=1e-9, rtol=0)
                                                  | np.isclose(q, limits[:, 1], atol=1e-9, rtol=0)):
        hint = (" (it sits on a joint limit: if only the answer is clipped, clip every iterate instead, "
                "so the descent moves along the limit)")
    return hint


def check_gradient_descent(ctx, problems, title):
    """problems: (target, lengths, q0, limits or None, best) with best the smallest reachable
    distance (0 for a reachable target). Verified in pybullet; the answer must lie inside
    the joint limits, be wrapped to (-pi, pi] and be within NUMERIC_TOLERANCE of the best
    reachable distance. The first problem is asked again at the end: a different answer the
    second time means state kept between calls, named in the reason of a failed scenario."""
    tally, worst, drawn, first = Tally(), 0.0, [], None
    for index, (target, lengths, q0, limits, best) in enumerate(problems):
        label = f"target ({target[0]:.3f}, {target[1]:.3f})" + (" (out of reach)" if best > 0 else "")
        with tally.case(label) as case:
            kwargs = {} if limits is None else {"joint_limits": limits.tolist()}
            q = expect_vector(ctx.student.gradient_descent_ik(target.tolist(), lengths.tolist(),
                                                              start_as_given(q0, index), **kwargs),
                              len(lengths), "gradient_descent_ik")
            if index == 0:
                first = q
            reached, points = pybullet_pose(ctx, lengths, q)
            gap = float(np.linalg.norm(reached - target)) - best
            worst = max(worst, gap)
            hint = descent_hint(ctx, lengths, q, target, limits) if gap >= NUMERIC_TOLERANCE else ""
            case.check(gap < NUMERIC_TOLERANCE,
                       f"ends {gap:.3g} m farther than the best reachable point{hint}" if best > 0
                       else f"ends {gap:.3g} m from the target{hint}")
            if limits is not None:
                # Limits are in the student's own angle range: compare unwrapped and wrapped.
                inside = np.all((q >= limits[:, 0] - 1e-9) & (q <= limits[:, 1] + 1e-9))
                wrapped_q = np.mod(q + np.pi, 2 * np.pi) - np.pi
                inside_wrapped = np.all((wrapped_q >= limits[:, 0] - 1e-9) & (wrapped_q <= limits[:, 1] + 1e-9))
                case.check(inside or inside_wrapped,
                           f"q = {np.round(q, 3).tolist()} leaves the joint limits {np.round(limits, 3).tolist()}")
            case.check(wrapped(q), f"q = {np.round(q, 4).tolist()} is not wrapped to (-pi, pi] (every returned "
                                   "angle is)")
            drawn.append((points, target, case.ok))
    reach = max(np.sum(p[1]) for p in problems)
    verdict = tally.verdict("answers verified in pybullet", figures=[partial(descent_figure, drawn, reach, title)],
                            metrics={"cases": len(problems), "worst gap (m)": worst})
    if verdict.score < 1 and first is not None:
        return verdict.scaled(1.0, state_hint(ctx, problems[0], first))
    return verdict


def state_hint(ctx, problem, first):
    """None, or a note when the first problem, asked again, gets another answer."""
    target, lengths, q0, limits, _ = problem
    kwargs = {} if limits is None else {"joint_limits": limits.tolist()}
    try:
        again = expect_vector(ctx.student.gradient_descent_ik(target.tolist(), lengths.tolist(),
                                                              start_as_given(q0, 0), **kwargs),
                              len(lengths), "gradient_descent_ik")
    except CASE_FAILURES:
        return None
    tool, _ = pybullet_pose(ctx, lengths, again)
    before, _ = pybullet_pose(ctx, lengths, first)
    if np.linalg.norm(tool - before) > 1e-9:
        return ("the same call answered differently the second time: does your code keep state between "
                "calls (a module-level best q, step size or counter)?")
    return None


def descent_figure(drawn, reach, title):
    """drawn: (pybullet's joint points, target, ok), over the circle of the longest arm's reach."""
    figure, axes = new_figure(6, 5.4)
    for points, target, ok in drawn:
        draw_planar_arm(axes, points, color=PASS_COLOR if ok else FAIL_COLOR, alpha=0.7, linewidth=2)
        axes.plot(*target, "*", color="black", markersize=10)
    t = np.linspace(0, 2 * np.pi, 200)
    axes.plot(reach * np.cos(t), reach * np.sin(t), ":", color="grey", label="reach")
    _plane_axes(figure, axes, title)
    _outcome_legend(figure, extra=[("reach", dict(linestyle=":", color="grey"))])
    return figure


def unreachable_problems(rng, lengths, count):
    reach = float(np.sum(lengths))
    problems = []
    for _ in range(count):
        bearing, distance = rng.uniform(-np.pi, np.pi), rng.uniform(1.2, 2.0) * reach
        target = distance * np.array([np.cos(bearing), np.sin(bearing)])
        problems.append((target, lengths, rng.uniform(-1, 1, len(lengths)), None, distance - reach))
    return problems


PUBLIC_LENGTHS = np.array([0.5, 0.4, 0.3])


@scenario(points=12)
def gradient_descent_reaches_targets(ctx):
    """Gradient-descent IK reaches 3-link targets within 1 mm, inside the joint limits"""
    problems = recorded_cases("gradient_descent_reaches_targets",
                              ("target", "lengths", "q0", "joint_limits", "best"))
    return check_gradient_descent(ctx, problems, "Your gradient-descent IK, in pybullet (limits: joints 2, 3 in [0, 2.2])")


def across_pi_problem(lengths, start_bearing, turn, distance=1.6):
    """An out-of-reach target `turn` rad on from a straight arm pointing at start_bearing, the
    short way across +-pi: the descent turns joint 1 past pi, and only wrapping brings it back."""
    reach = float(np.sum(lengths))
    bearing = start_bearing + turn
    target = distance * reach * np.array([np.cos(bearing), np.sin(bearing)])
    q0 = np.zeros(len(lengths))
    q0[0] = start_bearing
    return (target, np.asarray(lengths, dtype=float), q0, None, (distance - 1.0) * reach)


@scenario(points=6)
def gradient_descent_best_effort(ctx):
    """Gradient-descent IK returns the closest reachable point for targets out of reach"""
    problems = unreachable_problems(ctx.rng, PUBLIC_LENGTHS, 4) + [across_pi_problem(PUBLIC_LENGTHS, 2.9, 0.5)]
    return check_gradient_descent(ctx, problems, "Out-of-reach targets: the arm should point straight at them")


# --- gradient descent: its settings ---------------------------------------------------------
SETTINGS_WHY = {
    "max_iterations": "max_iterations=0 allows no step (is max_iterations used? does the descent start at q0?)",
    "learning_rate": "learning_rate=0 makes every step zero (is learning_rate used?)",
    "tolerance": "q0 is already within tolerance of the target (is tolerance used?)",
}


def _turned(vector, angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


def settings_problems(ctx, lengths, starts, turns):
    """The settings cases on one arm: (label, target, lengths, q0, kwargs, expectation, parameter).
    starts: four start poses; turns: four angles (rad). The targets lie, from the tool at each
    start, toward the base turned by turns[k]: half the reach away for max_iterations=0 and
    learning_rate=0, 6 cm for the tolerance case, 2.8 cm for the best-seen case (towards the base,
    so that they are reachable). expectation "stays": the tool ends within STOP_SLACK of where q0
    puts it; "no_worse": no farther from the target than q0 (the best q seen, q0 included)."""
    lengths = np.asarray(lengths, dtype=float)
    targets = []
    for q0, turn, distance in zip(starts, turns, (0.5 * np.sum(lengths), 0.5 * np.sum(lengths), 0.06, 0.028)):
        tool = pybullet_pose(ctx, lengths, np.asarray(q0, dtype=float))[0]
        inward = -tool / max(float(np.linalg.norm(tool)), 1e-9)
        targets.append(tool + distance * _turned(inward, turn))
    tolerance = 0.09
    return [("max_iterations=0", targets[0], lengths, starts[0],
             {"learning_rate": 0.001, "max_iterations": 0}, "stays", "max_iterations"),
            ("learning_rate=0", targets[1], lengths, starts[1], {"learning_rate": 0.0}, "stays", "learning_rate"),
            (f"tolerance={tolerance:g}", targets[2], lengths, starts[2],
             {"learning_rate": 0.001, "tolerance": tolerance}, "stays", "tolerance"),
            ("learning_rate=20, max_iterations=5", targets[3], lengths, starts[3],
             {"learning_rate": 20.0, "max_iterations": 5}, "no_worse", None)]


def check_descent_settings(ctx, problems):
    """problems: settings_problems' cases. The answer (verified in pybullet, wrapped) must do
    what the settings say: stop at once, or return the best q seen."""
    tally, drawn = Tally(), []
    for label, target, lengths, q0, kwargs, expectation, parameter in problems:
        with tally.case(label) as case:
            q = expect_vector(ctx.student.gradient_descent_ik(target.tolist(), lengths.tolist(),
                                                              as_input(q0, "list"), **kwargs),
                              len(lengths), "gradient_descent_ik")
            reached, points = pybullet_pose(ctx, lengths, q)
            start, _ = pybullet_pose(ctx, lengths, np.asarray(q0, dtype=float))
            if expectation == "stays":
                moved = float(np.linalg.norm(reached - start))
                case.check(moved <= STOP_SLACK, f"the tool ends {moved:.3g} m from where q0 puts it, although "
                                                f"{SETTINGS_WHY[parameter]}")
            else:
                f, f0 = (float(np.linalg.norm(p - target)) for p in (reached, start))
                case.check(f <= f0 + 1e-9, f"ends {f:.3g} m from the target, farther than q0 ({f0:.3g} m): return "
                                           "the best q seen, q0 included, not the last iterate")
            case.check(wrapped(q), f"q = {np.round(q, 4).tolist()} is not wrapped to (-pi, pi]")
            drawn.append((points, target, case.ok))
    reach = max(float(np.sum(p[2])) for p in problems)
    return tally.verdict("settings obeyed", figures=[partial(
        descent_figure, drawn, reach, "Your descent with its settings: stopped at once, or no worse than q0")])


@scenario(points=6)
def gradient_descent_settings(ctx):
    """Gradient-descent IK obeys max_iterations, learning_rate and tolerance, and returns the best q seen"""
    starts = [np.array([0.4, 0.9, 0.6]), np.array([1, 0, 1]), np.array([-0.5, 1.1, 0.7]), np.array([0.5, 0.6, 0.4])]
    return check_descent_settings(ctx, settings_problems(ctx, PUBLIC_LENGTHS, starts, (0.5, -0.8, 0.3, -0.4)))
