"""Hidden scenarios of lab cspace: the public checks on scenes drawn from the submission's hidden
seed (course secret + graded code): random robots, obstacles, grids, starts and goals, with the
answers of oracle.py. Never shipped to students."""
import math

import numpy as np

from autograder.scenario import scenario

from . import bullet_check
from .geometry import arm_step_margin, cell_angles, centre_of_cell, offset_polygon
from .oracle import (arm_answers, arm_run_answers, expected_arm, expected_translating, grid_clutter, plan_answers,
                     random_convex_polygon, reachable, translating_answers)
from .scenarios import PATH_SLACK, check_arm, check_arm_path, check_plan, check_translating, check_translating_path

RESOLUTION = 1 / 32


def random_bounds(rng):
    """Bounds on whole multiples of the resolution, 96..128 cells wide and 64..112 tall."""
    nx, ny = int(rng.integers(96, 129)), int(rng.integers(64, 113))
    x0, y0 = int(rng.integers(-64, 33)), int(rng.integers(-64, 33))
    return (x0 * RESOLUTION, (x0 + nx) * RESOLUTION, y0 * RESOLUTION, (y0 + ny) * RESOLUTION)


def random_robot(rng):
    """A convex robot whose reference point is well off its centre (so reflecting it matters)."""
    offset = rng.uniform(0.12, 0.25) * np.array([np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)])
    return random_convex_polygon(rng, offset, rng.uniform(0.14, 0.26), squash=rng.uniform(0.4, 1.0))


def random_bar(rng, length, width):
    """A thin rectangle held at one end, turned by a random angle."""
    turn = rng.uniform(0, np.pi)
    c, s = np.cos(turn), np.sin(turn)
    local = np.array([[0, -width / 2], [length, -width / 2], [length, width / 2], [0, width / 2]])
    return local @ np.array([[c, s], [-s, c]])


def random_obstacles(rng, bounds, count, radius=(0.18, 0.45), spacing=0.25):
    """Convex polygons inside the bounds, apart from one another."""
    xmin, xmax, ymin, ymax = bounds
    obstacles, centres = [], []
    for _ in range(200):
        if len(obstacles) == count:
            break
        r = rng.uniform(*radius)
        c = np.array([rng.uniform(xmin + r, xmax - r), rng.uniform(ymin + r, ymax - r)])
        if all(np.linalg.norm(c - d) > r + q + spacing for d, q in centres):
            obstacles.append(random_convex_polygon(rng, c, r, squash=rng.uniform(0.3, 1.0)))
            centres.append((c, r))
    return obstacles


@scenario(points=8)
def hidden_translating_cspace(ctx):
    """Translating C-spaces of hidden random robots and obstacles"""
    cases = []
    for k in range(2):
        bounds = random_bounds(ctx.rng)
        cases.append(dict(name=f"random robot {k + 1}", robot=random_robot(ctx.rng),
                          obstacles=random_obstacles(ctx.rng, bounds, int(ctx.rng.integers(3, 6))),
                          bounds=bounds, resolution=RESOLUTION))
    bounds = random_bounds(ctx.rng)
    bars = [random_bar(ctx.rng, ctx.rng.uniform(0.5, 0.8), 0.06) + c
            for c in ([(bounds[0] + bounds[1]) / 2 - 0.3, (bounds[2] + bounds[3]) / 2 - 0.2],
                      [bounds[0] + 0.9, bounds[2] + 0.6])]
    cases.append(dict(name="random bar among bars", robot=random_bar(ctx.rng, ctx.rng.uniform(0.6, 0.9), 0.08),
                      obstacles=bars + random_obstacles(ctx.rng, bounds, 1), bounds=bounds, resolution=RESOLUTION))
    for case in cases:
        case["probe"] = (case["bounds"][1] - 0.5, case["bounds"][2] + 0.4)
        case.update(translating_answers(case))
    return check_translating(ctx, cases, "Hidden robots and obstacles: C-obstacles = O + (-R)")


def random_circles(rng, lengths, count):
    """Circles clear of the base: one across link 1's reach, the rest anywhere within reach."""
    l1, l2 = lengths
    circles = []
    d = rng.uniform(0.35, 0.65) * l1
    r = rng.uniform(0.15, 0.25) * d
    circles.append((d * math.cos(a := rng.uniform(-np.pi, np.pi)), d * math.sin(a), r))
    while len(circles) < count:
        d = rng.uniform(0.3, 1.0) * (l1 + l2)
        r = rng.uniform(0.05, 0.18)
        if d - r > 0.08:
            circles.append((d * math.cos(a := rng.uniform(-np.pi, np.pi)), d * math.sin(a), r))
    return circles


def random_lengths(rng):
    return (round(float(rng.uniform(0.4, 1.0)), 3), round(float(rng.uniform(0.3, 0.9)), 3))


@scenario(points=8)
def hidden_arm_cspace(ctx):
    """Arm C-spaces of hidden random arms among random circles"""
    cases = []
    for k, n in enumerate((None, int(ctx.rng.choice([90, 120, 150])))):
        lengths = random_lengths(ctx.rng)
        cases.append(dict(name=f"random arm {k + 1}", lengths=lengths, n=n,
                          circles=random_circles(ctx.rng, lengths, int(ctx.rng.integers(2, 5)))))
    return check_arm(ctx, [dict(c, **arm_answers(c)) for c in cases], "Hidden arms: rows q1, columns q2")


