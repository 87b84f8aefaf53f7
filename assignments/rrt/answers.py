"""What every check of lab rrt shares: tolerances, how the grader passes inputs, how it reads
answers and prints configurations."""
import numpy as np

from autograder.lab.scenario import BadReturnValue

TURN_TOLERANCE = 1e-9         # rad
END_TOLERANCE = 1e-6          # rad: a path starts at start and ends at goal
ANGLE_SLACK = 1e-9            # rad: returned angles lie in [-pi, pi]


def as_input(values, index):
    """The numbers as a list or as a numpy array, in turn by index: the contract accepts both
    (tuples cross the pipe as lists)."""
    values = np.asarray(values, dtype=float)
    return values if index % 2 else values.tolist()


def expect_bool(value, what):
    if isinstance(value, bool) or (isinstance(value, int) and value in (0, 1)):
        return bool(value)
    raise BadReturnValue(f"{what} returned {str(value)[:60]}, expected True or False")


def wrapped(q):
    return bool(np.all(np.abs(q) <= np.pi + ANGLE_SLACK))


def fmt(q):
    return "(" + ", ".join(f"{v:.3f}" for v in np.asarray(q, dtype=float)) + ")"
