"""Lab jacobian's oracle, grader-side only (never shipped, like hidden.py): the kinematics and
the control law written out, the typical wrong variants the hints name, the hidden paths'
feasibility check, and expected(), the public cases, their answers and the tool's start on
the public paths, which `robograde release jacobian` records in expected.json. Hidden
scenarios import it for their own random cases."""
from pathlib import Path

import numpy as np

from autograder.lab.recorded import json_ready
from autograder.grade.seeds import public_seed

from . import scenarios
from .tracking import CONTROL_PERIOD, JOINT_SPEED_LIMIT

LAB = Path(__file__).resolve().parent.name


# --- kinematics the grader trusts (its own, never the reference module) ----------------------
def fk(q, lengths):
    theta = np.cumsum(q)
    return np.array([np.sum(lengths * np.cos(theta)), np.sum(lengths * np.sin(theta))])


def true_jacobian(q, lengths):
    """Column k is the tip's velocity per unit rate of joint k: J_k = sum_{i>=k} l_i (-sin th_i,
    cos th_i), th_i = q_1 + ... + q_i; the sums over i >= k are reversed cumulative sums."""
    theta = np.cumsum(q)
    return np.array([-_sums_from_each_joint_out(lengths * np.sin(theta)),
                     _sums_from_each_joint_out(lengths * np.cos(theta))])


def _sums_from_each_joint_out(terms):
    """[sum(terms[k:]) for each k], in one pass: [3, 2, 1] -> [6, 3, 1]."""
    return np.cumsum(terms[::-1])[::-1]


def control_law(q, lengths, p_desired, v_desired, gain, damping=0.0):
    """The contract's formula, written out: qdot = J^T (J J^T + lambda^2 I)^-1 (v_d + K (p_d - p))."""
    q, lengths = np.asarray(q, dtype=float), np.asarray(lengths, dtype=float)
    J = true_jacobian(q, lengths)
    v = np.asarray(v_desired, dtype=float) + gain * (np.asarray(p_desired, dtype=float) - fk(q, lengths))
    return J.T @ np.linalg.solve(J @ J.T + damping ** 2 * np.eye(2), v)


def true_jacobian_no_cumsum(q, lengths):
    J = np.zeros((2, len(q)))
    for k in range(len(q)):
        J[0, k] = -np.sum(lengths[k:] * np.sin(q[k:]))
        J[1, k] = np.sum(lengths[k:] * np.cos(q[k:]))
    return J


def true_jacobian_off_by_one(q, lengths):
    """Link i along theta_{i-1} (theta_0 = 0): the cumulative angle one joint late."""
    late = np.concatenate([[0.0], np.cumsum(q)[:-1]])
    return np.vstack([-_sums_from_each_joint_out(lengths * np.sin(late)),
                      _sums_from_each_joint_out(lengths * np.cos(late))])


def jacobian_variants(q, lengths):
    """[(why, J)] of the typical wrong Jacobians that need the formula (scenarios.jacobian_hint
    makes the others from the measured one)."""
    q, lengths = np.asarray(q), np.asarray(lengths)
    return [("it uses q_i instead of the cumulative angle q_1 + ... + q_i", true_jacobian_no_cumsum(q, lengths)),
            ("column k only holds link k (joint k moves every link after it too)",
             np.vstack([-lengths * np.sin(np.cumsum(q)), lengths * np.cos(np.cumsum(q))])),
            ("column k starts at link k + 1: joint k turns link k too, so the sum runs over i >= k",
             np.hstack([true_jacobian(q, lengths)[:, 1:], np.zeros((2, 1))])),
            ("the cumulative angle is one joint short: link i points along q_1 + ... + q_i, "
             "not q_1 + ... + q_(i-1)", true_jacobian_off_by_one(q, lengths))]


def jacobian_case(q, lengths):
    """(q, lengths, variants): a case of scenarios.check_jacobian."""
    return (q, lengths, jacobian_variants(q, lengths))


def rate_variants(q, lengths, p_d, v_d, gain, damping):
    """[(why, qdot)] of the typical wrong rates, those that differ from the law's here."""
    q, lengths = np.asarray(q, dtype=float), np.asarray(lengths, dtype=float)
    J = true_jacobian(q, lengths)
    error = np.asarray(p_d) - fk(q, lengths)

    def damped(v, lam2):
        return J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(2), v)

    v = np.asarray(v_d) + gain * error
    suspects = {"the feed-forward term v_d is missing": damped(gain * error, damping ** 2),
                "the feedback term K (p_d - p) is missing": damped(np.asarray(v_d), damping ** 2),
                "the feedback's sign is flipped (use p_d - p)": damped(np.asarray(v_d) - gain * error, damping ** 2),
                "J^T is used instead of the (pseudo-)inverse": J.T @ v,
                "the damping is ignored": damped(v, 0.0) if np.linalg.cond(J @ J.T) < 1e12 else None,
                "lambda is used where lambda^2 belongs": damped(v, damping)}
    law = control_law(q, lengths, p_d, v_d, gain, damping)
    return [(why, candidate) for why, candidate in suspects.items()
            if candidate is not None and not np.allclose(candidate, law, rtol=1e-6, atol=1e-9)]


