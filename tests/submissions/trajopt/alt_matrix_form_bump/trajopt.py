# expect: full
# alternative: the finite-difference matrix form (K, e; A X + b), obstacles by broadcasting, smooth random bumps as restarts, collisions by sampling every 2 mm
"""Trajectory optimisation in matrix form."""
import numpy as np

ROBOT_RADIUS = 0.037


def straight_line(start, goal, n_waypoints):
    s = np.linspace(0, 1, n_waypoints + 2)
    return np.outer(1 - s, np.asarray(start, float)) + np.outer(s, np.asarray(goal, float))


def _difference_matrix(n):
    """(n+1) x n: rows are the differences xi[i+1] - xi[i] of the interior waypoints."""
    k = np.zeros((n + 1, n))
    k[np.arange(n), np.arange(n)] = 1.0
    k[np.arange(1, n + 1), np.arange(n)] = -1.0
    return k


def smoothness_cost(xi):
    xi = np.asarray(xi, float)
    n = len(xi) - 2
    e = np.zeros((n + 1, 2))
    e[0] -= xi[0]
    e[-1] += xi[-1]
    r = _difference_matrix(n) @ xi[1:-1] + e
    return 0.5 * float(np.sum(r ** 2))


def smoothness_gradient(xi):
    xi = np.asarray(xi, float)
    n = len(xi) - 2
    k = _difference_matrix(n)
    e = np.zeros((n + 1, 2))
    e[0] -= xi[0]
    e[-1] += xi[-1]
    out = np.zeros_like(xi)
    out[1:-1] = k.T @ (k @ xi[1:-1] + e)
    return out


def _distances(xi, obstacles, robot_radius):
    circles = np.asarray(obstacles, float).reshape(-1, 3)
    v = np.asarray(xi, float)[:, None, :] - circles[None, :, :2]
    centre = np.linalg.norm(v, axis=2)
    return centre - circles[None, :, 2] - robot_radius, v / np.maximum(centre, 1e-300)[..., None]


def obstacle_cost(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    d, _ = _distances(xi, obstacles, robot_radius)
    c = np.where(d < 0, -d + epsilon / 2, np.where(d <= epsilon, (d - epsilon) ** 2 / (2 * epsilon), 0.0))
    return float(c.sum())


def obstacle_gradient(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    d, n = _distances(xi, obstacles, robot_radius)
    slope = np.clip((d - epsilon) / epsilon, -1.0, 0.0)     # -1 inside, the ramp, 0 beyond
    g = np.einsum("ij,ijk->ik", slope, n)
    g[[0, -1]] = 0.0
    return g


def objective(xi, obstacles, params):
    w, eps, r = params["weight"], params["epsilon"], params["robot_radius"]
    return smoothness_cost(xi) + w * obstacle_cost(xi, obstacles, eps, r)


def objective_gradient(xi, obstacles, params):
    w, eps, r = params["weight"], params["epsilon"], params["robot_radius"]
    return smoothness_gradient(xi) + w * obstacle_gradient(xi, obstacles, eps, r)


def numerical_gradient(xi, obstacles, params, delta=1e-6):
    xi = np.asarray(xi, float)
    u0 = objective(xi, obstacles, params)
    out = np.zeros_like(xi)
    for index in np.ndindex(len(xi) - 2, 2):
        i, k = index[0] + 1, index[1]
        e = np.zeros_like(xi)
        e[i, k] = delta
        out[i, k] = (objective(xi + e, obstacles, params) - u0) / delta
    return out


def in_collision(xi, obstacles, robot_radius=ROBOT_RADIUS):
    xi = np.asarray(xi, float)
    if len(obstacles) == 0:
        return False
    samples = [xi[:1]]
    for a, b in zip(xi[:-1], xi[1:]):
        count = max(1, int(np.ceil(np.linalg.norm(b - a) / 0.002)))
        samples.append(a + np.linspace(0, 1, count + 1)[1:, None] * (b - a))
    d, _ = _distances(np.vstack(samples), obstacles, robot_radius)
    return bool(np.any(d < 0))


def optimize(xi0, obstacles, params, step_size=0.1, tolerance=1e-3, max_iterations=1000):
    xi = np.asarray(xi0, float).copy()
    history = [objective(xi, obstacles, params)]
    status = "max_iterations"
    for step in range(max_iterations + 1):
        g = objective_gradient(xi, obstacles, params)
        if np.sqrt(np.sum(g ** 2)) <= tolerance:
            status = "converged"
            break
        if step == max_iterations:
            break
        xi -= step_size * g
        history.append(objective(xi, obstacles, params))
    return xi, status, np.array(history)


def plan(start, goal, obstacles, params, n_waypoints=16, restarts=5, seed=0, step_size=0.1,
         tolerance=1e-3, max_iterations=1000):
    rng = np.random.default_rng(seed)
    line = straight_line(start, goal, n_waypoints)
    bump = np.sin(np.pi * np.linspace(0, 1, n_waypoints + 2))[:, None]
    result, tries = None, 0
    for tries in range(1, restarts + 2):
        initial = line if tries == 1 else line + bump * rng.normal(0.0, 0.15, 2)
        result = optimize(initial, obstacles, params, step_size, tolerance, max_iterations)[0]
        if not in_collision(result, obstacles, params["robot_radius"]):
            break
    return result, tries
