"""Lab cspace: the grader's own geometry and its pybullet checks, against known values.

Real pybullet, no mocks. The submissions in tests/submissions/cspace/ are graded by the generic
tests/test_lab_verdicts.py; this file checks the pieces those verdicts rest on.
"""
import math

import numpy as np
import pytest

from autograder.lab.discovery import load_lab

LAB = load_lab("cspace")
LAB.public_scenarios  # importing the scenarios makes the lab folder importable as a package

from robograde_labs.cspace import bullet_check, geometry, oracle, scenarios  # noqa: E402
from sim.obstacles import add_prism  # noqa: E402
from sim.world import shared_world  # noqa: E402


def square(half, centre=(0.0, 0.0)):
    cx, cy = centre
    return np.array([[cx - half, cy - half], [cx + half, cy - half], [cx + half, cy + half], [cx - half, cy + half]])


# --- separating axes ----------------------------------------------------------------------
def test_sat_signed_distance_known_values():
    robot = square(0.1)
    obstacle = square(0.5, (1.0, 0.0))
    x = np.array([[0.0, 0.3, 0.45, 1.0]])
    y = np.zeros_like(x)
    s = oracle.sat_signed_distance(robot, obstacle, x, y)
    # apart by 0.4 and 0.1; touching deep inside: penetration 0.15 and 0.6 (to the nearest side)
    assert s[0] == pytest.approx([0.4, 0.1, -0.05, -0.6])


def test_sat_corner_distance_is_a_lower_bound():
    robot, obstacle = square(0.1), square(0.5, (1.0, 1.0))
    x, y = np.array([[0.3]]), np.array([[0.3]])   # corner to corner: true distance 0.1 sqrt 2
    s = float(oracle.sat_signed_distance(robot, obstacle, x, y)[0, 0])
    assert 0 < s <= 0.1 * math.sqrt(2) + 1e-12


def test_expected_translating_needs_the_reflection():
    robot = np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 0.2], [0.0, 0.2]])   # held at its lower-left corner
    obstacle = square(0.25, (1.0, 1.0))
    bounds = (0.0, 2.0, 0.0, 2.0)
    occupied, flexible, _ = oracle.expected_translating(robot, [obstacle], bounds, 1 / 16)
    px, py = geometry.cell_centres(bounds, 1 / 16)
    # O + (-R) = [0.25, 1.25] x [0.55, 1.25]
    inside = (px > 0.25) & (px < 1.25) & (py > 0.55) & (py < 1.25)
    firm = ~flexible
    assert np.array_equal(occupied[firm], inside[firm])
    assert firm.mean() > 0.8


def test_offset_polygon_contains_the_grown_polygon():
    rng = np.random.default_rng(3)
    for _ in range(20):
        poly = oracle.random_convex_polygon(rng, (0, 0), 0.3)
        grown = geometry.offset_polygon(poly, 0.05)
        assert geometry.signed_area(grown) > geometry.signed_area(poly) > 0
        normals = geometry.edge_normals(grown)
        for angle in np.linspace(0, 2 * np.pi, 36, endpoint=False):
            # every point of poly + disc(0.05) lies inside the grown polygon
            for v in poly:
                p = v + 0.05 * np.array([np.cos(angle), np.sin(angle)])
                assert np.all(np.sum((p - grown) * normals, axis=1) <= 1e-9)


# --- the arm --------------------------------------------------------------------------------
def test_arm_flexible_cells_are_where_the_answer_changes_inside_the_cell():
    """Points inside cells may answer differently from the centre only in flexible cells, and
    those lie within the (looser) Lipschitz band."""
    rng = np.random.default_rng(5)
    lengths, circles, n = (0.7, 0.5), [(0.4, 0.3, 0.1), (-0.6, -0.6, 0.2), (0.2, -0.3, 0.05)], 60
    occupied, flexible, _ = oracle.expected_arm(lengths, circles, n)
    q = geometry.joint_grid(n)
    half = np.pi / n
    for _ in range(6):
        dq1, dq2 = rng.uniform(-half, half, 2)
        q1, q2 = np.meshgrid(q + dq1, q + dq2, indexing="ij")
        c1, c2 = oracle.arm_clearances(lengths, circles, q1, q2)
        moved = np.minimum(c1, c2) <= 0
        assert not np.any((moved != occupied) & ~flexible)
    assert not np.any(flexible & ~oracle.arm_lipschitz_band(lengths, circles, n))
    assert flexible.mean() < 0.15


