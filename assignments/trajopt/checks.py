"""How lab trajopt judges an answer: inputs in the forms the contract allows, comparisons with
recorded answers and the hints for the wrong variants they match, and a trajectory's outcome:
its collisions, asked of pybullet, its corners and its length."""
import math

import numpy as np

from autograder.lab.scenario import BadReturnValue, expect_array, expect_scalar
from sim.obstacles import add_cylinder, closest_distance

CYLINDER_HEIGHT = 0.08     # m
PROBE_HEIGHT = 0.04        # m: the robot's disc, a short cylinder at the obstacles' mid-height
SAMPLE_SPACING = 0.002     # m between the disc's positions along a segment
MAX_SAMPLES = 20000        # positions along one trajectory at most (a diverged one is metres long)
NEAR = 0.02                # m: cylinders farther than this from a position need no pybullet query
TURN_LIMIT = 0.6           # rad: the sharpest corner a smooth trajectory may have
ENDPOINT_TOLERANCE = 1e-9  # m: the endpoints are not variables


def as_input(record):
    """A recorded input {"values", "form"} as the contract's caller would pass it: a list, a
    tuple (of tuples), a float array or an integer array, exactly as given."""
    values, form = record["values"], record["form"]
    if form == "list":
        return [list(v) if isinstance(v, list) else v for v in values]
    if form == "tuple":
        return tuple(tuple(v) if isinstance(v, list) else v for v in values)
    if form == "int_array":
        return np.asarray(values, dtype=float).round().astype(int)
    return np.asarray(values, dtype=float)


def fmt(values, digits=4):
    array = np.asarray(values, dtype=float)
    if array.ndim == 0:
        return f"{float(array):.{digits}g}"
    return "(" + ", ".join(f"{x:.{digits}g}" for x in array.ravel()) + ")"


def close(answer, expected, rtol=1e-6, atol=1e-9):
    answer, expected = np.asarray(answer, dtype=float), np.asarray(expected, dtype=float)
    return answer.shape == expected.shape and bool(
        np.linalg.norm(answer - expected) <= rtol * np.linalg.norm(expected) + atol)


def matching_hint(answer, expected, variants, messages, rtol=1e-6, atol=1e-9):
    """' (why)' for the first wrong variant the answer matches (and the right answer does not),
    or a sign flip; '' otherwise. variants: {name: recorded value}; messages: {name: why}."""
    answer = np.asarray(answer, dtype=float)
    if np.linalg.norm(np.asarray(expected, dtype=float)) > 0 and close(-answer, expected, rtol, atol):
        return " (" + messages.get("sign", "the sign is flipped") + ")"
    for name, why in messages.items():
        if name in variants and close(answer, variants[name], rtol, atol) \
                and not close(variants[name], expected, rtol, atol):
            return f" ({why})"
    return ""


def int_hint(record, answer, expected):
    """' (...)' when an integer input came back as whole numbers where the answer is not: the
    classic integer-array slip."""
    answer, expected = np.asarray(answer, dtype=float), np.asarray(expected, dtype=float)
    if record.get("form") == "int_array" and np.all(answer == np.round(answer)) \
            and not np.all(expected == np.round(expected)):
        return (" (whole numbers: the input was an integer array, and np.zeros_like or an in-place "
                "update kept its dtype; convert with np.asarray(x, dtype=float))")
    return ""


def gradient_rows(value, rows, what):
    return expect_array(value, (rows, 2), what)


def scalar(value, what):
    return expect_scalar(value, what)


