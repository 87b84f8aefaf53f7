"""Closed-loop episodes of lab gotogoal: the student's controller drives the simulated e-puck.

Every CONTROL_PERIOD (32 ms) the grader hands the student's go_to_goal a pose (the true one, or
the student's own odometry estimate fed by the simulated encoders), records the returned wheel
speeds exactly as returned, sends them to the robot (whose motors clamp at 6.28 rad/s), and
steps the physics. An episode ends when the robot has settled inside the goal tolerance or at
its time bound; the score looks at the true final pose only.
"""
import io
import math
from dataclasses import dataclass, field

import numpy as np

from autograder.lab.plots import (FAIL_COLOR, PASS_COLOR, REFERENCE_COLOR, blank_figure, figure_png, legend_below,
                                  new_figure)
from autograder.lab.scenario import CASE_FAILURES, angle_gap, expect_vector
from sim.epuck import AXLE_LENGTH, BODY_RADIUS, CONTROL_PERIOD, MAX_WHEEL_SPEED, WHEEL_RADIUS, EPuck, draw_epuck

POSITION_TOLERANCE = 0.02     # m
HEADING_TOLERANCE = 0.1       # rad
COMMAND_SLACK = 1e-6          # rad/s above 6.28 still counted as 6.28 (float round-off)
TOP_SPEED = WHEEL_RADIUS * MAX_WHEEL_SPEED                 # m/s, 0.129
TOP_TURN_RATE = 2 * WHEEL_RADIUS * MAX_WHEEL_SPEED / AXLE_LENGTH   # rad/s on the spot, 4.95
SETTLE_SECONDS = 0.6          # inside the tolerance this long and nearly still: the episode ends
SETTLE_MOTION = 0.002         # m ...
SETTLE_TURN = 0.01            # rad ... of motion at most during that second


def time_bound(start, goal):
    """A fair time limit: 3 x (straight-line time at top speed + the turns on the spot) + 5 s
    (the 5 s for a proportional controller's slow final approach)."""
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    distance = float(np.hypot(*(goal[:2] - start[:2])))
    bearing = math.atan2(goal[1] - start[1], goal[0] - start[0])
    turns = angle_gap(bearing, start[2]) + angle_gap(goal[2], bearing)
    return 3.0 * (distance / TOP_SPEED + turns / TOP_TURN_RATE) + 5.0


def pose_error(pose, goal):
    """(distance, |heading error|) of a pose from a goal."""
    return float(np.hypot(pose[0] - goal[0], pose[1] - goal[1])), angle_gap(float(goal[2]), float(pose[2]))


@dataclass
class Episode:
    start: np.ndarray
    goal: np.ndarray
    limit: float
    poses: list = field(default_factory=list)       # true poses, one per control period (and the start)
    estimates: list = field(default_factory=list)   # the poses handed to go_to_goal
    commands: list = field(default_factory=list)    # (left, right) as the student returned them
    error: Exception = None                         # one of CASE_FAILURES, mid-run
    settled: bool = False

    @property
    def times(self):
        return np.arange(len(self.poses)) * CONTROL_PERIOD

    @property
    def final(self):
        return self.poses[-1]

    @property
    def final_error(self):
        return pose_error(self.final, self.goal)

    @property
    def reached(self):
        distance, heading = self.final_error
        return self.error is None and distance < POSITION_TOLERANCE and heading < HEADING_TOLERANCE

    @property
    def peak_command(self):
        return float(np.max(np.abs(self.commands))) if self.commands else 0.0

    @property
    def over_limit(self):
        return self.peak_command > MAX_WHEEL_SPEED + COMMAND_SLACK

    @property
    def duration(self):
        return (len(self.poses) - 1) * CONTROL_PERIOD

    def entry_time(self):
        """When the robot entered the tolerance for good (None if it is not inside at the end)."""
        inside = [pose_error(p, self.goal)[0] < POSITION_TOLERANCE and
                  pose_error(p, self.goal)[1] < HEADING_TOLERANCE for p in self.poses]
        if not inside[-1]:
            return None
        k = len(inside) - 1
        while k > 0 and inside[k - 1]:
            k -= 1
        return k * CONTROL_PERIOD

    def outcome(self):
        """One line: where it ended, against the tolerance."""
        if self.error is not None:
            return getattr(self.error, "reason", str(self.error))
        distance, heading = self.final_error
        if self.reached:
            return f"reached: {100 * distance:.1f} cm, {heading:.3f} rad off after {self.duration:.1f} s"
        hint = ""
        if distance < POSITION_TOLERANCE:
            hint = ("; the position is reached but not the heading: near the goal, stop steering on "
                    "alpha and turn on the spot on eta")
        return (f"ended {100 * distance:.1f} cm and {heading:.2f} rad from the goal after "
                f"{self.duration:.1f} s (tolerance {100 * POSITION_TOLERANCE:.0f} cm, "
                f"{HEADING_TOLERANCE} rad; time bound {self.limit:.1f} s){hint}")


