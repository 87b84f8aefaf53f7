"""Public scenarios of lab ik. Every answer is verified in pybullet: the grader sets the
student's joint angles on a simulated arm and reads the end-effector link, so any valid
solution passes, not only the reference's.

The check_* functions take explicit cases; hidden.py feeds them random ones. They collect
what their figures show as plain numbers and hand the verdict a partial of a *_figure
function: the report draws it only when it shows it (never for a hidden scenario at full
marks), after the student's worker and the pybullet world are gone.
"""
from functools import partial

import numpy as np

from autograder.plots import FAIL_COLOR, PASS_COLOR, blank_figure, new_figure
from autograder.scenario import (Memo, StudentRaised, Tally, expect_scalar, expect_vector, scenario,
                                 wrap_angle)
from sim.draw import draw_planar_arm
from sim.planar_arm import shared_arm

FK_TOLERANCE = 1e-6          # m; pybullet's float32 kinematics agree to ~1e-7 at these sizes
ANALYTIC_TOLERANCE = 1e-6    # m
NUMERIC_TOLERANCE = 1e-3     # m
GRADIENT_TOLERANCE = 1e-4    # forward differences at delta = 1e-6 are this close
ANGLE_SLACK = 1e-9


def true_gradient(q, lengths, target):
    """grad f = J(q)^T (p - t) / |p - t|, the exact gradient of the distance."""
    theta = np.cumsum(q)
    p = np.array([np.sum(lengths * np.cos(theta)), np.sum(lengths * np.sin(theta))])
    jacobian = np.zeros((2, len(q)))
    for k in range(len(q)):
        jacobian[0, k] = -np.sum(lengths[k:] * np.sin(theta[k:]))
        jacobian[1, k] = np.sum(lengths[k:] * np.cos(theta[k:]))
    error = p - target
    return jacobian.T @ error / np.linalg.norm(error)


def forward_difference(q, lengths, target, delta):
    def f(x):
        theta = np.cumsum(x)
        p = np.array([np.sum(lengths * np.cos(theta)), np.sum(lengths * np.sin(theta))])
        return np.linalg.norm(p - target)
    return np.array([(f(q + delta * e) - f(q)) / delta for e in np.eye(len(q))])


def as_input(values, kind):
    """The same numbers as a list, a tuple or an array: the contract accepts all three."""
    values = np.asarray(values, dtype=float)
    return {"list": values.tolist(), "tuple": tuple(values.tolist()), "array": values}[kind]


def pybullet_pose(ctx, lengths, q):
    """(tool position, joint points) of the simulated arm set to q."""
    arm = shared_arm(ctx.world, lengths)
    arm.set_joint_angles(q)
    return arm.end_effector(), arm.joint_positions()


def _arm_axes(figure_title, count=1):
    if count == 1:
        figure, axes = new_figure(4.2, 4.2)
    else:
        figure = blank_figure(4.2 * count, 4.2)
        axes = [figure.add_subplot(1, count, i + 1) for i in range(count)]
        for a in axes:
            a.grid(True, alpha=0.3)
    figure.suptitle(figure_title)
    return figure, axes


def _outcome_legend(axes, extra=()):
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=PASS_COLOR, linewidth=2, label="your answer: right"),
               Line2D([], [], color=FAIL_COLOR, linewidth=2, label="your answer: wrong"),
               Line2D([], [], marker="*", color="black", linestyle="", markersize=9, label="target")]
    handles += [Line2D([], [], label=label, **style) for label, style in extra]
    axes.legend(handles=handles, loc="lower left", fontsize=8)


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
            case.check(error < FK_TOLERANCE, f"({answer[0]:.4f}, {answer[1]:.4f}) but pybullet reads "
                                             f"({actual[0]:.4f}, {actual[1]:.4f}), {error:.3g} m apart")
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
        ax.legend(loc="best", fontsize=8)
    return figure


