"""Lab trajopt: the grader's own formulas, its cases and problems, its pybullet checks and its
trajectory follower (real pybullet), and every contract parameter exercised."""
import doctest
import importlib.util
import inspect
import re
import shutil

import numpy as np
import pytest

from autograder.lab.discovery import load_lab
from autograder.grade.pipeline import grade_submission

LAB = load_lab("trajopt")
LAB.hidden_scenarios   # makes robograde_labs.trajopt.* importable
from robograde_labs.trajopt import checks as C          # noqa: E402
from robograde_labs.trajopt import hidden as H          # noqa: E402
from robograde_labs.trajopt import oracle as O          # noqa: E402
from robograde_labs.trajopt import problems as P        # noqa: E402
from robograde_labs.trajopt import tracking as T        # noqa: E402
from sim.world import shared_world                      # noqa: E402

PARAMS = {"weight": 0.3, "epsilon": 0.06, "robot_radius": 0.04}
OBSTACLES = [(0.3, 0.05, 0.05), (0.42, -0.08, 0.04), (0.9, 0.6, 0.05)]


def reference():
    spec = importlib.util.spec_from_file_location("trajopt_reference", LAB.reference_file)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def central_gradient(f, xi, h=1e-7):
    grad = np.zeros_like(xi)
    for i in range(1, len(xi) - 1):
        for k in range(2):
            e = np.zeros_like(xi)
            e[i, k] = h
            grad[i, k] = (f(xi + e) - f(xi - e)) / (2 * h)
    return grad


@pytest.mark.parametrize("seed", range(4))
def test_oracle_gradient_is_the_derivative_of_its_objective(seed):
    rng = np.random.default_rng(seed)
    xi = O.jittered(rng, (0.0, 0.0), (0.8, 0.05), 14, 0.03)
    d, _ = O.signed_distances(xi, OBSTACLES, PARAMS["robot_radius"])
    assert np.any(d < 0) and np.any((d > 0) & (d < PARAMS["epsilon"]))   # both pieces of c(d)
    numeric = central_gradient(lambda x: O.total(x, OBSTACLES, PARAMS), xi)
    assert np.allclose(O.total_gradient(xi, OBSTACLES, PARAMS), numeric, atol=1e-6)
    assert np.all(O.total_gradient(xi, OBSTACLES, PARAMS)[[0, -1]] == 0)


def test_chomp_cost_is_continuous_with_its_slope_at_zero_and_epsilon():
    eps = 0.05
    for d in (0.0, eps):
        below, above = O.cost_of(d - 1e-9, eps), O.cost_of(d + 1e-9, eps)
        assert abs(below - above) < 1e-8
        assert abs(O.slope_of(d - 1e-9, eps) - O.slope_of(d + 1e-9, eps)) < 1e-6
    assert O.cost_of(-0.02, eps) == pytest.approx(0.02 + eps / 2)
    assert O.cost_of(0.02, eps) == pytest.approx(0.03 ** 2 / 0.1)


def test_oracle_agrees_with_the_reference_on_random_cases():
    ref = reference()
    rng = np.random.default_rng(7)
    for _ in range(5):
        xi = O.jittered(rng, (0.1, -0.1), (0.9, 0.1), int(rng.integers(1, 15)), 0.04)
        assert ref.smoothness_cost(xi) == pytest.approx(O.smooth_cost(xi))
        assert np.allclose(ref.objective_gradient(xi, OBSTACLES, PARAMS), O.total_gradient(xi, OBSTACLES, PARAMS))
        assert ref.in_collision(xi, OBSTACLES, 0.04) == O.collides(xi, OBSTACLES, 0.04)


