"""Public scenarios of lab cspace.

Grids are compared with the grader's own geometry (geometry.py: separating axes for the
polygons, exact segment distances for the arm), never with the reference solution: cells the
C-obstacle boundary crosses accept either answer, every other cell must agree. Paths are
validated step by step and their cost compared with the grader's Dijkstra (any optimal path
passes, ties included). Planned paths are then executed in pybullet and checked with its own
collision queries (bullet_check.py).

The check_* functions take explicit cases; hidden.py feeds them random ones. They collect
what their figures show in records of plain data and hand the verdict a partial of a *_figure
function: the report draws it only when it shows it (never for a hidden scenario at full
marks), after the student's worker and the pybullet world are gone.
"""
import math
from functools import partial

import numpy as np

from autograder.scenario import BadReturnValue, Tally, scenario

from . import bullet_check, figures
from .geometry import (arm_clearances, arm_points, arm_step_margin, as_cells, cell_angles, cell_centres,
                       cell_of_angles, cell_of_point, centre_of_cell, dijkstra, expected_arm,
                       expected_translating, joint_grid, offset_polygon, validate_path)

PATH_SLACK = 0.005     # m of clearance kept on top of the step margin in the pybullet runs
COST_TOLERANCE = 1e-6


# --- helpers ----------------------------------------------------------------------------
def as_grid(value, shape, what, rows="rows", columns="columns"):
    """The student's grid as a bool array of exactly `shape`, or BadReturnValue."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        raise BadReturnValue(f"{what} returned {type(value).__name__}, expected a {shape} bool array") from None
    if array.dtype.kind not in "biuf" or array.ndim != 2:
        raise BadReturnValue(f"{what} returned {type(value).__name__} of shape {array.shape}, "
                             f"expected a bool array of shape {shape}")
    if array.shape != tuple(shape):
        hint = f" (transposed? rows are {rows}, columns {columns})" if array.shape == tuple(shape)[::-1] else ""
        raise BadReturnValue(f"{what} returned shape {array.shape}, expected {tuple(shape)}{hint}")
    if array.dtype.kind == "f" and not np.all(np.isfinite(array)):
        raise BadReturnValue(f"{what} returned non-finite values")
    return array.astype(bool)


def polygon_list(polygons):
    return [np.asarray(p, dtype=float).tolist() for p in polygons]


def step_counts(cells, shape, wrap):
    rows, cols = shape
    straight = diagonal = 0
    for a, b in zip(cells[:-1], cells[1:]):
        di, dj = b[0] - a[0], b[1] - a[1]
        if wrap:
            di, dj = (di + 1) % rows - 1, (dj + 1) % cols - 1
        if di and dj:
            diagonal += 1
        else:
            straight += 1
    return straight, diagonal


def clearance_text(worst):
    if worst is None:
        return ""
    if not math.isfinite(worst):
        return f", smallest clearance > {bullet_check.SEARCH * 1000:.0f} mm"
    return f", smallest clearance {worst * 1000:.1f} mm"


def describe_cost(cells, shape, wrap):
    s, d = step_counts(cells, shape, wrap)
    return f"{s} straight + {d} diagonal steps"


# --- translating robot ------------------------------------------------------------------
def translating_hint(grid, robot, obstacles, bounds, resolution):
    """Why a grid might be wrong: is it the C-space of the unreflected robot?"""
    unreflected, flexible, _ = expected_translating(-np.asarray(robot, dtype=float), obstacles, bounds, resolution)
    if not np.any((grid != unreflected) & ~flexible):
        return " (this is the grid of the robot NOT reflected: the C-obstacle is O + (-R))"
    return ""


def check_translating(ctx, cases, title):
    """cases: dicts name, robot (k, 2), obstacles [(m, 2)], bounds, resolution."""
    tally, records, total_wrong = Tally(), [], 0
    for index, case in enumerate(cases):
        robot = np.asarray(case["robot"], dtype=float)
        obstacles = [np.asarray(o, dtype=float) for o in case["obstacles"]]
        bounds, resolution = tuple(float(b) for b in case["bounds"]), float(case["resolution"])
        occupied, flexible, signed = expected_translating(robot, obstacles, bounds, resolution)
        record = dict(case=case, grid=None, occupied=occupied, flexible=flexible, signed=signed)
        records.append(record)
        with tally.case(case["name"]) as c:
            # lists for some cases, numpy arrays for others: the contract accepts both
            args = ((robot.tolist(), polygon_list(obstacles), list(bounds)) if index % 2 == 0
                    else (robot, obstacles, np.array(bounds)))
            grid = as_grid(ctx.student.translating_cspace(*args, resolution),
                           occupied.shape, "translating_cspace", rows="y", columns="x")
            record["grid"] = grid
            extra, missed = grid & ~occupied & ~flexible, ~grid & occupied & ~flexible
            wrong = int(extra.sum() + missed.sum())
            total_wrong += wrong
            if wrong:
                px, py = cell_centres(bounds, resolution)
                first = np.argwhere(extra | missed)[0]
                i, j = int(first[0]), int(first[1])
                at = f"cell ({i}, {j}) at ({px[i, j]:.3f}, {py[i, j]:.3f})"
                if extra[i, j]:
                    detail = f"{at} is marked occupied but the robot there is {signed[i, j]:.3f} m clear"
                else:
                    detail = f"{at} is marked free but the robot there overlaps an obstacle by {-signed[i, j]:.3f} m"
                c.check(False, f"{wrong} cells wrong away from the C-obstacle boundaries "
                               f"({int(extra.sum())} occupied that should be free, {int(missed.sum())} free that "
                               f"should be occupied); e.g. {detail}"
                               + translating_hint(grid, robot, obstacles, bounds, resolution))
    figure = partial(translating_figure, records, title)
    return tally.verdict("C-space grids agree with the grader's separating-axis test (boundary cells excepted)",
                         metrics={"cases": len(cases), "wrong cells": total_wrong}, figures=[figure])


def translating_figure(records, title):
    """One panel per case: the student's grid over the workspace (both are in metres, since the
    C-space of a translating robot is the plane of its reference point)."""
    figure, axes = figures.panels(len(records), 1, width=4.3, height=3.9, title=title)
    for a, record in zip(axes[0], records):
        case = record["case"]
        bounds, res = case["bounds"], case["resolution"]
        robot = np.asarray(case["robot"], dtype=float)
        extent = (bounds[0], bounds[1], bounds[2], bounds[3])
        handles = []
        if record["grid"] is not None:
            handles = figures.draw_grid(a, record["grid"], extent, record["occupied"], record["flexible"])
        else:
            a.text(0.5, 0.5, "no grid returned", transform=a.transAxes, ha="center")
        px, py = cell_centres(bounds, res)
        handles += figures.draw_boundary(a, px, py, record["signed"])
        figures.draw_polygons(a, case["obstacles"], alpha=0.8)
        handles.append(figures.Patch(facecolor=figures.REFERENCE_COLOR, edgecolor="black", label="obstacle"))
        probe = case.get("probe", ((bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2))
        figures.draw_robot_at(a, robot, probe, alpha=0.6)
        handles.append(figures.Patch(color=figures.PATH_COLOR, alpha=0.6, label="robot (x: reference point)"))
        a.set_xlim(bounds[0], bounds[1])
        a.set_ylim(bounds[2], bounds[3])
        a.set_aspect("equal")
        a.set_title(case["name"], fontsize=9)
        a.set_xlabel("x (m)  [column j]")
        a.set_ylabel("y (m)  [row i]")
        a.legend(handles=handles, loc="upper right", fontsize=6, framealpha=0.9)
    return figure


def box(x0, x1, y0, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


PUBLIC_TRANSLATING = [
    dict(name="square robot",
         robot=box(-0.15, 0.15, -0.15, 0.15),
         obstacles=[[[0.2, -0.6], [0.9, -0.4], [0.5, 0.3]],
                    [[-1.0, 0.3], [-0.6, 0.1], [-0.3, 0.5], [-0.5, 0.9], [-0.9, 0.8]]],
         bounds=(-1.5, 2.5, -1.0, 1.5), resolution=1 / 32, probe=(1.6, 0.8)),
    dict(name="triangle held at a corner",
         robot=[[0.0, 0.0], [0.5, 0.1], [0.1, 0.35]],
         obstacles=[[[0.0, 0.0], [0.6, 0.0], [0.6, 0.5], [0.0, 0.5]],
                    [[1.4, -0.8], [2.0, -0.5], [1.6, -0.1]],
                    [[-1.2, -0.9], [-0.6, -0.9], [-0.9, -0.4]]],
         bounds=(-1.5, 2.5, -1.0, 1.5), resolution=1 / 32, probe=(1.0, 0.9)),
    dict(name="bar held at one end",
         robot=box(0.0, 0.9, -0.04, 0.04),
         obstacles=[box(0.4, 0.5, -0.5, 0.5), [[1.5, 1.0], [2.2, 0.2], [2.4, 1.3]]],
         bounds=(-1.0, 3.0, -1.0, 1.5), resolution=1 / 32, probe=(1.0, -0.7)),
    dict(name="kite, tall bounds",
         robot=[[-0.1, -0.3], [0.25, 0.0], [0.0, 0.2], [-0.2, 0.05]],
         obstacles=[[[0.5, 1.2], [1.1, 1.4], [0.9, 2.1], [0.4, 1.8]], box(1.2, 1.9, 2.6, 2.8),
                    [[0.2, 3.2], [0.8, 3.0], [0.6, 3.6]]],
         bounds=(0.0, 2.5, 1.0, 4.0), resolution=1 / 32, probe=(1.8, 1.5)),
]


@scenario(points=14)
def translating_cspace_matches(ctx):
    """Translating robots' C-spaces (asymmetric robots, thin obstacles) agree cell by cell"""
    return check_translating(ctx, PUBLIC_TRANSLATING, "Your translating_cspace: C-obstacles = O + (-R)")


