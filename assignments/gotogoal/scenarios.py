"""Public scenarios of lab gotogoal.

The formula functions are checked against answers recorded from the handout's formulas at
release time (expected.json, written by the grader-side oracle.py: nothing shipped computes a
graded answer), with cases chosen where the classic mistakes show (angles across +-pi, goals
behind the robot, saturation). The controller is judged by outcomes only: the simulated e-puck
(pybullet, wheels in velocity control) must end within 2 cm and 0.1 rad of each goal within a
fair time bound, whatever the gains or the switching strategy. One run steers on the student's
own odometry and is scored on the true pose.

The check_* functions take cases with their answers (oracle.py's plain-data records); hidden.py
feeds them random ones.
"""
import math
from functools import partial

import numpy as np

from autograder.lab.plots import FAIL_COLOR, PASS_COLOR, REFERENCE_COLOR, legend_below, new_figure
from autograder.lab.recorded import expected as recorded
from autograder.lab.scenario import Memo, Tally, angle_gap, expect_scalar, expect_vector, scenario
from sim.epuck import CONTROL_PERIOD, MAX_WHEEL_SPEED, EPuck

from .driving import (COMMAND_SLACK, HEADING_TOLERANCE, POSITION_TOLERANCE, drive, ghost_path,
                      plot_commands, plot_episodes, plot_errors, replay_gif)

ANGLE_TOLERANCE = 1e-9
FORMULA_TOLERANCE = 1e-9
DEAD_RECKONING_POSITION = 0.01    # m after a 3 s scripted drive
DEAD_RECKONING_HEADING = 0.03     # rad


def as_input(values, kind):
    """The same numbers as a list, a tuple or an array, of the values' own type (ints stay
    ints: the contract accepts them all, and int arrays are a classic bug)."""
    values = np.asarray(values)
    return {"list": values.tolist(), "tuple": tuple(values.tolist()), "array": values}[kind]


def in_range(angle):
    """Is angle in (-pi, pi]? -pi itself is not: the convention makes it pi."""
    return -math.pi < angle <= math.pi + ANGLE_TOLERANCE


def range_note(angle):
    return " (-pi becomes pi)" if angle <= -math.pi + ANGLE_TOLERANCE else ""


KINDS = ("list", "tuple", "array")


# --- wrap_angle -------------------------------------------------------------------------------
def wrapped_equal(answer, expected, tolerance=ANGLE_TOLERANCE):
    """Equal as wrapped angles; near +-pi either sign is the same direction (rounding may put a
    computed angle on either side; in_range refuses -pi itself)."""
    if abs(abs(expected) - math.pi) < tolerance:
        return abs(abs(answer) - math.pi) < tolerance
    return abs(answer - expected) < tolerance


def angle_label(a):
    """An angle as a reader checks it: whole multiples of pi by name ('pi', '-3 pi'), others
    to six digits (3.14159 would read as a number just below pi)."""
    k = round(a / math.pi)
    if k and abs(a - k * math.pi) < 1e-12:
        return {1: "pi", -1: "-pi"}.get(k, f"{k} pi")
    return f"{a:.6g}"


def check_wrap_angle(ctx, cases, sweep=None):
    """cases: {"a", "expected"}; sweep: such cases over [-3 pi, 3 pi] for the sawtooth picture
    (None: no picture)."""
    tally, scored = Tally(one_line=True), []   # (a, expected, the answer or NaN)
    for a, expected in ((c["a"], c["expected"]) for c in cases):
        scored.append((a, expected, np.nan))
        with tally.case(f"wrap_angle({angle_label(a)})") as case:
            answer = expect_scalar(ctx.student.wrap_angle(a), "wrap_angle")
            scored[-1] = (a, expected, answer)
            case.check(in_range(answer), f"returned {answer:.6f}, outside (-pi, pi]{range_note(answer)}")
            case.check(wrapped_equal(answer, expected), f"returned {answer:.6f}, expected {expected:.6f}")
    if sweep is None:
        return tally.verdict("angles wrapped to (-pi, pi]")
    answers = []
    for a in (c["a"] for c in sweep):
        try:
            answers.append(expect_scalar(ctx.student.wrap_angle(float(a)), "wrap_angle"))
        except Exception:  # noqa: BLE001  (a crash here is already scored above)
            answers.append(np.nan)
    return tally.verdict("angles wrapped to (-pi, pi]", figures=[partial(wrap_figure, sweep, answers, scored)])


