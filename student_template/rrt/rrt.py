"""Lab rrt: sampling-based planning (RRT) for a 2-link arm among circular obstacles.

Configurations are q = (q1, q2) in radians: joint 1 turns link 1 away from the +x axis,
joint 2 is measured from link 1. Both angles live on a circle, so the configuration space
is a torus: the shortest way from q1 = 3.0 to q1 = -3.0 is a turn of +0.28 rad through pi.
Obstacles are circles (cx, cy, r) in metres; the links are segments from the base (the
origin) to the elbow and from the elbow to the tip.

Units: metres and radians. Inputs may be lists, tuples or numpy arrays.
"""
import numpy as np


def wrap_angle(angle):
    """Wrap an angle (or array of angles) to (-pi, pi]. Given: use it for your answers.

    >>> float(wrap_angle(3 * np.pi / 2))
    -1.5707963267948966
    """
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


def angle_difference(q_from, q_to):
    """The shortest signed turn of each joint from q_from to q_to: wrap(q_to - q_from).

    >>> angle_difference([3.0, 0.0], [-3.0, 0.5]).round(4)
    array([0.2832, 0.5   ])
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def configuration_distance(q_a, q_b):
    """Distance on the torus: the Euclidean norm of angle_difference(q_a, q_b), in radians."""
    # YOUR CODE HERE
    raise NotImplementedError()


def sample_configuration(rng, goal, goal_bias):
    """A random configuration: the goal with probability goal_bias, otherwise uniform over the
    torus (each angle uniform in [-pi, pi)). rng is a numpy Generator or an integer seed."""
    rng = np.random.default_rng(rng)  # a Generator passes through unchanged; a seed makes one
    # YOUR CODE HERE
    raise NotImplementedError()


def nearest(tree, q):
    """Index of the configuration in tree ((n, 2), or a list of pairs) nearest q on the torus."""
    # YOUR CODE HERE
    raise NotImplementedError()


def steer(q_from, q_to, step_size):
    """Move from q_from toward q_to along the shortest turn, by at most step_size (torus
    distance): q_to itself when it is that close, else the point step_size along. Wrapped."""
    # YOUR CODE HERE
    raise NotImplementedError()


def collision_free(q, lengths, obstacles):
    """True when neither link segment comes within r of any circle's centre (cx, cy, r).

    Distance from a centre c to the segment a-b: the closest point is a + t (b - a) with
    t = clip((c - a).(b - a) / |b - a|^2, 0, 1).
    """
    # YOUR CODE HERE
    raise NotImplementedError()


def collision_free_segment(q_a, q_b, lengths, obstacles, resolution=0.02):
    """True when every configuration along the shortest turn from q_a to q_b is collision
    free, checked at configurations at most `resolution` (torus distance) apart, both ends
    included."""
    # YOUR CODE HERE
    raise NotImplementedError()


def rrt(start, goal, obstacles, lengths, rng_seed=0, step_size=0.2, goal_bias=0.1,
        max_iterations=5000, resolution=0.02):
    """A collision-free path from start to goal, (k, 2): path[0] is start, path[-1] is goal,
    consecutive configurations at most step_size apart on the torus, every edge collision free
    (collision_free_segment). An empty (0, 2) array when start or goal is in collision or no
    path was found within max_iterations.

    Each iteration samples q_rand, finds the nearest tree node, steers from it toward q_rand,
    and adds the new node if the edge is collision free; when a new node is within step_size
    of the goal and the edge to the goal is free, the goal joins the tree and the path is read
    back through the parents.
    """
    # YOUR CODE HERE
    raise NotImplementedError()