def _settled(poses, goal):
    window = int(round(SETTLE_SECONDS / CONTROL_PERIOD))
    if len(poses) <= window or pose_error(poses[-1], goal)[0] >= POSITION_TOLERANCE:
        return False
    oldest = poses[-window - 1]   # cheap first: the window's first pose must be inside too
    if np.hypot(oldest[0] - goal[0], oldest[1] - goal[1]) >= POSITION_TOLERANCE:
        return False
    recent = np.asarray(poses[-window - 1:])
    distance = np.hypot(recent[:, 0] - goal[0], recent[:, 1] - goal[1])
    heading = angle_gap(goal[2], recent[:, 2])
    if np.any(distance >= POSITION_TOLERANCE) or np.any(heading >= HEADING_TOLERANCE):
        return False
    moved = np.max(np.hypot(*(recent[:, :2] - recent[-1, :2]).T))
    turned = np.max(angle_gap(recent[:, 2], recent[-1, 2]))
    return moved < SETTLE_MOTION and turned < SETTLE_TURN


def drive(world, student, start, goal, limit=None, odometry=False):
    """Run one episode: a fresh world, the e-puck at `start`, the student's go_to_goal every 32 ms.

    odometry=False hands go_to_goal the true pose; odometry=True hands it the student's own
    estimate, integrated by their odometry_update from the encoder increments of each period
    (starting from the known start pose). CASE_FAILURES end the episode and are
    kept in episode.error; timeouts and crashes propagate.
    """
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    limit = time_bound(start, goal) if limit is None else float(limit)
    world.reset()
    robot = EPuck(world, pose=start)
    episode = Episode(start=start, goal=goal, limit=limit)
    estimate = robot.pose()
    encoders = robot.wheel_angles()
    episode.poses.append(robot.pose())
    steps = int(math.ceil(limit / CONTROL_PERIOD))
    try:
        for _ in range(steps):
            seen = estimate if odometry else episode.poses[-1]
            episode.estimates.append(np.asarray(seen, float))
            command = expect_vector(student.go_to_goal(seen.tolist(), goal.tolist()), 2, "go_to_goal")
            episode.commands.append(command)
            robot.set_wheel_speeds(*command)
            robot.run(CONTROL_PERIOD)
            episode.poses.append(robot.pose())
            if odometry:
                reading = robot.wheel_angles()
                delta = reading - encoders
                encoders = reading
                estimate = expect_vector(student.odometry_update(np.asarray(estimate).tolist(), float(delta[0]),
                                                                 float(delta[1])), 3, "odometry_update")
            if _settled(episode.poses, goal):
                episode.settled = True
                break
    except CASE_FAILURES as exc:
        episode.error = exc
    if odometry:
        episode.estimates.append(np.asarray(estimate, float))
    return episode


def ghost_path(reference, start, goal, limit):
    """The reference controller's path on the ideal kinematic model (clamped wheels, 32 ms steps,
    the reference's own odometry): a grey ghost in the plots, never used for a score. None
    without the reference (a student's install)."""
    if reference is None:
        return None
    pose = np.asarray(start, float).copy()
    path = [pose.copy()]
    for _ in range(int(math.ceil(limit / CONTROL_PERIOD))):
        left, right = np.clip(np.asarray(reference.go_to_goal(pose, goal), float), -MAX_WHEEL_SPEED,
                              MAX_WHEEL_SPEED)
        pose = np.asarray(reference.odometry_update(pose, left * CONTROL_PERIOD, right * CONTROL_PERIOD), float)
        path.append(pose.copy())
        if left == 0 and right == 0:
            break
        if len(path) > 40 and np.max(np.abs(np.asarray(path[-30:]) - pose)) < 1e-4:
            break
    return np.asarray(path)


# --- pictures ---------------------------------------------------------------------------------
def _arrow(axes, pose, color, length=0.045, width=0.006, alpha=1.0, zorder=4, **kw):
    axes.arrow(pose[0], pose[1], length * math.cos(pose[2]), length * math.sin(pose[2]),
               width=width * 0.25, head_width=width * 1.6, head_length=width * 1.6,
               length_includes_head=True, color=color, alpha=alpha, zorder=zorder, **kw)


