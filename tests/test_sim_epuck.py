"""The simulated e-puck rolls like its kinematic model: straight runs and turns in place land
within 1 % of the prediction (r = 0.0205 m, d = 0.052 m), encoders count the wheel turns,
commands are clamped at 6.28 rad/s, and runs are deterministic. Real pybullet, no mocks."""
import math

import numpy as np
import pytest

from ideal_kinematics import unicycle_prediction
from sim import epuck
from sim.epuck import (AXLE_LENGTH, CONTROL_PERIOD, ENCODER_RESOLUTION, MAX_WHEEL_SPEED, WHEEL_RADIUS,
                       EPuck, epuck_urdf)
from sim.world import shared_world

RAMP_SECONDS = 0.2   # the motors ramp to speed in ~31 ms; measure after that


def steady_run(pose, left, right, seconds):
    """Start the wheels, wait for the ramp, then run `seconds` at constant speed: (start, end, robot)."""
    robot = EPuck(shared_world(), pose=pose)
    robot.set_wheel_speeds(left, right)
    robot.run(RAMP_SECONDS)
    start = robot.pose()
    robot.run(seconds)
    return start, robot.pose(), robot


@pytest.mark.parametrize("theta", [0.0, 0.7, 2.5, -1.9])
@pytest.mark.parametrize("speed", [MAX_WHEEL_SPEED, 3.0, -5.0])
def test_straight_run_within_one_percent(theta, speed):
    start, end, _ = steady_run((0.2, -0.1, theta), speed, speed, 4.0)
    predicted = unicycle_prediction(start, speed, speed, 4.0)
    travel = abs(WHEEL_RADIUS * speed * 4.0)
    assert np.hypot(*(end[:2] - predicted[:2])) < 0.01 * travel
    assert abs(math.remainder(end[2] - start[2], 2 * math.pi)) < 0.01


@pytest.mark.parametrize("speed", [MAX_WHEEL_SPEED, 2.0, -4.0])
def test_turn_in_place_within_one_percent(speed):
    seconds = 3.0
    start, end, robot = steady_run((0.0, 0.0, 0.4), -speed, speed, seconds)
    expected = WHEEL_RADIUS * 2 * speed / AXLE_LENGTH * seconds   # thetadot = r (phir - phil) / d
    # unwrap the measured turn with the encoder-free prediction's number of full turns
    turned = expected + math.remainder(end[2] - start[2] - expected, 2 * math.pi)
    assert abs(turned - expected) < 0.01 * abs(expected)
    assert np.hypot(*(end[:2] - start[:2])) < 0.003   # spins about the axle centre


def test_arc_lands_on_the_predicted_circle():
    start, end, _ = steady_run((0.0, 0.0, 0.0), 2.0, 5.0, 4.0)
    predicted = unicycle_prediction(start, 2.0, 5.0, 4.0)
    assert np.hypot(*(end[:2] - predicted[:2])) < 0.01 * WHEEL_RADIUS * 3.5 * 4.0
    assert abs(math.remainder(end[2] - predicted[2], 2 * math.pi)) < 0.01 * WHEEL_RADIUS * 3 / AXLE_LENGTH * 4


def test_encoders_count_the_wheel_turns_quantised():
    robot = EPuck(shared_world())
    robot.set_wheel_speeds(4.0, -2.5)
    robot.run(1.0)
    angles = robot.wheel_angles()
    assert np.allclose(angles / ENCODER_RESOLUTION, np.round(angles / ENCODER_RESOLUTION))
    assert np.all(np.abs(angles - robot.true_wheel_angles()) <= ENCODER_RESOLUTION / 2 + 1e-12)
    # one second minus the ~10 ms lost while the motors ramp up
    assert angles[0] == pytest.approx(4.0, abs=0.06)
    assert angles[1] == pytest.approx(-2.5, abs=0.06)


def test_commands_are_clamped_at_top_speed():
    robot = EPuck(shared_world())
    robot.set_wheel_speeds(20.0, -9.0)
    robot.run(0.5)
    assert robot.commanded.tolist() == [20.0, -9.0]
    assert np.allclose(robot.wheel_velocities(), [MAX_WHEEL_SPEED, -MAX_WHEEL_SPEED], atol=0.05)


