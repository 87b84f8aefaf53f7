"""The e-puck's ideal kinematics, for the tests that calibrate the simulated robot against it.

It lives with the tests, not in sim/: the students' bundle ships sim/, and this function
integrates odometry exactly (a graded function's answer)."""
import math

import numpy as np

from sim.epuck import AXLE_LENGTH, WHEEL_RADIUS


def unicycle_prediction(pose, left, right, seconds, r=WHEEL_RADIUS, d=AXLE_LENGTH):
    """Where ideal kinematics put the robot after `seconds` at constant wheel speeds (rad/s):
    the exact arc of v = r (left + right) / 2 and omega = r (right - left) / d."""
    x, y, theta = (float(v) for v in pose)
    v = r * (left + right) / 2
    omega = r * (right - left) / d
    if abs(omega) < 1e-12:
        return np.array([x + v * seconds * math.cos(theta), y + v * seconds * math.sin(theta), theta])
    new_theta = theta + omega * seconds
    return np.array([x + v / omega * (math.sin(new_theta) - math.sin(theta)),
                     y - v / omega * (math.cos(new_theta) - math.cos(theta)),
                     math.atan2(math.sin(new_theta), math.cos(new_theta))])
