# expect: full
# alternative: plain Python loops over waypoints and obstacles, a backtracking (Armijo) line search, normal restarts of 3 cm
"""Trajectory optimisation, written with lists and math where it reads better."""
import math

import numpy as np

ROBOT_RADIUS = 0.037


def straight_line(start, goal, n_waypoints):
    sx, sy = float(start[0]), float(start[1])
    gx, gy = float(goal[0]), float(goal[1])
    rows = []
    for i in range(n_waypoints + 2):
        t = i / (n_waypoints + 1)
        rows.append([sx + t * (gx - sx), sy + t * (gy - sy)])
    return np.array(rows)


def smoothness_cost(xi):
    total = 0.0
    for i in range(len(xi) - 1):
        dx = float(xi[i + 1][0]) - float(xi[i][0])
        dy = float(xi[i + 1][1]) - float(xi[i][1])
        total += dx * dx + dy * dy
    return total / 2


def smoothness_gradient(xi):
    n = len(xi)
    grad = np.zeros((n, 2))
    for i in range(1, n - 1):
        for k in range(2):
            grad[i, k] = 2 * float(xi[i][k]) - float(xi[i - 1][k]) - float(xi[i + 1][k])
    return grad


def _distance_and_direction(x, y, obstacle, robot_radius):
    cx, cy, r = (float(v) for v in obstacle)
    dx, dy = x - cx, y - cy
    centre = math.hypot(dx, dy)
    return centre - r - robot_radius, (dx / centre, dy / centre)


def obstacle_cost(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    total = 0.0
    for point in xi:
        for obstacle in obstacles:
            d, _ = _distance_and_direction(float(point[0]), float(point[1]), obstacle, robot_radius)
            if d < 0:
                total += epsilon / 2 - d
            elif d <= epsilon:
                total += (epsilon - d) ** 2 / (2 * epsilon)
    return total


def obstacle_gradient(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    n = len(xi)
    grad = np.zeros((n, 2))
    for i in range(1, n - 1):
        for obstacle in obstacles:
            d, (nx, ny) = _distance_and_direction(float(xi[i][0]), float(xi[i][1]), obstacle, robot_radius)
            slope = -1.0 if d < 0 else ((d - epsilon) / epsilon if d <= epsilon else 0.0)
            grad[i, 0] += slope * nx
            grad[i, 1] += slope * ny
    return grad


def objective(xi, obstacles, params):
    return smoothness_cost(xi) + params["weight"] * obstacle_cost(xi, obstacles, params["epsilon"],
                                                                  params["robot_radius"])


def objective_gradient(xi, obstacles, params):
    return smoothness_gradient(xi) + params["weight"] * obstacle_gradient(xi, obstacles, params["epsilon"],
                                                                          params["robot_radius"])


def numerical_gradient(xi, obstacles, params, delta=1e-6):
    base = [[float(v) for v in row] for row in xi]
    u = objective(base, obstacles, params)
    grad = np.zeros((len(base), 2))
    for i in range(1, len(base) - 1):
        for k in range(2):
            moved = [row[:] for row in base]
            moved[i][k] += delta
            grad[i, k] = (objective(moved, obstacles, params) - u) / delta
    return grad


def in_collision(xi, obstacles, robot_radius=ROBOT_RADIUS):
    for i in range(len(xi) - 1):
        ax, ay = float(xi[i][0]), float(xi[i][1])
        bx, by = float(xi[i + 1][0]), float(xi[i + 1][1])
        for cx, cy, r in obstacles:
            ux, uy = bx - ax, by - ay
            length2 = ux * ux + uy * uy
            t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((cx - ax) * ux + (cy - ay) * uy) / length2))
            if math.hypot(ax + t * ux - cx, ay + t * uy - cy) < r + robot_radius:
                return True
    return False


def optimize(xi0, obstacles, params, step_size=0.1, tolerance=1e-3, max_iterations=1000):
    xi = np.array(xi0, dtype=float)
    u = objective(xi, obstacles, params)
    history = [u]
    for _ in range(max_iterations):
        g = objective_gradient(xi, obstacles, params)
        squared = float(np.sum(g * g))
        if math.sqrt(squared) <= tolerance:
            return xi, "converged", history
        eta = step_size
        while True:   # Armijo: accept the step once U falls by half the first-order prediction
            trial = xi - eta * g
            u_trial = objective(trial, obstacles, params)
            if u_trial <= u - 0.5 * eta * squared or eta < 1e-12:
                break
            eta /= 2
        xi, u = trial, u_trial
        history.append(u)
    if np.linalg.norm(objective_gradient(xi, obstacles, params)) <= tolerance:
        return xi, "converged", history
    return xi, "max_iterations", history


def plan(start, goal, obstacles, params, n_waypoints=16, restarts=5, seed=0, step_size=0.1,
         tolerance=1e-3, max_iterations=1000):
    rng = np.random.default_rng(seed)
    line = straight_line(start, goal, n_waypoints)
    best = None
    for attempt in range(restarts + 1):
        start_from = line.copy()
        if attempt:
            start_from[1:-1] += rng.normal(0.0, 0.03, (n_waypoints, 2))
        xi, _, _ = optimize(start_from, obstacles, params, step_size=step_size, tolerance=tolerance,
                            max_iterations=max_iterations)
        if not in_collision(xi, obstacles, params["robot_radius"]):
            return xi, attempt + 1
        if best is None or objective(xi, obstacles, params) < objective(best, obstacles, params):
            best = xi
    return best, restarts + 1
