"""Checks of the torus pieces: angle_difference and configuration_distance, nearest, steer,
sample_configuration. Each takes explicit cases; the public and hidden scenarios feed them."""
from functools import partial

import numpy as np
from matplotlib.patches import Rectangle

from autograder.plots import FAIL_COLOR, PASS_COLOR
from autograder.scenario import Tally, expect_scalar, expect_vector

from . import figures, geometry
from .answers import ANGLE_SLACK, END_TOLERANCE, TURN_TOLERANCE, as_input, fmt, wrapped


def check_angles(ctx, pairs):
    """pairs: (q_from, q_to). angle_difference = wrap(q_to - q_from); distance = its norm."""
    tally, worst, drawn = Tally(), 0.0, []
    for index, (a, b) in enumerate(pairs):
        with tally.case(f"from {fmt(a)} to {fmt(b)}") as case:
            expected = geometry.turn(a, b)
            turn = expect_vector(ctx.student.angle_difference(as_input(a, index), as_input(b, index + 1)),
                                 2, "angle_difference")
            distance = expect_scalar(ctx.student.configuration_distance(as_input(a, index + 2), as_input(b, index)),
                                     "configuration_distance")
            error = float(np.max(np.abs(turn - expected)))
            worst = max(worst, error, abs(distance - np.linalg.norm(expected)))
            case.check(error < TURN_TOLERANCE, f"angle_difference gives {fmt(turn)}, the shortest turn is "
                                               f"{fmt(expected)}")
            case.check(abs(distance - np.linalg.norm(expected)) < TURN_TOLERANCE,
                       f"configuration_distance gives {distance:.4f}, the torus distance is "
                       f"{np.linalg.norm(expected):.4f}")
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
    ax.set_xlim(-np.pi, np.pi)
    ax.set_ylim(-np.pi, np.pi)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    return figure


def seam_pairs(rng, count):
    """Pairs whose shortest turn crosses q1 = pi, q2 = pi or both, and a few that do not."""
    pairs = [((3.0, 0.0), (-3.0, 0.5)), ((-3.1, 3.1), (3.1, -3.1)), ((0.5, -2.9), (0.2, 2.8)),
             ((1.0, 1.0), (1.0, 1.0))]
    while len(pairs) < count:
        a = rng.uniform(-np.pi, np.pi, 2)
        shift = rng.uniform(-1.2, 1.2, 2) + (np.pi * rng.choice([-1, 1], 2) if rng.random() < 0.7 else 0)
        pairs.append((a, geometry.wrap(a + shift)))
    return pairs


def nearest_cases(rng, count, across_seam=0.75):
    """(tree (n, 2), query): most queries sit near a seam with their nearest node just across it,
    where the distance on the square would pick another node."""
    cases = []
    while len(cases) < count:
        tree = rng.uniform(-np.pi, np.pi, (int(rng.integers(20, 60)), 2))
        query = rng.uniform(-np.pi, np.pi, 2)
        if rng.random() < across_seam:
            axis = int(rng.integers(2))
            query[axis] = rng.choice([-1, 1]) * rng.uniform(np.pi - 0.15, np.pi)
            neighbour = query.copy()
            neighbour[axis] = geometry.wrap(query[axis] + np.sign(query[axis]) * rng.uniform(0.1, 0.25))
            neighbour[1 - axis] = geometry.wrap(query[1 - axis] + rng.uniform(-0.1, 0.1))
            tree[int(rng.integers(len(tree)))] = neighbour
        distances = geometry.torus_distance(tree, query)
        best, second = np.sort(distances)[:2]
        if second - best > 1e-3:   # no near-ties: one right answer
            cases.append((tree, query))
    return cases


def check_nearest(ctx, cases):
    tally, drawn = Tally(), []
    for index, (tree, query) in enumerate(cases):
        expected = int(np.argmin(geometry.torus_distance(tree, query)))
        chosen = None
        with tally.case(f"a tree of {len(tree)} nodes, query {fmt(query)}") as case:
            value = expect_scalar(ctx.student.nearest(as_input(tree, index), as_input(query, index)), "nearest")
            case.check(value == int(value) and 0 <= value < len(tree),
                       f"returned {value:g}, not an index of the tree (0..{len(tree) - 1})")
            chosen = int(value) if case.ok else expected
            case.check(chosen == expected,
                       f"returned node {chosen} at {fmt(tree[chosen])}, {geometry.torus_distance(tree[chosen], query):.3f}"
                       f" rad away; node {expected} at {fmt(tree[expected])} is "
                       f"{geometry.torus_distance(tree[expected], query):.3f} rad away on the torus")
        if index < 4:
            drawn.append((tree, query, expected, chosen, case.ok))
    return tally.verdict("nearest nodes right (distance on the torus)", figures=[partial(nearest_figure, drawn)])


