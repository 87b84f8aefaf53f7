"""The arm and its obstacles in pybullet, and pybullet's own verdict on configurations.

The arm is sim/planar_arm.py's, generated with 4 mm links so that it matches the contract's
segments (the links' half-width, 2 mm, is within the grader's tolerance); the obstacles are
implicit cylinders (exact radii) standing around the arm's plane. Collision margins are set to
zero so that getClosestPoints returns exact signed distances. Configurations are set, not
driven: the check is about the path, not about a controller following it.
"""
import numpy as np

from sim.obstacles import add_cylinder, closest_distance
from sim.planar_arm import planar_arm_urdf

LINK_WIDTH = 0.004      # m
ARM_HEIGHT = 0.05       # m, the arm's plane above the ground; cylinders are twice as tall
SEARCH = 1.0            # m, getClosestPoints search radius: farther counts as clear


class BulletScene:
    """A thin 2-link arm among cylinders in ctx.world; clearance(qs) per configuration."""

    def __init__(self, world, lengths, circles):
        self.world, self.bullet = world, world.bullet
        lengths = [float(v) for v in lengths]
        # pybullet caches a URDF by its file name, even across resetSimulation: one name per arm.
        name = "rrt_arm_" + "_".join(repr(v) for v in lengths) + ".urdf"
        path = world.write_asset(name, planar_arm_urdf(lengths, width=LINK_WIDTH))
        self.arm = self.bullet.loadURDF(path, basePosition=[0, 0, ARM_HEIGHT], useFixedBase=True)
        self.cylinders = [add_cylinder(world, (cx, cy), r, height=2 * ARM_HEIGHT)
                          for cx, cy, r in np.asarray(circles, dtype=float).reshape(-1, 3)]
        for link in range(-1, 3):
            self.bullet.changeDynamics(self.arm, link, collisionMargin=0.0)
        for body in self.cylinders:
            self.bullet.changeDynamics(body, -1, collisionMargin=0.0)

    def set(self, q):
        self.bullet.resetJointState(self.arm, 0, float(q[0]))
        self.bullet.resetJointState(self.arm, 1, float(q[1]))

    def clearance(self, configurations):
        """pybullet's smallest signed distance between the arm and any cylinder, per
        configuration (m; +inf beyond SEARCH)."""
        out = np.full(len(configurations), np.inf)
        for k, q in enumerate(configurations):
            self.set(q)
            for body in self.cylinders:
                out[k] = min(out[k], closest_distance(self.world, self.arm, body, SEARCH))
        return out

    def tip(self, q):
        """The tool link's (x, y) as pybullet computes it."""
        self.set(q)
        return np.array(self.bullet.getLinkState(self.arm, 2, computeForwardKinematics=True)[4][:2])

