"""Potential fields, lab 5 (a correct submission written by a student, not the reference)."""
import math

import numpy as np


def attractive_force(p, goal, k_att):
    """F_att = k_att (g - p)."""
    gx, gy = goal
    px, py = p
    return np.array([k_att * (gx - px), k_att * (gy - py)])


def repulsive_force(p, obstacles, k_rep, rho0):
    """Sum of k_rep (1/rho - 1/rho0) / rho^2 along the outward normal, for rho <= rho0."""
    total = np.zeros(2)
    for cx, cy, r in obstacles:
        away = np.array([p[0] - cx, p[1] - cy], dtype=float)
        centre_distance = math.sqrt(away @ away)
        rho = centre_distance - r
        if rho > rho0:
            continue
        rho = max(rho, 1e-12)
        total += k_rep * (1 / rho - 1 / rho0) / rho**2 * (away / centre_distance)
    return total


def total_force(p, goal, obstacles, params):
    return (attractive_force(p, goal, params["k_att"])
            + repulsive_force(p, obstacles, params["k_rep"], params["rho0"]))


def potential(p, goal, obstacles, params):
    """U = 1/2 k_att |p - g|^2 + sum 1/2 k_rep (1/rho - 1/rho0)^2 (within rho0)."""
    u = 0.5 * params["k_att"] * ((p[0] - goal[0]) ** 2 + (p[1] - goal[1]) ** 2)
    for cx, cy, r in obstacles:
        rho = max(math.hypot(p[0] - cx, p[1] - cy) - r, 1e-12)
        if rho <= params["rho0"]:
            u += 0.5 * params["k_rep"] * (1 / rho - 1 / params["rho0"]) ** 2
    return u


def plan_path(start, goal, obstacles, params, step_size=0.01, max_steps=5000, goal_tolerance=0.02):
    """Normalised gradient steps; 'stuck' when U has not gone down for PATIENCE steps."""
    patience = 30
    p = np.array(start, dtype=float)
    path = [p.copy()]
    best_u, best_step = potential(p, goal, obstacles, params), 0
    for k in range(1, max_steps + 1):
        if math.dist(p, goal) <= goal_tolerance:
            return np.array(path), "reached"
        f = total_force(p, goal, obstacles, params)
        norm = np.linalg.norm(f)
        if norm < 1e-12:
            return np.array(path), "stuck"
        p = p + f * (step_size / norm)
        path.append(p.copy())
        u = potential(p, goal, obstacles, params)
        if u < best_u - 1e-9:
            best_u, best_step = u, k
        elif k - best_step > patience:
            return np.array(path), "stuck"
    status = "reached" if math.dist(p, goal) <= goal_tolerance else "max_steps"
    return np.array(path), status