def wrap_figure(sweep, answers, scored=()):
    """The student's wrap_angle over a sweep of [-3 pi, 3 pi] and at the scored cases
    (a, expected, answer or NaN), against the sawtooth, over every a shown."""
    figure, axes = new_figure(6.4, 3.6)
    points = [(c["a"], c["expected"], s) for c, s in zip(sweep, answers)] + list(scored)
    a_all = np.array([p[0] for p in points])
    low, high = float(a_all.min()), float(a_all.max())
    first, last = math.floor((low / math.pi + 1) / 2), math.ceil((high / math.pi - 1) / 2)
    for tooth in range(first, last + 1):   # the teeth a - 2 pi k on [(2k - 1) pi, (2k + 1) pi]
        left, right = max((2 * tooth - 1) * math.pi, low), min((2 * tooth + 1) * math.pi, high)
        axes.plot([left, right], [left - 2 * math.pi * tooth, right - 2 * math.pi * tooth], "-",
                  color=REFERENCE_COLOR, linewidth=2, label="wrap(a), expected" if tooth == first else None)
    ok = np.array([np.isfinite(s) and wrapped_equal(s, e) for _, e, s in points])
    answer = np.array([s if np.isfinite(s) else 0.0 for _, _, s in points])
    if ok.any():
        axes.plot(a_all[ok], answer[ok], "o", color=PASS_COLOR, markersize=4, label="yours, right")
    if not ok.all():
        axes.plot(a_all[~ok], answer[~ok], "x", color=FAIL_COLOR, markersize=7,
                  label="yours, wrong (an error: drawn at 0)")
    for level in (-math.pi, math.pi):
        axes.axhline(level, color="black", linestyle=":", linewidth=0.8)
    axes.set_xlim(low - 0.05 * (high - low), high + 0.05 * (high - low))
    axes.set_xlabel("a (rad)")
    axes.set_ylabel("wrap_angle(a) (rad)")
    axes.set_title("wrap_angle: a sawtooth between -pi and pi")
    legend_below(figure)
    return figure


@scenario(points=4)
def wrap_angle_wraps(ctx):
    """wrap_angle maps any angle to (-pi, pi]"""
    answers = recorded(__file__)
    return check_wrap_angle(ctx, answers["wrap_angle"], answers["wrap_sweep"])


# --- odometry ---------------------------------------------------------------------------------
def check_odometry_formula(tally, ctx, cases):
    """cases: {"pose", "dl", "dr", "r", "d" (None: the default), "expected" (the exact arc),
    "tolerance" (m, wide enough for Euler and midpoint integration)}."""
    for index, record in enumerate(cases):
        pose, dl, dr, r, d = (record[k] for k in ("pose", "dl", "dr", "r", "d"))
        kwargs = {}
        if r is not None:
            kwargs["r"] = r
        if d is not None:
            kwargs["d"] = d
        expected = np.asarray(record["expected"], dtype=float)
        extra = f", r={r}, d={d}" if kwargs else ""
        with tally.case(f"pose {np.round(pose, 3).tolist()}, increments ({dl:g}, {dr:g}) rad{extra}") as case:
            answer = expect_vector(ctx.student.odometry_update(as_input(pose, KINDS[index % 3]), dl, dr, **kwargs),
                                   3, "odometry_update")
            hint = ""
            if np.asarray(pose).dtype.kind == "i" and np.allclose(answer, np.round(answer)):
                hint = " (the pose came as ints: an int array keeps the new pose's decimals out)"
            gap = float(np.hypot(*(answer[:2] - expected[:2])))
            case.check(gap <= record["tolerance"],
                       f"position ({answer[0]:.6f}, {answer[1]:.6f}), expected ({expected[0]:.6f}, "
                       f"{expected[1]:.6f}) (ds = r (dl + dr) / 2){hint}")
            case.check(wrapped_equal(answer[2], expected[2], 1e-9),
                       f"theta {answer[2]:.6f}, expected {expected[2]:.6f} (dtheta = r (dr - dl) / d, wrapped)")
            case.check(in_range(answer[2]), f"theta {answer[2]:.6f} is outside (-pi, pi]{range_note(answer[2])}")