def plot_episodes(episodes, title, ghosts=None, estimates=False):
    """Top-down: start, goal (star + heading arrow), the true path (green reached, red not),
    heading arrows every second, the final robot, the reference's ghost path."""
    figure, axes = new_figure(6.6, 6.0)
    ghosts = ghosts or [None] * len(episodes)
    labels = set()

    def once(label):
        if label in labels:
            return None
        labels.add(label)
        return label

    for episode, ghost in zip(episodes, ghosts):
        color = PASS_COLOR if episode.reached and not episode.over_limit else FAIL_COLOR
        if ghost is not None:
            axes.plot(ghost[:, 0], ghost[:, 1], "--", color=REFERENCE_COLOR, linewidth=1.2, zorder=1,
                      label=once("reference controller (ideal kinematics)"))
        path = np.asarray(episode.poses)
        axes.plot(path[:, 0], path[:, 1], "-", color=color, linewidth=1.8, zorder=2,
                  label=once("your robot (true pose): reached" if color == PASS_COLOR else
                             "your robot (true pose): not reached"))
        if estimates and len(episode.estimates) > 1:
            est = np.asarray(episode.estimates)
            axes.plot(est[:, 0], est[:, 1], ":", color="#6a1b9a", linewidth=1.5, zorder=2,
                      label=once("your odometry estimate"))
        every = max(1, int(round(1.0 / CONTROL_PERIOD)))
        for pose in path[every::every][:-1]:
            _arrow(axes, pose, color, length=0.025, width=0.004, alpha=0.6)
        draw_epuck(axes, episode.final, color=color, alpha=0.8)
        axes.plot(*episode.start[:2], "o", color="black", markersize=5, zorder=5, label=once("start"))
        _arrow(axes, episode.start, "black", alpha=0.7)
        axes.plot(*episode.goal[:2], "*", color="#f9a825", markeredgecolor="black", markersize=13, zorder=6,
                  label=once("goal (arrow: heading)"))
        _arrow(axes, episode.goal, "#f57f17", length=0.05, zorder=6)
    axes.set_aspect("equal", adjustable="datalim")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(title, fontsize=10)
    legend_below(figure)
    return figure


def plot_errors(episodes, title):
    """Distance (log scale) and heading error over time, with the tolerances."""
    figure = blank_figure(6.6, 4.6)
    top, bottom = figure.subplots(2, 1, sharex=True)
    for index, episode in enumerate(episodes):
        errors = np.array([pose_error(p, episode.goal) for p in episode.poses])
        color = PASS_COLOR if episode.reached else FAIL_COLOR
        top.plot(episode.times, np.maximum(100 * errors[:, 0], 0.05), "-", color=color, alpha=0.75, linewidth=1.2)
        bottom.plot(episode.times, errors[:, 1], "-", color=color, alpha=0.75, linewidth=1.2)
    top.axhline(100 * POSITION_TOLERANCE, color="black", linestyle="--", linewidth=0.9, label="tolerance 2 cm")
    bottom.axhline(HEADING_TOLERANCE, color="black", linestyle="--", linewidth=0.9, label="tolerance 0.1 rad")
    top.set_yscale("log")
    top.set_ylabel("distance (cm)")
    bottom.set_ylabel("|heading error| (rad)")
    bottom.set_xlabel("time (s)")
    for axes in (top, bottom):
        axes.grid(True, alpha=0.3)
    top.plot([], [], "-", color=PASS_COLOR, label="reached")
    if any(not e.reached for e in episodes):
        top.plot([], [], "-", color=FAIL_COLOR, label="not reached")
    figure.suptitle(title, fontsize=10)
    top.set_title("distance to the goal", fontsize=9)
    bottom.set_title("heading error", fontsize=9)
    legend_below(figure)
    return figure


def plot_commands(episodes, title):
    """The wheel speeds the controller returned, with the motors' limit."""
    figure, axes = new_figure(6.6, 3.2)
    for index, episode in enumerate(episodes):
        if not episode.commands:
            continue
        c = np.asarray(episode.commands)
        t = np.arange(len(c)) * CONTROL_PERIOD
        axes.plot(t, c[:, 0], "-", color="#1565c0", alpha=0.7, linewidth=1, label="left" if index == 0 else None)
        axes.plot(t, c[:, 1], "-", color="#ef6c00", alpha=0.7, linewidth=1, label="right" if index == 0 else None)
    for sign in (1, -1):
        axes.axhline(sign * MAX_WHEEL_SPEED, color=FAIL_COLOR, linestyle="--", linewidth=1,
                     label="limit 6.28 rad/s" if sign == 1 else None)
    axes.set_xlabel("time (s)")
    axes.set_ylabel("commanded wheel speed (rad/s)")
    axes.set_title(title, fontsize=10)
    legend_below(figure)
    return figure


