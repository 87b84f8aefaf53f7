"""Lab potential: the grader's own math (the grader-side oracle), its fields, the hidden
fields' motions, and its path follower (real pybullet)."""
import doctest
import importlib.util
from dataclasses import replace

import numpy as np
import pytest

from autograder.lab.discovery import load_lab

LAB = load_lab("potential")
LAB.hidden_scenarios   # makes robograde_labs.potential.* importable
from robograde_labs.potential import fields as F            # noqa: E402
from robograde_labs.potential import hidden as H            # noqa: E402
from robograde_labs.potential import oracle as O            # noqa: E402
from robograde_labs.potential import scenarios as S         # noqa: E402
from robograde_labs.potential import tracking as T          # noqa: E402
from sim.epuck import BODY_RADIUS                           # noqa: E402
from sim.world import shared_world                          # noqa: E402

PARAMS = {"k_att": 0.7, "k_rep": 5e-4, "rho0": 0.15}
OBSTACLES = [(0.3, 0.1, 0.08), (0.5, -0.2, 0.1), (-0.2, 0.3, 0.05)]


def numeric_force(p, goal):
    """Minus the central-difference gradient of the grader's potential."""
    h = 1e-7
    grad = [(O.potential(p + e, goal, OBSTACLES, PARAMS) - O.potential(p - e, goal, OBSTACLES, PARAMS)) / (2 * h)
            for e in (np.array([h, 0.0]), np.array([0.0, h]))]
    return -np.array(grad)


@pytest.mark.parametrize("p", [(0.42, 0.12), (0.3, 0.25), (0.55, -0.05), (0.0, 0.0), (-0.2, 0.4), (0.62, -0.3)])
def test_force_is_minus_the_gradient_of_the_potential(p):
    p, goal = np.array(p), np.array([1.0, 0.2])
    force = O.total(p, goal, OBSTACLES, PARAMS)
    assert np.allclose(force, numeric_force(p, goal), rtol=1e-5, atol=1e-6)


def test_repulsion_has_its_cut_off_at_rho0_on_the_surface():
    cx, cy, r = OBSTACLES[1]
    inside = np.array([cx + r + 0.9 * PARAMS["rho0"], cy])
    outside = np.array([cx + r + 1.01 * PARAMS["rho0"], cy])
    f_in = O.repulsive(inside, OBSTACLES[1:2], PARAMS["k_rep"], PARAMS["rho0"])
    assert f_in[0] > 0 and abs(f_in[1]) < 1e-12           # away from the centre, along +x
    assert np.all(O.repulsive(outside, OBSTACLES[1:2], PARAMS["k_rep"], PARAMS["rho0"]) == 0)
    # a known value: rho = 0.05, rho0 = 0.1, k_rep = 1e-3 -> 1e-3 * (20 - 10) / 0.0025 = 4
    assert O.repulsive(np.array([0.15, 0.0]), [(0.0, 0.0, 0.1)], 1e-3, 0.1) == pytest.approx([4.0, 0.0])


def test_path_clearance_sees_segments_that_cut_through_an_obstacle():
    circle = [(0.5, 0.0, 0.1)]
    through = np.array([[0.3, 0.02], [0.7, 0.02]])       # both ends outside, the segment inside
    clearance, which = F.path_clearance(through, circle)
    assert which == 0 and clearance == pytest.approx(0.02 - 0.1)
    past = np.array([[0.3, 0.15], [0.7, 0.15]])
    assert F.path_clearance(past, circle)[0] == pytest.approx(0.05)
    assert F.path_clearance(past, [])[0] == float("inf")


def test_long_steps_fail_but_a_last_hop_onto_the_goal_is_allowed():
    from autograder.lab.scenario import Case
    f = F.Field("t", (0.0, 0.0), (0.095, 0.0), [])
    jump = np.array([[0.0, 0.0], [0.01, 0.0], [0.02, 0.0], [0.085, 0.0]])
    case = Case("jump")
    S.judge_path(case, f, jump, "reached")
    assert not case.ok and "step 3" in case.why
    hop = np.vstack([np.arange(9)[:, None] * [0.01, 0.0], [[0.095, 0.0]]])   # 0.015 m onto the goal
    case = Case("hop")
    S.judge_path(case, f, hop, "reached")
    assert case.ok, case.why


REACHED = [f for f in S.FREE_SPACE[:3] + S.ONE_OBSTACLE + S.CLUTTER + S.NARROW if f.expect == "reached"]
CLOSED = [f for f in S.NARROW if f.expect == "stuck"]


@pytest.mark.parametrize("f", REACHED, ids=lambda f: f.name)
def test_public_fields_lead_every_honest_descent_to_the_goal(f):
    assert O.reliably_reached(f, margin=0.03)


@pytest.mark.parametrize("f", CLOSED, ids=lambda f: f.name)
def test_a_passage_its_params_close_is_open_with_the_default_params(f):
    """The closed passage catches a planner that drops params: with the usual ones it passes."""
    assert O.reliably_trapped(f)
    assert O.reliably_reached(replace(f, params=dict(F.PARAMS), expect="reached"), margin=0.03)


