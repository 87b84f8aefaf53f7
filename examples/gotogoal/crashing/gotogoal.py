"""gotogoal, a crashing demo submission: odometry_update uses np.float (removed in numpy 1.24:
AttributeError on every call), and go_to_goal calls sys.exit() when it arrives ("stop the
program"), which ends the drive."""
import math
import sys

import numpy as np

WHEEL_RADIUS = 0.0205
AXLE_LENGTH = 0.052
MAX_SPEED = 6.28


def wrap_angle(a):
    return (a + math.pi) % (2 * math.pi) - math.pi if (a + math.pi) % (2 * math.pi) != 0 else math.pi


def odometry_update(pose, delta_phi_left, delta_phi_right, r=WHEEL_RADIUS, d=AXLE_LENGTH):
    ds = r * (delta_phi_left + delta_phi_right) / 2
    dtheta = r * (delta_phi_right - delta_phi_left) / d
    x, y, theta = pose
    x += ds * math.cos(theta)
    y += ds * math.sin(theta)
    return np.array([x, y, wrap_angle(theta + dtheta)], dtype=np.float)   # np.float: gone since numpy 1.24


def errors(pose, goal):
    dx, dy = goal[0] - pose[0], goal[1] - pose[1]
    return math.hypot(dx, dy), wrap_angle(math.atan2(dy, dx) - pose[2]), wrap_angle(goal[2] - pose[2])


def velocity_command(rho, alpha, eta, gains):
    return gains[0] * rho, gains[1] * alpha + gains[2] * eta


def wheel_speeds(xdot, thetadot, r=WHEEL_RADIUS, d=AXLE_LENGTH, max_speed=MAX_SPEED):
    left, right = (xdot - thetadot * d / 2) / r, (xdot + thetadot * d / 2) / r
    k = max(1.0, abs(left) / max_speed, abs(right) / max_speed)
    return np.array([left / k, right / k])


def go_to_goal(pose, goal):
    rho, alpha, eta = errors(pose, goal)
    if rho > 0.01:
        xdot, thetadot = velocity_command(rho, alpha, 0.0, (2.0, 4.0, 0.0))
        return wheel_speeds(xdot * max(math.cos(alpha), 0.0), thetadot)
    if abs(eta) < 0.01:
        print("goal reached!")
        sys.exit(0)                  # "stop the program": it stops the grader's worker instead
    return wheel_speeds(*velocity_command(0.0, 0.0, eta, (0.0, 0.0, 3.0)))
