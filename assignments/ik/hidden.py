"""Hidden scenarios of lab ik: the public checks on cases drawn from the submission's hidden
seed (course secret + submission name). Never shipped to students."""
import numpy as np

from autograder.scenario import scenario

from .scenarios import (analytic_problems, check_analytic_ik, check_forward_kinematics,
                        check_gradient, check_gradient_descent, gradient_cases, limited_problems,
                        random_fk_cases, unreachable_problems)


@scenario(points=8)
def hidden_forward_kinematics(ctx):
    """Forward kinematics on hidden random arms, n = 1..6"""
    return check_forward_kinematics(ctx, random_fk_cases(ctx.rng, counts=(1, 2, 3, 4, 5, 6), per_count=2,
                                                         max_length=1.5))


@scenario(points=10)
def hidden_analytic_ik(ctx):
    """Analytic IK on hidden random arms and targets"""
    return check_analytic_ik(ctx, analytic_problems(ctx.rng, arms=4, per_arm=3))


@scenario(points=4)
def hidden_numerical_gradient(ctx):
    """numerical_gradient on hidden random arms"""
    return check_gradient(ctx, gradient_cases(ctx.rng, 4))


@scenario(points=12)
def hidden_gradient_descent(ctx):
    """Gradient-descent IK on a hidden random 3-link arm with random joint limits"""
    lengths = ctx.rng.uniform(0.25, 0.5, 3)   # the public arm's scale: the default step suits it
    low = -ctx.rng.uniform(0.0, 1.0, 3)
    limits = np.stack([low, low + ctx.rng.uniform(1.5, 2.5, 3)], axis=1)
    return check_gradient_descent(ctx, limited_problems(ctx.rng, lengths, limits, 6, must_leave_unclipped=2),
                                  "Hidden arm and joint limits")


@scenario(points=6)
def hidden_best_effort(ctx):
    """Gradient-descent IK, hidden out-of-reach targets"""
    lengths = ctx.rng.uniform(0.25, 0.5, 3)
    return check_gradient_descent(ctx, unreachable_problems(ctx.rng, lengths, 4), "Hidden out-of-reach targets")
