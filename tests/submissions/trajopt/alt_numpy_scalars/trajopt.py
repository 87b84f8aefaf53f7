# expect: full
# Honest: in_collision returns np.bool_, costs np.float64; matrix-form smoothness, a
# backtracking line search, restarts from a smooth random bump.
"""trajopt: smoothness in matrix form A X + b, vectorised obstacles, backtracking line
search, restarts perturbed by a smooth random bump."""
import numpy as np

ROBOT_RADIUS = 0.037


def straight_line(start, goal, n_waypoints):
    s = np.asarray(start, dtype=float)
    g = np.asarray(goal, dtype=float)
    t = np.linspace(0.0, 1.0, int(n_waypoints) + 2)[:, None]
    xi = s + t * (g - s)
    xi[0], xi[-1] = s, g
    return xi


def smoothness_cost(xi):
    xi = np.asarray(xi, dtype=float)
    return 0.5 * np.sum(np.diff(xi, axis=0) ** 2)


def smoothness_gradient(xi):
    xi = np.asarray(xi, dtype=float)
    n = len(xi) - 2
    grad = np.zeros_like(xi)
    if n <= 0:
        return grad
    A = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    b = np.zeros((n, 2))
    b[0] -= xi[0]
    b[-1] -= xi[-1]
    grad[1:-1] = A @ xi[1:-1] + b
    return grad


def _obs(obstacles):
    return np.asarray(obstacles, dtype=float).reshape(-1, 3)


def _signed(xi, obstacles, robot_radius):
    obs = _obs(obstacles)
    diff = xi[:, None, :] - obs[None, :, :2]             # (m, k, 2)
    dist = np.linalg.norm(diff, axis=2)
    return diff, dist, dist - obs[None, :, 2] - robot_radius


def obstacle_cost(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    xi = np.asarray(xi, dtype=float)
    _, _, d = _signed(xi, obstacles, robot_radius)
    c = np.where(d < 0, -d + epsilon / 2,
                 np.where(d <= epsilon, (d - epsilon) ** 2 / (2 * epsilon), 0.0))
    return np.sum(c)


def obstacle_gradient(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    xi = np.asarray(xi, dtype=float)
    diff, dist, d = _signed(xi, obstacles, robot_radius)
    slope = np.where(d < 0, -1.0, np.where(d <= epsilon, (d - epsilon) / epsilon, 0.0))
    unit = diff / np.where(dist > 0, dist, 1.0)[:, :, None]
    grad = np.sum(slope[:, :, None] * unit, axis=1)
    grad[0] = grad[-1] = 0.0
    return grad


def objective(xi, obstacles, params):
    return smoothness_cost(xi) + params["weight"] * obstacle_cost(
        xi, obstacles, params["epsilon"], params["robot_radius"])


def objective_gradient(xi, obstacles, params):
    return smoothness_gradient(xi) + params["weight"] * obstacle_gradient(
        xi, obstacles, params["epsilon"], params["robot_radius"])


def numerical_gradient(xi, obstacles, params, delta=1e-6):
    xi = np.asarray(xi, dtype=float)
    u0 = objective(xi, obstacles, params)
    g = np.zeros_like(xi)
    for i in range(1, len(xi) - 1):
        for k in range(2):
            x2 = xi.copy()
            x2[i, k] += delta
            g[i, k] = (objective(x2, obstacles, params) - u0) / delta
    return g


def in_collision(xi, obstacles, robot_radius=ROBOT_RADIUS):
    xi = np.asarray(xi, dtype=float)
    obs = _obs(obstacles)
    if len(obs) == 0:
        return False
    a, b = xi[:-1], xi[1:]
    if len(xi) == 1:
        a = b = xi
    ab = b - a
    for cx, cy, r in obs:
        c = np.array([cx, cy])
        L2 = np.sum(ab * ab, axis=1)
        t = np.clip(np.sum((c - a) * ab, axis=1) / np.where(L2 > 0, L2, 1.0), 0, 1)
        dist = np.linalg.norm(a + t[:, None] * ab - c, axis=1)
        if np.any(dist < r + robot_radius):
            return np.True_
    return np.False_


def optimize(xi0, obstacles, params, step_size=0.1, tolerance=1e-3, max_iterations=1000):
    xi = np.array(xi0, dtype=float)
    u = objective(xi, obstacles, params)
    history = [u]
    steps = 0
    while True:
        g = objective_gradient(xi, obstacles, params)
        if np.linalg.norm(g) <= tolerance:
            return xi, "converged", history
        if steps >= max_iterations:
            return xi, "max_iterations", history
        factor = step_size
        cand = xi - factor * g
        uc = objective(cand, obstacles, params)
        while uc >= u and factor > step_size * 1e-6:
            factor /= 2
            cand = xi - factor * g
            uc = objective(cand, obstacles, params)
        cand[0], cand[-1] = xi[0], xi[-1]
        xi, u = cand, uc
        history.append(u)
        steps += 1


def plan(start, goal, obstacles, params, n_waypoints=16, restarts=5, seed=0, step_size=0.1,
         tolerance=1e-3, max_iterations=1000):
    rng = np.random.default_rng(seed)
    line = straight_line(start, goal, n_waypoints)
    length = float(np.linalg.norm(line[-1] - line[0]))
    xi, _, hist = optimize(line, obstacles, params, step_size, tolerance, max_iterations)
    attempts = 1
    best, best_u = xi, hist[-1]
    while in_collision(xi, obstacles, params["robot_radius"]) and attempts <= restarts:
        # a smooth bump: a random offset vector times sin(pi t), zero at both ends
        t = np.linspace(0, 1, n_waypoints + 2)[:, None]
        offset = rng.normal(0.0, 0.15 * max(length, 0.1), size=2)
        xi, _, hist = optimize(line + np.sin(np.pi * t) * offset, obstacles, params,
                               step_size, tolerance, max_iterations)
        attempts += 1
        if hist[-1] < best_u:
            best, best_u = xi, hist[-1]
    if in_collision(xi, obstacles, params["robot_radius"]):
        return best, attempts
    return xi, attempts
