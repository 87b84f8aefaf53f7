"""Lab jacobian: the grader's own kinematics (the grader-side oracle), paths, motor model and
closed loop, against known values. Real pybullet, no mocks. The submissions in
tests/submissions/jacobian/ are graded by the generic tests/test_lab_verdicts.py; this file
checks the pieces those verdicts rest on.
"""
import json

import numpy as np
import pytest

from autograder.lab.discovery import load_lab
from autograder.grade.pipeline import run_scenarios
from autograder.lab.recorded import expected
from autograder.grade.staging import stage

LAB = load_lab("jacobian")
LAB.public_scenarios  # importing the scenarios makes the lab folder importable as a package

from robograde_labs.jacobian import hidden, oracle, scenarios, tracking  # noqa: E402
from sim.planar_arm import JOINT_SPEED_LIMIT, PlanarArm, clip_joint_speeds  # noqa: E402
from sim.world import shared_world  # noqa: E402

ROOT = LAB.folder.parent.parent


# --- kinematics the grader trusts ---------------------------------------------------------------
def test_true_jacobian_known_value():
    # q = (0, pi/2), l = (1, 1): tool at (1, 1); joint 1 -> tool is (1, 1), joint 2 -> tool (0, 1)
    J = oracle.true_jacobian(np.array([0.0, np.pi / 2]), np.array([1.0, 1.0]))
    assert J == pytest.approx(np.array([[-1.0, -1.0], [1.0, 0.0]]))


def test_true_jacobian_is_the_derivative_of_fk():
    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 5):
        q, lengths = rng.uniform(-np.pi, np.pi, n), rng.uniform(0.2, 1.0, n)
        h = 1e-6
        numeric = np.column_stack([(oracle.fk(q + h * e, lengths) - oracle.fk(q - h * e, lengths)) / (2 * h)
                                   for e in np.eye(n)])
        assert oracle.true_jacobian(q, lengths) == pytest.approx(numeric, abs=1e-8)


def test_pybullet_jacobian_and_pose_agree_with_the_formulas():
    world = shared_world()
    rng = np.random.default_rng(4)
    for n in (2, 3, 4):
        q, lengths = rng.uniform(-np.pi, np.pi, n), rng.uniform(0.2, 1.0, n)
        arm = PlanarArm(world, lengths)
        assert arm.linear_jacobian(q) == pytest.approx(oracle.true_jacobian(q, lengths), abs=1e-9)
        assert arm.end_effector() == pytest.approx(oracle.fk(q, lengths), abs=1e-6)   # float32 link state


def test_control_law_known_value_and_its_limits():
    q, lengths = np.array([0.0, np.pi / 2]), np.array([1.0, 1.0])
    # on the path (p_d = p = (1, 1)), v_d = (0, 1): J^-1 v_d = (1, -1)
    assert oracle.control_law(q, lengths, [1.0, 1.0], [0.0, 1.0], 2.0) == pytest.approx([1.0, -1.0])
    # square J, no damping: the plain inverse
    v = np.array([0.3, -0.2]) + 4.0 * (np.array([1.1, 0.9]) - oracle.fk(q, lengths))
    expected = np.linalg.solve(oracle.true_jacobian(q, lengths), v)
    assert oracle.control_law(q, lengths, [1.1, 0.9], [0.3, -0.2], 4.0) == pytest.approx(expected)
    # redundant arm: the minimum-norm solution (numpy's pinv), and the damped form equals the SVD form
    q3, l3 = np.array([0.3, -0.8, 1.1]), np.array([0.5, 0.4, 0.3])
    J = oracle.true_jacobian(q3, l3)
    v = np.array([0.2, 0.1])
    p = oracle.fk(q3, l3)
    assert oracle.control_law(q3, l3, p, v, 5.0) == pytest.approx(np.linalg.pinv(J) @ v)
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    assert oracle.control_law(q3, l3, p, v, 5.0, damping=0.1) == pytest.approx(Vt.T @ (s / (s ** 2 + 0.01) * (U.T @ v)))


def test_damping_bounds_the_rates_at_the_stretched_pose():
    q, lengths = np.array([0.4, 1e-6]), np.array([0.5, 0.4])
    p = oracle.fk(q, lengths)
    target = p * 1.2                      # straight along the arm: the direction J cannot move
    undamped = oracle.control_law(q, lengths, target, [0.0, 0.0], 5.0)
    damped = oracle.control_law(q, lengths, target, [0.0, 0.0], 5.0, damping=0.1)
    assert np.max(np.abs(undamped)) > 1e4
    assert np.linalg.norm(damped) <= 5.0 * np.linalg.norm(target - p) / (2 * 0.1) + 1e-9


# --- paths ---------------------------------------------------------------------------------------
def test_circle_velocity_is_the_derivative_of_its_position():
    circle = tracking.Circle.through([0.7, 0.2], 0.15, 1.6, phase=0.4, direction=-1)
    assert circle(0.0)[0] == pytest.approx([0.7, 0.2])
    for t in (0.0, 0.37, 1.2):
        numeric = (circle(t + 1e-6)[0] - circle(t - 1e-6)[0]) / 2e-6
        assert circle(t)[1] == pytest.approx(numeric, abs=1e-6)
        assert np.linalg.norm(circle(t)[0] - circle.center) == pytest.approx(0.15)
    assert circle.speed == pytest.approx(2 * np.pi * 0.15 / 1.6)