# --- arm --------------------------------------------------------------------------------
def arm_hint(grid, lengths, circles, n, flexible):
    """Compare a wrong grid with common mistakes: one link ignored, only joint points tested."""
    q = joint_grid(n)
    q1, q2 = np.meshgrid(q, q, indexing="ij")
    c1, c2 = arm_clearances(lengths, circles, q1, q2)
    ex, ey, tx, ty = arm_points(lengths, q1, q2)
    ends = np.zeros_like(grid)
    for cx, cy, r in circles:
        ends |= (np.hypot(ex - cx, ey - cy) <= r) | (np.hypot(tx - cx, ty - cy) <= r) | (math.hypot(cx, cy) <= r)
    for variant, what in ((c1 <= 0, "only link 1 is checked"), (c2 <= 0, "only link 2 is checked"),
                          (ends, "only the joints and the tip are checked, not the links between them")):
        firm = ~flexible
        if np.mean(variant[firm] == grid[firm]) > 0.995:
            return f" (looks as if {what})"
    return ""


def check_arm(ctx, cases, title):
    """cases: dicts name, lengths, circles [(cx, cy, r)], n (None: call without n, expect 180)."""
    tally, records, total_wrong = Tally(), [], 0
    for index, case in enumerate(cases):
        lengths, circles = tuple(case["lengths"]), [tuple(c) for c in case["circles"]]
        n = case.get("n") or 180
        occupied, flexible, clearance = expected_arm(lengths, circles, n)
        record = dict(case=case, grid=None, occupied=occupied, flexible=flexible, clearance=clearance, wrong_q=None)
        records.append(record)
        with tally.case(case["name"]) as c:
            args = ((list(lengths), [list(x) for x in circles]) if index % 2 == 0
                    else (np.array(lengths), np.array(circles)))
            raw = ctx.student.arm_cspace(*args) if case.get("n") is None else ctx.student.arm_cspace(*args, n=n)
            grid = as_grid(raw, (n, n), "arm_cspace" + ("" if case.get("n") else " with the default n"),
                           rows="q1", columns="q2")
            record["grid"] = grid
            extra, missed = grid & ~occupied & ~flexible, ~grid & occupied & ~flexible
            wrong = int(extra.sum() + missed.sum())
            total_wrong += wrong
            if wrong:
                first = np.argwhere(extra | missed)[0]
                i, j = int(first[0]), int(first[1])
                q = cell_angles(n, (i, j))
                record["wrong_q"] = q
                at = f"cell ({i}, {j}), q = ({q[0]:.3f}, {q[1]:.3f})"
                if extra[i, j]:
                    detail = f"{at} is marked occupied but the arm there is {clearance[i, j]:.3f} m clear"
                else:
                    detail = f"{at} is marked free but the arm there reaches {-clearance[i, j]:.3f} m into a circle"
                c.check(False, f"{wrong} cells wrong away from the C-obstacle boundaries; e.g. {detail}"
                               + arm_hint(grid, lengths, circles, n, flexible))
    figure = partial(arm_figure, records, title)
    return tally.verdict("arm C-spaces agree with the grader's exact segment distances (boundary cells excepted)",
                         metrics={"cases": len(cases), "wrong cells": total_wrong}, figures=[figure])