def boolean(value, what):
    """True or False (numpy's too), nothing else: a truthy list is not an answer."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise BadReturnValue(f"{what} returned {type(value).__name__} {value!r:.40}, expected True or False")


def worst_row(answer, expected):
    """(row, its error) of the largest disagreement between two (n, 2) arrays of one shape."""
    errors = np.linalg.norm(np.asarray(answer, float) - np.asarray(expected, float), axis=1)
    row = int(np.argmax(errors))
    return row, float(errors[row])


# --- a trajectory's outcome -----------------------------------------------------------------------
def length(xi):
    return float(np.sum(np.linalg.norm(np.diff(np.asarray(xi, float), axis=0), axis=1)))


def sharpest_turn(xi):
    """(largest heading change at an interior waypoint in rad, that waypoint); segments shorter
    than 0.1 mm carry no heading and are skipped."""
    xi = np.asarray(xi, dtype=float)
    steps = np.diff(xi, axis=0)
    keep = np.linalg.norm(steps, axis=1) > 1e-4
    headings = np.arctan2(steps[keep, 1], steps[keep, 0])
    where = np.nonzero(keep)[0] + 1
    if len(headings) < 2:
        return 0.0, None
    turns = np.abs(np.angle(np.exp(1j * np.diff(headings))))
    k = int(np.argmax(turns))
    return float(turns[k]), int(where[k + 1] - 1) if k + 1 < len(where) else None


def positions_along(xi, spacing=SAMPLE_SPACING):
    """Every waypoint and points every `spacing` m between them (farther apart on a trajectory
    longer than MAX_SAMPLES spacings): (points, segment of each)."""
    xi = np.asarray(xi, dtype=float)
    spacing = max(spacing, length(xi) / MAX_SAMPLES)
    points, segments = [xi[:1]], [0]
    for k, (a, b) in enumerate(zip(xi[:-1], xi[1:])):
        count = max(1, int(math.ceil(np.linalg.norm(b - a) / spacing)))
        t = (np.arange(1, count + 1) / count)[:, None]
        points.append(a + t * (b - a))
        segments += [k] * count
    return np.vstack(points), np.array(segments)


class BulletScene:
    """The cylinders of a problem in the scenario's pybullet world and a disc of the robot's
    radius that visits positions: clearances come from pybullet's getClosestPoints."""

    def __init__(self, world, obstacles, radius):
        self.world, self.bullet = world, world.bullet
        b = self.bullet
        self.obstacles = [tuple(map(float, o)) for o in obstacles]
        self.cylinders = [add_cylinder(world, (cx, cy), r, height=CYLINDER_HEIGHT) for cx, cy, r in self.obstacles]
        shape = b.createCollisionShape(b.GEOM_CYLINDER, radius=float(radius), height=PROBE_HEIGHT)
        self.probe = b.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape,
                                       basePosition=[0.0, 0.0, CYLINDER_HEIGHT / 2])
        b.changeDynamics(self.probe, -1, collisionMargin=0.0)
        self.radius = float(radius)

    def clearance(self, xi):
        """(smallest disc-to-cylinder distance along the polyline, the position, its segment);
        +inf when nothing comes within NEAR. Negative: the disc overlaps a cylinder."""
        points, segments = positions_along(xi)
        best, where, segment = float("inf"), None, None
        if not self.obstacles:
            return best, where, segment
        centres = np.array([o[:2] for o in self.obstacles])
        radii = np.array([o[2] for o in self.obstacles])
        # the disc's distance to each cylinder by geometry decides which pairs pybullet is asked
        rough = np.linalg.norm(points[:, None, :] - centres[None], axis=2) - radii[None] - self.radius
        reset, height = self.bullet.resetBasePositionAndOrientation, CYLINDER_HEIGHT / 2
        for index in np.nonzero(np.min(rough, axis=1) < NEAR)[0]:
            x, y = points[index]
            reset(self.probe, [float(x), float(y), height], [0.0, 0.0, 0.0, 1.0])
            for body in np.nonzero(rough[index] < NEAR)[0]:
                distance = closest_distance(self.world, self.probe, self.cylinders[body], search=NEAR + 0.01)
                if distance < best:
                    best, where, segment = distance, (float(x), float(y)), int(segments[index])
        return best, where, segment
