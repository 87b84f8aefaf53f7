# expect: full
# alternative: vectorised forces, steps gain*F cut to step_size, stuck when the force vanishes
import numpy as np

GAIN = 0.02          # m per unit of force
FORCE_FLOOR = 1e-3   # |F| below this: a critical point of U


def attractive_force(p, goal, k_att):
    return k_att * (np.asarray(goal, dtype=float) - np.asarray(p, dtype=float))


def repulsive_force(p, obstacles, k_rep, rho0):
    circles = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    if len(circles) == 0:
        return np.zeros(2)
    offsets = np.asarray(p, dtype=float) - circles[:, :2]
    centre_distance = np.hypot(offsets[:, 0], offsets[:, 1])
    rho = centre_distance - circles[:, 2]
    near = rho <= rho0
    size = np.zeros(len(circles))
    size[near] = k_rep * (1 / rho[near] - 1 / rho0) / rho[near] ** 2
    return (size / centre_distance) @ offsets


def total_force(p, goal, obstacles, params):
    return attractive_force(p, goal, params["k_att"]) + repulsive_force(p, obstacles, params["k_rep"], params["rho0"])


def plan_path(start, goal, obstacles, params, step_size=0.01, max_steps=5000, goal_tolerance=0.02):
    goal = np.asarray(goal, dtype=float)
    points = [np.asarray(start, dtype=float)]
    steps = 0
    while np.linalg.norm(points[-1] - goal) > goal_tolerance:
        if steps == max_steps:
            return np.vstack(points), "max_steps"
        force = total_force(points[-1], goal, obstacles, params)
        size = np.linalg.norm(force)
        if size < FORCE_FLOOR:
            return np.vstack(points), "stuck"
        points.append(points[-1] + force * min(GAIN, step_size / size))
        steps += 1
    return np.vstack(points), "reached"