def arm_figure(records, title):
    """One column per case: the student's C-space above, the workspace (and the first wrong cell) below."""
    figure, axes = figures.panels(len(records), 2, width=4.2, height=3.9, title=title)
    for column, record in enumerate(records):
        case = record["case"]
        top, bottom = axes[0, column], axes[1, column]
        n = case.get("n") or 180
        if record["grid"] is not None:
            handles = figures.draw_arm_cspace(top, record["grid"], record["occupied"], record["flexible"],
                                              record["clearance"])
        else:
            handles = figures.draw_arm_cspace(top, np.zeros((n, n), dtype=bool), signed=record["clearance"])
            top.text(0.5, 0.5, "no grid returned", transform=top.transAxes, ha="center")
        top.legend(handles=handles, loc="upper right", fontsize=6, framealpha=0.9)
        top.set_title(f"{case['name']}: your C-space (n = {n})", fontsize=9)
        figures.draw_arm_workspace(bottom, case["lengths"], case["circles"], [], highlight=record["wrong_q"],
                                   highlight_label="arm at the first wrong cell")
        if record["wrong_q"] is not None:
            top.plot(*record["wrong_q"], "o", markersize=10, markerfacecolor="none", markeredgecolor=FAIL_MARK, mew=2)
            bottom.set_title("workspace: the arm at the first wrong cell", fontsize=9)
        else:
            bottom.set_title("workspace (base at the origin)", fontsize=9)
        bottom.legend(loc="upper right", fontsize=6)
    return figure