def test_thin_arm_in_pybullet_matches_segment_distances():
    world = shared_world()
    lengths, circles = (0.5, 0.4), [(0.6, 0.3, 0.1), (-0.3, 0.5, 0.15)]
    qs = np.random.default_rng(0).uniform(-np.pi, np.pi, (25, 2))
    for q in qs:
        world.reset()
        run = bullet_check.run_arm_path(world, lengths, circles, [q])
        c1, c2 = oracle.arm_clearances(lengths, circles, np.array(q[0]), np.array(q[1]))
        expected = float(min(c1, c2)) - bullet_check.LINK_RADIUS
        if expected > 0:    # apart: exact distances (deep penetrations are only signs)
            assert run["clearance"][0] == pytest.approx(expected, abs=1e-6)
        else:
            assert run["clearance"][0] <= 0
        assert run["elbow"] == pytest.approx([0.5 * np.cos(q[0]), 0.5 * np.sin(q[0])], abs=1e-6)


def test_thin_arms_of_different_lengths_are_not_confused():
    """pybullet caches URDFs by file name across resetSimulation: each arm needs its own."""
    world = shared_world()
    bullet_check.run_arm_path(world, (0.5, 0.4), [(1.4, 0.0, 0.1)], [(0.0, 0.0)])
    world.reset()
    run = bullet_check.run_arm_path(world, (0.9, 0.3), [(1.4, 0.0, 0.1)], [(0.0, 0.0)])
    assert run["clearance"][0] == pytest.approx(1.4 - 0.1 - 1.2 - bullet_check.LINK_RADIUS, abs=1e-6)
    assert run["elbow"] == pytest.approx([0.9, 0.0], abs=1e-6)


def test_prisms_without_margin_give_exact_distances():
    world = shared_world()
    b = world.bullet
    a = add_prism(world, square(0.1), (0.0, 0.0))
    c = add_prism(world, [[0, 0], [0.3, 0], [0, 0.3]], (0.5, 0.5))
    for body in (a, c):
        b.changeDynamics(body, -1, collisionMargin=0.0)
    # corner (0.1, 0.1) of the square to the triangle's corner (0.5, 0.5)
    distance = min(p[8] for p in b.getClosestPoints(a, c, 1.0))
    assert distance == pytest.approx(0.4 * math.sqrt(2), abs=1e-6)


def test_translation_run_detects_contact_and_clearance():
    world = shared_world()
    obstacle = square(0.2, (1.0, 0.0))
    # the square (half-width 0.1) slides right into the obstacle, whose left side is at x = 0.8
    run = bullet_check.run_translation(world, square(0.1), [obstacle], np.array([[0.4, 0.0], [0.75, 0.0]]))
    assert run["clearance"][0] == pytest.approx(0.3, abs=1e-6)
    assert run["clearance"].min() < 0
    assert run["positions"][run["worst_index"]][0] == pytest.approx(0.7, abs=0.011)   # the first contact
    world.reset()
    run = bullet_check.run_translation(world, square(0.1), [obstacle], np.array([[0.4, 0.0], [0.4, 0.3]]))
    assert run["clearance"].min() == pytest.approx(0.3, abs=1e-6)


# --- planning ---------------------------------------------------------------------------------
def test_dijkstra_costs_and_rules():
    g = np.zeros((5, 5), dtype=bool)
    assert oracle.dijkstra(g, (0, 0), (4, 4))[0] == pytest.approx(4 * math.sqrt(2))
    assert oracle.dijkstra(g, (0, 0), (0, 4))[0] == pytest.approx(4)
    assert oracle.dijkstra(g, (0, 0), (0, 4), wrap=True)[0] == pytest.approx(1)
    assert oracle.dijkstra(g, (0, 0), (4, 4), wrap=True)[0] == pytest.approx(math.sqrt(2))
    g[1, 0] = True                                          # a corner next to the diagonal
    assert oracle.dijkstra(g, (0, 0), (1, 1))[0] == pytest.approx(2)
    g[2, :] = True
    assert oracle.dijkstra(g, (0, 0), (4, 4))[1] == []
    # on the torus (0, 0) and (4, 4) are diagonal neighbours, the wall is not in the way
    assert oracle.dijkstra(g, (0, 0), (4, 4), wrap=True)[0] == pytest.approx(math.sqrt(2))


def test_validate_path_rejections():
    g = np.zeros((4, 6), dtype=bool)
    g[1, 1] = True
    ok = [(0, 0), (0, 1), (0, 2), (1, 2)]
    assert geometry.validate_path(g, ok, (0, 0), (1, 2), False) == (3.0, None)
    cost, why = geometry.validate_path(g, [(0, 0), (0, 2)], (0, 0), (0, 2), False)
    assert "8-neighbour" in why
    cost, why = geometry.validate_path(g, [(0, 0), (1, 1)], (0, 0), (1, 1), False)
    assert "occupied" in why
    cost, why = geometry.validate_path(g, [(0, 2), (1, 1)], (0, 2), (1, 1), False)
    assert "occupied" in why
    cost, why = geometry.validate_path(g, [(0, 1), (1, 2)], (0, 1), (1, 2), False)
    assert "cuts the corner" in why
    cost, why = geometry.validate_path(g, [(0, 0), (0, 5)], (0, 0), (0, 5), False)
    assert "no jumping" in why
    assert geometry.validate_path(g, [(0, 0), (0, 5)], (0, 0), (0, 5), True) == (1.0, None)
    assert geometry.validate_path(g, [(0, 0), (3, 5)], (0, 0), (3, 5), True) == (math.sqrt(2), None)
    cost, why = geometry.validate_path(g, [(0, 1), (0, 2)], (0, 0), (0, 2), False)
    assert "starts at" in why


