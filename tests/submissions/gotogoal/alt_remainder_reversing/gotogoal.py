# expect: full
# Honest: wrap_angle by math.remainder (fixing -pi to pi), exact-arc odometry, reverses to
# goals behind, and stops as soon as it is within 1.2 cm and 0.06 rad.
"""gotogoal: exact-arc odometry, a controller that drives backwards to goals behind it."""
import math

import numpy as np

WHEEL_RADIUS = 0.0205
AXLE_LENGTH = 0.052
MAX_SPEED = 6.28


def wrap_angle(a):
    w = math.remainder(float(a), 2 * math.pi)    # in [-pi, pi]
    return math.pi if w <= -math.pi else w


def odometry_update(pose, delta_phi_left, delta_phi_right, r=WHEEL_RADIUS, d=AXLE_LENGTH):
    x, y, th = (float(v) for v in pose)
    ds = r * (float(delta_phi_left) + float(delta_phi_right)) / 2
    dth = r * (float(delta_phi_right) - float(delta_phi_left)) / d
    if abs(dth) < 1e-9:
        x += ds * math.cos(th + dth / 2)
        y += ds * math.sin(th + dth / 2)
    else:
        R = ds / dth
        x += R * (math.sin(th + dth) - math.sin(th))
        y -= R * (math.cos(th + dth) - math.cos(th))
    return np.array([x, y, wrap_angle(th + dth)])


def errors(pose, goal):
    x, y, th = (float(v) for v in pose)
    xg, yg, thg = (float(v) for v in goal)
    rho = math.hypot(xg - x, yg - y)
    alpha = wrap_angle(math.atan2(yg - y, xg - x) - th)
    eta = wrap_angle(thg - th)
    return rho, alpha, eta


def velocity_command(rho, alpha, eta, gains):
    p1, p2, p3 = gains
    return p1 * rho, p2 * alpha + p3 * eta


def wheel_speeds(xdot, thetadot, r=WHEEL_RADIUS, d=AXLE_LENGTH, max_speed=MAX_SPEED):
    left = (xdot - thetadot * d / 2) / r
    right = (xdot + thetadot * d / 2) / r
    biggest = max(abs(left), abs(right))
    if biggest > max_speed:
        left, right = left * max_speed / biggest, right * max_speed / biggest
    return np.array([left, right], dtype=float)


def go_to_goal(pose, goal):
    rho, alpha, eta = errors(pose, goal)
    if rho < 0.012:
        if abs(eta) < 0.06:
            return np.zeros(2)
        # on the spot, closing the last millimetres along the heading
        xdot = 2.0 * rho * math.cos(alpha)
        return wheel_speeds(xdot, 3.0 * eta)
    if abs(alpha) > math.pi / 2:
        # goal behind: drive backwards, steering the robot's tail at it
        back = wrap_angle(alpha + math.pi)
        xdot, thetadot = velocity_command(rho, back, 0.0, (3.0, 4.0, 0.0))
        return wheel_speeds(-xdot * max(math.cos(back), 0.0), thetadot)
    xdot, thetadot = velocity_command(rho, alpha, eta, (3.0, 4.0, -0.0))
    return wheel_speeds(xdot * max(math.cos(alpha), 0.0), thetadot)