FAIL_MARK = figures.EXTRA_COLOR

PUBLIC_ARMS = [
    dict(name="two circles, default n", lengths=(1.0, 0.8),
         circles=[(1.2, 0.6, 0.25), (-0.9, -0.9, 0.3)], n=None),
    dict(name="circle mid-link", lengths=(0.6, 0.6),
         circles=[(0.3, -0.3, 0.08), (0.0, 0.9, 0.1)], n=120),
    dict(name="long forearm", lengths=(0.5, 0.9),
         circles=[(0.9, -0.6, 0.2), (-0.4, 0.8, 0.15), (-1.0, -0.2, 0.1)], n=90),
]


@scenario(points=14)
def arm_cspace_matches(ctx):
    """2-link arm C-spaces among circles agree cell by cell (both links, their whole length)"""
    return check_arm(ctx, PUBLIC_ARMS, "Your arm_cspace: rows q1, columns q2; both links are segments")


# --- planning ---------------------------------------------------------------------------
def check_plan(ctx, cases, title, panels=4):
    """cases: dicts name, grid (bool), start, goal, wrap. Valid and optimal, or [] if none.
    The figure shows `panels` cases, failed ones first."""
    tally, drawn, worst_excess = Tally(), [], 0.0
    for case in cases:
        grid = np.asarray(case["grid"], dtype=bool)
        start, goal, wrap = tuple(case["start"]), tuple(case["goal"]), bool(case["wrap"])
        best, optimal = dijkstra(grid, start, goal, wrap)
        record = dict(name=case["name"], grid=grid, start=start, goal=goal, wrap=wrap, optimal=optimal,
                      cells=None, ok=False, bad_cell=None)
        drawn.append(record)
        with tally.case(case["name"] + (" (wrap)" if wrap else "")) as c:
            raw = ctx.student.plan(grid, list(start), list(goal), wrap=wrap)
            try:
                cells = as_cells(raw)
            except ValueError as exc:
                raise BadReturnValue(str(exc)) from None
            record["cells"] = cells
            if math.isinf(best):
                why = ("the start is occupied" if grid[start] else "the goal is occupied" if grid[goal]
                       else "no path exists")
                c.check(not cells, f"{why}, so plan must return [], but it returned {len(cells)} cells")
                if cells:
                    cost, reason = validate_path(grid, cells, start, goal, wrap)
                    if reason:
                        c.why += f"; besides, {reason}"
            elif c.check(bool(cells), f"returned [] but a path of cost {best:.3f} exists "
                                      f"({describe_cost(optimal, grid.shape, wrap)})"):
                cost, reason = validate_path(grid, cells, start, goal, wrap)
                if reason:
                    c.check(False, reason)
                    if reason.startswith("step "):
                        record["bad_cell"] = cells[int(reason.split(":")[0].split()[1])]
                else:
                    worst_excess = max(worst_excess, cost - best)
                    c.check(cost <= best + COST_TOLERANCE,
                            f"path cost {cost:.3f} ({describe_cost(cells, grid.shape, wrap)}), but the optimum is "
                            f"{best:.3f} ({describe_cost(optimal, grid.shape, wrap)})")
        record["ok"] = tally.cases[-1].ok
    figure = partial(figures.plan_figure, drawn, title, most=panels)
    return tally.verdict("paths valid and of optimal cost ([] when there is none)",
                         metrics={"cases": len(cases), "worst excess cost": worst_excess}, figures=[figure])


