"""Lab cspace: configuration space, and planning through it on a grid.

A configuration space (C-space) has one axis per degree of freedom of the robot. An obstacle
in the workspace becomes a C-obstacle: the set of configurations where the robot touches it.

* A robot that only translates (no rotation), shaped like a convex polygon R around its
  reference point, touches a convex obstacle O exactly when its reference point lies in the
  Minkowski sum O + (-R) = {o - r : o in O, r in R}: the obstacle grown by the robot
  reflected through its reference point.
* A 2-link arm has C-space (q1, q2), a torus: both joint angles wrap around at +-pi.
* A grid over the C-space turns planning into a shortest-path search between cells.

Grids are boolean numpy arrays, True = occupied. Units: metres and radians.
"""
import heapq

import numpy as np


def convex_hull(points):
    """The convex hull of 2-D points, counter-clockwise, without collinear vertices.

    Andrew's monotone chain: sort by (x, y), build the lower and the upper chain, popping
    every vertex that does not turn left (cross product <= 0).

    >>> convex_hull([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]]).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def minkowski_sum(a, b):
    """The Minkowski sum A + B = {p + q : p in A, q in B} of two convex polygons.

    For convex polygons it is the convex hull of all pairwise vertex sums.

    >>> minkowski_sum([[0, 0], [1, 0], [0, 1]], [[0, 0], [2, 0], [2, 2], [0, 2]]).tolist()
    [[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [2.0, 3.0], [0.0, 3.0]]
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def translating_cspace(robot, obstacles, bounds, resolution):
    """Occupancy grid (ny, nx) of a translating convex robot among convex obstacles.

    C-obstacle_k = O_k + (-R) (Minkowski sum with the reflected robot); cell (i, j) has centre
    (x_j, y_i) = (xmin + (j + 0.5) res, ymin + (i + 0.5) res) and is True where that centre lies
    in some C-obstacle (boundary included). nx = round((xmax - xmin) / res), ny likewise.

    >>> robot = [[0, 0], [0.5, 0], [0.5, 0.5], [0, 0.5]]          # reference point at a corner
    >>> grid = translating_cspace(robot, [[[1, 1], [2, 1], [2, 2], [1, 2]]], (0, 3, 0, 2), 0.5)
    >>> grid.shape, grid[2].tolist()                              # row 2: y = 1.25
    ((4, 6), [False, True, True, True, False, False])
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def segment_point_distance(a, b, p):
    """Distance from point p to the segment a-b; a and b may be arrays of points (..., 2).

    The closest point is a + t (b - a) with t = clip((p - a).(b - a) / |b - a|^2, 0, 1).

    >>> float(segment_point_distance(np.array([0.0, 0.0]), np.array([2.0, 0.0]), np.array([1.0, 1.0])))
    1.0
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def arm_cspace(lengths, obstacles, n=180):
    """Occupancy grid (n, n) of a 2-link planar arm (base at the origin) among circles.

    Cell (i, j) is q1 = -pi + (i + 0.5) 2 pi / n, q2 = -pi + (j + 0.5) 2 pi / n; the elbow is at
    l1 (cos q1, sin q1) and the tip at elbow + l2 (cos(q1 + q2), sin(q1 + q2)). True where the
    segment base-elbow or elbow-tip comes within r of the centre of a circle (cx, cy, r).

    A circle on link 1's line at q1 = pi/4 blocks that whole row, whatever q2 is:
    >>> grid = arm_cspace([1.0, 1.0], [(0.5, 0.5, 0.1)], n=4)    # q = -3pi/4, -pi/4, pi/4, 3pi/4
    >>> grid.astype(int).tolist()
    [[0, 0, 0, 0], [0, 0, 0, 0], [1, 1, 1, 1], [0, 0, 0, 0]]
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def plan(grid, start, goal, wrap=False):
    """Minimum-cost 8-connected path of free cells from start to goal, both included.

    Dijkstra's algorithm: a straight step costs 1, a diagonal one sqrt(2) and needs both cells
    beside it free (no cutting corners). wrap=True joins the first and last row, and the first
    and last column (joint angles live on a torus). Returns [(i, j), ...], or [] when the goal
    cannot be reached or start or goal is occupied.

    >>> plan(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool), (0, 0), (2, 2))
    [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2)]
    """
    # YOUR CODE HERE
    raise NotImplementedError()
