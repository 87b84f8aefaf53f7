"""The grader's trajectory follower for lab trajopt: the simulated e-puck drives a trajectory.

Pure pursuit on the polyline through the waypoints: every control period (32 ms) the robot aims
at the point LOOKAHEAD metres ahead of its closest point on the path, along the arc of curvature
kappa = 2 sin(alpha) / L (alpha: that point's bearing in the robot frame, L its distance). The
wheel speeds follow from the differential drive's inverse kinematics, scaled down together when
a wheel would pass the motors' limit; a heading error above TURN_IN_PLACE turns the robot on the
spot first. The pose is pybullet's ground truth: this is the grader's controller, not the
student's.
"""
import math
from dataclasses import dataclass

import numpy as np

from sim.epuck import AXLE_LENGTH, BODY_RADIUS, CONTROL_PERIOD, MAX_WHEEL_SPEED, WHEEL_RADIUS, EPuck
from sim.obstacles import add_cylinder, closest_distance

LOOKAHEAD = 0.035        # m
CRUISE_SPEED = 0.1       # m/s, about 80 % of the e-puck's top speed
TURN_IN_PLACE = 1.0      # rad
ARRIVED = 0.01           # m from the trajectory's goal
CYLINDER_HEIGHT = 0.08   # m
MAX_SECONDS = 40.0       # s of simulated driving at most (a 1 m trajectory takes about 13 s)
AFTER_CONTACT = 20       # control periods in contact before the run is stopped
NEAR = 0.03              # m: cylinders closer than this to the body are asked of pybullet


@dataclass
class Drive:
    """What happened when the e-puck followed a trajectory."""
    poses: np.ndarray              # (k, 3) true poses, one per control period
    contacts: int                  # control periods with the body touching a cylinder
    clearance: float               # smallest body-to-cylinder distance from pybullet (inf if > NEAR)
    arrived: bool
    seconds: float
    first_contact: tuple = None    # (x, y) of the robot at the first contact


def densify(path, spacing=0.005):
    """The polyline resampled every `spacing` m (repeated waypoints dropped)."""
    path = np.asarray(path, dtype=float)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-9])
    path = path[keep]
    if len(path) < 2:
        return path
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    samples = np.linspace(0.0, arc[-1], max(2, int(math.ceil(arc[-1] / spacing)) + 1))
    return np.column_stack([np.interp(samples, arc, path[:, 0]), np.interp(samples, arc, path[:, 1])])


def initial_heading(dense, distance=0.03):
    for point in dense[1:]:
        if np.linalg.norm(point - dense[0]) >= distance:
            return math.atan2(point[1] - dense[0][1], point[0] - dense[0][0])
    if len(dense) > 1:
        return math.atan2(dense[-1][1] - dense[0][1], dense[-1][0] - dense[0][0])
    return 0.0


def pursuit_wheel_speeds(pose, target):
    """(left, right) rad/s along the arc from `pose` through `target` (world frame)."""
    x, y, theta = pose
    dx, dy = target[0] - x, target[1] - y
    alpha = math.atan2(math.sin(math.atan2(dy, dx) - theta), math.cos(math.atan2(dy, dx) - theta))
    distance = math.hypot(dx, dy)
    if abs(alpha) > TURN_IN_PLACE:
        v, omega = 0.0, math.copysign(2.5, alpha)
    else:
        v = CRUISE_SPEED * min(1.0, distance / LOOKAHEAD + 0.2)
        omega = v * 2.0 * math.sin(alpha) / max(distance, 1e-6)
    left = (v - omega * AXLE_LENGTH / 2) / WHEEL_RADIUS
    right = (v + omega * AXLE_LENGTH / 2) / WHEEL_RADIUS
    scale = max(1.0, abs(left) / MAX_WHEEL_SPEED, abs(right) / MAX_WHEEL_SPEED)
    return left / scale, right / scale


def follow(world, path, cylinders):
    """Build the scene (ground, the e-puck at the path's start, the cylinders) and drive the
    path with pure pursuit. cylinders: [(cx, cy, r), ...] as they stand."""
    dense = densify(path)
    robot = EPuck(world, pose=(dense[0][0], dense[0][1], initial_heading(dense)))
    bodies = [add_cylinder(world, (cx, cy), r, height=CYLINDER_HEIGHT) for cx, cy, r in cylinders]
    length = float(np.sum(np.linalg.norm(np.diff(dense, axis=0), axis=1))) if len(dense) > 1 else 0.0
    time_limit = min(2.5 * length / CRUISE_SPEED + 5.0, MAX_SECONDS)
    poses, contacts, clearance, first_contact = [], 0, float("inf"), None
    index, arrived = 0, False
    for _ in range(int(math.ceil(time_limit / CONTROL_PERIOD))):
        pose = robot.pose()
        poses.append(pose)
        if np.linalg.norm(pose[:2] - dense[-1]) < ARRIVED:
            arrived = True
            break
        # the closest path point, searched forward only (a path may pass near itself)
        window = dense[index:index + 80]
        index += int(np.argmin(np.linalg.norm(window - pose[:2], axis=1)))
        ahead = np.nonzero(np.linalg.norm(dense[index:] - pose[:2], axis=1) >= LOOKAHEAD)[0]
        target = dense[index + ahead[0]] if len(ahead) else dense[-1]
        robot.set_wheel_speeds(*pursuit_wheel_speeds(pose, target))
        robot.run(CONTROL_PERIOD)
        position = robot.pose()[:2]
        touching = False
        for body, (cx, cy, r) in zip(bodies, cylinders):
            if math.hypot(position[0] - cx, position[1] - cy) - r - BODY_RADIUS > NEAR:
                continue   # far apart: no need to ask pybullet
            distance = closest_distance(world, robot.body, body, search=NEAR + 0.01)
            clearance = min(clearance, distance)
            touching = touching or distance <= 0.0
        if touching:
            contacts += 1
            first_contact = first_contact or tuple(float(v) for v in position)
            if contacts >= AFTER_CONTACT:
                break   # it has hit something: enough for the verdict and the picture
    robot.set_wheel_speeds(0.0, 0.0)
    return Drive(poses=np.array(poses), contacts=contacts, clearance=clearance, arrived=arrived,
                 seconds=robot.time, first_contact=first_contact)
