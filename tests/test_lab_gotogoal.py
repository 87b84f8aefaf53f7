"""Lab gotogoal's own machinery: the episode runner on the real pybullet e-puck, its stopping
rule, the command-limit bookkeeping, the replay GIF, and the formula helpers the scenarios
judge with (the grader-side oracle's). Controllers here are plain Python objects standing in for the student's worker
(the physics is real pybullet; no mocks of the simulator)."""
import importlib
import io
import math
import sys

import numpy as np
import pytest

from autograder.lab.discovery import load_lab
from autograder.lab.scenario import angle_gap
from ideal_kinematics import unicycle_prediction
from sim.epuck import AXLE_LENGTH, MAX_WHEEL_SPEED, WHEEL_RADIUS
from sim.world import shared_world

LAB = load_lab("gotogoal")
LAB.public_scenarios  # noqa: B018  (imports the lab package robograde_labs.gotogoal)
driving = importlib.import_module("robograde_labs.gotogoal.driving")
scenarios = importlib.import_module("robograde_labs.gotogoal.scenarios")
oracle = LAB.import_module("oracle")
wrap_angle = oracle.wrap
REFERENCE = LAB.load_reference()


class Constant:
    """A 'controller' that always returns the same wheel speeds."""

    def __init__(self, left, right):
        self.command = [left, right]

    def go_to_goal(self, pose, goal):
        return list(self.command)


class Reference:
    """The reference's functions, called in-process."""

    def __getattr__(self, name):
        return getattr(REFERENCE, name)


def test_constant_commands_follow_the_unicycle_model():
    episode = driving.drive(shared_world(), Constant(3.0, 5.0), (0.0, 0.0, 0.5), (5.0, 5.0, 0.0), limit=2.0)
    assert len(episode.commands) == int(math.ceil(2.0 / 0.032))
    predicted = unicycle_prediction(episode.start, 3.0, 5.0, episode.duration)
    assert np.hypot(*(episode.final[:2] - predicted[:2])) < 0.003
    assert angle_gap(episode.final[2], predicted[2]) < 0.02
    assert not episode.reached and not episode.over_limit


def test_commands_above_the_limit_are_recorded_but_clamped():
    episode = driving.drive(shared_world(), Constant(9.0, 9.0), (0.0, 0.0, 0.0), (5.0, 0.0, 0.0), limit=1.0)
    assert episode.peak_command == pytest.approx(9.0)
    assert episode.over_limit
    # the robot itself ran at 6.28 rad/s: about 0.129 m/s, less the 31 ms ramp
    assert episode.final[0] == pytest.approx(WHEEL_RADIUS * MAX_WHEEL_SPEED * (episode.duration - 0.016), rel=0.02)
    just_at = driving.drive(shared_world(), Constant(MAX_WHEEL_SPEED, -MAX_WHEEL_SPEED), (0, 0, 0), (1, 0, 0), limit=0.2)
    assert not just_at.over_limit


def test_reference_controller_settles_early_and_reaches_the_goal():
    goal = (-0.15, 0.1, 2.5)
    episode = driving.drive(shared_world(), Reference(), (0.0, 0.0, 0.0), goal)
    assert episode.reached and episode.settled
    assert episode.duration < 0.6 * episode.limit
    distance, heading = episode.final_error
    assert distance < 0.01 and heading < 0.03


def test_a_robot_that_keeps_moving_runs_to_the_time_bound():
    episode = driving.drive(shared_world(), Constant(2.0, 2.2), (0.0, 0.0, 0.0), (0.05, 0.0, 0.0), limit=3.0)
    assert not episode.settled and not episode.reached
    assert episode.duration == pytest.approx(3.0, abs=0.04)
    assert "from the goal" in episode.outcome()


def test_odometry_run_feeds_the_students_estimate():
    episode = driving.drive(shared_world(), Reference(), (0.05, -0.05, 2.0), (0.1, -0.3, math.pi), odometry=True)
    assert episode.reached
    estimate, truth = episode.estimates[-1], episode.final
    assert np.hypot(*(estimate[:2] - truth[:2])) < 0.005


def test_episodes_are_deterministic():
    runs = [driving.drive(shared_world(), Reference(), (0.1, 0.0, -1.0), (-0.2, 0.2, 1.0)) for _ in range(2)]
    assert np.array_equal(np.asarray(runs[0].poses), np.asarray(runs[1].poses))


def test_time_bound_is_three_times_the_top_speed_time_plus_slack():
    straight = driving.time_bound((0, 0, 0), (0.3, 0, 0))
    assert straight == pytest.approx(3 * 0.3 / (WHEEL_RADIUS * MAX_WHEEL_SPEED) + 5.0)
    behind = driving.time_bound((0, 0, 0), (-0.3, 0, 0))
    turn_rate = 2 * WHEEL_RADIUS * MAX_WHEEL_SPEED / AXLE_LENGTH
    assert behind == pytest.approx(straight + 3 * 2 * math.pi / turn_rate)


def _frames(image, indices):
    for index in indices:
        image.seek(index)
        yield image.copy()