def blank(rows, cols):
    return np.zeros((rows, cols), dtype=bool)


def grid_room():
    g = blank(30, 40)
    g[8:22, 14:24] = True
    g[0:6, 30] = True
    return g


def grid_diagonal_wall():
    """A wall of single cells along a diagonal: impassable unless corners are cut."""
    g = blank(40, 40)
    for k in range(30):
        g[k, k + 6] = True
    return g


def grid_two_corridors():
    """A V of diagonal steps (20 steps, cost 28.3) or a U of straight ones (24 steps, cost 24):
    counting a diagonal as 1 picks the V."""
    g = np.ones((16, 23), dtype=bool)
    for t in range(11):                          # the V, 3 cells wide so diagonal moves are legal
        for row, col in ((3 + t, 1 + t), (3 + t, 21 - t)):
            g[row, col - 1:col + 2] = False
    g[1:4, 1] = False                            # the U: down from S, along row 1, up to G
    g[1, 1:22] = False
    g[1:4, 21] = False
    return g


def grid_clutter(rng, rows, cols, blocks, size=(2, 9)):
    g = blank(rows, cols)
    for _ in range(blocks):
        h, w = rng.integers(*size, 2)
        i, j = rng.integers(0, rows - h), rng.integers(0, cols - w)
        g[i:i + h, j:j + w] = True
    return g


def free_cell_far_from(grid, rng, anchor=None, wrap=False, min_distance=0):
    """A random free cell (reachable from anchor, at least min_distance cells from it)."""
    from .geometry import reachable
    mask = ~grid if anchor is None else reachable(grid, anchor, wrap)
    cells = np.argwhere(mask)
    if anchor is not None:
        far = cells[np.max(np.abs(cells - np.asarray(anchor)), axis=1) >= min_distance]
        cells = far if len(far) else cells
    return tuple(int(v) for v in cells[rng.integers(len(cells))])


def public_plan_cases(rng):
    clutter = grid_clutter(rng, 50, 60, 22)
    start = free_cell_far_from(clutter, rng)
    goal = free_cell_far_from(clutter, rng, anchor=start, min_distance=35)
    return [
        dict(name="room with a block", grid=grid_room(), start=(3, 3), goal=(26, 36), wrap=False),
        dict(name="diagonal wall", grid=grid_diagonal_wall(), start=(25, 10), goal=(8, 30), wrap=False),
        dict(name="two corridors", grid=grid_two_corridors(), start=(3, 1), goal=(3, 21), wrap=False),
        dict(name="clutter", grid=clutter, start=start, goal=goal, wrap=False),
    ]


@scenario(points=12)
def plan_optimal(ctx):
    """plan finds valid minimum-cost 8-connected paths (no corner cutting)"""
    return check_plan(ctx, public_plan_cases(ctx.rng), "Your plan: valid steps, optimal cost")


def grid_walls_apart():
    """Two full-height walls: the strips left and right of them meet only across the edge."""
    g = blank(30, 50)
    g[:, 12] = True
    g[:, 38] = True
    g[10:20, 2:6] = True
    return g


def grid_seam():
    g = blank(40, 50)
    g[18:22, 5:45] = True
    g[0:12, 20:23] = True
    return g


def wrap_cases():
    return [
        dict(name="walls apart", grid=grid_walls_apart(), start=(24, 7), goal=(12, 45), wrap=True),
        dict(name="across the seam", grid=grid_seam(), start=(2, 30), goal=(36, 27), wrap=True),
        dict(name="through a corner", grid=grid_seam(), start=(2, 2), goal=(37, 47), wrap=True),
        dict(name="same, no wrap", grid=grid_seam(), start=(2, 30), goal=(36, 27), wrap=False),
    ]


@scenario(points=8)
def plan_wrap(ctx):
    """plan with wrap=True uses the wrap-around (a torus), and never with wrap=False"""
    return check_plan(ctx, wrap_cases(), "Your plan on a torus (wrap=True) and on a plain grid")


def grid_enclosed():
    g = blank(30, 30)
    g[10:20, 10] = g[10:20, 19] = True
    g[10, 10:20] = g[19, 10:20] = True
    return g


