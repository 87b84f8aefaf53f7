# expect: full
# alternative: Heun (predictor-corrector) direction, stuck when the best distance to the goal stops improving, goal appended
import math

import numpy as np


def attractive_force(p, goal, k_att):
    return np.array([k_att * (goal[0] - p[0]), k_att * (goal[1] - p[1])], dtype=float)


def repulsive_force(p, obstacles, k_rep, rho0):
    fx = fy = 0.0
    for obstacle in obstacles:
        cx, cy, r = (float(v) for v in obstacle)
        dx, dy = float(p[0]) - cx, float(p[1]) - cy
        dist = math.hypot(dx, dy)
        rho = dist - r
        if 0 < rho <= rho0:
            magnitude = k_rep * (1.0 / rho - 1.0 / rho0) / (rho * rho)
            fx += magnitude * dx / dist
            fy += magnitude * dy / dist
    return np.array([fx, fy])


def total_force(p, goal, obstacles, params):
    k_att, k_rep, rho0 = params["k_att"], params["k_rep"], params["rho0"]
    return attractive_force(p, goal, k_att) + repulsive_force(p, obstacles, k_rep, rho0)


def _unit(v):
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def plan_path(start, goal, obstacles, params, step_size=0.01, max_steps=5000, goal_tolerance=0.02):
    goal = np.array(goal, dtype=float)
    p = np.array(start, dtype=float)
    path = [p]
    best, since_best = np.linalg.norm(p - goal), 0
    patience = 150
    for _ in range(max_steps):
        if np.linalg.norm(p - goal) <= goal_tolerance:
            path.append(goal.copy())     # finish exactly on the goal
            return np.array(path), "reached"
        d1 = _unit(total_force(p, goal, obstacles, params))
        d2 = _unit(total_force(p + step_size * d1, goal, obstacles, params))
        direction = _unit(d1 + d2)
        if not np.any(direction):
            direction = d1
        p = p + step_size * direction
        path.append(p)
        distance = np.linalg.norm(p - goal)
        if distance < best - step_size / 4:
            best, since_best = distance, 0
        else:
            since_best += 1
            if since_best >= patience:
                return np.array(path), "stuck"
    if np.linalg.norm(p - goal) <= goal_tolerance:
        return np.array(path), "reached"
    return np.array(path), "max_steps"
