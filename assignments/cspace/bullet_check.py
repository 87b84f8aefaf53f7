"""Executing planned paths in pybullet and asking pybullet's own collision queries.

* The arm: a 2-link arm whose links are thin capsules (radius LINK_RADIUS) from joint to
  joint, so it matches the contract's segments far better than sim/planar_arm.py's 4 cm
  boxes; the obstacles are implicit cylinders (exact radii). The students' C-space is
  computed for circles grown by LINK_RADIUS plus the clearance a step between two cell
  centres can lose, so any valid path of free cells executes without contact.
* The translating robot: its polygon as a convex prism moved along the path, against prism
  obstacles; the students' robot polygon is the prism's polygon grown by half a cell
  diagonal plus a slack, for the same reason. Collision margins are set to 0 so
  getClosestPoints returns exact distances.

Paths are executed kinematically (joints and bases are set, not driven): the check is about
the path, not about a controller following it.
"""
import numpy as np

from sim.obstacles import add_cylinder, add_prism
from sim.urdf import inertial, material, origin

LINK_RADIUS = 0.01        # m, capsule radius of the thin arm's links
LINK_HEIGHT = 0.05        # m, height of the links' axis above the ground (cylinders are 0.1 tall)
PRISM_HEIGHT = 0.1
MAX_JOINT_STEP = 0.01     # rad between checked configurations
MAX_BASE_STEP = 0.01      # m between checked positions
SEARCH = 0.5              # m, getClosestPoints search radius


def thin_arm_urdf(lengths, radius=LINK_RADIUS):
    """Two revolute joints about z at the origin and at the elbow; capsule links along x."""
    l1, l2 = (float(v) for v in lengths)
    links = [f'<link name="base">{inertial(1.0, 1e-3, 1e-3, 1e-3)}</link>']
    for k, length in enumerate((l1, l2), start=1):
        shape = f'<geometry><capsule radius="{radius!r}" length="{length!r}"/></geometry>'
        place = origin((length / 2, 0, LINK_HEIGHT), (0, np.pi / 2, 0))
        links.append(f'<link name="link{k}"><visual>{place}{shape}{material((0.1, 0.4, 0.8, 1))}</visual>'
                     f'<collision>{place}{shape}</collision>'
                     f'{inertial(0.1, 1e-3, 1e-3, 1e-3, (length / 2, 0, 0))}</link>')
    joints = [
        f'<joint name="joint1" type="revolute"><parent link="base"/><child link="link1"/>{origin()}'
        '<axis xyz="0 0 1"/><limit lower="-1e9" upper="1e9" effort="100" velocity="100"/></joint>',
        f'<joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/>{origin((l1, 0, 0))}'
        '<axis xyz="0 0 1"/><limit lower="-1e9" upper="1e9" effort="100" velocity="100"/></joint>',
    ]
    return f'<?xml version="1.0"?><robot name="thin_arm">{"".join(links)}{"".join(joints)}</robot>'


def interpolate_angles(qs, max_step=MAX_JOINT_STEP):
    """Configurations along a joint path, each move taken the short way round the torus."""
    qs = np.asarray(qs, dtype=float)
    out = [qs[0]]
    for a, b in zip(qs[:-1], qs[1:]):
        delta = (b - a + np.pi) % (2 * np.pi) - np.pi
        k = max(1, int(np.ceil(np.max(np.abs(delta)) / max_step)))
        for t in np.arange(1, k + 1) / k:
            out.append(a + t * delta)
    return np.array(out)


def interpolate_points(points, max_step=MAX_BASE_STEP):
    points = np.asarray(points, dtype=float)
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        k = max(1, int(np.ceil(np.linalg.norm(b - a) / max_step)))
        for t in np.arange(1, k + 1) / k:
            out.append(a + t * (b - a))
    return np.array(out)


def _closest(bullet, body, others):
    """(smallest signed distance from body to any of others, index of that obstacle)."""
    best, which = np.inf, -1
    for index, other in enumerate(others):
        for point in bullet.getClosestPoints(body, other, SEARCH):
            if point[8] < best:
                best, which = point[8], index
    return best, which


def _first_contact_or_closest(clearance):
    """Index of the first configuration in contact (distance <= 0), else of the closest one."""
    contact = np.flatnonzero(clearance <= 0.0)
    return int(contact[0]) if len(contact) else int(np.argmin(clearance))


def run_arm_path(world, lengths, circles, path_q):
    """Drive the thin arm through path_q (joint configurations, interpolated) among cylinders.

    Returns dict(clearance=array per checked configuration, q=those configurations,
    worst_index (the first contact, else the closest approach), worst_obstacle, and the
    elbow position read from pybullet there)."""
    b = world.bullet
    # pybullet caches a URDF by its file name, even across resetSimulation: one name per arm.
    name = "cspace_thin_arm_" + "_".join(repr(float(v)) for v in lengths) + ".urdf"
    arm = b.loadURDF(world.write_asset(name, thin_arm_urdf(lengths)), useFixedBase=True)
    for link in (-1, 0, 1):
        b.changeDynamics(arm, link, collisionMargin=0.0)
    cylinders = [add_cylinder(world, (cx, cy), r, height=2 * LINK_HEIGHT) for cx, cy, r in circles]
    qs = interpolate_angles(path_q)
    clearance, hit = np.empty(len(qs)), np.empty(len(qs), dtype=int)
    for k, q in enumerate(qs):
        b.resetJointState(arm, 0, float(q[0]))
        b.resetJointState(arm, 1, float(q[1]))
        clearance[k], hit[k] = _closest(b, arm, cylinders)
    worst = _first_contact_or_closest(clearance)
    b.resetJointState(arm, 0, float(qs[worst][0]))
    b.resetJointState(arm, 1, float(qs[worst][1]))
    elbow = np.array(b.getLinkState(arm, 1, computeForwardKinematics=True)[4][:2])
    return dict(clearance=clearance, q=qs, worst_index=worst, worst_obstacle=int(hit[worst]), elbow=elbow)


def run_translation(world, robot, obstacles, points):
    """Slide the robot prism (polygon relative to its reference point) through `points`.

    Returns dict(clearance per checked position, positions, worst_index, worst_obstacle)."""
    b = world.bullet
    body = add_prism(world, robot, position=points[0], height=PRISM_HEIGHT)
    others = [add_prism(world, o - np.mean(o, axis=0), position=np.mean(o, axis=0), height=PRISM_HEIGHT)
              for o in (np.asarray(o, dtype=float) for o in obstacles)]
    for handle in [body] + others:
        b.changeDynamics(handle, -1, collisionMargin=0.0)
    positions = interpolate_points(points)
    clearance, hit = np.empty(len(positions)), np.empty(len(positions), dtype=int)
    for k, p in enumerate(positions):
        b.resetBasePositionAndOrientation(body, [float(p[0]), float(p[1]), PRISM_HEIGHT / 2], [0, 0, 0, 1])
        clearance[k], hit[k] = _closest(b, body, others)
    worst = _first_contact_or_closest(clearance)
    return dict(clearance=clearance, positions=positions, worst_index=worst, worst_obstacle=int(hit[worst]))
