"""Checks of collision_free and collision_free_segment: the truth from the grader's exact
geometry, and pybullet's agreement for every configuration asked about. Cases stay clear of the
boundary (CLEAR), so that every fair checker gives the same answers."""
from functools import partial

import numpy as np

from autograder.scenario import Tally

from . import figures, geometry, problems
from .answers import as_input, expect_bool, fmt
from .bullet_scene import LINK_WIDTH, BulletScene

GRADER_STEP = 0.002           # rad between configurations the grader checks along an edge
CLEAR = 0.01                  # m: configurations and edges the grader asks about are this clear
BLOCKED_STRETCH = 0.06        # rad: blocked edges are blocked over at least this long a stretch


def bullet_clearance(ctx, scene, configurations):
    """pybullet's clearance of the contract's segment arm (its 4 mm links' half-width added back)."""
    world = ctx.world
    world.reset()
    return BulletScene(world, *scene).clearance(configurations) + LINK_WIDTH / 2


def agreed(ctx, scene, candidates):
    """The (scene, q, free) candidates whose answer is clear by CLEAR in the grader's geometry
    and the same in pybullet."""
    qs = np.array([q for q, _ in candidates]).reshape(-1, 2)
    exact = geometry.clearance(qs, *scene)
    bullet = bullet_clearance(ctx, scene, qs)
    return [(scene, q, free) for (q, free), e, b in zip(candidates, exact, bullet)
            if abs(e) >= CLEAR and (e > 0) == free and (b > 0) == free]


