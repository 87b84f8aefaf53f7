"""The grader's path follower for lab potential: the simulated e-puck drives a planned path.

Pure pursuit on the polyline: every control period (32 ms) the robot aims at the point of the
path LOOKAHEAD metres ahead of its closest point, with the arc curvature kappa = 2 sin(alpha)/L
(alpha the bearing of that point in the robot frame). The wheel speeds follow from the
differential drive's inverse kinematics, scaled down together when a wheel would pass the
motors' limit; a heading error above TURN_IN_PLACE makes the robot turn on the spot first.
The pose is pybullet's ground truth: this is the grader's controller, not the student's.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from sim.epuck import AXLE_LENGTH, BODY_RADIUS, CONTROL_PERIOD, MAX_WHEEL_SPEED, WHEEL_RADIUS, EPuck
from sim.obstacles import add_cylinder, closest_distance

LOOKAHEAD = 0.035        # m
CRUISE_SPEED = 0.07      # m/s, about 55 % of the e-puck's top speed
TURN_IN_PLACE = 1.0      # rad
ARRIVED = 0.01           # m from the path's last point
CYLINDER_HEIGHT = 0.08   # m
MAX_SECONDS = 45.0       # s of simulated driving at most (a 1 m field takes about 15 s)
AFTER_CONTACT = 30       # control periods in contact before the run is stopped
NEAR = 0.03              # m: cylinders closer than this to the body are checked in pybullet


@dataclass
class Drive:
    """What happened when the e-puck followed a path."""
    poses: np.ndarray                 # (k, 3) true poses, one per control period
    contacts: int                     # control periods with a robot-obstacle contact
    clearance: float                  # smallest body-to-cylinder distance (m) from pybullet, inf if > NEAR
    arrived: bool                     # reached the path's end before the time ran out
    seconds: float
    first_contact: tuple = None       # (x, y) of the robot at the first contact
    cylinders: list = field(default_factory=list)


def densify(path, spacing=0.005):
    """The polyline resampled every `spacing` m (so short and long student steps look alike)."""
    path = np.asarray(path, dtype=float)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-9])
    path = path[keep]
    if len(path) < 2:
        return path
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    samples = np.linspace(0.0, arc[-1], max(2, int(math.ceil(arc[-1] / spacing)) + 1))
    return np.column_stack([np.interp(samples, arc, path[:, 0]), np.interp(samples, arc, path[:, 1])])


def initial_heading(path, distance=0.03):
    path = np.asarray(path, dtype=float)
    for point in path[1:]:
        if np.linalg.norm(point - path[0]) >= distance:
            return math.atan2(point[1] - path[0][1], point[0] - path[0][0])
    if len(path) > 1 and np.linalg.norm(path[-1] - path[0]) > 0:
        return math.atan2(path[-1][1] - path[0][1], path[-1][0] - path[0][0])
    return 0.0


def pursuit_wheel_speeds(pose, target):
    """(left, right) rad/s to drive the arc through `target` (world frame) from `pose`."""
    x, y, theta = pose
    dx, dy = target[0] - x, target[1] - y
    alpha = math.atan2(dy, dx) - theta
    alpha = math.atan2(math.sin(alpha), math.cos(alpha))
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


def follow(world, path, cylinders, time_limit=None):
    """Build the scene (ground, e-puck at the path's start, cylinders of their physical radius)
    and drive the path with pure pursuit. cylinders: [(cx, cy, r), ...] ungrown."""
    dense = densify(path)
    start = dense[0]
    robot = EPuck(world, pose=(start[0], start[1], initial_heading(dense)))
    bodies = [add_cylinder(world, (cx, cy), r, height=CYLINDER_HEIGHT) for cx, cy, r in cylinders]
    length = float(np.sum(np.linalg.norm(np.diff(dense, axis=0), axis=1))) if len(dense) > 1 else 0.0
    if time_limit is None:
        time_limit = 3.0 * length / CRUISE_SPEED + 5.0
    time_limit = min(time_limit, MAX_SECONDS)
    poses, contacts, clearance, first_contact = [], 0, float("inf"), None
    index, arrived = 0, False
    steps = int(math.ceil(time_limit / CONTROL_PERIOD))
    for _ in range(steps):
        pose = robot.pose()
        poses.append(pose)
        if np.linalg.norm(pose[:2] - dense[-1]) < ARRIVED:
            arrived = True
            break
        # the closest path point, searched forward only (the path may pass near itself)
        window = dense[index:index + 80]
        index += int(np.argmin(np.linalg.norm(window - pose[:2], axis=1)))
        ahead = np.linalg.norm(dense[index:] - pose[:2], axis=1)
        beyond = np.nonzero(ahead >= LOOKAHEAD)[0]
        target = dense[index + beyond[0]] if len(beyond) else dense[-1]
        robot.set_wheel_speeds(*pursuit_wheel_speeds(pose, target))
        robot.run(CONTROL_PERIOD)
        touching = False
        position = robot.pose()[:2]
        for body, (cx, cy, r) in zip(bodies, cylinders):
            if math.hypot(position[0] - cx, position[1] - cy) - r - BODY_RADIUS > NEAR:
                continue   # far apart: no need to ask pybullet
            distance = closest_distance(world, robot.body, body, search=NEAR + 0.01)
            clearance = min(clearance, distance)
            touching = touching or distance <= 0.0
        if touching:
            contacts += 1
            if first_contact is None:
                first_contact = tuple(robot.pose()[:2])
        if contacts >= AFTER_CONTACT:
            break   # it has hit something: enough for the verdict and the picture
    robot.set_wheel_speeds(0.0, 0.0)
    return Drive(poses=np.array(poses), contacts=contacts, clearance=clearance, arrived=arrived,
                 seconds=robot.time, first_contact=first_contact, cylinders=list(cylinders))


def analytic_clearance(poses, cylinders):
    """Smallest distance between the body circle and the cylinders along the driven poses."""
    if not cylinders or len(poses) == 0:
        return float("inf")
    xy = np.asarray(poses)[:, :2]
    return float(min(np.min(np.linalg.norm(xy - np.array([cx, cy]), axis=1)) - r - BODY_RADIUS
                     for cx, cy, r in cylinders))