def test_public_cases_separate_every_wrong_reading_they_name():
    e = O.expected()
    for case in e["obstacle"]:
        if case["obstacles"]["values"]:
            d = np.asarray(case["distances"])
            assert np.any(d <= case["epsilon"]), case["label"]
    cost_variants = {k for c in e["obstacle"] for k, v in c["cost_variants"].items() if not np.isclose(v, c["cost"])}
    assert {"point_robot", "centre_distance", "no_margin", "hinge", "parabola_inside", "nearest_only",
            "first_only", "interior_only", "inside_only", "default_radius", "default_epsilon"} <= cost_variants
    collisions = {c["label"]: c for c in e["in_collision"]}
    for where in ("in the middle", "in the first segment", "in the last segment"):
        case = collisions[f"only between waypoints, {where}"]
        assert case["expected"] and not case["variants"]["waypoints_only"]
    assert any(c["expected"] != c["variants"]["first_only"] for c in e["in_collision"])
    assert any(c["expected"] != c["variants"]["point_robot"] for c in e["in_collision"])
    numerical = [c for c in e["numerical_gradient"] if c["delta"] and c["delta"] >= 1e-3]
    assert numerical and all(not np.allclose(c["variants"]["central"], c["expected"], atol=1e-6) for c in numerical)


def test_recorded_descents_take_safe_steps_that_any_line_search_keeps():
    steps = 0
    for case in O.expected()["descent"]:
        history = case["history"]
        assert all(b <= a for a, b in zip(history, history[1:])), case["label"]
        g = np.asarray(case["first_gradient"])
        step = case["settings"].get("step_size", 0.1)
        if len(history) > 1:   # the full step decreases U by at least step |g|^2 / 2 (Armijo, c = 1/2)
            steps += 1
            assert history[1] <= history[0] - 0.5 * step * float(np.sum(g ** 2)) + 1e-15, case["label"]
    assert steps >= 3


def test_shortest_path_around_one_circle_is_tangent_arc_tangent():
    rho, half = 0.15, 0.4                      # a circle on the segment's midpoint
    tangent = np.sqrt(half ** 2 - rho ** 2)
    angle = np.pi - 2 * np.arctan2(tangent, rho)
    exact = 2 * tangent + rho * angle
    found = O.shortest_length((-half, 0.0), (half, 0.0), [(0.0, 0.0, 0.1)], 0.05)
    assert exact <= found <= exact * 1.002
    ring = [(0.3 * np.cos(a), 0.3 * np.sin(a), 0.08) for a in np.linspace(0, 2 * np.pi, 12, endpoint=False)]
    assert not np.isfinite(O.shortest_length((0.0, 0.0), (1.0, 0.0), ring, 0.037))


def test_public_problems_are_fair_and_the_dead_centre_one_is_a_trap():
    for problem in (P.ONE_CYLINDER, P.CLUTTER):
        fair, _ = H.fair_first_attempt(problem)
        assert fair, problem.name
    xi = O.descend(O.line(P.DEAD_CENTRE.start, P.DEAD_CENTRE.goal, 16), P.DEAD_CENTRE.obstacles, P.PARAMS,
                   0.1, 1e-3, 1000)[0]
    assert np.all(xi[:, 1] == 0.0) and O.collides(xi, P.DEAD_CENTRE.obstacles, P.ROBOT_RADIUS)
    assert O.collides(O.line(P.WALL.start, P.WALL.goal, 16), P.WALL.obstacles, P.ROBOT_RADIUS)


def _restart(problem, kind, rng):
    """One restart's initial trajectory, in the styles honest students write."""
    n = problem.setting("n_waypoints")
    line = O.line(problem.start, problem.goal, n)
    span = float(np.linalg.norm(np.subtract(problem.goal, problem.start)))
    if kind == "normal, 3 cm":
        return line + np.vstack([[0, 0], rng.normal(0, 0.03, (n, 2)), [0, 0]])
    if kind == "normal, a tenth":
        return line + np.vstack([[0, 0], rng.normal(0, 0.1 * span, (n, 2)), [0, 0]])
    if kind == "bump":
        return line + np.sin(np.pi * np.linspace(0, 1, n + 2))[:, None] * rng.normal(0, 0.15, 2)
    via = (line[0] + line[-1]) / 2 + rng.uniform(-0.3 * span, 0.3 * span, 2)
    half = (n + 1) // 2
    return np.vstack([O.line(line[0], via, half)[:-1], O.line(via, line[-1], n - half - 1)])