def endpoints(rng, grid, wrap, min_distance):
    """Two free cells connected in the grid, far apart (shortest way round if wrap)."""
    rows, cols = grid.shape
    free = np.argwhere(~grid)
    for _ in range(50):
        start = tuple(int(v) for v in free[rng.integers(len(free))])
        component = np.argwhere(reachable(grid, start, wrap))
        d = np.abs(component - np.array(start))
        if wrap:
            d = np.minimum(d, np.array([rows, cols]) - d)
        far = component[np.max(d, axis=1) >= min_distance]
        if len(far):
            return start, tuple(int(v) for v in far[rng.integers(len(far))])
    raise RuntimeError("no two far-apart connected cells in the random grid")


def ring_around(grid, cell, size):
    g = grid.copy()
    i, j = cell
    rows, cols = g.shape
    for a in range(-size, size + 1):
        for b in (-size, size):
            g[(i + a) % rows, (j + b) % cols] = True
            g[(i + b) % rows, (j + a) % cols] = True
    return g


@scenario(points=8)
def hidden_plan(ctx):
    """plan on hidden random grids: cluttered, on a torus, wrap-only, and without a path"""
    rng = ctx.rng
    cases = []
    for k, wrap in enumerate((False, False, True)):
        rows, cols = int(rng.integers(40, 70)), int(rng.integers(40, 70))
        grid = grid_clutter(rng, rows, cols, int(rows * cols / 110))
        start, goal = endpoints(rng, grid, wrap, min(rows, cols) // 3)
        cases.append(dict(name=f"clutter {k + 1}", grid=grid, start=start, goal=goal, wrap=wrap))
    rows, cols = int(rng.integers(30, 50)), int(rng.integers(40, 60))
    grid = grid_clutter(rng, rows, cols, 8, size=(2, 6))
    a = int(rng.integers(8, cols // 2 - 4))
    b = int(rng.integers(cols // 2 + 4, cols - 8))
    grid[:, a] = grid[:, b] = True                      # two full walls: only the torus joins the outer strips
    left, right = np.zeros_like(grid), np.zeros_like(grid)
    left[:, :a], right[:, b + 1:] = True, True
    free_left, free_right = np.argwhere(~grid & left), np.argwhere(~grid & right)
    start = tuple(int(v) for v in free_left[rng.integers(len(free_left))])
    goal = tuple(int(v) for v in free_right[rng.integers(len(free_right))])
    if rng.uniform() < 0.5:                              # the same on rows: transpose everything
        grid, start, goal = grid.T.copy(), start[::-1], goal[::-1]
    cases.append(dict(name="walls, wrap only", grid=grid, start=start, goal=goal, wrap=True))
    rows, cols = int(rng.integers(30, 50)), int(rng.integers(30, 50))
    grid = grid_clutter(rng, rows, cols, 6, size=(2, 5))
    goal = (int(rng.integers(8, rows - 8)), int(rng.integers(8, cols - 8)))
    grid = ring_around(grid, goal, int(rng.integers(2, 5)))
    grid[goal] = False
    start = next(tuple(int(v) for v in c) for c in np.argwhere(~grid) if abs(c[0] - goal[0]) > 6)
    cases.append(dict(name="goal walled in", grid=grid, start=start, goal=goal, wrap=True))
    return check_plan(ctx, [dict(c, **plan_answers(c)) for c in cases], "Hidden grids", panels=3)


@scenario(points=6)
def hidden_arm_path_in_pybullet(ctx):
    """Hidden arm scenes: your arm_cspace + plan, executed in pybullet without contact"""
    rng = ctx.rng
    cases = []
    for k in range(2):
        for _ in range(20):
            lengths, n = random_lengths(rng), 90
            circles = random_circles(rng, lengths, int(rng.integers(3, 6)))
            grow = bullet_check.LINK_RADIUS + arm_step_margin(lengths, n) + PATH_SLACK
            occupied, flexible, _ = expected_arm(lengths, [(x, y, r + grow) for x, y, r in circles], n)
            conservative = occupied | flexible
            if np.mean(conservative) < 0.7:
                try:
                    start, goal = endpoints(rng, conservative, True, n // 3)
                except RuntimeError:
                    continue
                break
        else:
            raise RuntimeError("could not draw a hidden arm scene with a long enough path")
        cases.append(dict(name=f"hidden arm {k + 1}", lengths=lengths, n=n, circles=circles,
                          start_q=tuple(cell_angles(n, start)), goal_q=tuple(cell_angles(n, goal))))
    return check_arm_path(ctx, [dict(c, **arm_run_answers(c)) for c in cases],
                          "Hidden arm scenes, executed in pybullet")


@scenario(points=6)
def hidden_translating_path_in_pybullet(ctx):
    """Hidden robot and obstacles: your translating_cspace + plan, executed in pybullet"""
    rng = ctx.rng
    bounds = random_bounds(rng)
    robot = random_robot(rng)
    obstacles = random_obstacles(rng, bounds, int(rng.integers(3, 6)), spacing=0.35)
    grown = offset_polygon(robot, RESOLUTION / math.sqrt(2) + PATH_SLACK)
    occupied, flexible, _ = expected_translating(grown, obstacles, bounds, RESOLUTION)
    shape = occupied.shape
    start, goal = endpoints(rng, occupied | flexible, False, min(shape) // 2)
    case = dict(name="hidden scene", robot=robot, obstacles=obstacles, bounds=bounds, resolution=RESOLUTION,
                start=tuple(centre_of_cell(bounds, RESOLUTION, start)),
                goal=tuple(centre_of_cell(bounds, RESOLUTION, goal)))
    return check_translating_path(ctx, [case], "Hidden scene, executed in pybullet")