def grid_pinhole():
    """Two rooms that touch only at a corner: a diagonal move through it would cut corners."""
    g = blank(20, 20)
    g[:, 10] = True
    g[9, 10] = False
    g[9, 9] = g[8, 10] = True                   # keep only the diagonal (8, 9) -> (9, 10)...
    g[10, 10] = True
    g[9, 11] = True                              # ...and (9, 10) -> (10, 11) both blocked sides
    return g


def edge_cases():
    enclosed = grid_enclosed()
    occupied_start = blank(20, 20)
    occupied_start[5, 5] = True
    return [
        dict(name="goal walled in", grid=enclosed, start=(2, 2), goal=(15, 15), wrap=False),
        dict(name="walled in, torus", grid=enclosed, start=(2, 2), goal=(15, 15), wrap=True),
        dict(name="corner pinhole", grid=grid_pinhole(), start=(9, 3), goal=(9, 16), wrap=False),
        dict(name="start occupied", grid=occupied_start, start=(5, 5), goal=(15, 15), wrap=False),
        dict(name="goal occupied", grid=occupied_start, start=(15, 15), goal=(5, 5), wrap=True),
        dict(name="start is the goal", grid=enclosed, start=(4, 25), goal=(4, 25), wrap=False),
    ]


@scenario(points=6)
def plan_edge_cases(ctx):
    """plan returns [] when no path exists or start/goal is occupied, [start] when start = goal"""
    return check_plan(ctx, edge_cases(), "Your plan on the edge cases", panels=2)


# --- paths in pybullet ------------------------------------------------------------------
def arm_run_case(ctx, case, record):
    """Grid (circles grown by the link radius and a step margin), plan on the torus, run."""
    lengths, circles, n = tuple(case["lengths"]), [tuple(c) for c in case["circles"]], int(case["n"])
    grow = bullet_check.LINK_RADIUS + arm_step_margin(lengths, n) + PATH_SLACK
    grown = [(cx, cy, r + grow) for cx, cy, r in circles]
    record.update(grown=grown, lengths=lengths, circles=circles, n=n)
    grid = as_grid(ctx.student.arm_cspace(list(lengths), [list(c) for c in grown], n=n), (n, n), "arm_cspace",
                   rows="q1", columns="q2")
    record["grid"] = grid
    start, goal = cell_of_angles(n, case["start_q"]), cell_of_angles(n, case["goal_q"])
    record.update(start=start, goal=goal)
    if grid[start] or grid[goal]:
        return False, (f"your arm_cspace marks the {'start' if grid[start] else 'goal'} cell "
                       f"{start if grid[start] else goal} occupied, but the arm there is clear of the grown circles")
    cells = as_cells(ctx.student.plan(grid, list(start), list(goal), wrap=True))
    record["cells"] = cells
    if not cells:
        best, _ = dijkstra(grid, start, goal, wrap=True)
        exists = f"a path of cost {best:.2f} exists on your own grid" if math.isfinite(best) else \
            "your grid has no path, but the true C-space has one"
        return False, f"plan returned [] from {start} to {goal} with wrap=True; {exists}"
    cost, reason = validate_path(grid, cells, start, goal, wrap=True)
    if reason:
        return False, reason
    path_q = np.array([cell_angles(n, c) for c in cells])
    run = bullet_check.run_arm_path(ctx.world, lengths, circles, path_q)
    record["run"] = run
    worst = run["clearance"][run["worst_index"]]
    record["worst"] = float(run["clearance"].min())
    if worst <= 0.0:
        q = run["q"][run["worst_index"]]
        return False, (f"in pybullet the arm first touches circle {run['worst_obstacle']} at q = ({q[0]:.3f}, "
                       f"{q[1]:.3f}), configuration {run['worst_index']} of {len(run['q'])} along the interpolated "
                       f"path (up to {-record['worst'] * 1000:.0f} mm deep)")
    return True, ""


def check_arm_path(ctx, cases, title):
    """cases: dicts name, lengths, circles, n, start_q, goal_q. Planned on the student's own grid."""
    tally, records = Tally(), []
    for case in cases:
        record = dict(case=case, grid=None, cells=None, run=None, worst=None)
        records.append(record)
        with tally.case(case["name"]) as c:
            try:
                ok, why = arm_run_case(ctx, case, record)
            except ValueError as exc:   # as_cells on a malformed path
                raise BadReturnValue(str(exc)) from None
            c.check(ok, why)
        if records[-1].get("run") is not None:
            ctx.world.reset()
    figure = partial(arm_path_figure, records, title)
    worst = [r["worst"] for r in records if r["worst"] is not None]
    return tally.verdict("arm paths executed in pybullet without contact",
                         metrics={"cases": len(cases), "smallest clearance (m)": min(worst) if worst else float("nan")},
                         figures=[figure])