@pytest.mark.parametrize("seed", range(6))
def test_hidden_dead_centre_problems_need_a_restart_and_every_style_of_restart_escapes(seed):
    problem = H.random_dead_centre(np.random.default_rng(seed), "t")
    across = 1 if problem.start[1] == problem.goal[1] == 0.0 else 0
    assert problem.obstacles[0][across] == 0.0
    stuck = O.descend(O.line(problem.start, problem.goal, 16), problem.obstacles, problem.params, 0.1, 1e-3, 1000)[0]
    assert O.collides(stuck, problem.obstacles, problem.radius)
    scene_bound = O.length_bound(problem)
    rng = np.random.default_rng(100 + seed)
    for kind in ("normal, 3 cm", "normal, a tenth", "bump", "via point"):
        escaped = False
        for _ in range(3):      # an honest plan may need a restart or two: 5 are allowed
            xi = O.descend(_restart(problem, kind, rng), problem.obstacles, problem.params, 0.1, 1e-3, 1000)[0]
            if not O.collides(xi, problem.obstacles, problem.radius):
                escaped = True
                break
        assert escaped, kind
        assert C.sharpest_turn(xi)[0] <= C.TURN_LIMIT and C.length(xi) <= scene_bound, kind


@pytest.mark.parametrize("seed", range(4))
def test_hidden_clutter_is_fresh_fair_and_robust_to_other_step_rules(seed):
    problem, bound = H.random_clutter(np.random.default_rng(seed), "t")
    assert problem is not P.CLUTTER and H.fair_first_attempt(problem)[0]
    again, _ = H.random_clutter(np.random.default_rng(seed), "t")
    assert again.obstacles == problem.obstacles and again.start == problem.start
    # a halved step (a line search that always halves once) ends free too
    xi = O.descend(O.line(problem.start, problem.goal, 16), problem.obstacles, problem.params, 0.05, 1e-3, 2000)[0]
    assert not O.collides(xi, problem.obstacles, problem.radius) and C.length(xi) <= bound


@pytest.mark.parametrize("seed", range(3))
def test_hidden_formula_cases_fail_every_wrong_variant_in_every_case(seed):
    rng = np.random.default_rng(seed)
    for case in H.random_obstacle_cases(rng):
        for kind, value in case["cost_variants"].items():
            assert not np.isclose(value, case["cost"], rtol=1e-6), (case["label"], kind)
        for kind, value in case["gradient_variants"].items():
            assert not np.allclose(value, case["gradient"], rtol=1e-6, atol=1e-9), (case["label"], kind)
    collisions = H.random_collision_cases(rng)
    segment_only = [c for c in collisions if c["expected"] and not c["variants"]["waypoints_only"]]
    assert len(segment_only) == len(collisions) // 3
    assert H.random_collision_cases(np.random.default_rng(seed + 50))[0]["xi"] != collisions[0]["xi"]


def test_bullet_clearance_matches_geometry_and_sees_a_collision_between_waypoints():
    world = shared_world()
    scene = C.BulletScene(world, [(0.5, 0.0, 0.06)], 0.037)
    past = np.array([[0.0, 0.11], [0.5, 0.11], [1.0, 0.11]])
    clearance, where, _ = scene.clearance(past)
    assert clearance == pytest.approx(0.11 - 0.097, abs=1e-4) and where[0] == pytest.approx(0.5, abs=0.002)
    across = np.array([[0.0, 0.07], [0.4, 0.07], [0.62, 0.07], [1.0, 0.07]])   # waypoints 0.027 m clear
    assert min(np.linalg.norm(across - [0.5, 0.0], axis=1)) > 0.097
    clearance, where, segment = scene.clearance(across)
    assert clearance == pytest.approx(0.07 - 0.097, abs=1e-4) and segment == 1


def test_pure_pursuit_follows_an_l_shaped_path_closely():
    world = shared_world()
    leg = np.linspace(0, 0.4, 41)
    path = np.vstack([np.column_stack([leg, np.zeros_like(leg)]), np.column_stack([np.full(40, 0.4), leg[1:]])])
    drive = T.follow(world, path, [])
    assert drive.arrived and drive.contacts == 0
    dense = T.densify(path)
    deviation = np.max(np.min(np.linalg.norm(drive.poses[:, None, :2] - dense[None], axis=2), axis=1))
    assert deviation < 0.015


def test_driving_into_a_cylinder_is_reported_as_contact():
    world = shared_world()
    path = np.column_stack([np.linspace(0, 0.5, 51), np.zeros(51)])
    drive = T.follow(world, path, [(0.3, 0.0, 0.03)])
    assert drive.contacts > 0 and drive.first_contact[0] < 0.3 - 0.03 - 0.037 + 0.01


