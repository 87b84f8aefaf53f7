# expect: full
# alternative: an adaptive step (halved when U rises, grown back up to step_size), restarts through a random via point, gradient norm by hand
"""Trajectory optimisation: descent with an adaptive step, restarts through a random via point."""
import math

import numpy as np

ROBOT_RADIUS = 0.037


def straight_line(start, goal, n_waypoints):
    a, b = np.array(start, dtype=float), np.array(goal, dtype=float)
    return a + np.linspace(0.0, 1.0, n_waypoints + 2)[:, None] * (b - a)


def smoothness_cost(xi):
    d = np.diff(np.array(xi, dtype=float), axis=0)
    return float((d ** 2).sum()) / 2.0


def smoothness_gradient(xi):
    xi = np.array(xi, dtype=float)
    g = np.zeros_like(xi)
    g[1:-1] = (xi[1:-1] - xi[:-2]) - (xi[2:] - xi[1:-1])
    return g


def _cost_and_slope(d, epsilon):
    if d < 0:
        return epsilon / 2 - d, -1.0
    if d <= epsilon:
        return (d - epsilon) ** 2 / (2 * epsilon), (d - epsilon) / epsilon
    return 0.0, 0.0


def obstacle_cost(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    xi = np.array(xi, dtype=float)
    return sum(_cost_and_slope(math.dist(p, (o[0], o[1])) - o[2] - robot_radius, epsilon)[0]
               for p in xi for o in obstacles)


def obstacle_gradient(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    xi = np.array(xi, dtype=float)
    g = np.zeros_like(xi)
    for i in range(1, len(xi) - 1):
        for o in obstacles:
            away = xi[i] - np.array(o[:2], dtype=float)
            centre = math.sqrt(away[0] ** 2 + away[1] ** 2)
            g[i] += _cost_and_slope(centre - o[2] - robot_radius, epsilon)[1] * away / centre
    return g


def objective(xi, obstacles, params):
    return (smoothness_cost(xi)
            + params["weight"] * obstacle_cost(xi, obstacles, params["epsilon"], params["robot_radius"]))


def objective_gradient(xi, obstacles, params):
    return (smoothness_gradient(xi)
            + params["weight"] * obstacle_gradient(xi, obstacles, params["epsilon"], params["robot_radius"]))


def numerical_gradient(xi, obstacles, params, delta=1e-6):
    xi = np.array(xi, dtype=float)
    f0 = objective(xi, obstacles, params)
    g = np.zeros_like(xi)
    for i in range(1, len(xi) - 1):
        for k in (0, 1):
            xi[i, k] += delta
            g[i, k] = (objective(xi, obstacles, params) - f0) / delta
            xi[i, k] -= delta
    return g


def _point_segment(p, a, b):
    ab, ap = b - a, p - a
    denominator = ab @ ab
    t = 0.0 if denominator == 0 else min(1.0, max(0.0, (ap @ ab) / denominator))
    return float(np.linalg.norm(ap - t * ab))


def in_collision(xi, obstacles, robot_radius=ROBOT_RADIUS):
    xi = np.array(xi, dtype=float)
    return any(_point_segment(np.array(o[:2], dtype=float), xi[i], xi[i + 1]) < o[2] + robot_radius
               for o in obstacles for i in range(len(xi) - 1))


def optimize(xi0, obstacles, params, step_size=0.1, tolerance=1e-3, max_iterations=1000):
    xi = np.array(xi0, dtype=float)
    u = objective(xi, obstacles, params)
    history, eta, steps = [u], step_size, 0
    while True:
        g = objective_gradient(xi, obstacles, params)
        if math.sqrt(float((g * g).sum())) <= tolerance:
            return xi, "converged", history
        if steps == max_iterations:
            return xi, "max_iterations", history
        candidate = xi - eta * g
        u_new = objective(candidate, obstacles, params)
        while u_new > u and eta > 1e-9:      # overshot: shorten the step and try again
            eta /= 2
            candidate = xi - eta * g
            u_new = objective(candidate, obstacles, params)
        xi, u = candidate, u_new
        eta = min(step_size, eta * 1.5)
        steps += 1
        history.append(u)


def plan(start, goal, obstacles, params, n_waypoints=16, restarts=5, seed=0, step_size=0.1,
         tolerance=1e-3, max_iterations=1000):
    generator = np.random.default_rng(seed)
    line = straight_line(start, goal, n_waypoints)
    middle = (line[0] + line[-1]) / 2
    spread = 0.3 * np.linalg.norm(line[-1] - line[0])
    count = 1
    xi = optimize(line, obstacles, params, step_size, tolerance, max_iterations)[0]
    while in_collision(xi, obstacles, params["robot_radius"]) and count <= restarts:
        via = middle + generator.uniform(-spread, spread, 2)
        half = (n_waypoints + 1) // 2
        first = straight_line(line[0], via, half)
        second = straight_line(via, line[-1], n_waypoints - half - 1)
        initial = np.vstack([first[:-1], second])
        xi = optimize(initial, obstacles, params, step_size, tolerance, max_iterations)[0]
        count += 1
    return xi, count