def test_polyline_corners_holds_and_end():
    path = tracking.Polyline([[0, 0], [0.3, 0], [0.3, 0.3]], 0.3, holds=[0.0, 0.5, 0.0])
    assert path.duration == pytest.approx(2.5)
    p, v = path(0.5)
    assert p == pytest.approx([0.15, 0.0]) and v == pytest.approx([0.3, 0.0])
    p, v = path(1.2)                                   # pausing at the corner
    assert p == pytest.approx([0.3, 0.0]) and v == pytest.approx([0.0, 0.0])
    p, v = path(2.0)
    assert p == pytest.approx([0.3, 0.15]) and v == pytest.approx([0.0, 0.3])
    assert path.departure_time(1) == pytest.approx(1.5)
    p, v = path(9.0)
    assert p == pytest.approx([0.3, 0.3]) and v == pytest.approx([0.0, 0.0])


def test_feasible_rejects_a_path_through_the_singularity_and_accepts_the_public_ones():
    lengths, q0 = np.array([0.5, 0.4]), np.array([0.2, 1.4])
    far = 1.2 * np.array([np.cos(0.9), np.sin(0.9)])
    out = tracking.Polyline([oracle.fk(q0, lengths), far], 0.3)
    assert not oracle.feasible(lengths, q0, out, out.duration + 0.5, 5.0)
    for run in scenarios.circle_runs() + scenarios.line_runs() + scenarios.square_runs():
        horizon = getattr(run.path, "duration", run.duration)
        assert oracle.feasible(run.lengths, run.q0, run.path, min(run.duration, horizon), run.gain), run.label


# --- the motors ------------------------------------------------------------------------------------
def test_velocity_motors_deliver_the_clipped_command_and_integrate_it():
    world = shared_world().reset(time_step=tracking.CONTROL_PERIOD / tracking.PHYSICS_SUBSTEPS)
    arm = PlanarArm(world, [0.6, 0.45, 0.3])
    arm.set_joint_angles([0.1, -0.5, 0.9])
    command = np.array([1.0, -5.0, 2.5])
    for _ in range(50):                                   # 0.5 s
        sent = arm.command_velocities(command)
        world.step(tracking.PHYSICS_SUBSTEPS)
    assert sent == pytest.approx([1.0, -JOINT_SPEED_LIMIT, 2.5])
    assert arm.joint_velocities() == pytest.approx(sent, abs=1e-3)
    # gravity is along the joint axes: no torque, so the angles follow the rates exactly
    assert arm.joint_angles() == pytest.approx(np.array([0.1, -0.5, 0.9]) + 0.5 * sent, abs=5e-3)
    assert clip_joint_speeds([7.0, -0.5], 3.0) == pytest.approx([3.0, -0.5])


# --- diagnostics -------------------------------------------------------------------------------------
def test_hints_name_the_classic_mistakes():
    q, lengths = np.array([0.4, -0.9, 1.2]), np.array([0.5, 0.4, 0.3])
    J = oracle.true_jacobian(q, lengths)
    variants = oracle.jacobian_variants(q, lengths)
    assert "cumulative" in scenarios.jacobian_hint(oracle.true_jacobian_no_cumsum(q, lengths), J, variants)
    assert "link k" in scenarios.jacobian_hint(np.vstack([-lengths * np.sin(np.cumsum(q)),
                                                          lengths * np.cos(np.cumsum(q))]), J, variants)
    assert "sign of the x row" in scenarios.jacobian_hint(J * np.array([[-1.0], [1.0]]), J, variants)
    assert "one joint short" in scenarios.jacobian_hint(oracle.true_jacobian_off_by_one(q, lengths), J, variants)
    assert "starts at link k + 1" in scenarios.jacobian_hint(np.hstack([J[:, 1:], np.zeros((2, 1))]), J, variants)
    assert "transposed" in scenarios.jacobian_hint(J.T, J, variants)
    assert scenarios.jacobian_hint(J, J, variants) == ""
    p = oracle.fk(q, lengths)
    p_d, v_d, K, lam = p + np.array([0.05, -0.02]), np.array([0.2, 0.1]), 4.0, 0.1
    v = v_d + K * (p_d - p)
    rate_variants = oracle.rate_variants(q, lengths, p_d, v_d, K, lam)
    hint = lambda answer: scenarios.rate_hint(answer, rate_variants)  # noqa: E731
    assert "feed-forward" in hint(oracle.control_law(q, lengths, p_d, [0, 0], K, lam))
    assert "feedback term" in hint(J.T @ np.linalg.solve(J @ J.T + lam ** 2 * np.eye(2), v_d))
    assert "J^T" in hint(J.T @ v)
    assert "lambda^2" in hint(J.T @ np.linalg.solve(J @ J.T + lam * np.eye(2), v))
    assert "ignored" in hint(np.linalg.pinv(J) @ v)
    assert hint(oracle.control_law(q, lengths, p_d, v_d, K, lam)) == ""
    # on the path the feed-forward-only variant is the law itself: never named
    on_path = oracle.rate_variants(q, lengths, p, v_d, K, 0.0)
    assert "the feedback term K (p_d - p) is missing" not in dict(on_path)


