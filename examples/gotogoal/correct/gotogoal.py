"""gotogoal, a correct solution written differently from the reference: numpy throughout,
exact-arc odometry (as a chord), and a stateless turn-drive-turn controller: turn on the spot
until facing the goal, drive with steering, then turn on the spot to the goal heading."""
import math

import numpy as np

WHEEL_RADIUS = 0.0205
AXLE_LENGTH = 0.052
MAX_SPEED = 6.28

GAINS = (2.5, 4.0, 2.5)
NEAR = 0.008         # m: nearer than this, alpha is noise: steer on eta only
FACING = 0.4         # rad: drive only when the goal is within this bearing
DONE = 0.01          # rad of heading error: stop


def wrap_angle(a):
    w = float(np.arctan2(np.sin(a), np.cos(a)))
    return math.pi if w == -math.pi else w


def odometry_update(pose, delta_phi_left, delta_phi_right, r=WHEEL_RADIUS, d=AXLE_LENGTH):
    x, y, theta = np.asarray(pose, dtype=float)
    ds = r * (delta_phi_left + delta_phi_right) / 2
    dtheta = r * (delta_phi_right - delta_phi_left) / d
    if abs(dtheta) > 1e-10:
        # chord of the arc: length 2 R sin(dtheta/2) along the mean heading
        chord = 2 * ds / dtheta * np.sin(dtheta / 2)
    else:
        chord = ds
    mean = theta + dtheta / 2
    return np.array([x + chord * np.cos(mean), y + chord * np.sin(mean), wrap_angle(theta + dtheta)])


def errors(pose, goal):
    p, g = np.asarray(pose, dtype=float), np.asarray(goal, dtype=float)
    delta = g[:2] - p[:2]
    return float(np.linalg.norm(delta)), wrap_angle(np.arctan2(delta[1], delta[0]) - p[2]), wrap_angle(g[2] - p[2])


def velocity_command(rho, alpha, eta, gains):
    p = np.asarray(gains, dtype=float)
    return float(p[0] * rho), float(p[1] * alpha + p[2] * eta)


def wheel_speeds(xdot, thetadot, r=WHEEL_RADIUS, d=AXLE_LENGTH, max_speed=MAX_SPEED):
    m = np.array([[1.0, -d / 2], [1.0, d / 2]]) / r
    w = m @ np.array([xdot, thetadot], dtype=float)
    return w * min(1.0, max_speed / max(np.max(np.abs(w)), 1e-12))


def go_to_goal(pose, goal):
    rho, alpha, eta = errors(pose, goal)
    if rho > NEAR:
        if abs(alpha) > FACING:                      # not facing the goal: turn on the spot first
            return wheel_speeds(*velocity_command(0.0, alpha, 0.0, GAINS))
        return wheel_speeds(*velocity_command(rho, alpha, 0.0, GAINS))
    if abs(eta) < DONE:                              # there: stop
        return np.zeros(2)
    return wheel_speeds(*velocity_command(0.0, 0.0, eta, GAINS))   # near: only the heading counts