SCRIPTS = {
    # (seconds, left, right) segments of a scripted drive, read by the grader's encoders
    "S-curve": [(0.8, 6.0, 6.0), (1.0, 3.0, 6.0), (1.0, 6.0, 2.5), (0.4, 5.0, 5.0)],
    "spin, then reverse": [(0.7, -5.0, 5.0), (0.9, -6.0, -6.0), (0.8, 4.0, -2.0), (0.5, 6.0, 4.0)],
}


_SCRIPTED = Memo(8)   # (start, script) -> (true poses, encoder increments): see scripted_drive


def scripted_drive(world, start, script):
    """The open-loop drive of `script` from `start` in a fresh world: (true poses, one per 32 ms
    period and the start; (left, right) encoder increments of each period). It does not depend
    on the submission, and a rebuilt world replays bit for bit, so each (start, script) is
    simulated once per grading process (public runs: once for every submission)."""
    key = repr((np.asarray(start, float).tolist(), script))
    return _SCRIPTED.get(key, lambda: _scripted_drive(world, start, script))


def _scripted_drive(world, start, script):
    world.reset()
    robot = EPuck(world, pose=start)
    true_path, increments = [robot.pose()], []
    last = robot.wheel_angles()
    for seconds, left, right in script:
        robot.set_wheel_speeds(left, right)
        for _ in range(int(round(seconds / CONTROL_PERIOD))):
            robot.run(CONTROL_PERIOD)
            reading = robot.wheel_angles()
            increments.append(tuple(float(v) for v in reading - last))
            last = reading
            true_path.append(robot.pose())
    return np.asarray(true_path), increments


def dead_reckoning(ctx, start, script):
    """Drive the e-puck open-loop by `script`, feed the student's odometry_update the encoder
    increments of every 32 ms period; return (true path, estimated path)."""
    poses, increments = scripted_drive(ctx.world, start, script)
    estimate = poses[0].copy()
    estimates = [estimate]
    for dl, dr in increments:
        estimate = expect_vector(ctx.student.odometry_update(estimate.tolist(), dl, dr), 3, "odometry_update")
        estimates.append(estimate)
    return poses[:len(estimates)].copy(), np.asarray(estimates)


def check_odometry(ctx, cases, runs):
    """Formula cases, then dead reckoning on the simulated robot's encoders (runs: (start, script name))."""
    tally = Tally(one_line=True)
    check_odometry_formula(tally, ctx, cases)
    drawn = []   # (name, true path, estimates, ok)
    for start, name in runs:
        with tally.case(f"dead reckoning, {name} from {np.round(start, 2).tolist()}") as case:
            true_path, estimates = dead_reckoning(ctx, start, SCRIPTS[name])
            gap = float(np.hypot(*(true_path[-1, :2] - estimates[-1, :2])))
            turn = angle_gap(true_path[-1, 2], estimates[-1, 2])
            drawn.append((name, true_path, estimates, gap < DEAD_RECKONING_POSITION and turn < DEAD_RECKONING_HEADING))
            case.check(gap < DEAD_RECKONING_POSITION,
                       f"your estimate ends {100 * gap:.1f} cm from the true pose (allowed "
                       f"{100 * DEAD_RECKONING_POSITION:.0f} cm)")
            case.check(turn < DEAD_RECKONING_HEADING,
                       f"your heading ends {turn:.3f} rad off (allowed {DEAD_RECKONING_HEADING} rad)")
    return tally.verdict("odometry updates right", figures=[partial(dead_reckoning_figure, drawn)])


