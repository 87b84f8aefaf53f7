"""Checks of the torus pieces: angle_difference and configuration_distance, nearest, steer,
sample_configuration. Each takes explicit cases that carry their answers: the public scenarios
read them recorded in expected.json, the hidden ones draw them from oracle.py. The student's own
configurations are measured with angle_gap (unsigned, so that it answers no contract function)."""
from functools import partial

import numpy as np
from matplotlib.patches import Rectangle

from autograder.lab.plots import FAIL_COLOR, PASS_COLOR
from autograder.lab.scenario import Tally, angle_gap, expect_scalar, expect_vector

from . import figures
from .answers import ANGLE_SLACK, END_TOLERANCE, TURN_TOLERANCE, as_input, fmt, wrap_hint, wrapped


def check_angles(ctx, cases):
    """cases: dicts q_from, q_to, turn (wrap(q_to - q_from)) and distance (its norm)."""
    tally, worst, drawn = Tally(), 0.0, []
    for index, c in enumerate(cases):
        a, b, expected, norm = c["q_from"], c["q_to"], np.asarray(c["turn"], dtype=float), c["distance"]
        with tally.case(f"from {fmt(a)} to {fmt(b)}") as case:
            turn = expect_vector(ctx.student.angle_difference(as_input(a, index), as_input(b, index + 1)),
                                 2, "angle_difference")
            distance = expect_scalar(ctx.student.configuration_distance(as_input(a, index + 2), as_input(b, index)),
                                     "configuration_distance")
            error = float(np.max(np.abs(turn - expected)))
            worst = max(worst, error, abs(distance - norm))
            case.check(error < TURN_TOLERANCE, f"angle_difference gives {fmt(turn)}, the shortest turn is "
                                               f"{fmt(expected)}" + (wrap_hint(turn) if np.allclose(
                                                   np.abs(turn), np.abs(expected), atol=TURN_TOLERANCE) else ""))
            case.check(abs(distance - norm) < TURN_TOLERANCE,
                       f"configuration_distance gives {distance:.4f}, the torus distance is {norm:.4f}")
            drawn.append((a, b, case.ok))
    return tally.verdict("turns and distances right", metrics={"worst error (rad)": worst},
                         figures=[partial(angles_figure, drawn)])


def angles_figure(drawn):
    """Each (q_from, q_to, ok) as the shortest turn on the torus, green if the answers were right."""
    figure, axes = figures.grid_of_axes(1, title="Your shortest turns on the torus (green: right)")
    ax = axes[0, 0]
    for a, b, ok in drawn:
        color = PASS_COLOR if ok else FAIL_COLOR
        figures.draw_torus_path(ax, [a, b], color=color)
        ax.plot(*a, "o", color=color, markersize=4)
    figures.torus_axes(ax, "each turn from its start (o), the short way")
    return figure


def check_nearest(ctx, cases):
    """cases: dicts tree (n, 2), query, nearest (the index nearest on the torus) and distances
    (every node's torus distance to the query)."""
    tally, drawn = Tally(), []
    for index, c in enumerate(cases):
        tree, query, expected, distances = np.asarray(c["tree"], dtype=float), c["query"], c["nearest"], c["distances"]
        chosen = None
        with tally.case(f"a tree of {len(tree)} nodes, query {fmt(query)}") as case:
            value = expect_scalar(ctx.student.nearest(as_input(tree, index), as_input(query, index)), "nearest")
            case.check(value == int(value) and 0 <= value < len(tree),
                       f"returned {value:g}, not an index of the tree (0..{len(tree) - 1})")
            chosen = int(value) if case.ok else expected
            case.check(chosen == expected,
                       f"returned node {chosen} at {fmt(tree[chosen])}, {distances[chosen]:.3f}"
                       f" rad away; node {expected} at {fmt(tree[expected])} is "
                       f"{distances[expected]:.3f} rad away on the torus")
        if index < 4:
            drawn.append((tree, query, expected, chosen, case.ok))
    return tally.verdict("nearest nodes right (distance on the torus)", figures=[partial(nearest_figure, drawn)])