# --- a replay of one episode ------------------------------------------------------------------
def replay_gif(episode, title, ghost=None, frames=30, frame_ms=120, size=4.0):
    """An animated GIF of the episode seen from above, on metre axes: the goal (star, heading
    arrow, 2 cm tolerance circle), the start, the reference's ghost path, the robot replayed
    along its recorded true poses with the path behind it, and the time (size: inches at 100 dpi). Everything but the
    robot, its trail and the time is drawn once (matplotlib's blitting: copy_from_bbox,
    restore_region, draw_artist); each frame draws only those. A function of the recorded
    episode alone, so a report can make it long after the simulation moved on."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Polygon
    from PIL import Image

    path = np.asarray(episode.poses)
    figure, axes = new_figure(size, size + 0.35)
    if ghost is not None:
        axes.plot(ghost[:, 0], ghost[:, 1], "--", color=REFERENCE_COLOR, linewidth=1.2,
                  label="reference controller")
    axes.plot(path[:, 0], path[:, 1], "-", color=FAIL_COLOR, alpha=0.2, linewidth=1)
    goal, start = episode.goal, episode.start
    axes.add_patch(Circle(goal[:2], POSITION_TOLERANCE, facecolor="#f9a825", alpha=0.3, edgecolor="#f57f17"))
    axes.plot(*goal[:2], "*", color="#f9a825", markeredgecolor="black", markersize=12, label="goal (2 cm)")
    _arrow(axes, goal, "#f57f17", length=0.05, zorder=6)
    axes.plot(*start[:2], "o", color="black", markersize=5, label="start")
    points = np.vstack([path[:, :2], goal[None, :2], start[None, :2]] + ([ghost[:, :2]] if ghost is not None else []))
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = (low + high) / 2, max(0.1, 0.5 * float(np.max(high - low))) + 0.06
    axes.set_xlim(centre[0] - half, centre[0] + half)
    axes.set_ylim(centre[1] - half, centre[1] + half)
    axes.set_aspect("equal")
    axes.set(xlabel="x (m)", ylabel="y (m)")
    axes.set_title(title, fontsize=9)
    handles = axes.get_legend_handles_labels()[0] + [Line2D([], [], color=FAIL_COLOR, label="your robot")]
    axes.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=4,
                frameon=False)
    trail, = axes.plot([], [], "-", color=FAIL_COLOR, linewidth=1.8, animated=True)
    body = Circle((0, 0), BODY_RADIUS, facecolor=FAIL_COLOR, edgecolor="black", alpha=0.5, animated=True)
    nose = Polygon(np.zeros((3, 2)), closed=True, color="black", animated=True)
    clock = axes.text(0.03, 0.97, "", transform=axes.transAxes, va="top", fontsize=9, animated=True,
                      bbox=dict(facecolor="white", alpha=0.8, edgecolor="none"))
    axes.add_patch(body)
    axes.add_patch(nose)
    figure_png(figure)   # lays the figure out and draws its static part (animated artists skipped)
    canvas = figure.canvas
    background = canvas.copy_from_bbox(figure.bbox)
    images, palette = [], None
    for k in np.unique(np.linspace(0, len(path) - 1, frames).round().astype(int)):
        x, y, theta = path[k]
        canvas.restore_region(background)
        trail.set_data(path[:k + 1, 0], path[:k + 1, 1])
        body.set_center((x, y))
        ahead = np.array([math.cos(theta), math.sin(theta)])
        side = np.array([-ahead[1], ahead[0]])
        nose.set_xy([(x, y) + BODY_RADIUS * ahead, (x, y) + BODY_RADIUS * (0.4 * ahead + 0.3 * side),
                     (x, y) + BODY_RADIUS * (0.4 * ahead - 0.3 * side)])
        clock.set_text(f"t = {k * CONTROL_PERIOD:4.1f} s")
        for artist in (trail, body, nose, clock):
            axes.draw_artist(artist)
        frame = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
        frame = frame.convert("RGB")
        if palette is None:   # one palette for every frame: no flicker, and quantising is cheap
            palette = frame.quantize(colors=128, method=Image.Quantize.MEDIANCUT)
        images.append(frame.quantize(palette=palette, dither=Image.Dither.NONE))
    buffer = io.BytesIO()
    durations = [frame_ms] * (len(images) - 1) + [1500]
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=durations, loop=0)
    return buffer.getvalue()