def random_fk_cases(rng, counts=(1, 2, 3, 4), per_count=4, max_length=1.0):
    return [(rng.uniform(-np.pi, np.pi, n), rng.uniform(0.2, max_length, n))
            for n in counts for _ in range(per_count)]


@scenario(points=10)
def forward_kinematics_matches_pybullet(ctx):
    """Forward kinematics agrees with pybullet, n = 1..4 links"""
    return check_forward_kinematics(ctx, random_fk_cases(ctx.rng))


# --- analytic IK ------------------------------------------------------------------------
def reachable_targets(rng, lengths, count, margin=0.02):
    l1, l2 = lengths
    low, high = abs(l1 - l2) + margin * (l1 + l2), (l1 + l2) * (1 - margin)
    radius = rng.uniform(low, high, count)
    bearing = rng.uniform(-np.pi, np.pi, count)
    return np.stack([radius * np.cos(bearing), radius * np.sin(bearing)], axis=1)


def check_analytic_ik(ctx, problems):
    """problems: (target, lengths, elbow_up). Reached in pybullet, right elbow, wrapped angles."""
    tally, worst, drawn = Tally(), 0.0, []
    for target, lengths, elbow_up in problems:
        label = f"target ({target[0]:.3f}, {target[1]:.3f}), lengths {np.round(lengths, 3).tolist()}, elbow_up={elbow_up}"
        with tally.case(label) as case:
            q = expect_vector(ctx.student.analytic_ik(target.tolist(), list(lengths), elbow_up=elbow_up),
                              2, "analytic_ik")
            reached, points = pybullet_pose(ctx, lengths, q)
            error = float(np.linalg.norm(reached - target))
            worst = max(worst, error)
            case.check(error < ANALYTIC_TOLERANCE, f"the arm reaches ({reached[0]:.4f}, {reached[1]:.4f}), "
                                                   f"{error:.3g} m from the target")
            elbow = points[1]
            side = target[0] * elbow[1] - target[1] * elbow[0]  # > 0: elbow counter-clockwise of the base-target line
            case.check(side >= -1e-9 if elbow_up else side <= 1e-9,
                       f"wrong elbow: q2 = {q[1]:.3f} for elbow_up={elbow_up}")
            case.check(np.all(q > -np.pi - ANGLE_SLACK) and np.all(q <= np.pi + ANGLE_SLACK),
                       f"angles {np.round(q, 3).tolist()} are not wrapped to (-pi, pi]")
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
        _outcome_legend(ax)
    return figure


def analytic_problems(rng, arms=3, per_arm=4):
    problems = []
    for _ in range(arms):
        lengths = rng.uniform(0.3, 1.2, 2)
        for target in reachable_targets(rng, lengths, per_arm):
            problems += [(target, lengths, True), (target, lengths, False)]
    return problems


@scenario(points=12)
def analytic_ik_reaches_targets(ctx):
    """Analytic IK reaches targets all around the base, with the requested elbow"""
    problems = analytic_problems(ctx.rng)
    lengths = np.array([0.8, 0.5])  # targets behind the base: atan instead of atan2 fails here
    problems += [(np.array([-0.9, 0.3]), lengths, True), (np.array([-0.6, -0.7]), lengths, False),
                 (np.array([0.0, -1.1]), lengths, True), (np.array([-1.2, 0.0]), lengths, False)]
    return check_analytic_ik(ctx, problems)


@scenario(points=6)
def analytic_ik_rejects_unreachable(ctx):
    """Analytic IK raises ValueError for targets out of reach"""
    tally, marks = Tally(), []
    for lengths in ([0.8, 0.5], [0.6, 0.6], [0.4, 1.0]):
        l1, l2 = lengths
        radii = [1.3 * (l1 + l2), 1.02 * (l1 + l2)]
        if abs(l1 - l2) > 1e-9:
            radii.append(0.5 * abs(l1 - l2))
        for r in radii:
            bearing = ctx.rng.uniform(-np.pi, np.pi)
            target = [r * np.cos(bearing), r * np.sin(bearing)]
            with tally.case(f"target at {r:.3f} m, lengths {lengths}") as case:
                try:
                    answer = ctx.student.analytic_ik(target, lengths)
                except StudentRaised as exc:
                    case.check(exc.is_a("ValueError"), f"raised {exc.exc_type}, expected ValueError")
                else:
                    case.check(False, f"returned {answer!r:.60} instead of raising ValueError")
            if lengths == [0.8, 0.5]:
                marks.append((target, tally.cases[-1].ok))
    return tally.verdict("unreachable targets rejected with ValueError", figures=[partial(unreachable_figure, marks)])


