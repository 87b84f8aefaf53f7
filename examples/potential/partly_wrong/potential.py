"""Potential fields, lab 5 (a submission with two realistic bugs, marked BUG)."""
import numpy as np


def attractive_force(p, goal, k_att):
    return -k_att * (np.asarray(p, dtype=float) - np.asarray(goal, dtype=float))


def repulsive_force(p, obstacles, k_rep, rho0):
    p = np.asarray(p, dtype=float)
    force = np.zeros(2)
    for cx, cy, r in obstacles:
        d = p - np.array([cx, cy])
        dist = np.linalg.norm(d)
        rho = dist - r
        if dist <= rho0:   # BUG: the cut-off tests the distance to the centre, not rho
            force += k_rep * (1 / rho - 1 / rho0) / rho ** 2 * d / dist
    return force


def total_force(p, goal, obstacles, params):
    return attractive_force(p, goal, params["k_att"]) + repulsive_force(p, obstacles, params["k_rep"], params["rho0"])


def plan_path(start, goal, obstacles, params, step_size=0.01, max_steps=5000, goal_tolerance=0.02):
    p = np.asarray(start, dtype=float)
    path = [p]
    for _ in range(max_steps):
        if np.linalg.norm(p - goal) <= goal_tolerance:
            return np.array(path), "reached"
        f = total_force(p, goal, obstacles, params)
        if np.linalg.norm(f) == 0:   # BUG: normalised steps never land on F = 0 exactly
            return np.array(path), "stuck"
        p = p + step_size * f / np.linalg.norm(f)
        path.append(p)
    return np.array(path), "max_steps"