def arm_path_figure(records, title):
    """One row per case: the path on the student's grid, and the arm along it in pybullet."""
    figure, axes = figures.panels(2, len(records), width=4.6, height=4.2, title=title)
    for row, record in enumerate(records):
        case = record["case"]
        left, right = axes[row, 0], axes[row, 1]
        n = int(case["n"])
        grid = record["grid"] if record["grid"] is not None else np.zeros((n, n), dtype=bool)
        handles = figures.draw_arm_cspace(left, grid)
        cells = record["cells"] or []
        ok = record["run"] is not None and record["worst"] is not None and record["worst"] > 0
        handles += figures.draw_cells_path(left, cells, (n, n), figures.arm_cell_xy(n),
                                           color=figures.PASS_COLOR if ok else figures.FAIL_COLOR)
        for q, marker, label in ((case["start_q"], "^", "start"), (case["goal_q"], "*", "goal")):
            left.plot(*q, marker, color="black", markersize=10)
            handles.append(figures.Line2D([], [], marker=marker, color="black", linestyle="", label=label))
        left.legend(handles=handles, loc="upper right", fontsize=6, framealpha=0.9)
        left.set_title(f"{case['name']}: C-space of the grown circles", fontsize=9)
        run = record["run"]
        configurations = run["q"] if run is not None else np.array([case["start_q"], case["goal_q"]])
        highlight = None
        if run is not None and record["worst"] <= 0:
            highlight = run["q"][run["worst_index"]]
        figures.draw_arm_workspace(right, case["lengths"], case["circles"], configurations, highlight=highlight,
                                   grown=record.get("grown"))
        clearance = clearance_text(record["worst"])
        right.set_title(f"in pybullet{clearance}", fontsize=9)
        right.legend(loc="upper right", fontsize=6)
    return figure


PUBLIC_ARM_RUNS = [
    dict(name="round the back", lengths=(0.5, 0.4), n=90,
         circles=[(0.3, 0.0, 0.06), (-0.55, 0.45, 0.08), (0.0, -0.72, 0.1), (-0.45, -0.5, 0.06)],
         start_q=(0.8, 0.4), goal_q=(-0.8, -0.6)),
    dict(name="fold through pi", lengths=(0.6, 0.45), n=90,
         circles=[(0.35 * np.cos(a), 0.35 * np.sin(a), 0.06) for a in (-1.3, 1.3)]
                 + [(0.9 * np.cos(a), 0.9 * np.sin(a), 0.08) for a in np.linspace(-1.0, 1.0, 9)],
         start_q=(-0.6, 2.95), goal_q=(0.6, -2.9)),
]


@scenario(points=10)
def arm_path_in_pybullet(ctx):
    """Your arm_cspace + plan(wrap=True): the path, run on a simulated arm, touches no obstacle"""
    return check_arm_path(ctx, PUBLIC_ARM_RUNS, "Your planned arm paths, executed in pybullet")


def translation_run_case(ctx, case, record):
    core, obstacles = np.asarray(case["robot"], dtype=float), [np.asarray(o, dtype=float) for o in case["obstacles"]]
    bounds, res = tuple(case["bounds"]), float(case["resolution"])
    grown = offset_polygon(core, res / math.sqrt(2) + PATH_SLACK)
    record["grown"] = grown
    occupied, _, _ = expected_translating(grown, obstacles, bounds, res)
    grid = as_grid(ctx.student.translating_cspace(grown.tolist(), polygon_list(obstacles), list(bounds), res),
                   occupied.shape, "translating_cspace", rows="y", columns="x")
    record["grid"] = grid
    start, goal = cell_of_point(bounds, res, case["start"]), cell_of_point(bounds, res, case["goal"])
    record.update(start=start, goal=goal)
    if grid[start] or grid[goal]:
        return False, (f"your translating_cspace marks the {'start' if grid[start] else 'goal'} cell occupied, "
                       "but the robot there is clear")
    cells = as_cells(ctx.student.plan(grid, list(start), list(goal), wrap=False))
    record["cells"] = cells
    if not cells:
        return False, f"plan returned [] from {start} to {goal}, but a path exists"
    cost, reason = validate_path(grid, cells, start, goal, wrap=False)
    if reason:
        return False, reason
    points = np.array([centre_of_cell(bounds, res, c) for c in cells])
    run = bullet_check.run_translation(ctx.world, core, obstacles, points)
    record["run"] = run
    worst = float(run["clearance"][run["worst_index"]])
    record["worst"] = float(run["clearance"].min())
    if worst <= 0.0:
        p = run["positions"][run["worst_index"]]
        return False, (f"in pybullet the robot first touches obstacle {run['worst_obstacle']} at ({p[0]:.3f}, "
                       f"{p[1]:.3f}) (up to {-record['worst'] * 1000:.0f} mm deep along the path)")
    return True, ""


