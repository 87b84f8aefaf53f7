"""Public scenarios of lab rrt: what `robograde check rrt` runs. Every answer is judged by
outcome with the grader's own geometry (geometry.py) and, for collisions, by pybullet
(bullet_scene.py): any RRT that returns a valid path passes, whatever tree it grew.

The checks live beside this file (torus_checks, collision_checks, planning_checks) and take
explicit cases; hidden.py feeds them random ones.
"""
from autograder.scenario import scenario

from . import problems
from .collision_checks import (agreed, check_configurations, check_edges, configuration_cases, edge_cases,
                               mid_link_scene, public_scenes)
from .planning_checks import check_failures, check_planning, round_the_back_problems
from .torus_checks import (check_angles, check_nearest, check_sampling, check_steer, nearest_cases,
                           seam_pairs, steer_cases)


@scenario(points=6)
def angles_wrap_around(ctx):
    """angle_difference and configuration_distance take the short way round the torus"""
    return check_angles(ctx, seam_pairs(ctx.rng, 12))


@scenario(points=6)
def nearest_uses_the_torus(ctx):
    """nearest() picks the closest node on the torus, also across the seams"""
    return check_nearest(ctx, nearest_cases(ctx.rng, 8))


@scenario(points=8)
def steer_moves_one_step(ctx):
    """steer() moves at most one step the short way, and stops on a target within reach"""
    return check_steer(ctx, steer_cases(ctx.rng, 14))


@scenario(points=6)
def sample_configuration_covers_the_torus(ctx):
    """sample_configuration() returns the goal at the goal_bias rate, else uniform samples"""
    return check_sampling(ctx, goal=(1.2, -2.0))


@scenario(points=8)
def collision_free_matches_pybullet(ctx):
    """collision_free() agrees with pybullet, also for circles touching only mid-link"""
    scene, special = mid_link_scene()
    cases = configuration_cases(ctx, ctx.rng, public_scenes(), 12) + agreed(ctx, scene, special)
    return check_configurations(ctx, cases)


@scenario(points=8)
def collision_free_segment_checks_the_whole_edge(ctx):
    """collision_free_segment() checks the whole edge, the short way round"""
    return check_edges(ctx, edge_cases(ctx.rng, public_scenes(), 4, 4, 2))


@scenario(points=20)
def rrt_finds_collision_free_paths(ctx):
    """rrt() finds valid, collision-free paths that respect the step size"""
    return check_planning(ctx, problems.public_problems(), "Your RRT paths: C-space (top), workspace (bottom)")


@scenario(points=8)
def rrt_goes_round_the_back(ctx):
    """rrt() uses the wrap-around when only it connects start and goal"""
    return check_planning(ctx, round_the_back_problems(),
                          "Only the way round the back (through q1 = pi) connects start and goal")


@scenario(points=6)
def rrt_reports_no_path(ctx):
    """rrt() returns an empty path when start or goal is in collision or the goal is walled off"""
    return check_failures(ctx, problems.failure_problems(), control=problems.control_problem())
