"""Static obstacles for pybullet worlds: vertical cylinders and convex prisms standing on z = 0.

Their collision margin is set to 0: bullet's default (about 1 mm per convex shape) would make
clearances come out short. Static bodies never report contact points with each other: ask
closest_distance instead of getContactPoints.

Collision queries use the world's own pybullet: `touching(world, body_a, body_b, margin)`
returns the closest distance when it is below margin (negative means penetration).
"""
import numpy as np


def add_cylinder(world, center, radius, height=0.1, rgba=(0.55, 0.55, 0.55, 1.0)):
    """A static vertical cylinder (implicit, exact radius) with its base on the ground."""
    b = world.bullet
    collision = b.createCollisionShape(b.GEOM_CYLINDER, radius=float(radius), height=float(height))
    visual = b.createVisualShape(b.GEOM_CYLINDER, radius=float(radius), length=float(height), rgbaColor=rgba)
    body = b.createMultiBody(baseMass=0, baseCollisionShapeIndex=collision, baseVisualShapeIndex=visual,
                             basePosition=[float(center[0]), float(center[1]), height / 2])
    b.changeDynamics(body, -1, collisionMargin=0.0)
    return body


def prism_vertices(polygon, height):
    """Vertices of a vertical prism over a 2-D polygon ((k, 2), counter-clockwise), centred in z."""
    polygon = np.asarray(polygon, dtype=float)
    low = np.column_stack([polygon, np.full(len(polygon), -height / 2)])
    high = np.column_stack([polygon, np.full(len(polygon), height / 2)])
    return np.vstack([low, high]).tolist()


def add_prism(world, polygon, position=(0.0, 0.0), height=0.1, mass=0.0, rgba=(0.55, 0.55, 0.55, 1.0)):
    """A convex prism over `polygon` (vertices relative to `position`), base on the ground."""
    b = world.bullet
    vertices = prism_vertices(polygon, height)
    collision = b.createCollisionShape(b.GEOM_MESH, vertices=vertices)
    visual = b.createVisualShape(b.GEOM_MESH, vertices=vertices,
                                 indices=_prism_triangles(len(polygon)), rgbaColor=rgba)
    body = b.createMultiBody(baseMass=mass, baseCollisionShapeIndex=collision, baseVisualShapeIndex=visual,
                             basePosition=[float(position[0]), float(position[1]), height / 2])
    b.changeDynamics(body, -1, collisionMargin=0.0)
    return body


def _prism_triangles(k):
    triangles = []
    for i in range(1, k - 1):
        triangles += [0, i + 1, i, k, k + i, k + i + 1]
    for i in range(k):
        j = (i + 1) % k
        triangles += [i, j, k + j, i, k + j, k + i]
    return triangles


def closest_distance(world, body_a, body_b, search=0.05, link_a=None):
    """The smallest signed distance between two bodies (negative: penetration), or +inf
    when they are farther apart than `search` metres."""
    kwargs = {} if link_a is None else {"linkIndexA": link_a}
    points = world.bullet.getClosestPoints(body_a, body_b, search, **kwargs)
    return min((p[8] for p in points), default=float("inf"))