def rate_problem(case):
    """A rate_case with its answer and wrong variants: (label, q, lengths, p_d, v_d, gain,
    damping, qdot, variants), a case of scenarios.check_resolved_rate."""
    label, q, lengths, p_d, v_d, gain, damping = case
    return case + (control_law(q, lengths, p_d, v_d, gain, damping), rate_variants(q, lengths, p_d, v_d, gain, damping))


def rate_case(rng, n, *, feed_forward=True, feedback=True, damping=0.0, q=None, lengths=None, far=False):
    """A random resolved_rate problem; p_d is near (or, far=True, beyond) the end effector."""
    lengths = rng.uniform(0.3, 0.8, n) if lengths is None else np.asarray(lengths, dtype=float)
    q = rng.uniform(-np.pi, np.pi, n) if q is None else np.asarray(q, dtype=float)
    p = fk(q, lengths)
    offset = rng.uniform(-0.1, 0.1, 2) if feedback else np.zeros(2)
    p_d = p + offset if not far else p * (1 + 0.2 / np.linalg.norm(p)) + offset
    v_d = rng.uniform(-0.4, 0.4, 2) if feed_forward else np.zeros(2)
    gain = float(np.round(rng.uniform(2.0, 8.0), 2))
    terms = "v_d and feedback" if feed_forward and feedback else "v_d only, p_d = p" if feed_forward \
        else "feedback only, v_d = 0"
    label = f"{n} links, {terms}, K = {gain:g}" + (f", damping = {damping:g}" if damping else "") + \
        (", arm stretched (singular)" if far else "")
    return (label, q, lengths, p_d, v_d, gain, damping)


def rate_cases(rng):
    """The public scenario's cases."""
    return [rate_case(rng, 2, feedback=False), rate_case(rng, 2, feed_forward=False), rate_case(rng, 2),
            rate_case(rng, 3), rate_case(rng, 4, feedback=False), rate_case(rng, 3, feed_forward=False),
            rate_case(rng, 2, damping=0.1), rate_case(rng, 3, damping=0.05),
            rate_case(rng, 2, damping=0.1, q=[0.4, 0.0], lengths=[0.5, 0.4], far=True),
            ("2 links, every input an int, K = 2", np.array([1, 1]), np.array([1, 1]), np.array([0, 2]),
             np.array([1, 0]), 2, 0)]


# --- hidden paths ---------------------------------------------------------------------------
def feasible(lengths, q0, path, duration, gain, damping=0.0, speed_limit=JOINT_SPEED_LIMIT,
             min_singular=0.08):
    """Does the contract's own law (kinematics only, no pybullet) follow this path with every joint
    below 70% of the speed limit and J's smallest singular value above min_singular (m)?
    Used to keep random hidden paths away from singularities and saturation."""
    q = np.asarray(q0, dtype=float).copy()
    lengths = np.asarray(lengths, dtype=float)
    for k in range(int(round(duration / CONTROL_PERIOD))):
        p_d, v_d = path(k * CONTROL_PERIOD)
        if np.linalg.svd(true_jacobian(q, lengths), compute_uv=False)[-1] < min_singular:
            return False
        qdot = control_law(q, lengths, p_d, v_d, gain, damping)
        if np.max(np.abs(qdot)) > 0.7 * speed_limit:
            return False
        q = q + CONTROL_PERIOD * qdot
    return True


# --- the public cases, recorded -----------------------------------------------------------
def _public_rng(scenario_name):
    return np.random.default_rng(public_seed(LAB, scenario_name))


def expected():
    """The public Jacobian and resolved_rate cases, drawn from their public seeds as the
    scenarios drew them, with their answers and wrong variants; and the tool's position at the
    start of every public closed-loop run (the paths start there)."""
    jacobians = [{"q": q, "lengths": lengths, "variants": variants} for q, lengths, variants in
                 (jacobian_case(q, lengths) for q, lengths in
                  scenarios.jacobian_cases(_public_rng("jacobian_matches_derivative")))]
    rates = [dict(zip(("label", "q", "lengths", "p_d", "v_d", "gain", "damping", "qdot", "variants"), problem))
             for problem in map(rate_problem, rate_cases(_public_rng("resolved_rate_matches_formula")))]
    starts = {}

    def tool(q0, lengths):
        starts[scenarios.start_key(q0, lengths)] = fk(np.asarray(q0, dtype=float), np.asarray(lengths, dtype=float))
        return starts[scenarios.start_key(q0, lengths)]

    scenarios.circle_runs(tool), scenarios.line_runs(tool), scenarios.square_runs(tool), scenarios.singular_run(tool)
    return json_ready({"jacobian_matches_derivative": jacobians, "resolved_rate_matches_formula": rates,
                   "tool_at_start": starts})
