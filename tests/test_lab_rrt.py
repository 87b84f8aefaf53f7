"""Lab rrt's planning problems are what their scenarios claim, by the grader's own grid proof."""
import importlib

import numpy as np

from autograder.lab.discovery import PACKAGE_PREFIX, load_lab


def lab_module(name):
    load_lab("rrt").scenarios(include_hidden=False)    # makes the lab folder importable
    return importlib.import_module(f"{PACKAGE_PREFIX}.rrt.{name}")


def blocked(problem, oracle):
    edge = oracle.edge_configurations(problem.start, problem.goal, 0.01)
    return problem.scene.clearance(edge).min() < 0


def test_public_problems_are_solvable_and_need_planning():
    oracle = lab_module("oracle")
    for problem in oracle.public_problems(oracle.public_scenes()):
        assert oracle.solvable(problem), problem.label
        assert blocked(problem, oracle), problem.label


def test_round_the_back_problems_are_solvable_only_through_the_seam():
    oracle = lab_module("oracle")
    for problem in oracle.round_the_back_problems():
        assert oracle.only_round_the_back(problem), problem.label


def test_failure_problems_have_no_answer():
    oracle = lab_module("oracle")
    goal_in, start_in, walled, no_budget = oracle.failure_problems(oracle.public_scenes())
    assert goal_in.scene.clearance(goal_in.goal) < 0
    assert start_in.scene.clearance(start_in.start) < 0
    assert oracle.unsolvable(walled)
    # solvable, but not in zero iterations: the start is not within one step of the goal
    assert no_budget.max_iterations == 0 and oracle.solvable(no_budget)
    assert oracle.torus_distance(no_budget.start, no_budget.goal) > no_budget.step_size


def test_the_goal_bias_problem_is_a_free_straight_turn_within_its_budget():
    oracle = lab_module("oracle")
    problem = oracle.goal_bias_problem(oracle.public_scenes())
    assert problem.options == {"goal_bias": 1.0}
    assert not blocked(problem, oracle)
    edge = oracle.edge_configurations(problem.start, problem.goal, 0.01)
    assert problem.scene.clearance(edge).min() > 0.05
    reference = load_lab("rrt").load_reference()
    path = reference.rrt(problem.start, problem.goal, problem.circles, problem.lengths, **problem.kwargs())
    assert len(path) and np.allclose(path[-1], problem.goal)


def test_the_needle_edge_is_caught_at_its_resolution_and_missed_at_the_default():
    oracle = lab_module("oracle")
    reference = load_lab("rrt").load_reference()
    s, case = oracle.needle_edge()
    assert not case["free"] and case["stretch"] > case["resolution"]
    args = (case["q_a"], case["q_b"], s.lengths, s.circles)
    assert min(s.clearance(case["q_a"]), s.clearance(case["q_b"])) > 2 * oracle.CLEAR
    assert reference.collision_free_segment(*args, resolution=case["resolution"]) is False
    assert reference.collision_free_segment(*args) is True


def test_the_needle_end_edges_are_blocked_at_one_end_only():
    oracle = lab_module("oracle")
    reference = load_lab("rrt").load_reference()
    s, _ = oracle.needle_edge()
    for case in oracle.needle_end_edges(s):
        a, b = case["q_a"], case["q_b"]
        blocked, other = (b, a) if case["blocked_end"] == "last" else (a, b)
        assert not case["free"] and s.clearance(blocked) < 0 < s.clearance(other)
        assert reference.collision_free_segment(a, b, s.lengths, s.circles) is False
        # every configuration but the blocked end, ten pieces apart, is free
        turn = oracle.turn(a, b)
        pieces = [a + turn * (i / 10) for i in range(11)]
        assert sum(s.clearance(q) < 0 for q in pieces) == 1


def test_the_no_path_control_is_solvable_on_the_plain_square_and_needs_a_detour():
    oracle = lab_module("oracle")
    control = oracle.control_problem(oracle.public_scenes())
    margin = oracle.safe_margin(control.lengths, oracle.GRID)
    assert oracle.solvable(control) and blocked(control, oracle)
    assert oracle.connected(oracle.labels(control, margin, wrap_around=False), control.start, control.goal)
    assert not np.allclose(control.start, control.goal)


def test_recorded_scenes_and_problems_read_back_as_the_oracle_made_them():
    oracle, scenarios = lab_module("oracle"), lab_module("scenarios")
    made = oracle.public_problems(oracle.public_scenes())
    made = made + [oracle.goal_bias_problem(oracle.public_scenes())]
    read = scenarios.recorded_problems(scenarios.expected(scenarios.__file__)["rrt_finds_collision_free_paths"])
    assert [p.label for p in read] == [p.label for p in made]
    for mine, theirs in zip(made, read):
        assert np.array_equal(mine.start, theirs.start) and np.array_equal(mine.goal, theirs.goal)
        assert np.array_equal(mine.circles, theirs.circles) and mine.kwargs() == theirs.kwargs()
        assert np.array_equal(mine.scene.cspace_image(), theirs.scene.cspace_image())


def test_hidden_problems_go_round_a_thin_pillar_only_the_long_way():
    oracle = lab_module("oracle")
    rng = np.random.default_rng(3)
    for k in range(3):
        problem = oracle.band_problem(rng, f"band {k}")
        assert oracle.only_round_the_back(problem) and blocked(problem, oracle)
        (cx, cy, r), = problem.circles[:1]
        assert 2 * np.arcsin(r / np.hypot(cx, cy)) <= oracle.BAND_SHARE * problem.step_size


def test_the_public_round_the_back_problems_include_a_thin_pillar_to_jump():
    """`robograde check` shows an RRT that checks only its new nodes: one public problem's
    pillar is a band across q1 narrower than half a step, which such a tree jumps."""
    oracle, scenarios = lab_module("oracle"), lab_module("scenarios")
    read = scenarios.recorded_problems(scenarios.expected(scenarios.__file__)["rrt_goes_round_the_back"])
    thin = [p for p in read if "thin pillar" in p.label]
    assert len(thin) == 1
    problem, = thin
    assert oracle.only_round_the_back(problem) and blocked(problem, oracle)
    (cx, cy, r), = problem.circles[:1]
    assert 2 * np.arcsin(r / np.hypot(cx, cy)) <= oracle.BAND_SHARE * problem.step_size
