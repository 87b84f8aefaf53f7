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
        return np.array([self.bullet.getJointState(self.body, i)[0] for i in range(self.n)])

    def joint_velocities(self):
        return np.array([self.bullet.getJointState(self.body, i)[1] for i in range(self.n)])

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
