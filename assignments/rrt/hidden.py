"""Hidden scenarios of lab rrt: the public checks on random scenes and problems drawn by
oracle.py from the submission's hidden seed (course secret + graded code). Never shipped to
students.

Re-rolling must not pay: a submission that changes its code meets new cases, so each hidden
score must hang on the submission, not on the draw. The mix of cases is fixed (so many queries
across a seam, so many near targets, seam edges of one kind), and every planning problem is
one whose outcome does not hang on the planner's luck (oracle.band_problem)."""
from autograder.lab.scenario import combine, scenario

from . import oracle
from .collision_checks import check_configurations, check_edges
from .planning_checks import check_planning
from .torus_checks import check_nearest, check_steer


def hidden_scenes(rng, count):
    return [oracle.random_scene(rng) for _ in range(count)]


def both(first, second, first_label, second_label):
    """One verdict worth the mean of two checks, with both reasons and all plots."""
    return combine([(1, first), (1, second)], f"{first_label}: {first.reason}. {second_label}: {second.reason}")


@scenario(points=8)
def hidden_collision_checks(ctx):
    """collision_free() and collision_free_segment() on hidden random scenes"""
    scenes = hidden_scenes(ctx.rng, 2)
    return both(check_configurations(ctx, oracle.configuration_cases(ctx.world, ctx.rng, scenes, 10)),
                check_edges(ctx, oracle.edge_cases(ctx.rng, scenes, 3, 3, 1, seam_free=True)),
                "configurations", "edges")


@scenario(points=6)
def hidden_nearest_and_steer(ctx):
    """nearest() and steer() on hidden random trees and targets"""
    return both(check_nearest(ctx, oracle.nearest_cases(ctx.rng, 6, seam_count=4)),
                check_steer(ctx, oracle.steer_cases(ctx.rng, 12, alternate=True)), "nearest", "steer")


@scenario(points=16)
def hidden_rrt_paths(ctx):
    """rrt() on hidden random scenes, start and goal, and step sizes"""
    cases = [oracle.band_problem(ctx.rng, f"hidden problem {k + 1}", clutter=(2, 5)) for k in range(2)]
    return check_planning(ctx, cases, "Your RRT on hidden problems")


@scenario(points=8)
def hidden_round_the_back_problem(ctx):
    """rrt() on a hidden problem that only the wrap-around solves"""
    return check_planning(ctx, [oracle.band_problem(ctx.rng, "the way round the back (joint 1 through pi)",
                                                    clutter=(1, 3))],
                          "Hidden: only the way round the back connects start and goal")
