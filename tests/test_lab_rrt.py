"""Lab rrt's planning problems are what their scenarios claim, by the grader's own grid proof."""
import importlib

import numpy as np

from autograder.labs import PACKAGE_PREFIX, load_lab


def lab_module(name):
    load_lab("rrt").scenarios(include_hidden=False)    # makes the lab folder importable
    return importlib.import_module(f"{PACKAGE_PREFIX}.rrt.{name}")


def blocked(problem, geometry):
    edge = geometry.edge_configurations(problem.start, problem.goal, 0.01)
    return geometry.clearance(edge, problem.lengths, problem.circles).min() < 0


def test_public_problems_are_solvable_and_need_planning():
    problems, geometry = lab_module("problems"), lab_module("geometry")
    for problem in problems.public_problems():
        assert problems.solvable(problem), problem.label
        assert blocked(problem, geometry), problem.label


def test_round_the_back_problems_are_solvable_only_through_the_seam():
    problems, checks = lab_module("problems"), lab_module("planning_checks")
    for problem in checks.round_the_back_problems():
        assert problems.only_round_the_back(problem), problem.label


def test_failure_problems_have_no_answer():
    problems, geometry = lab_module("problems"), lab_module("geometry")
    goal_in, start_in, walled = problems.failure_problems()
    assert geometry.clearance(goal_in.goal, goal_in.lengths, goal_in.circles) < 0
    assert geometry.clearance(start_in.start, start_in.lengths, start_in.circles) < 0
    assert problems.unsolvable(walled)


def test_the_no_path_control_is_solvable_on_the_plain_square_and_needs_a_detour():
    problems, geometry = lab_module("problems"), lab_module("geometry")
    control = problems.control_problem()
    margin = geometry.safe_margin(control.lengths, problems.GRID)
    assert problems.solvable(control) and blocked(control, geometry)
    assert geometry.connected(problems.labels(control, margin, wrap_around=False), control.start, control.goal)
    assert not np.allclose(control.start, control.goal)