def dead_reckoning_figure(drawn):
    """True paths (black) and the student's dead-reckoned estimates (green within bounds, red not)."""
    figure, axes = new_figure(6.4, 5.0)
    for index, (name, true_path, estimates, ok) in enumerate(drawn):
        axes.plot(true_path[:, 0], true_path[:, 1], "-", color="black", linewidth=1.5,
                  label="true path (simulator)" if index == 0 else None)
        axes.plot(estimates[:, 0], estimates[:, 1], "--", color=PASS_COLOR if ok else FAIL_COLOR, linewidth=1.8,
                  label=f"your odometry, {name}")
        axes.plot(*true_path[0, :2], "o", color="black", markersize=5)
    axes.set_aspect("equal", adjustable="datalim")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title("Dead reckoning from the simulated encoders (every 32 ms)", fontsize=10)
    legend_below(figure)
    return figure


@scenario(points=8)
def odometry_update_integrates(ctx):
    """odometry_update: the handout's increments, and dead reckoning on the simulated encoders"""
    return check_odometry(ctx, recorded(__file__)["odometry_update"], [((0.0, 0.0, 0.0), "S-curve"),
                                                       ((0.1, -0.1, 2.8), "spin, then reverse")])


# --- errors -----------------------------------------------------------------------------------
def check_errors(ctx, cases, title):
    """cases: {"pose", "goal", "expected": (rho, alpha, eta)}."""
    tally, directions = Tally(one_line=True), []   # (goal direction in the robot frame, errors right)
    for index, record in enumerate(cases):
        pose, goal = np.asarray(record["pose"], float), np.asarray(record["goal"], float)
        expected = record["expected"]
        with tally.case(f"pose {np.round(pose, 3).tolist()}, goal {np.round(goal, 3).tolist()}") as case:
            answer = expect_vector(ctx.student.errors(as_input(record["pose"], KINDS[index % 3]),
                                                      as_input(record["goal"], KINDS[(index + 1) % 3])), 3, "errors")
            case.check(abs(answer[0] - expected[0]) < FORMULA_TOLERANCE,
                       f"rho = {answer[0]:.6f}, expected {expected[0]:.6f}")
            case.check(wrapped_equal(answer[1], expected[1]),
                       f"alpha = {answer[1]:.6f}, expected {expected[1]:.6f} (atan2, minus theta, wrapped)")
            case.check(wrapped_equal(answer[2], expected[2]),
                       f"eta = {answer[2]:.6f}, expected {expected[2]:.6f} (theta_g - theta, wrapped)")
            for name, angle in (("alpha", answer[1]), ("eta", answer[2])):
                case.check(in_range(angle), f"{name} = {angle:.6f} is outside (-pi, pi]{range_note(angle)}")
        # the goal as seen from the robot: at the expected bearing alpha
        directions.append((np.array([math.cos(expected[1]), math.sin(expected[1])]), tally.cases[-1].ok))
    return tally.verdict("(rho, alpha, eta) right", figures=[partial(goal_directions_figure, directions, title)])


def goal_directions_figure(directions, title):
    """Each case's goal direction seen from the robot, marked right (o) or wrong (x)."""
    figure, axes = new_figure(6.2, 6.0)
    for local, ok in directions:
        axes.plot(*local, "o" if ok else "x", color=PASS_COLOR if ok else FAIL_COLOR, markersize=8)
    t = np.linspace(0, 2 * math.pi, 200)
    axes.plot(np.cos(t), np.sin(t), ":", color="grey")
    axes.arrow(0, 0, 0.35, 0, width=0.02, color="black", length_includes_head=True)
    axes.text(0.05, 0.06, "robot heading (x_R)", fontsize=8)
    axes.plot([], [], "o", color=PASS_COLOR, label="goal direction: errors right")
    axes.plot([], [], "x", color=FAIL_COLOR, label="goal direction: errors wrong")
    axes.fill_between([-1.2, 0], -1.2, 1.2, color="#ffe0b2", alpha=0.4, label="goals behind the robot")
    axes.set_xlim(-1.25, 1.25)
    axes.set_ylim(-1.25, 1.25)
    axes.set_aspect("equal")
    axes.set_xlabel("x_R, ahead of the robot (unit distance)")
    axes.set_ylabel("y_R, left of the robot (unit distance)")
    axes.set_title(title, fontsize=10)
    legend_below(figure)
    return figure