@pytest.mark.parametrize("f", S.TRAPS + CLOSED, ids=lambda f: f.name)
def test_public_traps_catch_every_honest_descent(f):
    assert O.reliably_trapped(f)
    path, status = O.descend(f.start, f.goal, f.obstacles, f.params)
    assert status == "stuck" and len(path) < f.max_steps / 10


@pytest.mark.parametrize("f", H.CLUTTER + [H.PASSAGE] + H.DRIVEN + H.TRAPS, ids=lambda f: f.name)
def test_hidden_fields_are_fair_to_every_honest_descent(f):
    assert (O.reliably_trapped if f.expect == "stuck" else O.reliably_reached)(f)


def test_a_moved_field_is_the_same_problem_at_other_coordinates():
    base = H.CLUTTER[1]
    a, b = (H.moved(np.random.default_rng(5), base, "m") for _ in range(2))
    assert a.obstacles == b.obstacles and a.start == b.start and a.picture == b.picture
    assert not np.allclose(a.start, base.start)
    points = lambda f: np.array([f.start, f.goal] + [o[:2] for o in f.obstacles])   # noqa: E731
    gaps = lambda xy: np.linalg.norm(xy[:, None] - xy[None], axis=-1)               # noqa: E731
    assert np.allclose(gaps(points(a)), gaps(points(base)))
    # the grader's descent meets the same problem: as long a path, the same clearance
    (path, status), (moved_path, moved_status) = (O.descend(f.start, f.goal, f.obstacles, f.params, f.step_size)
                                                  for f in (base, a))
    assert status == moved_status == "reached" and abs(len(path) - len(moved_path)) <= 1
    assert F.path_clearance(moved_path, a.obstacles)[0] == pytest.approx(F.path_clearance(path, base.obstacles)[0],
                                                                           abs=1e-3)
    trap = H.moved(np.random.default_rng(5), H.TRAPS[0], "t")
    assert trap.minimum is not None and O.reliably_trapped(trap)


def test_the_hint_names_a_recorded_wrong_formula():
    record = O.repulsive_case("rho < rho0", [0.16, 0.0], [(0.0, 0.0, 0.1), (0.6, 0.0, 0.1)], 1e-3, 0.2)
    expected = np.array(record["expected"])
    for name, why in S.VARIANT_HINTS:
        assert why in S.force_hint(np.array(record["variants"][name]), expected, record["variants"])
    assert "sign is flipped" in S.force_hint(-expected, expected, record["variants"])
    assert S.force_hint(expected + 1.0, expected, record["variants"]) == ""


def test_public_fields_carry_their_recorded_pictures_and_minima():
    fields = S.recorded_fields(S.CLUTTER + S.TRAPS)
    assert all(f.picture is not None for f in fields)
    assert all(f.minimum is not None for f in fields if f.expect == "stuck")
    figure = S.path_figures([(f, None, True, "-", "") for f in fields[:1]], "t")
    assert figure.axes[0].collections      # the contours and the arrows were drawn


def test_pure_pursuit_follows_an_l_shaped_path_closely():
    world = shared_world()
    leg = np.linspace(0, 0.4, 41)
    path = np.vstack([np.column_stack([leg, np.zeros_like(leg)]),
                      np.column_stack([np.full(40, 0.4), leg[1:]])])
    drive = T.follow(world, path, [])
    assert drive.arrived and drive.contacts == 0
    xy = drive.poses[:, :2]
    dense = T.densify(path)
    deviation = np.max(np.min(np.linalg.norm(xy[:, None, :] - dense[None, :, :], axis=2), axis=1))
    assert deviation < 0.015                           # the corner is cut by about 1 cm at most
    assert np.linalg.norm(xy[-1] - path[-1]) < T.ARRIVED + 0.005


def test_driving_into_a_cylinder_is_reported_as_contact():
    world = shared_world()
    path = np.column_stack([np.linspace(0, 0.5, 51), np.zeros(51)])
    drive = T.follow(world, path, [(0.3, 0.0, 0.03)])
    assert drive.contacts > 0 and drive.first_contact is not None
    assert drive.first_contact[0] < 0.3 - 0.03 - BODY_RADIUS + 0.01


def test_reference_docstring_examples():
    spec = importlib.util.spec_from_file_location("potential_reference", LAB.reference_file)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    result = doctest.testmod(module)
    assert result.attempted >= 5 and result.failed == 0


@pytest.mark.parametrize("submission, scenario_name, hint", [
    ("eager_stuck", "plan_path_one_obstacle", "the stuck detector fired while the path still made progress"),
    ("centre_distance", "plan_path_trap_stuck", "fix the forces first"),
])
def test_plan_reasons_point_at_the_detector_or_the_forces(submission, scenario_name, hint):
    from pathlib import Path
    from autograder.grade.pipeline import grade_submission
    folder = Path(__file__).resolve().parent / "submissions" / "potential" / submission
    entry, = grade_submission(LAB, folder, name=submission, only={scenario_name}, pictures=False).scenarios
    assert entry.score < entry.points and hint in entry.reason, entry.reason
