"""Lab jacobian: resolved-rate control of a planar arm.

Planar serial arm with its base at the origin. Joint 1 turns link 1 away from the +x axis;
joint i's angle is measured from link i-1. With link lengths l_i and the cumulative angles
theta_i = q_1 + ... + q_i:

    p = (x, y) = (sum_i l_i cos theta_i, sum_i l_i sin theta_i)

The Jacobian maps joint rates to the end effector's velocity, v_e = J(q) qdot, and
resolved-rate control inverts it every control period:

    qdot = J^+ (v_d + K (p_d - p)),    J^+ = J^T (J J^T + lambda^2 I)^-1

Units: metres, radians, seconds. Inputs may be lists, tuples or numpy arrays.
"""
import numpy as np


def forward_kinematics(q, lengths):
    """End-effector position (x, y) of an n-link planar arm, in metres.

    p = [sum_i l_i cos(theta_i), sum_i l_i sin(theta_i)],  theta_i = q_1 + ... + q_i.

    >>> forward_kinematics([0.0, np.pi / 2], [1.0, 1.0]).round(6)
    array([1., 1.])
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def jacobian(q, lengths):
    """The (2, n) Jacobian J = d(x, y)/dq of the end effector, in metres per radian.

    Joint k turns everything beyond it, so column k sums the links k..n:
        J[0, k] = -sum_{i >= k} l_i sin(theta_i),   J[1, k] = sum_{i >= k} l_i cos(theta_i).
    Column k is the vector from joint k to the tool, turned by +90 degrees.

    >>> jacobian([0.0, np.pi / 2], [1.0, 1.0]).round(6)
    array([[-1., -1.],
           [ 1.,  0.]])
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def resolved_rate(q, lengths, p_desired, v_desired, gain, damping=0.0):
    """Joint rates (n,) in rad/s that move the end effector along a desired path.

    qdot = J^+ (v_d + K (p_d - p)) with the damped pseudo-inverse
    J^+ = J^T (J J^T + lambda^2 I)^-1 (lambda = damping, in metres; K = gain, in 1/s).
    v_d is the feed-forward (the path's own velocity, m/s), K (p_d - p) the feedback that
    pulls the end effector back onto the path. damping = 0 gives J^-1 for a square J.

    >>> resolved_rate([0.0, np.pi / 2], [1.0, 1.0], [1.0, 1.0], [0.0, 1.0], gain=2.0).round(6)
    array([ 1., -1.])
    """
    # YOUR CODE HERE
    raise NotImplementedError()
