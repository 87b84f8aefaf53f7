"""Grader-side answers of lab trajopt: never shipped (`release --bundle` refuses this file).

The handout's formulas, written independently of the reference, answer the formula cases: the
public ones once, at release time, into expected.json (expected(); the public scenarios only
read that file), the hidden ones while grading (hidden.py builds its random cases here). Beside
each answer a case records the values of the typical wrong variants the hints name.

Also grader-side: the descent (the recorded first steps, and the screening of hidden problems)
and the shortest path that keeps the margin (the bound of "no longer than needed").
"""
import math

import numpy as np

from .problems import (CLUTTER, DEAD_CENTRE, DEFAULTS, ONE_CYLINDER, PARAMS, ROBOT_RADIUS, START_NEAR,
                       TWO_CYLINDERS)


# --- the formulas -----------------------------------------------------------------------------
def _points(xi):
    return np.asarray(xi, dtype=float).reshape(-1, 2)


def _circles(obstacles):
    array = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    return array[:, :2], array[:, 2]


def signed_distances(xi, obstacles, robot_radius):
    """(waypoints, obstacles) distances from the robot's disc to each cylinder, and the unit
    vectors from each centre to each waypoint."""
    centres, radii = _circles(obstacles)
    offset = _points(xi)[:, None, :] - centres[None, :, :]
    distance = np.sqrt(np.sum(offset ** 2, axis=2))
    with np.errstate(invalid="ignore", divide="ignore"):
        normal = np.where(distance[..., None] > 0, offset / distance[..., None], 0.0)
    return distance - radii[None, :] - robot_radius, normal


def cost_of(d, epsilon):
    """CHOMP's c(d): -d + eps/2 inside, (d - eps)^2 / (2 eps) in the margin, 0 beyond."""
    d = np.asarray(d, dtype=float)
    return np.where(d < 0, epsilon / 2 - d, np.where(d <= epsilon, (epsilon - d) ** 2 / (2 * epsilon), 0.0))


def slope_of(d, epsilon):
    d = np.asarray(d, dtype=float)
    return np.where(d < 0, -1.0, np.where(d <= epsilon, (d - epsilon) / epsilon, 0.0))


def smooth_cost(xi):
    steps = np.diff(_points(xi), axis=0)
    return 0.5 * float(np.einsum("ij,ij->", steps, steps))


def smooth_gradient(xi):
    """A X + b in the matrix form of the handout, laid out in the trajectory's rows."""
    points = _points(xi)
    n = len(points) - 2
    gradient = np.zeros_like(points)
    if n > 0:
        a = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
        b = np.zeros((n, 2))
        b[0] -= points[0]
        b[-1] -= points[-1]
        gradient[1:-1] = a @ points[1:-1] + b
    return gradient


