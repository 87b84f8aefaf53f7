"""Lab ik: the grader-side oracle and what the hidden scenarios rest on. The submissions in
tests/submissions/ik/ are graded by the generic tests/test_lab_verdicts.py; this file checks
the recorded public answers and the hidden problems' screening.
"""
import numpy as np
import pytest

from autograder.lab.discovery import load_lab
from autograder.lab.recorded import expected

LAB = load_lab("ik")
LAB.public_scenarios  # importing the scenarios makes the lab folder importable as a package

from robograde_labs.ik import oracle, scenarios  # noqa: E402


def distance(q, lengths, target):
    theta = np.cumsum(q)
    return np.hypot(np.sum(lengths * np.cos(theta)) - target[0], np.sum(lengths * np.sin(theta)) - target[1])


def fixed_step_descent(target, lengths, q0, limits, clip, gradient, iterations=5000):
    """The contract's descent, q <- q - 0.1 grad f, with or without clipping into the limits."""
    q = np.clip(q0, limits[:, 0], limits[:, 1]) if clip else np.array(q0, dtype=float)
    for _ in range(iterations):
        if distance(q, lengths, target) <= 1e-4:
            break
        q = q - 0.1 * gradient(q, lengths, target)
        if clip:
            q = np.clip(q, limits[:, 0], limits[:, 1])
    return q


def forward_gradient(q, lengths, target, delta=1e-6):
    f = distance(q, lengths, target)
    return np.array([(distance(q + delta * e, lengths, target) - f) / delta for e in np.eye(len(q))])


def inside(q, limits):
    wrapped = np.mod(q + np.pi, 2 * np.pi) - np.pi
    return bool(np.all((wrapped >= limits[:, 0] - 1e-9) & (wrapped <= limits[:, 1] + 1e-9)))


def test_recorded_gradients_are_the_derivative_of_the_distance():
    cases = expected(scenarios.__file__)["numerical_gradient_matches"]
    assert len(cases) == 8
    assert all(isinstance(v, int) for case in cases[6:] for v in case["q"])   # two of ints, sent as ints
    for case in cases:
        q, lengths, target = (np.array(case[k]) for k in ("q", "lengths", "target"))
        h = 1e-6
        central = [(distance(q + h * e, lengths, target) - distance(q - h * e, lengths, target)) / (2 * h)
                   for e in np.eye(len(q))]
        assert case["gradient"] == pytest.approx(central, abs=1e-7)
        assert case["forward_difference"] == pytest.approx(
            forward_gradient(q, lengths, target, scenarios.LARGE_DELTA), abs=1e-12)
        assert not np.allclose(case["forward_difference"], case["gradient"], atol=1e-4)   # delta shows


def test_recorded_descent_problems_are_reachable_inside_their_limits():
    problems = expected(scenarios.__file__)["gradient_descent_reaches_targets"]
    assert len(problems) == 7
    for problem in problems:
        target, lengths, q0, limits = (np.array(problem[k]) for k in ("target", "lengths", "q0", "joint_limits"))
        q = fixed_step_descent(target, lengths, q0, limits, True, forward_gradient)
        assert distance(q, lengths, target) < scenarios.NUMERIC_TOLERANCE and inside(q, limits)


def hidden_arm(seed):
    rng = np.random.default_rng(seed)
    lengths = rng.uniform(0.25, 0.5, 3)
    low = -rng.uniform(0.0, 1.0, 3)
    return rng, lengths, np.stack([low, low + rng.uniform(1.5, 2.5, 3)], axis=1)


@pytest.mark.parametrize("seed", [1, 2])
def test_a_missing_clip_shows_on_the_stiff_joint_problems_and_not_on_the_others(seed):
    rng, lengths, limits = hidden_arm(seed)
    stiff = oracle.stiff_joint_problems(rng, lengths, limits, 2)
    others = oracle.limited_problems(rng, lengths, limits, 4, others_stay=True)
    assert len(stiff) == 2 and len(others) == 4
    for gradient in (oracle.true_gradient, forward_gradient):
        for target, lengths_, q0, own, best in stiff + others:
            clipped = fixed_step_descent(target, lengths_, q0, own, True, gradient)
            assert distance(clipped, lengths_, target) < scenarios.NUMERIC_TOLERANCE and inside(clipped, own)
        for target, lengths_, q0, own, best in stiff:
            free = fixed_step_descent(target, lengths_, q0, own, False, gradient)
            assert not (distance(free, lengths_, target) < scenarios.NUMERIC_TOLERANCE and inside(free, own))
        for target, lengths_, q0, own, best in others:
            free = fixed_step_descent(target, lengths_, q0, own, False, gradient)
            assert distance(free, lengths_, target) < scenarios.NUMERIC_TOLERANCE and inside(free, own)


def test_stiff_joint_problems_narrow_one_joint_of_the_arms_limits():
    rng, lengths, limits = hidden_arm(3)
    for target, _, q0, own, best in oracle.stiff_joint_problems(rng, lengths, limits, 2):
        narrowed = np.flatnonzero(np.any(own != limits, axis=1))
        assert len(narrowed) == 1 and own[narrowed[0], 1] - own[narrowed[0], 0] <= 0.3 + 1e-12
        assert np.all(own[:, 0] >= limits[:, 0]) and np.all(own[:, 1] <= limits[:, 1])
        assert np.all((q0 >= own[:, 0]) & (q0 <= own[:, 1])) and best == 0.0


@pytest.mark.parametrize("submission, scenario_name, hint", [
    ("elbow_swapped", "analytic_ik_reaches_targets", "elbow_up=True is the solution with q2 <= 0"),
    ("no_reach_check", "analytic_ik_rejects_unreachable", "out of reach"),
])
def test_analytic_ik_reasons_say_what_the_contract_wants(submission, scenario_name, hint):
    from pathlib import Path
    from autograder.grade.pipeline import grade_submission
    folder = Path(__file__).resolve().parent / "submissions" / "ik" / submission
    entry, = grade_submission(LAB, folder, name=submission, only={scenario_name}, pictures=False).scenarios
    assert entry.score < entry.points and hint in entry.reason, entry.reason
