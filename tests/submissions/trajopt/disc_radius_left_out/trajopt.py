# expect: fails obstacle_cost_matches obstacle_gradient_matches objective_matches optimize_clears_obstacles
# Bug: d = |p - c| - r: the robot is its centre point, robot_radius never subtracted.
"""trajopt: explicit loops, normal perturbations of the interior waypoints."""
import math

import numpy as np

ROBOT_RADIUS = 0.037


def straight_line(start, goal, n_waypoints):
    s = np.array(start, dtype=float)
    g = np.array(goal, dtype=float)
    N = int(n_waypoints)
    return np.array([s + (g - s) * i / (N + 1) for i in range(N + 2)])


def smoothness_cost(xi):
    total = 0.0
    for i in range(len(xi) - 1):
        dx = float(xi[i + 1][0]) - float(xi[i][0])
        dy = float(xi[i + 1][1]) - float(xi[i][1])
        total += dx * dx + dy * dy
    return 0.5 * total


def smoothness_gradient(xi):
    xi = np.array(xi, dtype=float)
    g = np.zeros_like(xi)
    for i in range(1, len(xi) - 1):
        g[i] = 2 * xi[i] - xi[i - 1] - xi[i + 1]
    return g


def _c(d, eps):
    if d < 0:
        return -d + eps / 2
    if d <= eps:
        return (d - eps) ** 2 / (2 * eps)
    return 0.0


def _dc(d, eps):
    if d < 0:
        return -1.0
    if d <= eps:
        return (d - eps) / eps
    return 0.0


def obstacle_cost(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    total = 0.0
    for p in xi:
        for cx, cy, r in obstacles:
            d = math.hypot(float(p[0]) - cx, float(p[1]) - cy) - r
            total += _c(d, epsilon)
    return total


def obstacle_gradient(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    xi = np.array(xi, dtype=float)
    g = np.zeros_like(xi)
    for i in range(1, len(xi) - 1):
        for cx, cy, r in obstacles:
            v = xi[i] - np.array([cx, cy], dtype=float)
            n = float(np.linalg.norm(v))
            d = n - r
            g[i] += _dc(d, epsilon) * v / n
    return g


def objective(xi, obstacles, params):
    return smoothness_cost(xi) + params["weight"] * obstacle_cost(
        xi, obstacles, params["epsilon"], params["robot_radius"])


def objective_gradient(xi, obstacles, params):
    return smoothness_gradient(xi) + params["weight"] * obstacle_gradient(
        xi, obstacles, params["epsilon"], params["robot_radius"])


def numerical_gradient(xi, obstacles, params, delta=1e-6):
    xi = np.array(xi, dtype=float)
    base = objective(xi, obstacles, params)
    g = np.zeros_like(xi)
    for i in range(1, len(xi) - 1):
        for k in (0, 1):
            moved = xi.copy()
            moved[i, k] = moved[i, k] + delta
            g[i, k] = (objective(moved, obstacles, params) - base) / delta
    return g


def in_collision(xi, obstacles, robot_radius=ROBOT_RADIUS):
    xi = np.array(xi, dtype=float)
    for cx, cy, r in obstacles:
        c = np.array([cx, cy], dtype=float)
        for i in range(len(xi) - 1):
            a, b = xi[i], xi[i + 1]
            ab = b - a
            L2 = float(ab @ ab)
            t = 0.0 if L2 == 0 else min(1.0, max(0.0, float((c - a) @ ab) / L2))
            if np.linalg.norm(a + t * ab - c) < r + robot_radius:
                return True
    return False


def optimize(xi0, obstacles, params, step_size=0.1, tolerance=1e-3, max_iterations=1000):
    xi = np.array(xi0, dtype=float)
    history = [objective(xi, obstacles, params)]
    for _ in range(max_iterations):
        g = objective_gradient(xi, obstacles, params)
        if np.linalg.norm(g) <= tolerance:
            return xi, "converged", history
        xi = xi - step_size * g
        history.append(objective(xi, obstacles, params))
    if np.linalg.norm(objective_gradient(xi, obstacles, params)) <= tolerance:
        return xi, "converged", history
    return xi, "max_iterations", history


def plan(start, goal, obstacles, params, n_waypoints=16, restarts=5, seed=0, step_size=0.1,
         tolerance=1e-3, max_iterations=1000):
    rng = np.random.default_rng(seed)
    line = straight_line(start, goal, n_waypoints)
    scale = 0.1 * float(np.linalg.norm(line[-1] - line[0]))
    attempts = 0
    xi = None
    for attempt in range(restarts + 1):
        init = line.copy()
        if attempt > 0:
            init[1:-1] += rng.normal(0.0, max(scale, 0.03), size=(n_waypoints, 2))
        xi, _, _ = optimize(init, obstacles, params, step_size, tolerance, max_iterations)
        attempts += 1
        if not in_collision(xi, obstacles, params["robot_radius"]):
            break
    return xi, attempts