def nearest_figure(drawn):
    """Up to four (tree, query, expected, chosen, ok) cases, one panel each."""
    figure, axes = figures.grid_of_axes(len(drawn), title="nearest(): the query (*), your node "
                                        "(line) and the nearest on the torus (circle)")
    for number, (ax, (tree, query, expected, chosen, ok)) in enumerate(zip(axes[0], drawn), 1):
        ax.plot(tree[:, 0], tree[:, 1], ".", color="#9e9e9e")
        ax.plot(*query, "*", color="black", markersize=11)
        ax.plot(*tree[expected], "o", markerfacecolor="none", markeredgecolor=PASS_COLOR, markersize=12, mew=2)
        if chosen is not None:
            figures.draw_torus_path(ax, [query, tree[chosen]], color=PASS_COLOR if ok else FAIL_COLOR)
        figures.torus_axes(ax, f"case {number}: " + ("right" if ok else "wrong"))
    return figure


def check_steer(ctx, cases):
    """cases: dicts q_from, q_to, step_size, steered (the answer) and distance (from q_from to
    q_to on the torus)."""
    tally, drawn = Tally(), []
    for index, c in enumerate(cases):
        a, b, step, expected, reach = c["q_from"], c["q_to"], c["step_size"], c["steered"], c["distance"]
        with tally.case(f"from {fmt(a)} toward {fmt(b)}, step_size {step:.3f}") as case:
            q = expect_vector(ctx.student.steer(as_input(a, index), as_input(b, index), step), 2, "steer")
            moved = float(np.linalg.norm(angle_gap(a, q)))
            case.check(moved <= step + TURN_TOLERANCE, f"moves {moved:.4f} rad, more than step_size {step:.3f}")
            if reach <= step:
                case.check(np.linalg.norm(angle_gap(q, b)) < TURN_TOLERANCE,
                           f"the target is {reach:.3f} rad away, within one step, "
                           f"but steer returns {fmt(q)} instead of the target itself")
            else:
                case.check(abs(moved - step) < END_TOLERANCE,
                           f"moves {moved:.4f} rad toward a target {reach:.3f} rad away: "
                           f"a full step is {step:.3f}")
            case.check(np.linalg.norm(angle_gap(q, expected)) < 1e-6,
                       f"ends at {fmt(q)}, not on the shortest turn toward the target ({fmt(expected)})")
            case.check(wrapped(q), f"{fmt(q)} is not wrapped to (-pi, pi]" + wrap_hint(q))
            drawn.append((a, b, q, case.ok))
    return tally.verdict("steps right (at most step_size, the short way, stopping on near targets)",
                         figures=[partial(steer_figure, drawn)])


def steer_figure(drawn):
    """Each (q_from, q_to, the student's step, ok) on one torus square."""
    figure, axes = figures.grid_of_axes(1, title="steer(): from o toward x, your step in colour")
    ax = axes[0, 0]
    for a, b, q, ok in drawn:
        ax.plot(*a, "o", color="black", markersize=3)
        ax.plot(*b, "x", color="black", markersize=5)
        figures.draw_torus_path(ax, [a, q], color=PASS_COLOR if ok else FAIL_COLOR, linewidth=2.5)
    figures.torus_axes(ax, "your steps (green: right, red: wrong)")
    return figure


