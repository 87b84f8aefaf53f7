"""An n-link planar arm in pybullet, generated from its link lengths.

Joint i turns about z and is placed at the tip of link i-1; a fixed "tool" link sits at the
tip of the last link, so its world frame position is the end effector:
    x = sum_i l_i cos(q_1 + ... + q_i),  y = sum_i l_i sin(q_1 + ... + q_i).

>>> from sim.world import shared_world
>>> arm = PlanarArm(shared_world(), [1.0, 0.5])
>>> arm.set_joint_angles([0.0, 0.0]); arm.end_effector().round(6).tolist()
[1.5, 0.0]
"""
import numpy as np

from .urdf import geometry_box, geometry_sphere, inertial, material, origin

LINK_WIDTH = 0.04
LINK_DENSITY_KG_PER_M = 1.0
# Joint motors of a small arm top out at a few rad/s (hobby servos about 6 rad/s, the big joints
# of industrial arms 2-4 rad/s). command_velocities clips each joint to the limit, as a motor
# driver does, so a grader can compare the rates requested with those delivered.
JOINT_SPEED_LIMIT = 3.0     # rad/s
JOINT_MAX_TORQUE = 50.0     # N m: ample for links of 1 kg/m, so the motors track their targets


def planar_arm_urdf(lengths, width=LINK_WIDTH):
    links, joints = [f'<link name="base">{inertial(1.0, 1e-3, 1e-3, 1e-3)}</link>'], []
    parent, offset = "base", 0.0
    for i, length in enumerate(lengths):
        length = float(length)
        mass = max(LINK_DENSITY_KG_PER_M * length, 1e-3)
        izz = mass * (length ** 2 + width ** 2) / 12 + mass * (length / 2) ** 2
        box = geometry_box(length, width, width)
        links.append(
            f'<link name="link{i + 1}">'
            f'<visual>{origin((length / 2, 0, 0))}{box}{material((0.2, 0.4, 0.8, 1))}</visual>'
            f'<collision>{origin((length / 2, 0, 0))}{box}</collision>'
            f'{inertial(mass, izz / 10, izz, izz, (length / 2, 0, 0))}</link>')
        joints.append(
            f'<joint name="joint{i + 1}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{i + 1}"/>{origin((offset, 0, 0))}<axis xyz="0 0 1"/>'
            f'<limit lower="-1e9" upper="1e9" effort="1000" velocity="1000"/></joint>')
        parent, offset = f"link{i + 1}", length
    links.append(f'<link name="tool"><visual>{geometry_sphere(width * 0.6)}</visual>'
                 f'{inertial(1e-3, 1e-7, 1e-7, 1e-7)}</link>')
    joints.append(f'<joint name="tool_joint" type="fixed"><parent link="{parent}"/>'
                  f'<child link="tool"/>{origin((offset, 0, 0))}</joint>')
    return f'<?xml version="1.0"?><robot name="planar_arm">{"".join(links)}{"".join(joints)}</robot>'


class PlanarArm:
    """The arm loaded into a World, base fixed at `base` (x, y, z)."""

    def __init__(self, world, lengths, base=(0.0, 0.0, 0.0)):
        self.world, self.bullet = world, world.bullet
        self.lengths = np.asarray(lengths, dtype=float)
        self.n = len(self.lengths)
        name = "arm_" + "_".join(f"{l:.9g}" for l in self.lengths) + ".urdf"
        path = world.write_asset(name, planar_arm_urdf(self.lengths))
        self.body = self.bullet.loadURDF(path, basePosition=base, useFixedBase=True)
        self.tool_link = self.n  # joints 0..n-1 are revolute, joint n is the fixed tool joint

    def set_joint_angles(self, q):
        """Teleport the joints to q (rad); no physics step."""
        for i, angle in enumerate(np.asarray(q, dtype=float)):
            self.bullet.resetJointState(self.body, i, float(angle), 0.0)

    def joint_angles(self):
        return np.array([state[0] for state in self.bullet.getJointStates(self.body, range(self.n))])

    def joint_velocities(self):
        return np.array([state[1] for state in self.bullet.getJointStates(self.body, range(self.n))])

    def end_effector(self):
        """(x, y) of the tool link's frame, as pybullet computes it."""
        state = self.bullet.getLinkState(self.body, self.tool_link, computeForwardKinematics=True)
        return np.array(state[4][:2])

    def joint_positions(self):
        """(n + 1, 2): the base, every joint and the tool, for drawing."""
        points = [self.bullet.getBasePositionAndOrientation(self.body)[0][:2]]
        for link in range(self.n + 1):
            points.append(self.bullet.getLinkState(self.body, link, computeForwardKinematics=True)[4][:2])
        return np.array(points[:1] + points[2:])  # link 0's frame is at the base: skip it

    def velocity_control(self, qdot, max_force=50.0):
        """Command joint velocities (rad/s) through pybullet's velocity motors."""
        self.bullet.setJointMotorControlArray(
            self.body, list(range(self.n)), self.bullet.VELOCITY_CONTROL,
            targetVelocities=[float(v) for v in qdot], forces=[max_force] * self.n)

    def command_velocities(self, qdot, speed_limit=JOINT_SPEED_LIMIT, max_force=JOINT_MAX_TORQUE):
        """Command joint rates (rad/s) through the velocity motors, each clipped to
        [-speed_limit, speed_limit]; returns the clipped command actually sent."""
        command = clip_joint_speeds(qdot, speed_limit)
        self.velocity_control(command, max_force=max_force)
        return command

    def linear_jacobian(self, q=None):
        """(2, n) d(x, y)/dq of the tool link as pybullet computes it, at the current angles
        (or at q: the joints are teleported there first, like set_joint_angles)."""
        if q is not None:
            self.set_joint_angles(q)
        angles = self.joint_angles().tolist()
        zeros = [0.0] * self.n
        linear, _ = self.bullet.calculateJacobian(self.body, self.tool_link, [0.0, 0.0, 0.0],
                                                  angles, zeros, zeros)
        return np.array(linear)[:2]


def shared_arm(world, lengths):
    """An arm of these lengths at the origin, loaded once per world reset: for checks that
    only teleport the joints and read poses, so one body serves every case of a scenario."""
    lengths = np.asarray(lengths, dtype=float)
    key = ("planar_arm", tuple(lengths.tolist()))
    if key not in world.loaded:
        world.loaded[key] = PlanarArm(world, lengths)
    return world.loaded[key]


def clip_joint_speeds(qdot, speed_limit=JOINT_SPEED_LIMIT):
    """Each joint rate clipped to [-speed_limit, speed_limit]: what the motor can deliver."""
    return np.clip(np.asarray(qdot, dtype=float), -speed_limit, speed_limit)
