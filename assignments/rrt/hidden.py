"""Hidden scenarios of lab rrt: the public checks on random scenes and problems drawn by
oracle.py from the submission's hidden seed (course secret + graded code). Never shipped to
students."""
from autograder.scenario import Verdict, scenario

from . import oracle
from .collision_checks import check_configurations, check_edges
from .planning_checks import check_planning
from .torus_checks import check_nearest, check_steer


def hidden_scenes(rng, count):
    return [oracle.random_scene(rng) for _ in range(count)]


def both(first, second, first_label, second_label):
    """One verdict worth the mean of two checks, with both reasons and all plots."""
    return Verdict((first.score + second.score) / 2, f"{first_label}: {first.reason}. {second_label}: {second.reason}",
                   {**first.metrics, **second.metrics}, first.figures + second.figures)


@scenario(points=8)
def hidden_collision_checks(ctx):
    """collision_free() and collision_free_segment() on hidden random scenes"""
    scenes = hidden_scenes(ctx.rng, 2)
    return both(check_configurations(ctx, oracle.configuration_cases(ctx.world, ctx.rng, scenes, 10)),
                check_edges(ctx, oracle.edge_cases(ctx.rng, scenes, 3, 3, 1)), "configurations", "edges")


@scenario(points=6)
def hidden_nearest_and_steer(ctx):
    """nearest() and steer() on hidden random trees and targets"""
    return both(check_nearest(ctx, oracle.nearest_cases(ctx.rng, 6)), check_steer(ctx, oracle.steer_cases(ctx.rng, 12)),
                "nearest", "steer")


@scenario(points=16)
def hidden_rrt_paths(ctx):
    """rrt() on hidden random scenes, start and goal, and step sizes"""
    cases = [oracle.random_problem(ctx.rng, f"hidden problem {k + 1}",
                                   step_size=float(ctx.rng.uniform(0.15, 0.3))) for k in range(3)]
    return check_planning(ctx, cases, "Your RRT on hidden problems")


def hidden_round_the_back(rng, tries=20):
    for _ in range(tries):
        problem = oracle.round_the_back(rotation=rng.uniform(-0.8, 0.8),
                                        lengths=(rng.uniform(0.7, 0.95), rng.uniform(0.45, 0.7)),
                                        spread=rng.uniform(0.95, 1.25),
                                        q2=rng.uniform(-1.2, 1.2, 2))
        if oracle.only_round_the_back(problem):
            return problem
    raise RuntimeError("no hidden round-the-back problem")


@scenario(points=8)
def hidden_round_the_back_problem(ctx):
    """rrt() on a hidden problem that only the wrap-around solves"""
    return check_planning(ctx, [hidden_round_the_back(ctx.rng)],
                          "Hidden: only the way round the back connects start and goal")