def obs_cost(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    if len(obstacles) == 0:
        return 0.0
    d, _ = signed_distances(xi, obstacles, robot_radius)
    return float(np.sum(cost_of(d, epsilon)))


def obs_gradient(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS, end_rows=False):
    """end_rows: also the endpoints' rows (a wrong variant: they are not variables)."""
    gradient = np.zeros_like(_points(xi))
    if len(obstacles):
        d, normal = signed_distances(xi, obstacles, robot_radius)
        gradient = np.sum(slope_of(d, epsilon)[..., None] * normal, axis=1)
    if not end_rows:
        gradient[0] = gradient[-1] = 0.0
    return gradient


def total(xi, obstacles, params):
    return smooth_cost(xi) + params["weight"] * obs_cost(xi, obstacles, params["epsilon"], params["robot_radius"])


def total_gradient(xi, obstacles, params):
    return smooth_gradient(xi) + params["weight"] * obs_gradient(xi, obstacles, params["epsilon"],
                                                                 params["robot_radius"])


def forward_differences(xi, obstacles, params, delta, central=False):
    points = _points(xi)
    gradient = np.zeros_like(points)
    base = total(points, obstacles, params)
    for i in range(1, len(points) - 1):
        for k in range(2):
            ahead, behind = points.copy(), points.copy()
            ahead[i, k] += delta
            behind[i, k] -= delta
            gradient[i, k] = ((total(ahead, obstacles, params) - total(behind, obstacles, params)) / (2 * delta)
                              if central else (total(ahead, obstacles, params) - base) / delta)
    return gradient


def segment_distances(xi, centre):
    """Distance from `centre` to each segment of the polyline."""
    points = _points(xi)
    a, b = points[:-1], points[1:]
    ab = b - a
    length2 = np.sum(ab ** 2, axis=1)
    t = np.clip(np.sum((np.asarray(centre, float) - a) * ab, axis=1) / np.where(length2 > 0, length2, 1.0), 0, 1)
    return np.linalg.norm(a + t[:, None] * ab - centre, axis=1)


def collides(xi, obstacles, robot_radius, waypoints_only=False):
    points = _points(xi)
    for cx, cy, r in np.asarray(obstacles, dtype=float).reshape(-1, 3):
        gaps = (np.linalg.norm(points - [cx, cy], axis=1) if waypoints_only
                else segment_distances(points, (cx, cy)))
        if np.min(gaps) < r + robot_radius:
            return True
    return False


def descend(xi0, obstacles, params, step_size, tolerance, max_iterations):
    """The handout's fixed-step descent: (xi, status, history)."""
    xi = _points(xi0).copy()
    history = [total(xi, obstacles, params)]
    steps = 0
    while True:
        gradient = total_gradient(xi, obstacles, params)
        if np.linalg.norm(gradient) <= tolerance:
            return xi, "converged", history
        if steps == max_iterations:
            return xi, "max_iterations", history
        xi = xi - step_size * gradient
        steps += 1
        history.append(total(xi, obstacles, params))


def line(start, goal, n):
    t = np.linspace(0.0, 1.0, n + 2)[:, None]
    return np.asarray(start, float) + t * (np.asarray(goal, float) - np.asarray(start, float))


def curvature_bound(obstacles, params):
    """An upper bound of U's curvature: 4 from the smoothness, weight/epsilon per obstacle whose
    margin a point can be in at once."""
    return 4.0 + params["weight"] / params["epsilon"] * _overlaps(obstacles, params)


def _overlaps(obstacles, params):
    """The most obstacles whose grown margins (r + R + eps) share a point, by pairs (an upper bound)."""
    circles = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    reach = circles[:, 2] + params["robot_radius"] + params["epsilon"]
    most = 1 if len(circles) else 0
    for i in range(len(circles)):
        near = np.linalg.norm(circles[:, :2] - circles[i, :2], axis=1) < reach + reach[i]
        most = max(most, int(np.sum(near)))
    return most


# --- wrong variants, for the hints (never for the score) ---------------------------------------
def _variant_cost(xi, obstacles, epsilon, robot_radius, kind):
    points = _points(xi)
    if len(obstacles) == 0:
        return 0.0
    d, _ = signed_distances(points, obstacles, robot_radius)
    if kind == "point_robot":
        d = d + robot_radius
    elif kind == "centre_distance":
        d = d + _circles(obstacles)[1][None, :]
    if kind == "no_margin":
        c = np.where(d < 0, -d, 0.0)
    elif kind == "inside_only":
        c = np.where(d < 0, -d + epsilon / 2, 0.0)
    elif kind == "hinge":
        c = np.where(d < epsilon, epsilon - d, 0.0)
    elif kind == "parabola_inside":
        c = np.where(d <= epsilon, (epsilon - d) ** 2 / (2 * epsilon), 0.0)
    else:
        c = cost_of(d, epsilon)
    if kind == "nearest_only":
        c = c[np.arange(len(points)), np.argmin(d, axis=1)][:, None]
    elif kind == "first_only":
        c = c[:, :1]
    if kind == "interior_only":
        c = c[1:-1]
    return float(np.sum(c))


def _variant_gradient(xi, obstacles, epsilon, robot_radius, kind):
    points = _points(xi)
    gradient = np.zeros_like(points)
    if len(obstacles):
        d, normal = signed_distances(points, obstacles, robot_radius)
        if kind == "point_robot":
            d = d + robot_radius
        elif kind == "centre_distance":
            d = d + _circles(obstacles)[1][None, :]
        if kind == "no_margin":
            s = np.where(d < 0, -1.0, 0.0)
        elif kind == "hinge":
            s = np.where(d < epsilon, -1.0, 0.0)
        elif kind == "parabola_inside":
            s = np.where(d <= epsilon, (d - epsilon) / epsilon, 0.0)
        else:
            s = slope_of(d, epsilon)
        if kind == "nearest_only":
            keep = np.zeros_like(s)
            keep[np.arange(len(points)), np.argmin(d, axis=1)] = 1.0
            s = s * keep
        elif kind == "first_only":
            s = s * (np.arange(s.shape[1]) == 0)[None, :]
        gradient = np.sum(s[..., None] * normal, axis=1)
    if kind != "end_rows":
        gradient[0] = gradient[-1] = 0.0
    return gradient


OBSTACLE_VARIANTS = ("point_robot", "centre_distance", "no_margin", "hinge", "parabola_inside", "nearest_only",
                     "first_only")


def obstacle_variants(xi, obstacles, epsilon, robot_radius, cost):
    """{variant: value} of the wrong readings a hint can name (cost or gradient)."""
    compute = _variant_cost if cost else _variant_gradient
    kinds = OBSTACLE_VARIANTS + (("interior_only", "inside_only") if cost else ("end_rows",))
    out = {kind: _plain(compute(xi, obstacles, epsilon, robot_radius, kind)) for kind in kinds}
    if robot_radius != ROBOT_RADIUS:
        out["default_radius"] = _plain(compute(xi, obstacles, epsilon, ROBOT_RADIUS, "right"))
    if epsilon != PARAMS["epsilon"]:
        out["default_epsilon"] = _plain(compute(xi, obstacles, PARAMS["epsilon"], robot_radius, "right"))
    return out


def smoothness_variants(xi):
    points = _points(xi)
    steps = np.diff(points, axis=0)
    full = smooth_gradient(points)
    no_boundary = full.copy()
    if len(points) > 2:
        no_boundary[1] += points[0]
        no_boundary[-2] += points[-1]
    end_rows = full.copy()
    end_rows[0], end_rows[-1] = points[0] - points[1], points[-1] - points[-2]
    return {"cost": {"no_half": float(np.sum(steps ** 2)),
                     "interior_only": 0.5 * float(np.sum(steps[1:-1] ** 2)),
                     "lengths": float(np.sum(np.linalg.norm(steps, axis=1)))},
            "gradient": {"no_boundary": _plain(no_boundary), "end_rows": _plain(end_rows),
                         "doubled": _plain(2 * full)}}


def objective_variants(xi, obstacles, params):
    p = dict(params)
    out = {"weight_ignored": {**p, "weight": 1.0}, "default_weight": {**p, "weight": PARAMS["weight"]},
           "default_epsilon": {**p, "epsilon": PARAMS["epsilon"]},
           "default_radius": {**p, "robot_radius": ROBOT_RADIUS}}
    values = {}
    for kind, q in out.items():
        if q == p:
            continue
        values[kind] = {"value": total(xi, obstacles, q), "gradient": _plain(total_gradient(xi, obstacles, q))}
    values["smoothness_only"] = {"value": smooth_cost(xi), "gradient": _plain(smooth_gradient(xi))}
    return values


def _plain(array):
    return np.asarray(array, dtype=float).tolist()


# --- cases as plain data ------------------------------------------------------------------------
def in_form(values, form):
    """Recorded values and how the scenario hands them over ("list", "tuple", "array" or
    "int_array", whose values must be whole numbers)."""
    array = np.asarray(values, dtype=float)
    if form == "int_array":
        assert np.all(array == np.round(array)), "an int_array case needs whole numbers"
    return {"values": array.tolist(), "form": form}


def straight_case(start, goal, n, form):
    return {"start": in_form(start, form), "goal": in_form(goal, form), "n_waypoints": int(n),
            "expected": _plain(line(start, goal, n)),
            "variants": {"n_total": _plain(line(start, goal, max(n - 2, 0))),
                         "ends_left_out": _plain(line(start, goal, n + 2)[1:-1])}}


def smoothness_case(label, xi, form):
    return {"label": label, "xi": in_form(xi, form), "cost": smooth_cost(xi),
            "gradient": _plain(smooth_gradient(xi)), "variants": smoothness_variants(xi)}


def obstacle_case(label, xi, obstacles, epsilon, robot_radius=None, form="list", obstacle_form="list"):
    """robot_radius None: the call leaves it out (the default, ROBOT_RADIUS)."""
    radius = ROBOT_RADIUS if robot_radius is None else robot_radius
    return {"label": label, "xi": in_form(xi, form), "obstacles": in_form(obstacles, obstacle_form),
            "epsilon": float(epsilon), "robot_radius": robot_radius,
            "cost": obs_cost(xi, obstacles, epsilon, radius),
            "gradient": _plain(obs_gradient(xi, obstacles, epsilon, radius)),
            "cost_variants": obstacle_variants(xi, obstacles, epsilon, radius, cost=True),
            "gradient_variants": obstacle_variants(xi, obstacles, epsilon, radius, cost=False),
            "distances": _plain(signed_distances(xi, obstacles, radius)[0]) if len(obstacles) else []}


def objective_case(label, xi, obstacles, params, form="list"):
    return {"label": label, "xi": in_form(xi, form), "obstacles": [list(map(float, o)) for o in obstacles],
            "params": dict(params), "value": total(xi, obstacles, params),
            "gradient": _plain(total_gradient(xi, obstacles, params)),
            "variants": objective_variants(xi, obstacles, params)}


def numerical_case(label, xi, obstacles, params, delta=None, form="list"):
    """delta None: the call leaves it out (1e-6)."""
    step = 1e-6 if delta is None else delta
    return {"label": label, "xi": in_form(xi, form), "obstacles": [list(map(float, o)) for o in obstacles],
            "params": dict(params), "delta": delta,
            "expected": _plain(forward_differences(xi, obstacles, params, step)),
            "variants": {"central": _plain(forward_differences(xi, obstacles, params, step, central=True)),
                         "exact": _plain(total_gradient(xi, obstacles, params)),
                         "default_delta": _plain(forward_differences(xi, obstacles, params, 1e-6))}}


def collision_case(label, xi, obstacles, robot_radius=None, form="list"):
    radius = ROBOT_RADIUS if robot_radius is None else robot_radius
    clearances = [float(np.min(segment_distances(xi, (cx, cy))) - r - radius) for cx, cy, r in obstacles]
    return {"label": label, "xi": in_form(xi, form), "obstacles": [list(map(float, o)) for o in obstacles],
            "robot_radius": robot_radius, "expected": collides(xi, obstacles, radius),
            "variants": {"waypoints_only": collides(xi, obstacles, radius, waypoints_only=True),
                         "first_only": collides(xi, obstacles[:1], radius),
                         "point_robot": collides(xi, obstacles, 0.0),
                         "default_radius": collides(xi, obstacles, ROBOT_RADIUS)},
            "clearance": min(clearances, default=float("inf")) if clearances else None}


def descent_case(label, xi0, obstacles, params, form="list", **settings):
    """A descent whose iterates are known: the settings make its steps safe (U decreases by at
    least step_size |g|^2 / 2 at each), so a line search takes them whole too."""
    step = settings.get("step_size", DEFAULTS["step_size"])
    assert step * curvature_bound(obstacles, params) <= 1.0, f"{label}: step_size {step} is not safe"
    xi, status, history = descend(xi0, obstacles, params, step,
                                  settings.get("tolerance", DEFAULTS["tolerance"]),
                                  settings.get("max_iterations", DEFAULTS["max_iterations"]))
    return {"label": label, "xi0": in_form(xi0, form), "obstacles": [list(map(float, o)) for o in obstacles],
            "params": dict(params), "settings": settings, "expected": _plain(xi), "status": status,
            "history": [float(h) for h in history],
            "first_gradient": _plain(total_gradient(xi0, obstacles, params))}


def free_space_case(label, xi0, form="list", **settings):
    """No obstacles: U is the smoothness, minimised by the evenly spaced straight line."""
    points = _points(xi0)
    n = len(points) - 2
    minimiser = line(points[0], points[-1], n)
    step = settings.get("step_size", DEFAULTS["step_size"])
    assert step * 4.0 <= 1.0, f"{label}: step_size {step} is not safe"
    xi, status, history = descend(points, [], PARAMS, step, settings.get("tolerance", DEFAULTS["tolerance"]),
                                  settings.get("max_iterations", DEFAULTS["max_iterations"]))
    return {"label": label, "xi0": in_form(xi0, form), "settings": settings, "minimiser": _plain(minimiser),
            "u0": smooth_cost(points), "u_min": smooth_cost(minimiser),
            # |xi - xi*| <= |grad U| / lambda_min(A): how far "converged" may stop from xi*
            "lambda_min": 2.0 - 2.0 * math.cos(math.pi / (n + 1)),
            "status": status, "steps": len(history) - 1}


# --- the shortest path that keeps the margin ----------------------------------------------------
def shortest_length(start, goal, obstacles, clearance, samples=72):
    """Length of the shortest path from start to goal that stays `clearance` from every
    cylinder's surface, on a visibility graph of points around the circles r + clearance (placed
    so that their chords stay outside the circle: within 0.1 % of the true length); inf when no
    path exists."""
    circles = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    centres, rho = circles[:, :2], circles[:, 2] + clearance
    nodes = [np.asarray(start, float), np.asarray(goal, float)]
    angles = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    ring = np.column_stack([np.cos(angles), np.sin(angles)]) / math.cos(math.pi / samples)
    for centre, radius in zip(centres, rho):
        nodes += list(centre + radius * ring)
    nodes = np.array(nodes)
    if len(circles):
        inside = np.any(np.linalg.norm(nodes[:, None, :] - centres[None], axis=2) < rho[None] * (1 - 1e-9), axis=1)
        inside[:2] = False
        nodes = nodes[~inside]
    count = len(nodes)
    a, b = nodes[:, None, :], nodes[None, :, :]
    ab = b - a
    length = np.linalg.norm(ab, axis=2)
    visible = np.ones((count, count), dtype=bool)
    for centre, radius in zip(centres, rho):
        t = np.clip(np.sum((centre - a) * ab, axis=2) / np.where(length > 0, length ** 2, 1.0), 0, 1)
        gap = np.linalg.norm(a + t[..., None] * ab - centre, axis=2)
        visible &= gap >= radius * (1 - 1e-6)
    weights = np.where(visible, length, np.inf)
    best = np.full(count, np.inf)
    best[0] = 0.0
    done = np.zeros(count, dtype=bool)
    for _ in range(count):
        here = int(np.argmin(np.where(done, np.inf, best)))
        if not np.isfinite(best[here]) or here == 1:
            break
        done[here] = True
        best = np.minimum(best, best[here] + weights[here])
    return float(best[1])


def length_bound(problem):
    """The longest trajectory "no longer than needed" accepts for a problem: 10 % and 1 cm over
    the shortest path that keeps half the margin from every cylinder (an optimised trajectory
    settles inside the margin, where the smoothness and the obstacle cost balance)."""
    shortest = shortest_length(problem.start, problem.goal, problem.obstacles,
                               problem.radius + problem.epsilon / 2)
    return 1.1 * shortest + 0.01 if np.isfinite(shortest) else None


# --- the public cases ---------------------------------------------------------------------------
def jittered(rng, start, goal, n, jitter):
    """The straight line with its interior waypoints moved by normal offsets of `jitter` m."""
    xi = line(start, goal, n)
    xi[1:-1] += rng.normal(0.0, jitter, (n, 2))
    return xi


def zigzag(problem, n=16, amplitude=0.08):
    """The straight line of a problem with its interior waypoints alternately pushed to either
    side: a rough initial trajectory for the descent."""
    xi = line(problem.start, problem.goal, n)
    along = np.subtract(problem.goal, problem.start) / np.linalg.norm(np.subtract(problem.goal, problem.start))
    across = np.array([-along[1], along[0]])
    xi[1:-1] += amplitude * np.array([(-1) ** k for k in range(n)])[:, None] * across
    return np.round(xi, 6)


def public_straight_cases():
    return [straight_case((0.1, -0.2), (0.9, 0.4), 4, "list"),
            straight_case((1, 2), (4, -1), 2, "int_array"),
            straight_case((0.5, 0.5), (-0.3, 0.1), 0, "tuple"),
            straight_case((-1, 0), (2, 3), 7, "tuple"),
            straight_case((0.25, 0.75), (0.3, -0.6), 16, "array")]


def public_smoothness_cases(rng):
    return [smoothness_case("N = 5", jittered(rng, (0.3, -0.2), (1.1, 0.4), 5, 0.05), "list"),
            smoothness_case("N = 12", jittered(rng, (-0.6, 0.5), (0.4, 0.9), 12, 0.03), "array"),
            smoothness_case("N = 1", [(0.2, 0.7), (0.5, 0.1), (0.9, 0.6)], "tuple"),
            smoothness_case("N = 0: start and goal only", [(0.4, -0.3), (1.0, 0.5)], "list"),
            smoothness_case("whole numbers", [(1, 2), (2, 4), (4, 3), (5, 5), (7, 4)], "int_array"),
            smoothness_case("N = 8, far from the origin", jittered(rng, (2.5, -1.5), (3.2, -0.8), 8, 0.04),
                            "list")]


def public_obstacle_cases(rng):
    one = [(0.5, 0.03, 0.07)]
    pair = [(0.4, 0.12, 0.05), (0.5, -0.03, 0.05)]          # margins that overlap
    three = [(0.3, -0.05, 0.06), (0.5, 0.13, 0.07), (1.2, 1.0, 0.1)]   # the first two's margins meet
    return [
        obstacle_case("the line through one cylinder", jittered(rng, (0.1, 0.0), (0.9, 0.05), 12, 0.01),
                      one, 0.05),
        obstacle_case("two cylinders, margins overlapping", jittered(rng, (0.1, 0.04), (0.8, 0.06), 12, 0.01),
                      pair, 0.05, form="array", obstacle_form="array"),
        obstacle_case("the start in a margin", jittered(rng, (0.3, -0.15), (1.0, 0.3), 10, 0.01),
                      [(0.3, -0.27, 0.05), (0.7, 0.1, 0.06)], 0.05, robot_radius=0.037),
        obstacle_case("three cylinders, one far away", jittered(rng, (0.0, 0.0), (1.0, 0.1), 14, 0.015),
                      three, 0.05, form="tuple", obstacle_form="tuple"),
        obstacle_case("a waypoint in two margins", [(0.0, 0.0), (0.4, 0.04), (0.45, 0.07), (0.9, 0.1)],
                      [(0.3, -0.05, 0.06), (0.5, 0.13, 0.07)], 0.05),
        obstacle_case("epsilon = 0.12", jittered(rng, (0.1, 0.0), (0.9, 0.05), 12, 0.01), one, 0.12),
        obstacle_case("robot_radius = 0.06, the goal in a margin", jittered(rng, (0.0, 0.0), (1.15, 0.85), 14, 0.015),
                      three, 0.05, robot_radius=0.06),
        obstacle_case("no obstacles", jittered(rng, (0.2, 0.2), (0.7, 0.5), 6, 0.02), [], 0.05),
        obstacle_case("whole numbers", [(0, 0), (1, 1), (2, 1), (3, 2), (4, 1), (5, 0)], [(2, 0, 0.6), (4, 2, 0.5)],
                      0.5, robot_radius=0.2, form="int_array"),
    ]


def public_objective_cases(rng):
    two = [(0.4, 0.12, 0.05), (0.62, -0.03, 0.06)]
    xi = jittered(rng, (0.1, 0.04), (0.9, 0.02), 12, 0.012)
    return [objective_case("the usual constants", xi, two, PARAMS),
            objective_case("weight = 0.5", xi, two, {**PARAMS, "weight": 0.5}, form="array"),
            objective_case("epsilon = 0.09", xi, two, {**PARAMS, "epsilon": 0.09}),
            objective_case("robot_radius = 0.05", xi, two, {**PARAMS, "robot_radius": 0.05}, form="tuple"),
            objective_case("no obstacles", jittered(rng, (0.3, 0.2), (0.8, 0.9), 7, 0.03), [], PARAMS),
            objective_case("whole numbers", [(0, 0), (1, 1), (2, 1), (3, 0)], [(2, 0, 0.6)],
                           {"weight": 2.5, "epsilon": 0.5, "robot_radius": 0.2}, form="int_array")]


def public_numerical_cases(rng):
    two = [(0.4, 0.12, 0.05), (0.62, -0.03, 0.06)]
    return [numerical_case("delta left out (1e-6)", jittered(rng, (0.1, 0.04), (0.9, 0.02), 10, 0.012), two,
                           PARAMS),
            numerical_case("delta = 0.01", jittered(rng, (0.1, 0.04), (0.9, 0.02), 10, 0.012), two, PARAMS,
                           delta=0.01, form="array"),
            numerical_case("delta = 0.01, other constants", jittered(rng, (0.0, 0.1), (0.8, 0.0), 8, 0.02), two,
                           {"weight": 0.4, "epsilon": 0.08, "robot_radius": 0.045}, delta=0.01),
            numerical_case("delta = 0.002, no obstacles", jittered(rng, (0.5, 0.5), (1.0, 0.2), 6, 0.05), [], PARAMS,
                           delta=0.002, form="tuple"),
            numerical_case("delta = 0.05, whole numbers", [(0, 0), (1, 1), (2, 1), (3, 0)], [(2, 0, 0.6)],
                           {"weight": 2.0, "epsilon": 0.5, "robot_radius": 0.2}, delta=0.05, form="int_array")]


def public_collision_cases():
    cylinder = [(0.5, 0.0, 0.06)]
    far = 0.06 + 0.037 + 0.012                               # 12 mm clear of the disc
    return [
        collision_case("free, 12 mm past a cylinder", [(0.0, far), (0.25, far), (0.5, far), (0.75, far), (1.0, far)],
                       cylinder),
        collision_case("a waypoint inside", [(0.0, 0.05), (0.25, 0.05), (0.5, 0.05), (0.75, 0.05), (1.0, 0.05)],
                       cylinder),
        collision_case("only between waypoints, in the middle", [(0.0, 0.0), (0.3, 0.0), (0.7, 0.0), (1.0, 0.0)],
                       [(0.5, 0.06, 0.04)], form="array"),
        collision_case("only between waypoints, in the first segment", [(0.0, 0.0), (0.4, 0.0), (0.6, 0.3), (0.9, 0.4)],
                       [(0.2, -0.055, 0.03)]),
        collision_case("only between waypoints, in the last segment", [(0.0, 0.4), (0.3, 0.3), (0.5, 0.0), (0.9, 0.0)],
                       [(0.7, 0.055, 0.03)], form="tuple"),
        collision_case("only the last of three cylinders", [(0.0, 0.0), (0.2, 0.0), (0.4, 0.0), (0.6, 0.0)],
                       [(0.1, 0.3, 0.05), (0.3, -0.4, 0.05), (0.43, 0.03, 0.02)]),
        collision_case("the disc collides where its centre does not", [(0.0, far - 0.02), (0.5, far - 0.02), (1.0, far - 0.02)],
                       cylinder),
        collision_case("robot_radius = 0.02: free", [(0.0, 0.09), (0.5, 0.09), (1.0, 0.09)], cylinder, robot_radius=0.02),
        collision_case("robot_radius = 0.08: a collision", [(0.0, 0.13), (0.5, 0.13), (1.0, 0.13)], cylinder,
                       robot_radius=0.08),
        collision_case("whole numbers, free", [(0, 0), (1, 0), (2, 0), (3, 0)], [(2, 1, 0.9)], robot_radius=0.05,
                       form="int_array"),
        collision_case("no obstacles", [(0.0, 0.0), (0.5, 0.5)], []),
    ]


def public_descent_cases():
    rough = zigzag(TWO_CYLINDERS)
    return [
        descent_case("one step", rough, TWO_CYLINDERS.obstacles, PARAMS, step_size=0.05, max_iterations=1),
        descent_case("five steps", rough, TWO_CYLINDERS.obstacles, PARAMS, form="array", step_size=0.08,
                     max_iterations=5),
        descent_case("max_iterations = 0", rough, TWO_CYLINDERS.obstacles, PARAMS, max_iterations=0),
        descent_case("already within the tolerance", rough, TWO_CYLINDERS.obstacles, PARAMS, tolerance=10.0),
        descent_case("three steps, other constants", rough, TWO_CYLINDERS.obstacles,
                     {"weight": 0.3, "epsilon": 0.08, "robot_radius": 0.045}, step_size=0.08, max_iterations=3),
        descent_case("whole numbers, two steps", [(0, 0), (1, 1), (2, -1), (3, 0)], [], PARAMS, form="int_array",
                     step_size=0.25, max_iterations=2),
    ]


def public_free_space_cases(rng):
    wobbly = jittered(rng, (0.2, -0.1), (1.0, 0.3), 8, 0.06)
    return [free_space_case("tolerance 1e-3", wobbly, step_size=0.2, tolerance=1e-3, max_iterations=2000),
            free_space_case("tolerance 1e-6", wobbly, form="array", step_size=0.2, tolerance=1e-6,
                            max_iterations=2000),
            free_space_case("budget of 50 steps", wobbly, step_size=0.2, tolerance=1e-8, max_iterations=50),
            free_space_case("whole numbers", [(0, 0), (1, 2), (2, -1), (3, 1), (5, 1)], form="int_array",
                            step_size=0.25, tolerance=1e-5, max_iterations=3000)]


OTHER_PLAN_PARAMS = {"weight": 0.2, "epsilon": 0.08, "robot_radius": 0.05}


def public_settings():
    """plan_passes_settings: the trajectories a plan must return when its settings stop the
    descent early (the straight line, a few known steps)."""
    p = ONE_CYLINDER
    three = descend(line(p.start, p.goal, 16), p.obstacles, p.params, 0.05, 1e-3, 3)[0]
    other = descend(line(p.start, p.goal, 16), p.obstacles, OTHER_PLAN_PARAMS, 0.05, 1e-3, 3)[0]
    return {"straight": _plain(line(p.start, p.goal, 16)), "three_steps": _plain(three),
            "three_steps_other_params": _plain(other), "other_params": dict(OTHER_PLAN_PARAMS)}


def run_record(problem, xi0):
    """What the outcome checks of a descent or a plan on `problem` need: its initial trajectory,
    U there and the length bound."""
    return {"xi0": in_form(xi0, "array"), "u0": total(xi0, problem.obstacles, problem.params),
            "length_bound": length_bound(problem)}


def public_runs():
    starts = {TWO_CYLINDERS.name: zigzag(TWO_CYLINDERS)}
    return {p.name: run_record(p, starts.get(p.name, line(p.start, p.goal, DEFAULTS["n_waypoints"])))
            for p in (ONE_CYLINDER, TWO_CYLINDERS, START_NEAR, DEAD_CENTRE, CLUTTER)}


def expected():
    """The public cases and their answers (expected.json)."""
    rng = np.random.default_rng(25)
    return {
        "straight_line": public_straight_cases(),
        "smoothness": public_smoothness_cases(rng),
        "obstacle": public_obstacle_cases(rng),
        "objective": public_objective_cases(rng),
        "numerical_gradient": public_numerical_cases(rng),
        "in_collision": public_collision_cases(),
        "descent": public_descent_cases(),
        "free_space": public_free_space_cases(rng),
        "runs": public_runs(),
        "plan_settings": public_settings(),
    }