def nearest_figure(drawn):
    """Up to four (tree, query, expected, chosen, ok) cases, one panel each."""
    figure, axes = figures.grid_of_axes(len(drawn), title="nearest(): the query (*), your node "
                                        "(line) and the nearest on the torus (circle)")
    for ax, (tree, query, expected, chosen, ok) in zip(axes[0], drawn):
        ax.plot(tree[:, 0], tree[:, 1], ".", color="#9e9e9e")
        ax.plot(*query, "*", color="black", markersize=11)
        ax.plot(*tree[expected], "o", markerfacecolor="none", markeredgecolor=PASS_COLOR, markersize=12, mew=2)
        if chosen is not None:
            figures.draw_torus_path(ax, [query, tree[chosen]], color=PASS_COLOR if ok else FAIL_COLOR)
        ax.set_xlim(-np.pi, np.pi)
        ax.set_ylim(-np.pi, np.pi)
        ax.set_aspect("equal")
    return figure


def steer_cases(rng, count):
    """(q_from, q_to, step_size): far targets, near ones (steer must stop on them), across seams."""
    cases = [((0.0, 0.0), (1.0, 0.5), 0.2), ((0.0, 0.0), (0.1, -0.05), 0.2), ((3.0, -3.0), (-3.0, 3.0), 0.2),
             ((3.1, 0.0), (-3.1, 0.05), 0.3), ((-1.0, 2.0), (-1.0, 2.0), 0.2), ((2.9, 2.9), (-2.0, -2.5), 0.5)]
    while len(cases) < count:
        a = rng.uniform(-np.pi, np.pi, 2)
        step = rng.uniform(0.1, 0.4)
        reach = step * (rng.uniform(0.3, 0.95) if rng.random() < 0.4 else rng.uniform(1.5, 8.0))
        direction = rng.normal(size=2)
        cases.append((a, geometry.wrap(a + reach * direction / np.linalg.norm(direction)), step))
    return cases


def expected_steer(a, b, step):
    delta = geometry.turn(a, b)
    distance = np.linalg.norm(delta)
    if distance <= step:
        return geometry.wrap(b)
    return geometry.wrap(np.asarray(a, dtype=float) + delta * step / distance)


def check_steer(ctx, cases):
    tally, drawn = Tally(), []
    for index, (a, b, step) in enumerate(cases):
        with tally.case(f"from {fmt(a)} toward {fmt(b)}, step_size {step:.3f}") as case:
            q = expect_vector(ctx.student.steer(as_input(a, index), as_input(b, index), step), 2, "steer")
            expected = expected_steer(a, b, step)
            moved = float(geometry.torus_distance(a, q))
            near = geometry.torus_distance(a, b) <= step
            case.check(moved <= step + TURN_TOLERANCE, f"moves {moved:.4f} rad, more than step_size {step:.3f}")
            if near:
                case.check(geometry.torus_distance(q, b) < TURN_TOLERANCE,
                           f"the target is {geometry.torus_distance(a, b):.3f} rad away, within one step, "
                           f"but steer returns {fmt(q)} instead of the target itself")
            else:
                case.check(abs(moved - step) < END_TOLERANCE,
                           f"moves {moved:.4f} rad toward a target {geometry.torus_distance(a, b):.3f} rad away: "
                           f"a full step is {step:.3f}")
            case.check(geometry.torus_distance(q, expected) < 1e-6,
                       f"ends at {fmt(q)}, not on the shortest turn toward the target ({fmt(expected)})")
            case.check(wrapped(q), f"{fmt(q)} is not wrapped to (-pi, pi]")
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
    ax.set_xlim(-np.pi, np.pi)
    ax.set_ylim(-np.pi, np.pi)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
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
            if geometry.torus_distance(q, goal) < TURN_TOLERANCE:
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
            zero_hits += geometry.torus_distance(q, goal) < TURN_TOLERANCE
            samples.append(q)
        case.check(zero_hits == 0, f"the goal came {zero_hits} times with goal_bias=0")
    samples = np.array(samples).reshape(-1, 2)
    with tally.case("the samples lie in the square [-pi, pi]^2") as case:
        outside = int(np.sum(np.any(np.abs(samples) > np.pi + ANGLE_SLACK, axis=1)))
        case.check(len(samples) > 0 and outside == 0, f"{outside} of {len(samples)} samples lie outside")
    with tally.case("the samples cover the four quadrants evenly") as case:
        quadrant = (samples[:, 0] > 0).astype(int) * 2 + (samples[:, 1] > 0)
        counts = np.bincount(quadrant, minlength=4)
        n = len(samples)
        case.check(n > 0 and np.all(np.abs(counts - n / 4) <= sigmas * np.sqrt(n * 0.25 * 0.75)),
                   f"quadrant counts {counts.tolist()} of {n}: uniform sampling gives about {n / 4:.0f} each")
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
    ax.set_xlim(-np.pi - 0.3, np.pi + 0.3)
    ax.set_ylim(-np.pi - 0.3, np.pi + 0.3)
    ax.add_patch(Rectangle((-np.pi, -np.pi), 2 * np.pi, 2 * np.pi, fill=False, linestyle="--"))
    ax.set_aspect("equal")
    return figure