def test_pose_is_the_start_pose_and_wrapped():
    robot = EPuck(shared_world(), pose=(0.3, -0.4, math.pi))
    pose = robot.pose()
    assert np.allclose(pose[:2], [0.3, -0.4], atol=1e-4)
    assert abs(math.remainder(pose[2] - math.pi, 2 * math.pi)) < 1e-4
    assert -math.pi < pose[2] <= math.pi


def test_runs_are_deterministic():
    def episode():
        robot = EPuck(shared_world(), pose=(0.0, 0.1, 1.0))
        for k in range(40):
            robot.set_wheel_speeds(6.0 * math.sin(0.2 * k), 5.0 * math.cos(0.3 * k))
            robot.run(CONTROL_PERIOD)
        return robot.pose().tolist() + robot.wheel_angles().tolist()
    assert episode() == episode()


def test_model_parameters():
    text = epuck_urdf()
    assert "continuous" in text and 'axis xyz="0 1 0"' in text
    robot = EPuck(shared_world())
    b = robot.bullet
    masses = [b.getDynamicsInfo(robot.body, link)[0] for link in range(-1, b.getNumJoints(robot.body))]
    assert sum(masses) == pytest.approx(0.15, abs=0.002)


def _drive_and_reverse(solver=None):
    """End poses and run lengths of drives that start, bend and turn back, with the model's own
    contact solver or with `solver` (setPhysicsEngineParameter keywords) applied after loading."""
    ends = []
    for theta in (0.0, 2.0):
        for left, right in ((3.0, 3.0), (MAX_WHEEL_SPEED, MAX_WHEEL_SPEED), (-3.0, 3.0), (6.0, 1.0)):
            world = shared_world()
            robot = EPuck(world, pose=(0.1, -0.2, theta))
            if solver:
                world.bullet.setPhysicsEngineParameter(**solver)
            robot.set_wheel_speeds(left, right)
            robot.run(60 * CONTROL_PERIOD)
            robot.set_wheel_speeds(0.5 * right, -0.5 * left)
            robot.run(30 * CONTROL_PERIOD)
            ends.append((robot.pose(), WHEEL_RADIUS * max(abs(left), abs(right)) * 60 * CONTROL_PERIOD))
    return ends


def test_contact_solver_settings_match_a_converged_solver():
    """The solver's early stop (SOLVER_RESIDUAL) saves time, not accuracy: every run ends where
    a solver run to convergence (400 iterations, residual 1e-10) puts it, within 1 % of the run
    and 0.01 rad. A residual of 1e-4 misses by about 3 %."""
    converged = _drive_and_reverse(dict(numSolverIterations=400, solverResidualThreshold=1e-10))
    for (pose, length), (truth, _) in zip(_drive_and_reverse(), converged):
        assert np.hypot(*(pose[:2] - truth[:2])) < 0.01 * length
        assert abs(math.remainder(pose[2] - truth[2], 2 * math.pi)) < 0.01


def test_skipping_the_grounds_lifted_contact_points_keeps_the_runs(monkeypatch):
    """GROUND_CONTACT_PROCESSING hands the solver only the contact points that touch the ground:
    every run ends where it does when bullet solves every point of the wheels' manifolds (its
    default), within 1 % of the run and 0.01 rad."""
    ours = _drive_and_reverse()
    monkeypatch.setattr(epuck, "GROUND_CONTACT_PROCESSING", 1e30)   # bullet's BT_LARGE_FLOAT
    every_point = _drive_and_reverse()
    assert any(not np.array_equal(a, b) for (a, _), (b, _) in zip(ours, every_point))   # in force
    for (pose, length), (truth, _) in zip(ours, every_point):
        assert np.hypot(*(pose[:2] - truth[:2])) < 0.01 * length
        assert abs(math.remainder(pose[2] - truth[2], 2 * math.pi)) < 0.01
