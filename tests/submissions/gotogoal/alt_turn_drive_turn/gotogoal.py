# expect: full
# alternative: turn-drive-turn state machine with module state and low gains, exact-arc odometry, while-loop wrapping, saturation by the larger ratio
import math

import numpy as np

WHEEL_RADIUS = 0.0205
AXLE_LENGTH = 0.052
MAX_SPEED = 6.28

_memory = {"goal": None, "phase": "turn"}


def wrap_angle(a):
    a = float(a)
    while a > math.pi:
        a -= 2 * math.pi
    while a <= -math.pi:
        a += 2 * math.pi
    return a


def odometry_update(pose, delta_phi_left, delta_phi_right, r=WHEEL_RADIUS, d=AXLE_LENGTH):
    x, y, theta = [float(v) for v in pose]
    ds = r * (delta_phi_left + delta_phi_right) / 2
    dtheta = r * (delta_phi_right - delta_phi_left) / d
    if abs(dtheta) < 1e-9:
        x += ds * math.cos(theta)
        y += ds * math.sin(theta)
    else:
        radius = ds / dtheta
        x += radius * (math.sin(theta + dtheta) - math.sin(theta))
        y -= radius * (math.cos(theta + dtheta) - math.cos(theta))
    return np.array([x, y, wrap_angle(theta + dtheta)])


def errors(pose, goal):
    x, y, theta = pose
    gx, gy, gtheta = goal
    rho = math.hypot(gx - x, gy - y)
    alpha = wrap_angle(math.atan2(gy - y, gx - x) - theta)
    eta = wrap_angle(gtheta - theta)
    return (rho, alpha, eta)


def velocity_command(rho, alpha, eta, gains):
    p1, p2, p3 = gains
    xdot = p1 * rho
    thetadot = p2 * alpha + p3 * eta
    return (xdot, thetadot)


def wheel_speeds(xdot, thetadot, r=WHEEL_RADIUS, d=AXLE_LENGTH, max_speed=MAX_SPEED):
    speeds = np.array([xdot - thetadot * d / 2, xdot + thetadot * d / 2]) / r
    ratio = np.max(np.abs(speeds)) / max_speed
    return speeds / ratio if ratio > 1 else speeds


def go_to_goal(pose, goal):
    goal = tuple(float(v) for v in goal)
    if _memory["goal"] != goal:
        _memory.update(goal=goal, phase="turn")
    rho, alpha, eta = errors(pose, goal)
    phase = _memory["phase"]
    if phase == "turn":                      # face the goal
        if rho < 0.01:
            phase = "align"
        elif abs(alpha) < 0.05:
            phase = "drive"
    if phase == "drive":                     # straight at it, small steering corrections
        if rho < 0.006:
            phase = "align"
        elif abs(alpha) > 1.0:
            phase = "turn"
    if phase == "align" and abs(eta) < 0.02:
        phase = "done"
    _memory["phase"] = phase
    if phase == "turn":
        return wheel_speeds(*velocity_command(0.0, alpha, 0.0, (0.0, 2.0, 0.0)))
    if phase == "drive":
        return wheel_speeds(*velocity_command(rho, alpha, 0.0, (1.2, 2.0, 0.0)))
    if phase == "align":
        return wheel_speeds(*velocity_command(0.0, 0.0, eta, (0.0, 0.0, 1.5)))
    return np.zeros(2)
