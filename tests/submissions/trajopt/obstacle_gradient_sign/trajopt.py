# expect: fails obstacle_gradient_matches optimize_clears_obstacles plan_through_clutter
# bug: the obstacle gradient's sign is flipped: the descent pulls the waypoints into the cylinders
"""Trajectory optimisation for the e-puck, with one typical bug (see the second line)."""
import numpy as np

ROBOT_RADIUS = 0.037


def straight_line(start, goal, n_waypoints):
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    t = np.linspace(0.0, 1.0, n_waypoints + 2)
    return np.array([start + s * (goal - start) for s in t])


def smoothness_cost(xi):
    xi = np.asarray(xi, dtype=float)
    steps = xi[1:] - xi[:-1]
    return 0.5 * float(np.sum(steps * steps))


def smoothness_gradient(xi):
    xi = np.asarray(xi, dtype=float)
    grad = np.zeros(xi.shape)
    for i in range(1, len(xi) - 1):
        grad[i] = 2 * xi[i] - xi[i - 1] - xi[i + 1]
    return grad


def _signed_distance(p, obstacle, robot_radius):
    cx, cy, r = obstacle
    offset = p - np.array([cx, cy], dtype=float)
    dist = np.linalg.norm(offset)
    return dist - r - robot_radius, offset / dist


def _cost(d, epsilon):
    if d < 0:
        return -d + epsilon / 2
    if d <= epsilon:
        return (d - epsilon) ** 2 / (2 * epsilon)
    return 0.0


def _slope(d, epsilon):
    if d < 0:
        return -1.0
    if d <= epsilon:
        return (d - epsilon) / epsilon
    return 0.0


def obstacle_cost(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    xi = np.asarray(xi, dtype=float)
    total = 0.0
    for p in xi:
        for obstacle in obstacles:
            d, _ = _signed_distance(p, obstacle, robot_radius)
            total += _cost(d, epsilon)
    return total


def obstacle_gradient(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    xi = np.asarray(xi, dtype=float)
    grad = np.zeros(xi.shape)
    for i in range(1, len(xi) - 1):
        for obstacle in obstacles:
            d, normal = _signed_distance(xi[i], obstacle, robot_radius)
            grad[i] -= _slope(d, epsilon) * normal
    return grad


def objective(xi, obstacles, params):
    return smoothness_cost(xi) + params["weight"] * obstacle_cost(xi, obstacles, params["epsilon"],
                                                                  params["robot_radius"])


def objective_gradient(xi, obstacles, params):
    return smoothness_gradient(xi) + params["weight"] * obstacle_gradient(xi, obstacles, params["epsilon"],
                                                                          params["robot_radius"])


def numerical_gradient(xi, obstacles, params, delta=1e-6):
    xi = np.array(xi, dtype=float)
    u0 = objective(xi, obstacles, params)
    grad = np.zeros(xi.shape)
    for i in range(1, len(xi) - 1):
        for k in range(2):
            shifted = xi.copy()
            shifted[i, k] += delta
            grad[i, k] = (objective(shifted, obstacles, params) - u0) / delta
    return grad


def _segment_distance(a, b, c):
    ab = b - a
    if np.dot(ab, ab) == 0:
        return np.linalg.norm(c - a)
    t = np.clip(np.dot(c - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return np.linalg.norm(a + t * ab - c)


def in_collision(xi, obstacles, robot_radius=ROBOT_RADIUS):
    xi = np.asarray(xi, dtype=float)
    for cx, cy, r in obstacles:
        c = np.array([cx, cy], dtype=float)
        for a, b in zip(xi[:-1], xi[1:]):
            if _segment_distance(a, b, c) < r + robot_radius:
                return True
    return False


def optimize(xi0, obstacles, params, step_size=0.1, tolerance=1e-3, max_iterations=1000):
    xi = np.array(xi0, dtype=float)
    history = [objective(xi, obstacles, params)]
    iterations = 0
    while True:
        g = objective_gradient(xi, obstacles, params)
        if np.linalg.norm(g) <= tolerance:
            return xi, "converged", history
        if iterations >= max_iterations:
            return xi, "max_iterations", history
        xi = xi - step_size * g
        iterations += 1
        history.append(objective(xi, obstacles, params))


def plan(start, goal, obstacles, params, n_waypoints=16, restarts=5, seed=0, step_size=0.1,
         tolerance=1e-3, max_iterations=1000):
    rng = np.random.default_rng(seed)
    line = straight_line(start, goal, n_waypoints)
    xi, attempts = line, 0
    for attempt in range(restarts + 1):
        initial = line.copy()
        if attempt > 0:
            initial[1:-1] += rng.normal(0.0, 0.05, size=(n_waypoints, 2))
        xi, status, history = optimize(initial, obstacles, params, step_size, tolerance, max_iterations)
        attempts += 1
        if not in_collision(xi, obstacles, params["robot_radius"]):
            break
    return xi, attempts