def check_sampling(ctx, goal, goal_bias=0.3, biased_calls=400, uniform_calls=300, sigmas=5.0):
    """Statistics of many calls, each with its own seed: the goal's share is goal_bias (within
    `sigmas` binomial standard deviations), and the other samples cover the square evenly."""
    tally = Tally()
    seeds = ctx.rng.integers(0, 2 ** 31, biased_calls + uniform_calls)
    samples, hits = [], 0
    with tally.case(f"{biased_calls} samples with goal_bias={goal_bias}") as case:
        for seed in seeds[:biased_calls]:
            q = expect_vector(ctx.student.sample_configuration(int(seed), list(goal), goal_bias), 2,
                              "sample_configuration")
            if np.linalg.norm(angle_gap(q, goal)) < TURN_TOLERANCE:
                hits += 1
            else:
                samples.append(q)
        expected, sd = biased_calls * goal_bias, np.sqrt(biased_calls * goal_bias * (1 - goal_bias))
        case.check(abs(hits - expected) <= sigmas * sd,
                   f"the goal came {hits} times, expected about {expected:.0f} (goal_bias={goal_bias})")
    with tally.case(f"{uniform_calls} samples with goal_bias=0") as case:
        zero_hits = 0
        for seed in seeds[biased_calls:]:
            q = expect_vector(ctx.student.sample_configuration(int(seed), list(goal), 0.0), 2,
                              "sample_configuration")
            zero_hits += np.linalg.norm(angle_gap(q, goal)) < TURN_TOLERANCE
            samples.append(q)
        case.check(zero_hits == 0, f"the goal came {zero_hits} times with goal_bias=0")
    samples = np.array(samples).reshape(-1, 2)
    with tally.case("the samples lie in the square [-pi, pi]^2") as case:
        outside = int(np.sum(np.any(np.abs(samples) > np.pi + ANGLE_SLACK, axis=1)))
        low, high = (samples.min(axis=0).round(2).tolist(), samples.max(axis=0).round(2).tolist()) \
            if len(samples) else ([], [])
        case.check(len(samples) > 0 and outside == 0,
                   f"{outside} of {len(samples)} samples lie outside (per joint they range from {low} to "
                   f"{high}): draw each angle uniform in [-pi, pi), e.g. rng.uniform(-np.pi, np.pi, 2)")
    with tally.case("the samples cover the four quadrants evenly") as case:
        quadrant = (samples[:, 0] > 0).astype(int) * 2 + (samples[:, 1] > 0)
        counts = np.bincount(quadrant, minlength=4)
        n = len(samples)
        case.check(n > 0 and np.all(np.abs(counts - n / 4) <= sigmas * np.sqrt(n * 0.25 * 0.75)),
                   f"quadrant counts {counts.tolist()} of {n}: uniform sampling gives about {n / 4:.0f} each")
    with tally.case("the same seed gives the same sample") as case:
        seed = int(seeds[0])
        first, again = (expect_vector(ctx.student.sample_configuration(seed, list(goal), 0.0), 2,
                                      "sample_configuration") for _ in range(2))
        case.check(np.array_equal(first, again), f"seed {seed} gave {fmt(first)}, then {fmt(again)}: draw every "
                                                 "random number from rng (not from np.random or random)")
    with tally.case("different seeds give different samples") as case:
        distinct = len({tuple(np.round(q, 12)) for q in samples})
        case.check(len(samples) > 0 and distinct >= 0.98 * len(samples), f"only {distinct} distinct samples of {len(samples)}: "
                                                    "is the rng argument used?")
    title = f"Your samples (goal_bias=0: grey; goal *): goal {hits}/{biased_calls} times with bias {goal_bias}"
    return tally.verdict("sampling properties right", figures=[partial(sampling_figure, samples, goal, title)],
                         metrics={"goal share": hits / biased_calls, "expected share": goal_bias})


def sampling_figure(samples, goal, title):
    """The student's samples (n, 2) around the square [-pi, pi]^2, the goal as a star."""
    figure, axes = figures.grid_of_axes(1, title=title)
    ax = axes[0, 0]
    ax.plot(samples[:, 0], samples[:, 1], ".", color="#757575", markersize=3)
    ax.plot(*goal, "*", color="black", markersize=14)
    ax.add_patch(Rectangle((-np.pi, -np.pi), 2 * np.pi, 2 * np.pi, fill=False, linestyle="--"))
    figures.torus_axes(ax, "the square [-pi, pi]^2 dashed", margin=0.3)
    return figure
