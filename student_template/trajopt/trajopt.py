"""Lab trajopt: trajectory optimisation by gradient descent for the e-puck among round obstacles.

A trajectory xi is an (N+2, 2) array of waypoints: xi[0] = start and xi[N+1] = goal are fixed,
the N interior waypoints are the variables. The objective is

    U(xi)         = U_smooth(xi) + weight * U_obs(xi)
    U_smooth(xi)  = 1/2 sum_{i=0..N} |xi[i+1] - xi[i]|^2
    U_obs(xi)     = sum_{i=0..N+1} sum_j c(d_j(xi[i]))
    d_j(p)        = |p - c_j| - r_j - robot_radius      (signed distance of the robot's DISC)
    c(d)          = -d + epsilon/2                  if d < 0
                  = (d - epsilon)^2 / (2 epsilon)   if 0 <= d <= epsilon
                  = 0                               if d > epsilon

Gradients have the trajectory's shape (N+2, 2); their first and last rows are zero, because
the endpoints are not variables. Obstacles are (cx, cy, r) cylinders as they stand (not grown).
Units: metres. Inputs may be lists, tuples or numpy arrays (integer ones too).
"""
import numpy as np

ROBOT_RADIUS = 0.037        # m, the e-puck's body


def straight_line(start, goal, n_waypoints):
    """The (n_waypoints + 2, 2) trajectory from start to goal with evenly spaced waypoints.

    >>> straight_line([0, 0], [1, 2], 1)
    array([[0. , 0. ],
           [0.5, 1. ],
           [1. , 2. ]])
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def smoothness_cost(xi):
    """U_smooth = 1/2 sum of the squared lengths of the N+1 segments, endpoints included.

    >>> smoothness_cost([[0, 0], [1, 0], [1, 2]])
    2.5
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def smoothness_gradient(xi):
    """dU_smooth/dxi[i] = 2 xi[i] - xi[i-1] - xi[i+1] for the interior waypoints; rows 0 and
    N+1 are zero. (In matrix form: A xi_interior + b, with A tridiagonal (2, -1) and
    b = (-start, 0, ..., 0, -goal): the boundary terms.)

    >>> smoothness_gradient([[0, 0], [1, 0], [1, 2]])
    array([[ 0.,  0.],
           [ 1., -2.],
           [ 0.,  0.]])
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def obstacle_cost(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    """U_obs: c(d_j(xi[i])) summed over every waypoint (endpoints included) and every obstacle.

    >>> round(obstacle_cost([[0.0, 0.0], [0.2, 0.0]], [(0.0, 0.1, 0.02)], 0.1, 0.03), 6)   # d = 0.05
    0.0125
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def obstacle_gradient(xi, obstacles, epsilon, robot_radius=ROBOT_RADIUS):
    """dU_obs/dxi[i] = sum_j c'(d_j) (xi[i] - c_j) / |xi[i] - c_j|, with c'(d) = -1 inside the
    obstacle, (d - epsilon) / epsilon within the margin and 0 beyond; rows 0 and N+1 are zero.
    At an obstacle's centre the direction is undefined (the grader never asks there).

    >>> obstacle_gradient([[0.0, 0.0], [0.0, 0.05], [0.2, 0.0]], [(0.0, 0.0, 0.01)], 0.1, 0.02)
    array([[ 0. ,  0. ],
           [ 0. , -0.8],
           [ 0. ,  0. ]])
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def objective(xi, obstacles, params):
    """U = U_smooth + weight * U_obs; params = {"weight", "epsilon", "robot_radius"}.

    >>> objective([[0, 0], [1, 0], [1, 2]], [], {"weight": 0.1, "epsilon": 0.05, "robot_radius": 0.037})
    2.5
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def objective_gradient(xi, obstacles, params):
    """grad U = grad U_smooth + weight * grad U_obs, (N+2, 2) with rows 0 and N+1 zero.

    >>> objective_gradient([[0, 0], [1, 0], [1, 2]], [], {"weight": 0.1, "epsilon": 0.05,
    ...                    "robot_radius": 0.037})
    array([[ 0.,  0.],
           [ 1., -2.],
           [ 0.,  0.]])
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def numerical_gradient(xi, obstacles, params, delta=1e-6):
    """Forward differences of objective: entry (i, k) = (U(xi + delta e_ik) - U(xi)) / delta for
    the interior waypoints i = 1..N and k = x, y; rows 0 and N+1 are zero. Use it to check
    objective_gradient: they should agree to about delta.

    >>> numerical_gradient([[0, 0], [1, 0], [1, 2]], [], {"weight": 0.1, "epsilon": 0.05,
    ...                    "robot_radius": 0.037}, delta=1e-3).round(4)
    array([[ 0.   ,  0.   ],
           [ 1.001, -1.999],
           [ 0.   ,  0.   ]])
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def in_collision(xi, obstacles, robot_radius=ROBOT_RADIUS):
    """True when the robot's disc, moved along the polyline through the waypoints, overlaps an
    obstacle somewhere: at a waypoint or anywhere between two of them (the distance from an
    obstacle's centre to a segment is below r + robot_radius).

    >>> in_collision([[0.0, 0.0], [0.2, 0.0]], [(0.1, 0.05, 0.02)], 0.037)   # between the two
    True
    >>> in_collision([[0.0, 0.0], [0.2, 0.0]], [(0.1, 0.07, 0.02)], 0.037)
    False
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def optimize(xi0, obstacles, params, step_size=0.1, tolerance=1e-3, max_iterations=1000):
    """Gradient descent on U from xi0 with the endpoints fixed: xi <- xi - step_size grad U.

    Before each step, stop with status "converged" if |grad U| (the norm of the whole gradient
    array) is at most tolerance; after max_iterations steps, stop with "max_iterations".
    Returns (xi, status, history): the last trajectory, the status, and history, the list of
    U(xi) for every iterate from xi0 on (so len(history) = steps taken + 1).

    >>> xi, status, history = optimize([[0, 0], [0.5, 0.4], [1, 0]], [], {"weight": 0.1,
    ...                                "epsilon": 0.05, "robot_radius": 0.037}, step_size=0.5)
    >>> xi.round(6).tolist(), status, len(history)
    ([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]], 'converged', 2)
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def plan(start, goal, obstacles, params, n_waypoints=16, restarts=5, seed=0, step_size=0.1,
         tolerance=1e-3, max_iterations=1000):
    """Optimise the straight line; while the result collides (in_collision), restart from the
    straight line plus a random perturbation of its interior waypoints, at most `restarts`
    times. Perturbations come from np.random.default_rng(seed), made once per call.

    Returns (xi, attempts): the first collision-free result, or the last one if every attempt
    collides, and the number of descents run (1 when the straight line's descent is free).

    >>> xi, attempts = plan([0, 0], [1, 0], [], {"weight": 0.1, "epsilon": 0.05, "robot_radius": 0.037})
    >>> xi.shape, attempts
    ((18, 2), 1)
    """
    # YOUR CODE HERE
    raise NotImplementedError()