def unreachable_figure(marks):
    """marks: (target, ok) for the (0.8, 0.5) arm, inside its reach's two circles."""
    figure, axes = new_figure(5, 5)
    for target, ok in marks:
        axes.plot(*target, "o", color=PASS_COLOR if ok else FAIL_COLOR)
    t = np.linspace(0, 2 * np.pi, 200)
    for r in (1.3, 0.3):
        axes.plot(r * np.cos(t), r * np.sin(t), "--", color="grey")
    axes.set_aspect("equal")
    axes.set_title("Reach of the (0.8, 0.5) arm and the unreachable targets", fontsize=10)
    return figure


# --- distance and gradient --------------------------------------------------------------
@scenario(points=4)
def distance_matches_pybullet(ctx):
    """distance_to_goal is the distance from pybullet's end effector to the target"""
    tally, drawn = Tally(), []
    for n in (1, 2, 3, 3, 4):
        q, lengths = ctx.rng.uniform(-np.pi, np.pi, n), ctx.rng.uniform(0.2, 1.0, n)
        target = ctx.rng.uniform(-1.5, 1.5, 2)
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
    axes.set_title("Your distance_to_goal along each dotted line")
    return figure


def check_gradient(ctx, cases, large_delta=0.05):
    """cases: (q, lengths, target). Default delta: close to the true gradient. A large delta:
    equal to the forward difference with that delta (the argument must be used)."""
    tally, errors = Tally(), []
    for q, lengths, target in cases:
        with tally.case(f"q={np.round(q, 3).tolist()}, delta=1e-6") as case:
            g = expect_vector(ctx.student.numerical_gradient(q.tolist(), lengths.tolist(), target.tolist()),
                              len(q), "numerical_gradient")
            error = float(np.max(np.abs(g - true_gradient(q, lengths, target))))
            errors.append(error)
            case.check(error < GRADIENT_TOLERANCE, f"{np.round(g, 5).tolist()}, true gradient "
                       f"{np.round(true_gradient(q, lengths, target), 5).tolist()}")
    for q, lengths, target in cases[: max(1, len(cases) // 2)]:
        with tally.case(f"q={np.round(q, 3).tolist()}, delta={large_delta}") as case:
            g = expect_vector(ctx.student.numerical_gradient(q.tolist(), lengths.tolist(), target.tolist(),
                                                             delta=large_delta), len(q), "numerical_gradient")
            expected = forward_difference(q, lengths, target, large_delta)
            case.check(np.max(np.abs(g - expected)) < 1e-8,
                       f"{np.round(g, 5).tolist()}, but forward differences with delta={large_delta} give "
                       f"{np.round(expected, 5).tolist()} (is delta used? forward, not central?)")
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
    axes.set_ylabel("max |g - true gradient|")
    axes.legend()
    return figure


def gradient_cases(rng, count, n_range=(2, 5)):
    cases = []
    while len(cases) < count:
        n = int(rng.integers(*n_range))
        q, lengths = rng.uniform(-np.pi, np.pi, n), rng.uniform(0.3, 1.0, n)
        target = rng.uniform(-1.5, 1.5, 2)
        theta = np.cumsum(q)
        p = np.array([np.sum(lengths * np.cos(theta)), np.sum(lengths * np.sin(theta))])
        if np.linalg.norm(p - target) > 0.1:  # keep away from the cone's tip, where f has a kink
            cases.append((q, lengths, target))
    return cases


@scenario(points=10)
def numerical_gradient_matches(ctx):
    """numerical_gradient matches the true gradient and uses forward differences of delta"""
    return check_gradient(ctx, gradient_cases(ctx.rng, 6))


# --- gradient descent -------------------------------------------------------------------
def check_gradient_descent(ctx, problems, title):
    """problems: (target, lengths, q0, limits or None, best) with best the smallest reachable
    distance (0 for a reachable target). Verified in pybullet; the answer must lie inside
    the joint limits and be within NUMERIC_TOLERANCE of the best reachable distance."""
    tally, worst, drawn = Tally(), 0.0, []
    for target, lengths, q0, limits, best in problems:
        label = f"target ({target[0]:.3f}, {target[1]:.3f})" + (" (out of reach)" if best > 0 else "")
        with tally.case(label) as case:
            kwargs = {} if limits is None else {"joint_limits": limits.tolist()}
            q = expect_vector(ctx.student.gradient_descent_ik(target.tolist(), lengths.tolist(), q0.tolist(),
                                                              **kwargs), len(lengths), "gradient_descent_ik")
            reached, points = pybullet_pose(ctx, lengths, q)
            gap = float(np.linalg.norm(reached - target)) - best
            worst = max(worst, gap)
            case.check(gap < NUMERIC_TOLERANCE,
                       f"ends {gap:.3g} m farther than the best reachable point" if best > 0
                       else f"ends {gap:.3g} m from the target")
            if limits is not None:
                # Limits are in the student's own angle range: compare unwrapped and wrapped.
                inside = np.all((q >= limits[:, 0] - 1e-9) & (q <= limits[:, 1] + 1e-9))
                inside_wrapped = np.all((wrap_angle(q) >= limits[:, 0] - 1e-9) & (wrap_angle(q) <= limits[:, 1] + 1e-9))
                case.check(inside or inside_wrapped,
                           f"q = {np.round(q, 3).tolist()} leaves the joint limits {np.round(limits, 3).tolist()}")
            drawn.append((points, target, case.ok))
    reach = max(np.sum(p[1]) for p in problems)
    return tally.verdict("answers verified in pybullet", figures=[partial(descent_figure, drawn, reach, title)],
                         metrics={"cases": len(problems), "worst gap (m)": worst})


def descent_figure(drawn, reach, title):
    """drawn: (pybullet's joint points, target, ok), over the circle of the longest arm's reach."""
    figure, axes = new_figure(6, 5.4)
    for points, target, ok in drawn:
        draw_planar_arm(axes, points, color=PASS_COLOR if ok else FAIL_COLOR, alpha=0.7, linewidth=2)
        axes.plot(*target, "*", color="black", markersize=10)
    t = np.linspace(0, 2 * np.pi, 200)
    axes.plot(reach * np.cos(t), reach * np.sin(t), ":", color="grey", label="reach")
    axes.set_title(title, fontsize=10)
    _outcome_legend(axes, extra=[("reach", dict(linestyle=":", color="grey"))])
    return figure


def _batch_fk(q, lengths):
    theta = np.cumsum(q, axis=1)
    return np.stack([(lengths * np.cos(theta)).sum(axis=1), (lengths * np.sin(theta)).sum(axis=1)], axis=1)


def _screen(targets, lengths, q0, limits, count, must_leave, iterations=5000, free_iterations=2000):
    """The three descents limited_problems screens with, run in one loop for the m candidate
    rows of targets and q0: a fixed-step and an adaptive projected descent (up to `iterations`
    each) and a fixed-step descent without clipping (up to `free_iterations`, for "leaves").
    Each step is q <- clip(q - s J^T (p - t) / |p - t|, limits), s starting at 0.1; the adaptive
    descent accepts a step only if |p - t| falls, then s *= 1.2, else s *= 0.5. Each iteration computes only the rows still running (a row
    stops when f <= 1e-4 or at its cap), and the loop ends once the finished candidates give
    `count` solvable ones, `must_leave` of them leaving (or no unfinished one could still
    leave). Returns (solvable, leaves), (m,) bool: solvable only for candidates decided by then."""
    m, n = q0.shape
    low = np.concatenate([np.tile(limits[:, 0], (2 * m, 1)), np.full((m, n), -np.inf)])
    high = np.concatenate([np.tile(limits[:, 1], (2 * m, 1)), np.full((m, n), np.inf)])
    adaptive = np.repeat([False, True, False], m)
    cap = np.repeat([iterations, iterations, free_iterations], m)
    rows, goal = np.arange(3 * m), np.tile(targets, (3, 1))
    step = np.full(3 * m, 0.1)

    def evaluate(q):   # the tool's error and, for the gradient, l_k cos / sin of the link angles
        theta = np.cumsum(q, axis=1)
        c, s = lengths * np.cos(theta), lengths * np.sin(theta)
        ex, ey = c.sum(axis=1) - goal[:, 0], s.sum(axis=1) - goal[:, 1]
        return c, s, ex, ey, np.hypot(ex, ey)

    q = np.clip(np.tile(q0, (3, 1)), low, high)
    c, s, ex, ey, f = evaluate(q)
    final_f, final_q, done = np.full(3 * m, np.inf), np.zeros((3 * m, n)), np.zeros(3 * m, bool)

    def verdicts():
        wrapped = wrap_angle(final_q[2 * m:])
        leaves = np.any((wrapped < limits[:, 0] - 1e-6) | (wrapped > limits[:, 1] + 1e-6), axis=1)
        solvable = done[:m] & done[m:2 * m] & done[2 * m:] & (final_f[:m] < 3e-4) & (final_f[m:2 * m] < 3e-4)
        return solvable, leaves

    iteration = 0
    while True:
        finished = (f <= 1e-4) | (iteration >= cap)
        if finished.any():
            final_f[rows[finished]], final_q[rows[finished]], done[rows[finished]] = f[finished], q[finished], True
            keep = ~finished
            rows, goal, low, high, adaptive, cap, step = (a[keep] for a in (rows, goal, low, high, adaptive, cap, step))
            q, c, s, ex, ey, f = (a[keep] for a in (q, c, s, ex, ey, f))
            solvable, leaves = verdicts()
            pending = ~(done[:m] & done[m:2 * m] & done[2 * m:])
            could_leave = pending & (~done[2 * m:] | leaves)   # might still add a leaving one
            if not len(rows) or (solvable.sum() >= count and
                                 ((solvable & leaves).sum() >= must_leave or not could_leave.any())):
                return solvable, leaves
        dx = -np.cumsum(s[:, ::-1], axis=1)[:, ::-1]   # dx/dq_k
        dy = np.cumsum(c[:, ::-1], axis=1)[:, ::-1]    # dy/dq_k
        gradient = (dx * ex[:, None] + dy * ey[:, None]) / np.maximum(f, 1e-12)[:, None]
        candidate = np.clip(q - step[:, None] * gradient, low, high)
        new = evaluate(candidate)
        accept = ~adaptive | (new[4] < f)
        if accept.all():
            q, (c, s, ex, ey, f) = candidate, new
        else:
            q = np.where(accept[:, None], candidate, q)
            c, s = np.where(accept[:, None], new[0], c), np.where(accept[:, None], new[1], s)
            ex, ey, f = (np.where(accept, a, b) for a, b in zip(new[2:], (ex, ey, f)))
        step = np.where(adaptive & accept, step * 1.2, np.where(adaptive, step * 0.5, step))
        iteration += 1


_SCREENED = Memo(16)   # (rng state, inputs) -> (problems, rng state after): see limited_problems


def _memo_key(rng, *inputs):
    parts = [repr(rng.bit_generator.state)]
    for value in inputs:
        parts.append(repr(np.asarray(value).tolist()) if value is not None else "None")
    return "|".join(parts)


def limited_problems(rng, lengths, limits, count, start=None, margin=0.1, spread=0.8,
                     must_leave_unclipped=0, candidates=40):
    """Targets made from joint angles inside the limits (a margin away from them), so they are
    reachable without leaving them; the first `must_leave_unclipped` are ones where descent
    without clipping would end outside them (those catch a missing clip). The start is `start`
    (clipped into the limits) or a random perturbation of the goal angles. Only problems that
    both a fixed-step and an adaptive descent of the grader's own solve are kept: many
    methods must pass, not one.

    The screening depends only on the inputs and the generator's state: a public scenario
    (same seed for every submission) screens once per grading process, later submissions
    reuse its problems and the generator continues from the same state."""
    key = _memo_key(rng, lengths, limits, count, start, margin, spread, must_leave_unclipped, candidates)

    def screen():
        found = _limited_problems(rng, lengths, limits, count, start, margin, spread, must_leave_unclipped,
                                  candidates)
        return found, rng.bit_generator.state

    problems, state = _SCREENED.get(key, screen)
    rng.bit_generator.state = state     # on a hit, as if it had been screened again
    return [tuple(np.copy(v) if isinstance(v, np.ndarray) else v for v in p) for p in problems]


def _limited_problems(rng, lengths, limits, count, start, margin, spread, must_leave_unclipped, candidates):
    span = limits[:, 1] - limits[:, 0]
    q_goal = rng.uniform(limits[:, 0] + margin * span, limits[:, 1] - margin * span, (candidates, len(lengths)))
    targets = _batch_fk(q_goal, lengths)
    guess = q_goal + rng.uniform(-spread, spread, q_goal.shape) if start is None else np.tile(start, (candidates, 1))
    q0 = np.clip(guess, limits[:, 0], limits[:, 1])
    solvable, leaves = _screen(targets, lengths, q0, limits, count, must_leave_unclipped)
    leaving = [i for i in np.flatnonzero(solvable & leaves)][:must_leave_unclipped]
    others = [i for i in np.flatnonzero(solvable) if i not in leaving][:count - len(leaving)]
    return [(targets[i], lengths, q0[i], limits, 0.0) for i in leaving + others]


def unreachable_problems(rng, lengths, count):
    reach = float(np.sum(lengths))
    problems = []
    for _ in range(count):
        bearing, distance = rng.uniform(-np.pi, np.pi), rng.uniform(1.2, 2.0) * reach
        target = distance * np.array([np.cos(bearing), np.sin(bearing)])
        problems.append((target, lengths, rng.uniform(-1, 1, len(lengths)), None, distance - reach))
    return problems


# Joints 2 and 3 may only bend counter-clockwise: starting straight, the unconstrained descent
# often bends the other way, so skipping the clipping shows up in the answer.
PUBLIC_LENGTHS = np.array([0.5, 0.4, 0.3])
PUBLIC_LIMITS = np.array([[-np.pi / 2, np.pi / 2], [0.0, 2.2], [0.0, 2.2]])


@scenario(points=12)
def gradient_descent_reaches_targets(ctx):
    """Gradient-descent IK reaches 3-link targets within 1 mm, inside the joint limits"""
    problems = limited_problems(ctx.rng, PUBLIC_LENGTHS, PUBLIC_LIMITS, 5, start=np.zeros(3),
                                must_leave_unclipped=3)
    free = np.array([[-np.pi, np.pi]] * 3)
    problems += limited_problems(ctx.rng, PUBLIC_LENGTHS, free, 2, start=np.zeros(3))
    return check_gradient_descent(ctx, problems, "Your gradient-descent IK, in pybullet (limits: joints 2, 3 in [0, 2.2])")


@scenario(points=6)
def gradient_descent_best_effort(ctx):
    """Gradient-descent IK returns the closest reachable point for targets out of reach"""
    return check_gradient_descent(ctx, unreachable_problems(ctx.rng, PUBLIC_LENGTHS, 4),
                                  "Out-of-reach targets: the arm should point straight at them")