@scenario(points=6)
def errors_all_around(ctx):
    """errors: rho, alpha, eta for goals all around the robot, across +-pi"""
    return check_errors(ctx, recorded(__file__)["errors"], "Goals seen from the robot (x_R forward): "
                                                   "are rho, alpha, eta right?")


# --- velocity command -------------------------------------------------------------------------
def check_velocity_command(ctx, cases):
    """cases: {"rho", "alpha", "eta", "gains", "expected": (xdot, thetadot)}."""
    tally = Tally(one_line=True)
    for record in cases:
        rho, alpha, eta, gains = (record[k] for k in ("rho", "alpha", "eta", "gains"))
        expected = np.asarray(record["expected"], dtype=float)
        with tally.case(f"rho={rho:g}, alpha={alpha:g}, eta={eta:g}, gains={tuple(gains)}") as case:
            answer = expect_vector(ctx.student.velocity_command(rho, alpha, eta, list(gains)), 2, "velocity_command")
            case.check(np.allclose(answer, expected, rtol=1e-9, atol=1e-12),
                       f"(xdot, thetadot) = ({answer[0]:.6g}, {answer[1]:.6g}), expected "
                       f"({expected[0]:.6g}, {expected[1]:.6g})")
    return tally.verdict("update rules right: xdot = p1 rho, thetadot = p2 alpha + p3 eta")


@scenario(points=3)
def velocity_command_update_rules(ctx):
    """velocity_command follows the update rules"""
    return check_velocity_command(ctx, recorded(__file__)["velocity_command"])


# --- wheel speeds -----------------------------------------------------------------------------
def check_wheel_speeds(ctx, cases, title):
    """cases: {"xdot", "thetadot", "r", "d", "max_speed" (None: the default), "raw" (the inverse
    kinematics), "expected" (raw, scaled down to max_speed if a wheel exceeds it)}."""
    tally, drawn = Tally(one_line=True), []   # the default robot's cases: (raw, expected, answer, saturated, ok)
    for record in cases:
        xdot, thetadot, r, d, top = (record[k] for k in ("xdot", "thetadot", "r", "d", "max_speed"))
        kwargs = {k: v for k, v in (("r", r), ("d", d), ("max_speed", top)) if v is not None}
        tt = top or MAX_WHEEL_SPEED
        raw, expected = np.asarray(record["raw"], dtype=float), np.asarray(record["expected"], dtype=float)
        saturated = float(np.max(np.abs(raw))) > tt
        label = f"xdot={xdot:g} m/s, thetadot={thetadot:g} rad/s" + (f", {kwargs}" if kwargs else "")
        answer = None
        with tally.case(label) as case:
            answer = expect_vector(ctx.student.wheel_speeds(xdot, thetadot, **kwargs), 2, "wheel_speeds")
            if not saturated:
                case.check(np.allclose(answer, expected, rtol=1e-9, atol=1e-9),
                           f"({answer[0]:.5f}, {answer[1]:.5f}) rad/s, expected ({expected[0]:.5f}, "
                           f"{expected[1]:.5f}) (left = (xdot - thetadot d/2) / r)")
            else:
                peak = float(np.max(np.abs(answer)))
                cross = float(answer[0] * raw[1] - answer[1] * raw[0]) / (np.linalg.norm(raw) * max(peak, 1e-12))
                same_direction = float(np.dot(answer, raw)) > 0
                case.check(peak <= tt * (1 + 1e-9),
                           f"({answer[0]:.4f}, {answer[1]:.4f}) rad/s exceeds max_speed {tt:g}")
                case.check(abs(cross) < 1e-9 and same_direction,
                           f"({answer[0]:.4f}, {answer[1]:.4f}) rad/s changes the ratio of "
                           f"({raw[0]:.4f}, {raw[1]:.4f}): scale both wheels by the same factor")
                case.check(abs(peak - tt) < 1e-9 * tt,
                           f"({answer[0]:.4f}, {answer[1]:.4f}) rad/s: the faster wheel should run at "
                           f"max_speed {tt:g}, expected ({expected[0]:.4f}, {expected[1]:.4f})")
        if top is None and r is None and d is None:
            drawn.append((raw, expected, answer, saturated, tally.cases[-1].ok))
    return tally.verdict("wheel speeds right (saturation keeps the ratio)",
                         figures=[partial(wheel_plane_figure, drawn, title)])


