# expect: full
# alternative: PythonRobotics move_to_pose polar controller (rho, alpha, beta), reverses for goals behind, then turns on the spot within 8 mm; Euler odometry, atan2 wrap, saturation by ratio
import math

import numpy as np

WHEEL_RADIUS = 0.0205
AXLE_LENGTH = 0.052
MAX_SPEED = 6.28

K_RHO, K_ALPHA, K_BETA = 9.0, 15.0, 3.0


def wrap_angle(a):
    wrapped = math.atan2(math.sin(a), math.cos(a))
    return math.pi if wrapped <= -math.pi else wrapped


def odometry_update(pose, delta_phi_left, delta_phi_right, r=WHEEL_RADIUS, d=AXLE_LENGTH):
    x, y, theta = pose
    ds = r * (delta_phi_right + delta_phi_left) / 2.0
    dtheta = r * (delta_phi_right - delta_phi_left) / d
    return np.array([x + ds * math.cos(theta), y + ds * math.sin(theta), wrap_angle(theta + dtheta)])


def errors(pose, goal):
    dx, dy = goal[0] - pose[0], goal[1] - pose[1]
    return math.sqrt(dx * dx + dy * dy), wrap_angle(math.atan2(dy, dx) - pose[2]), wrap_angle(goal[2] - pose[2])


def velocity_command(rho, alpha, eta, gains):
    return gains[0] * rho, gains[1] * alpha + gains[2] * eta


def wheel_speeds(xdot, thetadot, r=WHEEL_RADIUS, d=AXLE_LENGTH, max_speed=MAX_SPEED):
    left = (xdot - thetadot * d / 2.0) / r
    right = (xdot + thetadot * d / 2.0) / r
    scale = max(abs(left), abs(right)) / max_speed
    if scale > 1.0:
        left, right = left / scale, right / scale
    return np.array([left, right])


def go_to_goal(pose, goal):
    rho, alpha, eta = errors(pose, goal)
    if rho < 0.008:                              # at the goal: alpha is meaningless, turn to the heading
        if abs(eta) < 0.01:
            return np.array([0.0, 0.0])
        return wheel_speeds(0.0, 3.0 * eta)
    beta = wrap_angle(eta - alpha)               # PythonRobotics: beta = theta_goal - theta - alpha
    v = K_RHO * rho
    w = K_ALPHA * alpha - K_BETA * beta
    if alpha > math.pi / 2 or alpha < -math.pi / 2:
        v = -v
    return wheel_speeds(v, w)
