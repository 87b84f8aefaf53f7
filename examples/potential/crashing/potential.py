"""Potential fields, lab 5 (a submission that crashes when there are no obstacles)."""
import numpy as np


def attractive_force(p, goal, k_att):
    return k_att * (np.asarray(goal, dtype=float) - np.asarray(p, dtype=float))


def repulsive_force(p, obstacles, k_rep, rho0):
    circles = np.array(obstacles, dtype=float)
    d = np.asarray(p, dtype=float) - circles[:, :2]     # IndexError when obstacles == []
    dist = np.linalg.norm(d, axis=1)
    rho = dist - circles[:, 2]
    scale = np.where(rho <= rho0, k_rep * (1 / rho - 1 / rho0) / rho ** 2, 0.0)
    return (scale / dist) @ d


def total_force(p, goal, obstacles, params):
    return attractive_force(p, goal, params["k_att"]) + repulsive_force(p, obstacles, params["k_rep"], params["rho0"])


def plan_path(start, goal, obstacles, params, step_size=0.01, max_steps=5000, goal_tolerance=0.02):
    p = np.asarray(start, dtype=float)
    path = [p]
    while len(path) <= max_steps:
        if np.linalg.norm(p - goal) <= goal_tolerance:
            return np.array(path), "reached"
        f = total_force(p, goal, obstacles, params)
        p = p + step_size * f / np.linalg.norm(f)
        path.append(p)
        if len(path) > 50 and np.linalg.norm(path[-1] - path[-50]) < 3 * step_size:
            return np.array(path), "stuck"
    return np.array(path), "max_steps"
