"""Lab rrt's oracle, grader-side only (never shipped, like hidden.py): the exact torus geometry
and the contract's answers, the scenes and problems with the proofs that they are what they
claim, the case generators with their answers, and expected(), the public cases that
`robograde release rrt` records in expected.json. Hidden scenarios import it for random cases.

* The torus: turn(a, b) = wrap(b - a) per joint; distance = |turn|; an edge is the shortest
  turn from a to b, interpolated linearly in the turn.
* Clearance of the arm at a configuration: geometry.Scene.clearance (exact, vectorised), here
  also as a function of (q, lengths, circles).
* Solvability: an occupancy grid of the torus at cell centres q = -pi + (i + 0.5) 2 pi / n,
  free where the clearance is at least a margin, and its 4-connected components with or
  without the wrap-around (BFS). Between neighbouring cell centres the clearance changes by at
  most (l1 + l2) |dq1| + l2 |dq2| (no point of the arm is farther than l1 + l2 from the base),
  so a margin above that bound makes every chain of free cells a collision-free path. A problem
  is solvable when start and goal lie in the same component of the grid with a safe margin;
  "only round the back" when they do on the torus but not on the square [-pi, pi)^2 cut at the
  seam; "no path" when they lie in different components even of the grid with no margin at
  all, whose cells are smaller than the C-obstacles that separate them.
"""
from collections import deque
from functools import partial
from pathlib import Path

import numpy as np

from autograder.lab.scenario import Memo
from autograder.grade.seeds import public_seed

from .collision_checks import bullet_clearance
from .figures import IMAGE_CELLS
from .geometry import Scene, pack_image
from .planning_checks import GRADER_STEP
from .problems import Problem

LAB = Path(__file__).resolve().parent.name

TWO_PI = 2 * np.pi


def wrap(angle):
    """To (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), TWO_PI)


def turn(q_from, q_to):
    """The shortest signed turn of each joint, (..., 2)."""
    return wrap(np.asarray(q_to, dtype=float) - np.asarray(q_from, dtype=float))


def torus_distance(q_a, q_b):
    return np.linalg.norm(turn(q_a, q_b), axis=-1)


def edge_configurations(q_a, q_b, max_step):
    """Configurations along the shortest turn from q_a to q_b, at most max_step apart, both ends."""
    delta = turn(q_a, q_b)
    count = max(1, int(np.ceil(np.linalg.norm(delta) / max_step)))
    t = np.linspace(0.0, 1.0, count + 1)[:, None]
    return wrap(np.asarray(q_a, dtype=float) + t * delta)


def arm_points(q, lengths):
    """Elbow and tip of the arm at configurations q (..., 2): two arrays (..., 2)."""
    q = np.asarray(q, dtype=float)
    l1, l2 = (float(v) for v in lengths)
    q1, q12 = q[..., 0], q[..., 0] + q[..., 1]
    elbow = l1 * np.stack([np.cos(q1), np.sin(q1)], axis=-1)
    tip = elbow + l2 * np.stack([np.cos(q12), np.sin(q12)], axis=-1)
    return elbow, tip


def clearance(q, lengths, circles):
    """The arm's clearance (m) at each configuration of q (..., 2); negative: penetration."""
    return Scene(lengths, circles).clearance(q)


def cell_centres(n):
    return -np.pi + (np.arange(n) + 0.5) * TWO_PI / n


_GRIDS = Memo(16)   # (lengths, circles, n, margin) -> free grid: see free_grid


def free_grid(lengths, circles, n, margin):
    """(n, n) bool, row i = q1, column j = q2: True where the clearance is at least margin.

    A scene's grid is computed once per grading process (the 16 most recent are kept): public
    scenes, their checks and their pictures ask for the same grids for every submission."""
    key = (np.asarray(lengths, dtype=float).tobytes(), np.asarray(circles, dtype=float).tobytes(), int(n),
           float(margin))
    return _GRIDS.get(key, lambda: _free_grid(lengths, circles, n, margin)).copy()