def check_translating_path(ctx, cases, title):
    """cases: dicts name, robot (the prism's polygon), obstacles, bounds, resolution, start, goal (points)."""
    tally, records = Tally(), []
    for case in cases:
        record = dict(case=case, grid=None, cells=None, run=None, worst=None)
        records.append(record)
        with tally.case(case["name"]) as c:
            try:
                ok, why = translation_run_case(ctx, case, record)
            except ValueError as exc:
                raise BadReturnValue(str(exc)) from None
            c.check(ok, why)
        if record["run"] is not None:
            ctx.world.reset()
    figure = partial(translation_path_figure, records, title)
    worst = [r["worst"] for r in records if r["worst"] is not None]
    return tally.verdict("robot paths executed in pybullet without contact",
                         metrics={"cases": len(cases), "smallest clearance (m)": min(worst) if worst else float("nan")},
                         figures=[figure])


def translation_path_figure(records, title):
    """One panel per case: the path on the student's grid, the robot along it, first contact."""
    figure, axes = figures.panels(len(records), 1, width=5.2, height=4.6, title=title)
    for a, record in zip(axes[0], records):
        case = record["case"]
        bounds, res = case["bounds"], case["resolution"]
        extent = (bounds[0], bounds[1], bounds[2], bounds[3])
        handles = []
        if record["grid"] is not None:
            handles = figures.draw_grid(a, record["grid"], extent, alpha=0.35)
        figures.draw_polygons(a, case["obstacles"], alpha=1.0)
        run = record["run"]
        ok = run is not None and record["worst"] > 0
        color = figures.PASS_COLOR if ok else figures.FAIL_COLOR
        if record["cells"]:
            points = np.array([centre_of_cell(bounds, res, c) for c in record["cells"]])
            a.plot(points[:, 0], points[:, 1], "-", color=color, linewidth=2, label="your path")
            picks = np.unique(np.linspace(0, len(points) - 1, 6).round().astype(int))
            for k in picks:
                figures.draw_robot_at(a, case["robot"], points[k], color=figures.PATH_COLOR, alpha=0.25)
        if run is not None and record["worst"] <= 0:
            figures.draw_robot_at(a, case["robot"], run["positions"][run["worst_index"]], color=figures.FAIL_COLOR,
                                  alpha=0.7, label="first contact in pybullet")
        a.plot(*case["start"], "^", color="black", markersize=9, label="start")
        a.plot(*case["goal"], "*", color="black", markersize=12, label="goal")
        a.set_xlim(bounds[0], bounds[1])
        a.set_ylim(bounds[2], bounds[3])
        a.set_aspect("equal")
        clearance = clearance_text(record["worst"])
        a.set_title(f"{case['name']}{clearance}", fontsize=9)
        a.set_xlabel("x (m)")
        a.set_ylabel("y (m)")
        a.legend(handles=handles + a.get_legend_handles_labels()[0], loc="upper right", fontsize=6)
    return figure


PUBLIC_TRANSLATIONS = [
    dict(name="tail past the wall",
         robot=[[-0.5, -0.05], [0.0, -0.05], [0.0, 0.12], [-0.5, 0.05]],
         obstacles=[box(-0.4, 0.2, -0.45, 0.45), [[1.35, -0.3], [1.9, -0.6], [1.8, 0.5]]],
         bounds=(-1.0, 2.0, -1.25, 1.25), resolution=1 / 32, start=(0.3, -1.0), goal=(0.35, 1.0)),
]


@scenario(points=8)
def translating_path_in_pybullet(ctx):
    """Your translating_cspace + plan: the robot prism slid along the path touches no obstacle"""
    return check_translating_path(ctx, PUBLIC_TRANSLATIONS, "Your planned robot path, executed in pybullet")