def wheel_plane_figure(drawn, title):
    """The wheel-speed plane: inverse kinematics (o), expected after saturation (.), the
    student's answer (x), inside the motors' square."""
    figure, axes = new_figure(5.8, 5.6)
    largest = MAX_WHEEL_SPEED
    for raw, expected, answer, saturated, ok in drawn:
        largest = max(largest, float(np.max(np.abs(raw))))
        axes.plot(*raw, "o", markerfacecolor="none", markeredgecolor=REFERENCE_COLOR, markersize=7)
        if saturated:
            axes.plot([0, raw[0]], [0, raw[1]], ":", color=REFERENCE_COLOR, linewidth=0.8)
        axes.plot(*expected, ".", color="black", markersize=7)
        if answer is not None:
            axes.plot(*answer, "x", color=PASS_COLOR if ok else FAIL_COLOR, markersize=9, mew=2)
    s = MAX_WHEEL_SPEED
    axes.plot([-s, s, s, -s, -s], [-s, -s, s, s, -s], "-", color=FAIL_COLOR, linewidth=1, label="|phidot| = 6.28")
    axes.plot([], [], "o", markerfacecolor="none", markeredgecolor=REFERENCE_COLOR, label="inverse kinematics")
    axes.plot([], [], ".", color="black", label="expected (scaled along the ray)")
    axes.plot([], [], "x", color=PASS_COLOR, label="yours")
    lim = min(largest, 40) * 1.1
    axes.set_xlim(-lim, lim)
    axes.set_ylim(-lim, lim)
    axes.set_aspect("equal")
    axes.axhline(0, color="grey", linewidth=0.5)
    axes.axvline(0, color="grey", linewidth=0.5)
    axes.set_xlabel("phidot_left (rad/s)")
    axes.set_ylabel("phidot_right (rad/s)")
    axes.set_title(title, fontsize=10)
    legend_below(figure)
    return figure


@scenario(points=7)
def wheel_speeds_inverse_kinematics(ctx):
    """wheel_speeds: inverse kinematics, saturated by one common factor"""
    return check_wheel_speeds(ctx, recorded(__file__)["wheel_speeds"],
                              "Wheel-speed plane: a saturated command is scaled back along its ray")


# --- closed loop ------------------------------------------------------------------------------
def command_penalty(verdict, episodes, factor=0.5):
    """Commands above 6.28 rad/s are never silently accepted: the score is multiplied by factor."""
    peak = max((e.peak_command for e in episodes), default=0.0)
    if peak > MAX_WHEEL_SPEED + COMMAND_SLACK:
        verdict = verdict.scaled(factor, f"go_to_goal commanded up to {peak:.2f} rad/s, above the motors' "
                                         f"{MAX_WHEEL_SPEED} rad/s (score x{factor})").extended(
            figures=[partial(plot_commands, episodes, "Your wheel commands: the motors stop at 6.28 rad/s")])
    return verdict.extended(metrics={"peak command (rad/s)": round(peak, 4)})


def run_goals(ctx, problems, title, odometry=False, error_plot=True):
    """problems: (start, goal). One episode each; a GIF of the first failure. error_plot:
    True always adds the errors-over-time figure, False only when a goal was missed."""
    tally, episodes, ghosts, animations = Tally(one_line=True), [], [], []
    for start, goal in problems:
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        label = f"start {np.round(start, 2).tolist()} -> goal {np.round(goal, 2).tolist()}"
        with tally.case(label) as case:
            episode = drive(ctx.world, ctx.student, start, goal, odometry=odometry)
            episodes.append(episode)
            ghosts.append(ghost_path(ctx.reference, start, goal, episode.limit))
            if episode.error is None and not episode.reached and not animations:
                animations.append(partial(replay_gif, episode, f"Replay of your first missed goal\n{label}",
                                          ghosts[-1]))
            if episode.error is not None:
                raise episode.error
            case.check(episode.reached, episode.outcome())
    figures = []
    if episodes:
        figures.append(partial(plot_episodes, episodes, title, ghosts, estimates=odometry))
        if error_plot or any(not e.reached for e in episodes):
            figures.append(partial(plot_errors, episodes, "Distance and heading error over time (tolerance dashed)"))
    reached = [e for e in episodes if e.reached]
    metrics = {"episodes": len(problems), "reached": len(reached),
               "worst final distance (m)": round(max((e.final_error[0] for e in episodes), default=0.0), 4),
               "worst final heading error (rad)": round(max((e.final_error[1] for e in episodes), default=0.0), 4),
               "slowest (s)": round(max((e.duration for e in reached), default=0.0), 2)}
    verdict = tally.verdict(f"goals reached within {100 * POSITION_TOLERANCE:.0f} cm and {HEADING_TOLERANCE} rad",
                            metrics=metrics, figures=figures, animations=animations)
    return command_penalty(verdict, episodes).one_line()