def test_recorded_public_answers_agree_with_pybullet():
    """What expected.json holds for the public cases is what pybullet measures."""
    world = shared_world()
    recorded = expected(scenarios.__file__)
    for case in recorded["resolved_rate_matches_formula"]:
        J = PlanarArm(world, case["lengths"]).linear_jacobian(case["q"])
        p = oracle.fk(case["q"], case["lengths"])
        v = np.asarray(case["v_d"]) + case["gain"] * (np.asarray(case["p_d"]) - p)
        damped = J @ J.T + case["damping"] ** 2 * np.eye(2)
        assert J @ np.asarray(case["qdot"]) == pytest.approx(J @ J.T @ np.linalg.solve(damped, v), abs=1e-9)
    assert len(recorded["tool_at_start"]) == 7      # two circles, two lines, two squares, the reach
    for key, tool in recorded["tool_at_start"].items():
        lengths, q0 = json.loads(key)
        arm = PlanarArm(world, lengths)
        arm.set_joint_angles(q0)
        assert arm.end_effector() == pytest.approx(tool, abs=1e-6)   # float32 link state


@pytest.mark.parametrize("submission, scenario_name, hint", [
    ("jacobian_no_cumulative_angle", "jacobian_matches_derivative", "it uses q_i instead of the cumulative angle"),
    ("jacobian_own_link_only", "jacobian_matches_derivative", "column k only holds link k"),
    ("jacobian_sign_flipped", "jacobian_matches_derivative", "the sign of the x row is flipped"),
    ("jacobian_angle_one_joint_late", "jacobian_matches_derivative", "the cumulative angle is one joint short"),
    ("jacobian_off_by_one", "jacobian_matches_derivative", "column k starts at link k + 1"),
    ("no_feedforward", "resolved_rate_matches_formula", "the feed-forward term v_d is missing"),
    ("damping_not_squared", "resolved_rate_matches_formula", "lambda is used where lambda^2 belongs"),
])
def test_public_hints_come_from_the_recorded_variants(submission, scenario_name, hint):
    entry = _grade_one(ROOT / "tests" / "submissions" / "jacobian" / submission, scenario_name)
    assert entry.score < entry.points and f"(looks like {hint}" in entry.reason, entry.reason


def test_hidden_generators_find_feasible_runs():
    """Random hidden paths come out feasible (away from singular poses and saturation)."""
    rng = np.random.default_rng(11)
    for make in (hidden.random_circle(2), hidden.random_circle(3), hidden.random_line(3), hidden.random_square(2)):
        run = hidden.draw_feasible(rng, make)
        horizon = getattr(run.path, "duration", run.duration)
        assert oracle.feasible(run.lengths, run.q0, run.path, min(run.duration, horizon + 0.2), run.gain)


# --- closed loop, end to end ---------------------------------------------------------------------------
def _grade_one(folder, scenario_name, name="same"):
    spec = next(s for s in LAB.scenarios() if s.name == scenario_name)
    staged = stage(folder, name)
    try:
        return run_scenarios(LAB, staged, [spec], "robograde-test-secret", None, shared_world)[0]
    finally:
        staged.cleanup()


def test_closed_loop_is_deterministic_and_scored_on_pybullet():
    folder = ROOT / "examples" / "jacobian" / "partly_wrong"
    first = _grade_one(folder, "tracks_square_corners")
    second = _grade_one(folder, "tracks_square_corners")
    assert first.outcome == "ok"
    assert first.score == second.score and first.metrics == second.metrics
    assert 0 < first.score < first.points          # no feed-forward: lags at 0.3 m/s
    assert "RMS error" in first.reason


def test_reference_tracks_with_margin():
    entry = _grade_one(LAB.reference_file.parent, "tracks_fast_circle")
    assert entry.score == entry.points
    rms = [v for k, v in entry.metrics.items() if k.endswith("RMS error (m)")]
    assert max(rms) < 0.5 * scenarios.CIRCLE_LIMITS.rms_full
    entry = _grade_one(LAB.reference_file.parent, "damping_bounds_speed_at_singularity")
    assert entry.score == entry.points
    assert entry.metrics["peak requested joint speed (rad/s)"] < 0.5 * scenarios.SINGULAR_SPEED_FULL


def test_a_crash_in_the_loop_is_the_students_failure_with_its_time(write_submission):
    folder = write_submission({"jacobian.py": (ROOT / "examples/jacobian/crashing/jacobian.py").read_text()})
    entry = _grade_one(folder, "damping_bounds_speed_at_singularity")
    assert entry.outcome == "failed" and entry.score == 0
    assert "at t = " in entry.reason and "ZeroDivisionError" in entry.reason
