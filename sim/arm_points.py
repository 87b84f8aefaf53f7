"""Where a planar arm's joints are, for the figures of labs that plan for the arm.

Its own module, so that a students' bundle ships it only to labs that import it: the last
point is the arm's forward kinematics, which labs ik and jacobian grade."""
import numpy as np


def planar_arm_points(q, lengths):
    """(n + 1, 2) joint positions of a planar arm, base first: the FK of every prefix (m).

    >>> planar_arm_points([0.0, np.pi / 2], [1.0, 1.0]).round(6).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    """
    angles = np.cumsum(np.asarray(q, dtype=float))
    steps = np.stack([np.asarray(lengths) * np.cos(angles), np.asarray(lengths) * np.sin(angles)], axis=1)
    return np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])