def test_inputs_reach_the_student_in_the_form_recorded():
    assert C.as_input({"values": [[1.0, 2.0]], "form": "int_array"}).dtype.kind == "i"
    assert isinstance(C.as_input({"values": [[1.0, 2.0]], "form": "tuple"})[0], tuple)
    assert isinstance(C.as_input({"values": [[1.0, 2.0]], "form": "list"})[0], list)
    forms = {c["xi"]["form"] for c in O.expected()["smoothness"] + O.expected()["obstacle"]}
    assert forms == {"list", "tuple", "array", "int_array"}


def test_reference_docstring_examples():
    result = doctest.testmod(reference())
    assert result.attempted >= 12 and result.failed == 0


# --- every contract parameter changes the answer in a check (the handout's table) --------------
PINS = {   # the value a student who ignores the parameter hard-codes
    "n_waypoints": 16, "epsilon": 0.05, "robot_radius": 0.037, "delta": 1e-6, "step_size": 0.1,
    "tolerance": 1e-3, "max_iterations": 1000, "restarts": 5, "seed": 0,
    "params.weight": 0.1, "params.epsilon": 0.05, "params.robot_radius": 0.037}


def handout_table():
    """{(function, parameter): [scenario, ...]} from the handout's table; params keys as
    "params.KEY"."""
    text = (LAB.folder / "README.md").read_text()
    table = text.split("| function | parameter | varied in |", 1)[1]
    rows = {}
    for line in table.strip().splitlines()[1:]:
        if not line.startswith("|"):
            break
        functions, parameters, scenarios = [cell.strip() for cell in line.strip("|").split("|")]
        keys = re.search(r"params \(([^)]*)\)", parameters)
        names = re.sub(r"\([^)]*\)", "", parameters).replace(" ", "").split(",")
        if keys:
            names += [f"params.{k.strip()}" for k in keys.group(1).split(",")]
        for function in functions.replace(" ", "").split(","):
            for name in names:
                rows[(function, name)] = scenarios.replace(" ", "").split(",")
    return rows


def test_the_handout_table_names_every_contract_parameter_and_real_scenarios():
    table, ref = handout_table(), reference()
    scenario_names = {s.name for s in LAB.scenarios()}
    for function in LAB.functions:
        for name in inspect.signature(getattr(ref, function)).parameters:
            assert (function, name) in table, f"{function}({name}) has no check that varies it"
            if name == "params":
                for key in P.PARAMS:
                    assert (function, f"params.{key}") in table, f"{function}: params['{key}'] is never varied"
    assert {s for scenarios in table.values() for s in scenarios} <= scenario_names


def _pinned_submission(folder, function, parameter, value):
    """The reference, with `function` ignoring `parameter` (always `value` instead)."""
    if parameter.startswith("params."):
        change = f'bound.arguments["params"] = {{**bound.arguments["params"], {parameter[7:]!r}: {value!r}}}'
    else:
        change = f"bound.arguments[{parameter!r}] = {value!r}"
    wrapper = f'''

import inspect as _inspect
_original_{function} = {function}


def {function}(*args, **kwargs):
    bound = _inspect.signature(_original_{function}).bind(*args, **kwargs)
    bound.apply_defaults()
    {change}
    return _original_{function}(*bound.args, **bound.kwargs)
'''
    folder.mkdir()
    (folder / "trajopt.py").write_text(LAB.reference_file.read_text() + wrapper)
    return folder


KNOBS = [(f, p) for (f, p) in sorted(handout_table()) if p in PINS]


@pytest.mark.parametrize("function, parameter", KNOBS, ids=[f"{f}-{p}" for f, p in KNOBS])
def test_ignoring_a_parameter_costs_points_where_the_table_says(function, parameter, tmp_path):
    scenarios = handout_table()[(function, parameter)]
    folder = _pinned_submission(tmp_path / "pinned", function, parameter, PINS[parameter])
    result = grade_submission(LAB, folder, name="pinned", include_hidden=False, only=scenarios)
    lost = [e.name for e in result.scenarios if e.score < e.points]
    assert lost, f"{function} ignoring {parameter} keeps full marks in {scenarios}"
    shutil.rmtree(folder)