def test_replay_is_an_animated_gif():
    from PIL import Image
    episode = driving.drive(shared_world(), Constant(2.0, 4.0), (0.0, 0.0, 0.0), (0.3, 0.3, 0.0), limit=1.5)
    shared_world().reset()        # the replay needs only the recorded episode
    gif = driving.replay_gif(episode, "a replay", frames=6)
    image = Image.open(io.BytesIO(gif))
    assert image.format == "GIF" and image.n_frames == 6 and image.width >= 300
    first, last = (np.asarray(frame.convert("RGB"), dtype=int) for frame in _frames(image, (0, 5)))
    assert np.abs(first - last).sum() > 0            # the robot moved between the frames


def test_ghost_path_of_the_reference_reaches_the_goal():
    path = driving.ghost_path(REFERENCE, (0.0, 0.0, 0.0), (-0.2, -0.1, 1.0), 15.0)
    assert driving.pose_error(path[-1], (-0.2, -0.1, 1.0))[0] < 0.01
    assert driving.ghost_path(None, (0, 0, 0), (1, 0, 0), 5.0) is None


@pytest.mark.parametrize("pose, dl, dr", [((0.0, 0.0, 0.3), 0.2, 0.1), ((1.0, -1.0, 3.1), -0.1, 0.15),
                                          ((0.0, 0.0, -2.0), 0.3, 0.3)])
def test_odometry_tolerance_admits_euler_and_midpoint_but_not_a_wrong_axle(pose, dl, dr):
    r, d = WHEEL_RADIUS, AXLE_LENGTH
    exact = oracle.exact_arc(pose, dl, dr, r, d)
    ds, dtheta = r * (dl + dr) / 2, r * (dr - dl) / d
    x, y, theta = pose
    euler = np.array([x + ds * math.cos(theta), y + ds * math.sin(theta)])
    midpoint = np.array([x + ds * math.cos(theta + dtheta / 2), y + ds * math.sin(theta + dtheta / 2)])
    tolerance = oracle.odometry_tolerance(dl, dr, r, d)
    assert np.hypot(*(euler - exact[:2])) <= tolerance
    assert np.hypot(*(midpoint - exact[:2])) <= tolerance
    assert exact[2] == pytest.approx(wrap_angle(theta + dtheta))
    double_turn = wrap_angle(theta + 2 * dtheta)
    if abs(dtheta) > 0:
        assert not scenarios.wrapped_equal(double_turn, exact[2], 1e-9)
    # the exact arc agrees with the simulator's own prediction helper for a constant-speed step
    assert np.allclose(exact, unicycle_prediction(pose, dl, dr, 1.0), atol=1e-12)


def test_wrapped_equal_accepts_either_sign_only_at_pi():
    assert scenarios.wrapped_equal(-math.pi, math.pi)
    assert scenarios.wrapped_equal(math.pi, wrap_angle(-math.pi))
    assert not scenarios.wrapped_equal(-3.0, 3.0)
    assert not scenarios.wrapped_equal(3.5, wrap_angle(3.5))


def test_public_goals_surround_the_robot_and_need_turns():
    bearings, turns = [], []
    for start, goal in scenarios.public_goals():
        dx, dy = goal[0] - start[0], goal[1] - start[1]
        if math.hypot(dx, dy) > 0.01:
            bearings.append(wrap_angle(math.atan2(dy, dx) - start[2]))
        turns.append(abs(wrap_angle(goal[2] - start[2])))
    assert sum(abs(b) > math.pi / 2 for b in bearings) >= 3          # goals behind the robot
    assert max(turns) > 3.0                                           # a half turn at the end
    assert len({round(b, 1) for b in bearings}) >= 8                  # all around


def test_hidden_cases_come_from_the_seed():
    hidden = sys.modules["robograde_labs.gotogoal.hidden"] if "robograde_labs.gotogoal.hidden" in sys.modules \
        else importlib.import_module("robograde_labs.gotogoal.hidden")
    a = [hidden.random_goal_around(np.random.default_rng(7), (0, 0, 0)) for _ in range(2)]
    b = [hidden.random_goal_around(np.random.default_rng(7), (0, 0, 0)) for _ in range(2)]
    assert a == b
    behind = hidden.random_goal_around(np.random.default_rng(3), (0.0, 0.0, 0.0), behind=True)
    assert abs(math.atan2(behind[1], behind[0])) > 2.2 - 1e-9


def test_a_robot_at_the_goal_position_with_the_wrong_heading_is_told_to_turn_on_eta():
    at_position = driving.drive(shared_world(), Constant(0.0, 0.0), (0.0, 0.0, 0.0), (0.005, 0.0, 1.5), limit=1.0)
    assert not at_position.reached
    assert "turn on the spot on eta" in at_position.outcome()
    far = driving.drive(shared_world(), Constant(0.0, 0.0), (0.0, 0.0, 0.0), (0.3, 0.0, 1.5), limit=1.0)
    assert "turn on the spot" not in far.outcome()


def test_wrap_cases_name_multiples_of_pi():
    assert [scenarios.angle_label(a) for a in (math.pi, -math.pi, 3 * math.pi, -2 * math.pi)] == \
        ["pi", "-pi", "3 pi", "-2 pi"]
    assert scenarios.angle_label(math.pi + 1e-9) == "3.14159"
    assert scenarios.angle_label(0.0) == "0"