def _free_grid(lengths, circles, n, margin):
    c = cell_centres(n)
    q = np.stack(np.meshgrid(c, c, indexing="ij"), axis=-1)
    return clearance(q, lengths, circles) >= margin


def safe_margin(lengths, n, slack=0.02):
    """A clearance that keeps the straight move between neighbouring free cells collision free."""
    l1, l2 = (float(v) for v in lengths)
    return (l1 + l2) * TWO_PI / n + slack


def cell_of(q, n):
    """The grid cell (i, j) holding configuration q."""
    index = np.floor((wrap(q) + np.pi) / TWO_PI * n).astype(int) % n
    return int(index[0]), int(index[1])


def _neighbours(cell, shape, wrap_around):
    n1, n2 = shape
    i, j = cell
    for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
        if wrap_around:
            yield a % n1, b % n2
        elif 0 <= a < n1 and 0 <= b < n2:
            yield a, b


def components(free, wrap_around=True):
    """Labels of the 4-connected components of the free cells (-1 for occupied), by BFS."""
    # nested lists, not numpy scalar indexing: the search visits every free cell
    cells, marks = np.asarray(free, dtype=bool).tolist(), np.full(free.shape, -1, dtype=int).tolist()
    label = 0
    for i, j in zip(*np.nonzero(free)):
        if marks[i][j] >= 0:
            continue
        marks[i][j] = label
        queue = deque([(int(i), int(j))])
        while queue:
            for a, b in _neighbours(queue.popleft(), free.shape, wrap_around):
                if cells[a][b] and marks[a][b] < 0:
                    marks[a][b] = label
                    queue.append((a, b))
        label += 1
    return np.array(marks, dtype=int).reshape(free.shape)


def connected(labels, q_a, q_b):
    """True when both configurations' cells are free and in the same component."""
    n = labels.shape[0]
    a, b = labels[cell_of(q_a, n)], labels[cell_of(q_b, n)]
    return bool(a >= 0 and a == b)


def reaches(free, q_a, q_b, wrap_around=True):
    """True when the cells of q_a and q_b are free and 4-connected: a flood fill from q_a's
    cell, a whole front of cells per numpy step (a BFS cell by cell would be slow)."""
    n = free.shape[0]
    start, goal = cell_of(q_a, n), cell_of(q_b, n)
    if not (free[start] and free[goal]):
        return False
    seen = np.zeros_like(free, dtype=bool)
    seen[start] = True
    while not seen[goal]:
        grown = seen.copy()
        if wrap_around:
            grown |= np.roll(seen, 1, 0) | np.roll(seen, -1, 0) | np.roll(seen, 1, 1) | np.roll(seen, -1, 1)
        else:
            grown[1:] |= seen[:-1]
            grown[:-1] |= seen[1:]
            grown[:, 1:] |= seen[:, :-1]
            grown[:, :-1] |= seen[:, 1:]
        grown &= free
        if np.array_equal(grown, seen):
            return False
        seen = grown
    return True


def cspace_image(lengths, circles):
    """The C-obstacles at the feedback pictures' resolution: (IMAGE_CELLS, IMAGE_CELLS) bool."""
    return ~free_grid(lengths, circles, IMAGE_CELLS, 0.0)


def scene(lengths, circles):
    """A Scene whose picture is drawn when first shown."""
    return Scene(lengths, circles, partial(cspace_image, np.asarray(lengths, dtype=float),
                                           np.asarray(circles, dtype=float).reshape(-1, 3)))


# --- the torus pieces: cases and answers ----------------------------------------------------
def angle_cases(pairs):
    """(q_from, q_to) pairs with their answers: the cases check_angles takes."""
    return [dict(q_from=a, q_to=b, turn=turn(a, b), distance=float(np.linalg.norm(turn(a, b)))) for a, b in pairs]