def public_goals():
    """Goals all around a robot at the origin heading +x: ahead, beside, behind, at several
    distances, with final headings that need a turn (one of half a turn), one very near."""
    goals = []
    headings = [0.0, 1.5, math.pi, -2.0, 2.4, -0.7, 0.9, -2.9]
    for k in range(8):
        bearing = k * math.pi / 4 + 0.05
        distance = (0.12, 0.3, 0.2, 0.35, 0.15, 0.25, 0.1, 0.3)[k]
        goals.append(((0.0, 0.0, 0.0), (distance * math.cos(bearing), distance * math.sin(bearing), headings[k])))
    goals.append(((0.0, 0.0, 0.0), (-0.05, 0.01, math.pi / 2)))     # just behind: turn, creep, turn
    goals.append(((0.1, 0.1, 1.0), (0.1, 0.1, -2.0)))                # the same spot, another heading
    return goals


@scenario(points=20)
def go_to_goal_all_around(ctx):
    """go_to_goal drives the simulated e-puck to goals all around it (true pose fed back)"""
    return run_goals(ctx, public_goals(), "Your controller on the simulated e-puck (ground-truth pose)")


PUBLIC_ODOMETRY_GOALS = [((0.0, 0.0, 0.0), (0.3, 0.2, math.pi / 2)),
                         ((0.0, 0.0, 0.0), (-0.25, 0.1, -math.pi / 2)),
                         ((0.05, -0.05, 2.0), (0.1, -0.3, math.pi))]


@scenario(points=8)
def go_to_goal_on_odometry(ctx):
    """go_to_goal steered by your own odometry_update on the encoders, scored on the true pose"""
    return run_goals(ctx, PUBLIC_ODOMETRY_GOALS,
                     "Steering on your odometry (dotted) - scored on the true pose (solid)", odometry=True)


def check_command_limit(ctx, problems, seconds=2.5):
    """Far goals make most controllers ask for more than the motors give: every returned
    command must stay within 6.28 rad/s (the robot clamps anyway; the command must not rely on it)."""
    tally, episodes = Tally(one_line=True), []
    for start, goal in problems:
        with tally.case(f"goal {np.round(goal, 2).tolist()} from {np.round(start, 2).tolist()}") as case:
            episode = drive(ctx.world, ctx.student, start, goal, limit=seconds)
            episodes.append(episode)
            if episode.error is not None:
                raise episode.error
            case.check(not episode.over_limit,
                       f"commanded {episode.peak_command:.3f} rad/s, above {MAX_WHEEL_SPEED} rad/s "
                       "(saturate in wheel_speeds)")
    peak = max((e.peak_command for e in episodes), default=0.0)
    figure = partial(plot_commands, episodes, "Your wheel commands towards far goals (first 2.5 s)")
    return tally.verdict(f"commands within {MAX_WHEEL_SPEED} rad/s", metrics={"peak command (rad/s)": round(peak, 4)},
                         figures=[figure])


@scenario(points=4)
def commands_within_motor_limit(ctx):
    """go_to_goal never commands more than 6.28 rad/s, even towards far goals"""
    return check_command_limit(ctx, [((0.0, 0.0, 0.0), (1.5, 0.1, 0.0)), ((0.0, 0.0, 0.0), (-1.0, 0.8, 2.0)),
                                     ((0.0, 0.0, 1.0), (0.2, -1.2, -1.5))])