def configuration_cases(ctx, rng, scenes, per_scene):
    """Random configurations, half free and half in collision, per scene."""
    cases = []
    for scene in scenes:
        qs = rng.uniform(-np.pi, np.pi, (200, 2))
        exact = geometry.clearance(qs, *scene)
        free = [(q, True) for q, e in zip(qs, exact) if e >= CLEAR][:per_scene // 2]
        hit = [(q, False) for q, e in zip(qs, exact) if e <= -CLEAR][:per_scene - per_scene // 2]
        cases += agreed(ctx, scene, free + hit)
    return cases


def mid_link_scene():
    """Two small circles, each touching only the middle of a link at one configuration, far
    from the joints and the tip (a check of those points alone misses them), and a free one."""
    lengths = np.array([0.8, 0.6])
    through_link1, through_link2, free = np.array([0.0, 1.2]), np.array([1.5, 1.0]), np.array([-1.0, 0.5])
    middle1 = geometry.arm_points(through_link1, lengths)[0] / 2
    middle2 = np.mean(geometry.arm_points(through_link2, lengths), axis=0)
    circles = np.array([[*middle1, 0.05], [*middle2, 0.05]])
    return (lengths, circles), [(through_link1, False), (through_link2, False), (free, True)]


def check_configurations(ctx, cases):
    tally, shown = Tally(), []
    for index, (scene, q, expected) in enumerate(cases):
        lengths, circles = scene
        with tally.case(f"q={fmt(q)} among {len(circles)} circles") as case:
            value = expect_bool(ctx.student.collision_free(as_input(q, index), as_input(lengths, index),
                                                           as_input(circles, index)), "collision_free")
            clearance = float(geometry.clearance(q, lengths, circles))
            case.check(value == expected, f"returned {value}, but the arm is "
                       + (f"{clearance:.3f} m clear of every circle" if expected else
                          f"{-clearance:.3f} m inside a circle (pybullet agrees)"))
        shown.append(dict(scene=scene, q=q, expected=expected, ok=tally.cases[-1].ok))
    figure = partial(figures.edge_figure, shown, "collision_free(): o free, x in collision (green: your answer right)")
    return tally.verdict("collision answers right (pybullet and exact geometry agree)", figures=[figure])


def public_scenes():
    return [(np.array(problems.PILLARS_LENGTHS), np.array(problems.PILLARS)),
            (np.array(problems.CLUTTER_LENGTHS), np.array(problems.CLUTTER))]


def edge_truth(q_a, q_b, lengths, circles, short_way=True):
    """(min clearance along the edge, blocked stretch in rad, end clearances) at GRADER_STEP."""
    if short_way:
        dense = geometry.edge_configurations(q_a, q_b, GRADER_STEP)
    else:  # the straight line on the square, as if angles did not wrap
        a, b = np.asarray(q_a, dtype=float), np.asarray(q_b, dtype=float)
        count = max(1, int(np.ceil(np.linalg.norm(b - a) / GRADER_STEP)))
        dense = a + np.linspace(0, 1, count + 1)[:, None] * (b - a)
    c = geometry.clearance(dense, lengths, circles)
    spacing = np.linalg.norm(geometry.turn(dense[0], dense[1])) if len(dense) > 1 else 0.0
    return float(c.min()), float(np.sum(c < -CLEAR) * spacing), (float(c[0]), float(c[-1]))


def edge_cases(rng, scenes, free_count, blocked_count, seam_count):
    """(scene, q_a, q_b, expected): free edges; edges with free ends blocked in the middle;
    seam edges, whose short way and the line on the square disagree."""
    cases = []
    for lengths, circles in scenes:
        quota = {"free": free_count, "blocked": blocked_count, "seam": seam_count}
        for _ in range(3000):
            if not any(quota.values()):
                break
            a = rng.uniform(-np.pi, np.pi, 2)
            seam = quota["seam"] > 0 and rng.random() < 0.5
            if seam:
                a[0] = rng.choice([-1, 1]) * rng.uniform(np.pi - 0.4, np.pi)
                b = geometry.wrap(a + np.array([np.sign(a[0]) * rng.uniform(0.3, 0.8), rng.uniform(-0.3, 0.3)]))
            else:
                direction = rng.normal(size=2)
                b = geometry.wrap(a + rng.uniform(0.2, 0.8) * direction / np.linalg.norm(direction))
            low, stretch, ends = edge_truth(a, b, lengths, circles)
            if min(ends) < 2 * CLEAR:
                continue
            free = low >= CLEAR
            if not free and stretch < BLOCKED_STRETCH:
                continue   # grazing edges: a fair checker may answer either way
            if seam:
                box_low, box_stretch, _ = edge_truth(a, b, lengths, circles, short_way=False)
                box_free = box_low >= CLEAR
                if box_free == free or (not box_free and box_stretch < BLOCKED_STRETCH):
                    continue
                quota["seam"] -= 1
            elif quota["free" if free else "blocked"] > 0:
                quota["free" if free else "blocked"] -= 1
            else:
                continue
            cases.append(((lengths, circles), a, b, free))
    return cases


def check_edges(ctx, cases):
    tally, shown = Tally(), []
    for index, (scene, a, b, expected) in enumerate(cases):
        lengths, circles = scene
        kwargs = {"resolution": 0.01} if index % 4 == 3 else {}
        with tally.case(f"edge {fmt(a)} -> {fmt(b)}" + (" (resolution=0.01)" if kwargs else "")) as case:
            value = expect_bool(ctx.student.collision_free_segment(
                as_input(a, index), as_input(b, index), as_input(lengths, index), as_input(circles, index),
                **kwargs), "collision_free_segment")
            low, stretch, _ = edge_truth(a, b, lengths, circles)
            crosses = np.any(np.abs(np.asarray(b) - np.asarray(a)) > np.pi)
            why = (f"both ends are free but {stretch:.2f} rad of the edge passes through a circle "
                   f"(up to {-low:.3f} m deep)" if not expected else f"the whole edge is {low:.3f} m clear")
            if crosses:
                why += " (taken the short way, across the seam)"
            case.check(value == expected, f"returned {value}; {why}")
        shown.append(dict(scene=scene, edge=[a, b], ok=tally.cases[-1].ok))
    figure = partial(figures.edge_figure, shown, "collision_free_segment(): each edge the short way "
                                                 "(green: your answer right)")
    return tally.verdict("edge answers right", figures=[figure])