FIXED_PAIRS = [((3.0, 0.0), (-3.0, 0.5)), ((-3.1, 3.1), (3.1, -3.1)), ((0.5, -2.9), (0.2, 2.8)),
               ((1.0, 1.0), (1.0, 1.0)),
               # half turns, exactly: wrapped to (-pi, pi] both are +pi (a [-pi, pi) wrap gives -pi)
               ((0.0, 0.0), (np.pi, -np.pi)), ((-np.pi, np.pi), (0.0, 0.0)),
               ((3.0, -2.0), (-3.0, 2.0))]   # whole numbers: they go as ints


def seam_pairs(rng, count):
    """Pairs whose shortest turn crosses q1 = pi, q2 = pi or both, and a few that do not: the
    FIXED_PAIRS first, then random ones up to count."""
    pairs = list(FIXED_PAIRS)
    while len(pairs) < count:
        a = rng.uniform(-np.pi, np.pi, 2)
        shift = rng.uniform(-1.2, 1.2, 2) + (np.pi * rng.choice([-1, 1], 2) if rng.random() < 0.7 else 0)
        pairs.append((a, wrap(a + shift)))
    return pairs


def nearest_cases(rng, count, across_seam=0.75, seam_count=None):
    """(tree (n, 2), query) with the nearest node on the torus and every node's distance: most
    queries sit near a seam with their nearest node just across it, where the distance on the
    square would pick another node. seam_count: exactly that many such queries and the rest
    where the square and the torus agree (a fixed mix, so that a hidden score does not hang on
    the draw); None: each query across a seam with probability across_seam."""
    cases = []
    while len(cases) < count:
        tree = rng.uniform(-np.pi, np.pi, (int(rng.integers(20, 60)), 2))
        query = rng.uniform(-np.pi, np.pi, 2)
        seam = rng.random() < across_seam if seam_count is None else len(cases) < seam_count
        if seam:
            axis = int(rng.integers(2))
            query[axis] = rng.choice([-1, 1]) * rng.uniform(np.pi - 0.15, np.pi)
            neighbour = query.copy()
            neighbour[axis] = wrap(query[axis] + np.sign(query[axis]) * rng.uniform(0.1, 0.25))
            neighbour[1 - axis] = wrap(query[1 - axis] + rng.uniform(-0.1, 0.1))
            tree[int(rng.integers(len(tree)))] = neighbour
        distances = torus_distance(tree, query)
        best, second = np.sort(distances)[:2]
        if second - best <= 1e-3:   # near-ties: no one right answer
            continue
        on_square = int(np.argmin(np.linalg.norm(tree - query, axis=1)))
        if seam_count is not None and (on_square == int(np.argmin(distances))) == seam:
            continue
        cases.append(dict(tree=tree, query=query, nearest=int(np.argmin(distances)), distances=distances))
    return cases


def expected_steer(a, b, step):
    delta = turn(a, b)
    distance = np.linalg.norm(delta)
    if distance <= step:
        return wrap(b)
    return wrap(np.asarray(a, dtype=float) + delta * step / distance)


def steer_cases(rng, count, alternate=False):
    """(q_from, q_to, step_size) with the step and the distance to the target: far targets,
    near ones (steer must stop on them), across seams. The random targets are near with
    probability 0.4, or, alternate, near and far in turn (a fixed mix for hidden scores)."""
    cases = [((0.0, 0.0), (1.0, 0.5), 0.2), ((0.0, 0.0), (0.1, -0.05), 0.2), ((3.0, -3.0), (-3.0, 3.0), 0.2),
             ((3.1, 0.0), (-3.1, 0.05), 0.3), ((-1.0, 2.0), (-1.0, 2.0), 0.2), ((2.9, 2.9), (-2.0, -2.5), 0.5),
             ((3.0, 0.5), (-np.pi, 0.4), 0.3),   # a near target at q1 = -pi: steer returns +pi
             ((3.0, 0.0), (-3.0, 1.0), 0.5)]     # whole numbers, sent as ints
    while len(cases) < count:
        a = rng.uniform(-np.pi, np.pi, 2)
        step = rng.uniform(0.1, 0.4)
        near = len(cases) % 2 == 0 if alternate else rng.random() < 0.4
        reach = step * (rng.uniform(0.3, 0.95) if near else rng.uniform(1.5, 8.0))
        direction = rng.normal(size=2)
        cases.append((a, wrap(a + reach * direction / np.linalg.norm(direction)), step))
    return [dict(q_from=a, q_to=b, step_size=step, steered=expected_steer(a, b, step),
                 distance=float(torus_distance(a, b))) for a, b, step in cases]