def test_as_cells_accepts_lists_arrays_and_empty():
    assert geometry.as_cells([]) == []
    assert geometry.as_cells(np.zeros((0, 2))) == []
    assert geometry.as_cells([[1, 2], (3, 4)]) == [(1, 2), (3, 4)]
    assert geometry.as_cells(np.array([[1.0, 2.0]])) == [(1, 2)]
    for bad in (None, 5, [[1.5, 2]], [[1, 2, 3]]):
        with pytest.raises(ValueError):
            geometry.as_cells(bad)


def test_public_grids_discriminate():
    """The designed grids really separate the typical bugs (checked with the grader's Dijkstra)."""
    corridors = oracle.grid_two_corridors()
    cost, path = oracle.dijkstra(corridors, (3, 1), (3, 21))
    assert cost == pytest.approx(24)
    # with unit diagonals, the V (20 steps) beats the U (24): its true cost is higher
    assert 20 * math.sqrt(2) > cost
    walls = oracle.grid_walls_apart()
    assert oracle.dijkstra(walls, (24, 7), (12, 45), wrap=False)[1] == []
    assert oracle.dijkstra(walls, (24, 7), (12, 45), wrap=True)[1]
    pinhole = oracle.grid_pinhole()
    assert oracle.dijkstra(pinhole, (9, 3), (9, 16))[1] == []
    assert not oracle.dijkstra(oracle.grid_diagonal_wall(), (25, 10), (8, 30))[0] == math.inf


def test_public_arm_runs_need_the_wrap_and_leave_room():
    """Only the torus connects start and goal, and the grader's own optimal path on the most
    restrictive acceptable grid runs clear of every cylinder in pybullet."""
    world = shared_world()
    for case in oracle.PUBLIC_ARM_RUNS:
        lengths, n = case["lengths"], case["n"]
        grow = bullet_check.LINK_RADIUS + geometry.arm_step_margin(lengths, n) + scenarios.PATH_SLACK
        occupied, flexible, _ = oracle.expected_arm(lengths, [(x, y, r + grow) for x, y, r in case["circles"]], n)
        start, goal = geometry.cell_of_angles(n, case["start_q"]), geometry.cell_of_angles(n, case["goal_q"])
        assert oracle.dijkstra(occupied | flexible, start, goal, wrap=False)[1] == []
        cost, path = oracle.dijkstra(occupied | flexible, start, goal, wrap=True)
        assert path
        world.reset()
        run = bullet_check.run_arm_path(world, lengths, case["circles"],
                                        np.array([geometry.cell_angles(n, c) for c in path]))
        assert run["clearance"].min() > 0


def test_step_margin_bounds_the_clearance_lost_between_cells():
    rng = np.random.default_rng(9)
    lengths, circles, n = (0.8, 0.6), [(0.5, 0.5, 0.1), (-0.2, 0.9, 0.15)], 90
    margin = geometry.arm_step_margin(lengths, n)
    step = 2 * np.pi / n
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 2)
        d = rng.integers(-1, 2, 2) * step
        qs = q + np.outer(np.linspace(0, 1, 21), d)
        c1, c2 = oracle.arm_clearances(lengths, circles, qs[:, 0], qs[:, 1])
        c = np.minimum(c1, c2)
        assert c.min() >= min(c[0], c[-1]) - margin - 1e-12


def test_cost_fields_are_dijkstras_costs_and_show_where_cutting_corners_pays():
    rng = np.random.default_rng(4)
    for wrap in (False, True):
        grid = oracle.grid_clutter(rng, 30, 40, 14)
        free = [tuple(int(v) for v in c) for c in np.argwhere(~grid)]
        start = free[0]
        for cut in (False, True):
            field = oracle.cost_field(grid, start, wrap, cut_corners=cut)
            for k in rng.integers(len(free), size=15):
                assert field[free[k]] == pytest.approx(oracle.dijkstra(grid, start, free[k], wrap, cut_corners=cut)[0])
    g = np.zeros((3, 3), dtype=bool)
    g[1, 1] = True
    pays = oracle.corner_cutting_pays(g, (0, 1), False)
    assert pays[1, 2] and pays[1, 0]            # sqrt 2 past the occupied centre instead of 2
    assert pays[2, 1] and not pays[0, 2]        # 2 sqrt 2 instead of 4; straight ahead
    g[0, 1] = g[1, 0] = True
    assert not oracle.corner_cutting_pays(g, (2, 2), False)[0, 0]   # walled in: no valid path to beat