# --- collisions: cases and answers ---------------------------------------------------------
CLEAR = 0.01                  # m: configurations and edges the grader asks about are this clear
BLOCKED_STRETCH = 0.06        # rad: blocked edges are blocked over at least this long a stretch


def agreed(world, scene, candidates):
    """The (q, free) candidates whose answer is clear by CLEAR in the grader's geometry and the
    same in pybullet, as the cases check_configurations takes."""
    qs = np.array([q for q, _ in candidates]).reshape(-1, 2)
    exact = scene.clearance(qs)
    bullet = bullet_clearance(world, scene, qs)
    return [dict(scene=scene, q=q, free=free, clearance=float(e)) for (q, free), e, b in zip(candidates, exact, bullet)
            if abs(e) >= CLEAR and (e > 0) == free and (b > 0) == free]


def configuration_cases(world, rng, scenes, per_scene):
    """Random configurations, half free and half in collision, per scene."""
    cases = []
    for s in scenes:
        qs = rng.uniform(-np.pi, np.pi, (200, 2))
        exact = s.clearance(qs)
        free = [(q, True) for q, e in zip(qs, exact) if e >= CLEAR][:per_scene // 2]
        hit = [(q, False) for q, e in zip(qs, exact) if e <= -CLEAR][:per_scene - per_scene // 2]
        cases += agreed(world, s, free + hit)
    return cases


def mid_link_scene():
    """Two small circles, each touching only the middle of a link at one configuration, far
    from the joints and the tip (a check of those points alone misses them), and a free one:
    (scene, [(q, free)])."""
    lengths = np.array([0.8, 0.6])
    through_link1, through_link2, free = np.array([0.0, 1.2]), np.array([1.5, 1.0]), np.array([-1.0, 0.5])
    middle1 = arm_points(through_link1, lengths)[0] / 2
    middle2 = np.mean(arm_points(through_link2, lengths), axis=0)
    circles = np.array([[*middle1, 0.05], [*middle2, 0.05]])
    return scene(lengths, circles), [(through_link1, False), (through_link2, False), (free, True)]


def edge_truth(q_a, q_b, s, short_way=True):
    """(min clearance along the edge, blocked stretch in rad, end clearances) at GRADER_STEP."""
    if short_way:
        dense = edge_configurations(q_a, q_b, GRADER_STEP)
    else:  # the straight line on the square, as if angles did not wrap
        a, b = np.asarray(q_a, dtype=float), np.asarray(q_b, dtype=float)
        count = max(1, int(np.ceil(np.linalg.norm(b - a) / GRADER_STEP)))
        dense = a + np.linspace(0, 1, count + 1)[:, None] * (b - a)
    c = s.clearance(dense)
    spacing = np.linalg.norm(turn(dense[0], dense[1])) if len(dense) > 1 else 0.0
    return float(c.min()), float(np.sum(c < -CLEAR) * spacing), (float(c[0]), float(c[-1]))


def edge_cases(rng, scenes, free_count, blocked_count, seam_count, seam_free=None):
    """Edges with their answers, the cases check_edges takes: free edges; edges with free ends
    blocked in the middle; seam edges, whose short way and the line on the square disagree
    (seam_free: only those whose short way is free, or blocked; None: either)."""
    cases = []
    for s in scenes:
        quota = {"free": free_count, "blocked": blocked_count, "seam": seam_count}
        for _ in range(3000):
            if not any(quota.values()):
                break
            a = rng.uniform(-np.pi, np.pi, 2)
            seam = quota["seam"] > 0 and rng.random() < 0.5
            if seam:
                a[0] = rng.choice([-1, 1]) * rng.uniform(np.pi - 0.4, np.pi)
                b = wrap(a + np.array([np.sign(a[0]) * rng.uniform(0.3, 0.8), rng.uniform(-0.3, 0.3)]))
            else:
                direction = rng.normal(size=2)
                b = wrap(a + rng.uniform(0.2, 0.8) * direction / np.linalg.norm(direction))
            low, stretch, ends = edge_truth(a, b, s)
            if min(ends) < 2 * CLEAR:
                continue
            free = low >= CLEAR
            if not free and stretch < BLOCKED_STRETCH:
                continue   # grazing edges: a fair checker may answer either way
            if seam:
                box_low, box_stretch, _ = edge_truth(a, b, s, short_way=False)
                box_free = box_low >= CLEAR
                if box_free == free or (not box_free and box_stretch < BLOCKED_STRETCH):
                    continue
                if seam_free is not None and free != seam_free:
                    continue
                quota["seam"] -= 1
            elif quota["free" if free else "blocked"] > 0:
                quota["free" if free else "blocked"] -= 1
            else:
                continue
            cases.append(dict(scene=s, q_a=a, q_b=b, free=free, lowest=low, stretch=stretch))
    return cases


NEEDLE_BEARING, NEEDLE_DISTANCE, NEEDLE_HALF_WIDTH = 0.7, 0.6, 0.006   # rad, m, rad


def needle_edge():
    """(scene, edge case) for an edge blocked over only 2 * NEEDLE_HALF_WIDTH = 0.012 rad: a
    needle on link 1's line at NEEDLE_BEARING, the edge a 0.19 rad turn of joint 1 across it.
    Asked with resolution = 0.01, configurations at most 0.01 apart land on the blocked
    stretch; at the default 0.02 (ten pieces of 0.019 rad) the nearest is 0.0095 rad from the
    needle's bearing, past it: a check that ignores resolution calls the edge free."""
    radius = NEEDLE_DISTANCE * np.sin(NEEDLE_HALF_WIDTH)
    circles = [(NEEDLE_DISTANCE * np.cos(NEEDLE_BEARING), NEEDLE_DISTANCE * np.sin(NEEDLE_BEARING), radius)]
    s = scene((0.8, 0.6), circles)
    q_a = np.array([NEEDLE_BEARING - 0.0665, 1.5])
    q_b = q_a + np.array([0.19, 0.0])
    return s, needle_case(s, q_a, q_b, resolution=0.01)


def needle_case(s, q_a, q_b, resolution=None, blocked_end=None):
    """An edge case on the needle's scene, its blocked stretch measured finely (resolution
    None: asked with the default)."""
    dense = edge_configurations(q_a, q_b, GRADER_STEP / 10)
    c = s.clearance(dense)
    stretch = float(np.sum(c < 0) * np.linalg.norm(turn(dense[0], dense[1])))
    return dict(scene=s, q_a=q_a, q_b=q_b, free=bool(c.min() >= 0), lowest=float(c.min()), stretch=stretch,
                resolution=resolution, blocked_end=blocked_end)


def needle_end_edges(s):
    """Edges of 0.19 rad (ten pieces at the default resolution) that only their last, or only
    their first, configuration shows blocked: they end (start) with link 1 on the needle, and
    the blocked stretch, 0.006 rad, is shorter than a piece. A check that leaves out an end of
    the edge (range(k) or range(1, k + 1) where the contract says i = 0..k) calls them free."""
    on_needle = np.array([NEEDLE_BEARING, 1.5])
    away = np.array([0.19, 0.0])
    return [needle_case(s, on_needle - away, on_needle, blocked_end="last"),
            needle_case(s, on_needle, on_needle + away, blocked_end="first")]


# --- planning problems ------------------------------------------------------------------
GRID = 128                # cells per axis of the solvability grid
BAND_SHARE = 0.5          # a thin pillar's band across q1 is at most this share of a step wide


def problem(s, start, goal, label, **extra):
    return Problem(s, wrap(start), wrap(goal), label, **extra)


def labels(p, margin, wrap_around=True, n=GRID):
    free = free_grid(p.lengths, p.circles, n, margin)
    return components(free, wrap_around)


def solvable(p):
    margin = safe_margin(p.lengths, GRID)
    return connected(labels(p, margin), p.start, p.goal)


def only_round_the_back(p):
    """Connected on the torus with a safe margin, disconnected on the cut square even with none."""
    return solvable(p) and not connected(labels(p, 0.0, wrap_around=False), p.start, p.goal)


def unsolvable(p):
    """Start and goal free, but in different components of the torus grid with no margin."""
    free_ends = all(clearance(q, p.lengths, p.circles) > 0 for q in (p.start, p.goal))
    return free_ends and not connected(labels(p, 0.0), p.start, p.goal)


PILLARS_LENGTHS = (0.8, 0.6)
PILLARS = [(1.05, 0.3, 0.14), (-0.4, 1.0, 0.15), (0.3, -1.1, 0.13), (-1.0, -0.5, 0.12)]
CLUTTER_LENGTHS = (0.7, 0.7)
CLUTTER = [(0.45, 0.0, 0.1), (0.3, 1.0, 0.15), (-1.0, 0.6, 0.13), (-0.7, -0.9, 0.1), (0.9, -0.8, 0.15)]
WALLS = [(0.45 * np.cos(a), 0.45 * np.sin(a), 0.1) for a in (0.4, 2.4)]


def round_the_back(rotation=0.0, lengths=(0.9, 0.6), spread=1.1, q2=(0.7, -0.5)):
    """A pillar that link 1 cannot pass, with start and goal on either side of it: the only way
    is to turn joint 1 the long way round, through q1 = +-pi (when rotation is near 0)."""
    l1 = float(lengths[0])
    c, s = np.cos(rotation), np.sin(rotation)
    pillar = (0.6 * l1 * c, 0.6 * l1 * s, 0.12)
    far = (-1.3 * l1 * s, 1.3 * l1 * c, 0.1)   # beside the way round: link 2 must mind it
    return problem(scene(lengths, [pillar, far]), (rotation - spread, q2[0]), (rotation + spread, q2[1]),
                   "the way round the back (joint 1 through pi)")


def tip_at(point, lengths):
    """The configuration (elbow down) that puts the arm's tip at point: law of cosines."""
    x, y = point
    l1, l2 = lengths
    q2 = np.arccos(np.clip((x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0))
    return np.array([np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2)), q2])


def public_scenes():
    """The public scenes by name: what expected.json records (with their pictures)."""
    return {"pillars": scene(PILLARS_LENGTHS, PILLARS), "clutter": scene(CLUTTER_LENGTHS, CLUTTER),
            "one pillar": scene(PILLARS_LENGTHS, PILLARS[:1]), "walls": scene((0.8, 0.6), WALLS)}


def public_problems(scenes):
    """Solvable problems on two fixed scenes whose straight edge is blocked; one needs a small
    step, one takes long steps across the seam."""
    pillars, clutter = scenes["pillars"], scenes["clutter"]
    return [
        problem(pillars, (-0.8, 0.0), (1.0, 0.0), "pillars, round a C-obstacle"),
        problem(pillars, (-2.0, 0.5), (2.6, -0.6), "pillars, the short way through q1 = pi"),
        problem(clutter, (0.7, -1.5), (2.0, -0.2), "clutter, small steps", step_size=0.12),
        problem(clutter, (1.0, 2.0), (-2.0, -1.6), "clutter, long steps round the back", step_size=0.3),
    ]


def round_the_back_problems():
    return [round_the_back(), round_the_back(0.6, (0.8, 0.6), 1.0, (0.3, -1.0))]


def control_problem(scenes):
    """Solvable, and answered by any working RRT in a few dozen iterations: one pillar blocks
    the straight turn from start to goal, no seam needed. rrt_reports_no_path's proof that the
    planner finds paths at all (an rrt() that always returns nothing must not score there)."""
    return problem(scenes["one pillar"], (1.5, 0.3), (-1.1, -0.4), "one pillar in the way", step_size=0.25)


def failure_problems(scenes):
    """Problems with no answer: the goal in collision, the start in collision, the goal walled off."""
    inside_pillar = tip_at(PILLARS[0][:2], PILLARS_LENGTHS)
    return [
        problem(scenes["pillars"], (-0.8, 0.0), inside_pillar, "goal in collision"),
        problem(scenes["pillars"], inside_pillar, (-0.8, 0.0), "start in collision"),
        problem(scenes["walls"], (1.4, 0.5), (-1.5, 0.5), "goal walled off", max_iterations=600),
        problem(scenes["pillars"], (-0.8, 0.0), (1.0, 0.0), "max_iterations = 0: no tree grows",
                max_iterations=0),
    ]


GOAL_BIAS_BUDGET = 2   # iterations beyond the ceil(distance / step_size) that steering straight needs


def goal_bias_problem(scenes):
    """goal_bias = 1: every sample is the goal, so the tree steers straight at it and gets there
    in ceil(distance / step_size) iterations; the budget allows GOAL_BIAS_BUDGET more. An RRT
    that samples with another bias wanders and runs out of iterations."""
    start, goal, step = np.array([-2.0, -0.5]), np.array([-0.5, 0.5]), 0.2
    budget = int(np.ceil(torus_distance(start, goal) / step)) + GOAL_BIAS_BUDGET
    return problem(scenes["one pillar"], start, goal, "goal_bias = 1: straight at the goal", step_size=step,
                   max_iterations=budget, options={"goal_bias": 1.0})


# --- random scenes and problems (hidden scenarios) ---------------------------------------
def random_scene(rng, count_range=(2, 5)):
    """Pillars that only link 2 reaches, and sometimes one that link 1 reaches too (it becomes
    a wall across every q2: two of them would cut the torus in two)."""
    lengths = np.array([rng.uniform(0.6, 1.0), rng.uniform(0.4, 0.8)])
    l1, reach = float(lengths[0]), float(lengths.sum())
    circles = []
    for k in range(int(rng.integers(*count_range))):
        r = rng.uniform(0.08, 0.16)
        near = k == 0 and rng.random() < 0.5
        distance = rng.uniform(r + 0.25, l1 - r) if near else rng.uniform(l1 + r + 0.05, reach - 0.05)
        bearing = rng.uniform(-np.pi, np.pi)
        circles.append((distance * np.cos(bearing), distance * np.sin(bearing), r))
    return scene(lengths, np.array(circles))


def band_problem(rng, label, clutter=(1, 4), tries=200):
    """A thin pillar that link 1 cannot pass stands between start and goal, and q1 = +-pi lies
    on the far side: its C-obstacle is a band across every q2, at most BAND_SHARE of a step
    wide, so the only way is the long way round, through the seam, past pillars that only link
    2 reaches. The outcome hangs on the planner, not on its luck: an RRT whose edges are free
    by their ends alone jumps the band whatever its seed (and whatever case it draws), a right
    one goes round."""
    for _ in range(tries):
        l1, l2 = rng.uniform(0.75, 1.0), rng.uniform(0.4, 0.7)
        r = rng.uniform(0.05, 0.055)
        d = rng.uniform(0.75 * l1, l1 - r - 0.02)
        step = float(rng.uniform(0.2, 0.3))
        if 2 * np.arcsin(r / d) > BAND_SHARE * step:
            continue
        bearing = rng.uniform(-0.8, 0.8)
        circles = [(d * np.cos(bearing), d * np.sin(bearing), r)]
        for _ in range(int(rng.integers(*clutter))):
            radius = rng.uniform(0.08, 0.14)
            distance = rng.uniform(l1 + radius + 0.05, l1 + l2 - 0.05)
            angle = rng.uniform(-np.pi, np.pi)
            circles.append((distance * np.cos(angle), distance * np.sin(angle), radius))
        s = scene((l1, l2), circles)
        margin = safe_margin(s.lengths, GRID)
        free = free_grid(s.lengths, s.circles, GRID, margin)
        for _ in range(20):
            start = np.array([bearing - rng.uniform(0.35, 1.3), rng.uniform(-np.pi, np.pi)])
            goal = np.array([bearing + rng.uniform(0.35, 1.3), rng.uniform(-np.pi, np.pi)])
            if min(s.clearance(start), s.clearance(goal)) >= margin and reaches(free, start, goal):
                return problem(s, start, goal, label, step_size=step)
    raise RuntimeError("could not draw a problem round a thin pillar")


# --- expected.json ----------------------------------------------------------------------
def _plain(value, names):
    """JSON-ready: arrays and tuples as lists, numpy scalars as numbers, scenes by name."""
    if isinstance(value, Scene):
        return names[id(value)]
    if isinstance(value, Problem):
        return _plain(dict(scene=value.scene, start=value.start, goal=value.goal, label=value.label,
                           step_size=value.step_size, max_iterations=value.max_iterations,
                           options=value.options), names)
    if isinstance(value, dict):
        return {str(k): _plain(v, names) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(v, names) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    return value


def expected():
    """The public scenarios' scenes, cases and answers, drawn with the public seeds."""
    from sim.world import shared_world

    def rng(scenario):
        return np.random.default_rng(public_seed(LAB, scenario))

    world = shared_world()
    scenes = public_scenes()
    mid_link, special = mid_link_scene()
    round_back = round_the_back_problems()
    # the public face of the hidden band problems: an RRT that checks only its new nodes
    # jumps the thin pillar's band, so `robograde check` already shows that bug
    thin_pillar = band_problem(rng("rrt_goes_round_the_back"), "round the back past a thin pillar")
    needle_scene, needle = needle_edge()
    scenes.update({"mid-link": mid_link, "round the back 1": round_back[0].scene,
                   "round the back 2": round_back[1].scene, "thin pillar": thin_pillar.scene,
                   "needle": needle_scene})
    names = {id(s): name for name, s in scenes.items()}
    pair = [scenes["pillars"], scenes["clutter"]]
    data = {
        "scenes": {name: dict(lengths=s.lengths, circles=s.circles, image=pack_image(s.cspace_image()))
                   for name, s in scenes.items()},
        "angles_wrap_around": angle_cases(seam_pairs(rng("angles_wrap_around"), 12)),
        "nearest_uses_the_torus": nearest_cases(rng("nearest_uses_the_torus"), 8),
        "steer_moves_one_step": steer_cases(rng("steer_moves_one_step"), 14),
        "collision_free_matches_pybullet": (configuration_cases(world, rng("collision_free_matches_pybullet"), pair, 12)
                                            + agreed(world, mid_link, special)),
        "collision_free_segment_checks_the_whole_edge": edge_cases(
            rng("collision_free_segment_checks_the_whole_edge"), pair, 4, 4, 2) + [needle] + needle_end_edges(needle_scene),
        "rrt_finds_collision_free_paths": public_problems(scenes) + [goal_bias_problem(scenes)],
        "rrt_goes_round_the_back": round_back + [thin_pillar],
        "rrt_reports_no_path": dict(failures=failure_problems(scenes), control=control_problem(scenes)),
    }
    return _plain(data, names)
