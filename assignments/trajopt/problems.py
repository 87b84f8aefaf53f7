"""Planning problems of lab trajopt: a start, a goal and the cylinders (cx, cy, r) as they stand,
with the constants and the descent's settings the grader passes. Inputs only: what a problem's
answer must look like is judged by outcome (checks.py), never against a recorded trajectory."""
from dataclasses import dataclass, field

import numpy as np

ROBOT_RADIUS = 0.037                                        # m, the e-puck's body
PARAMS = {"weight": 0.1, "epsilon": 0.05, "robot_radius": ROBOT_RADIUS}
DEFAULTS = {"n_waypoints": 16, "restarts": 5, "seed": 0, "step_size": 0.1, "tolerance": 1e-3,
            "max_iterations": 1000}


@dataclass
class Problem:
    """plan(start, goal, obstacles, params, **settings) with settings over DEFAULTS."""
    name: str
    start: tuple
    goal: tuple
    obstacles: list
    params: dict = field(default_factory=lambda: dict(PARAMS))
    settings: dict = field(default_factory=dict)

    def setting(self, name):
        return self.settings.get(name, DEFAULTS[name])

    def with_settings(self, name=None, **settings):
        return Problem(name or self.name, self.start, self.goal, self.obstacles, dict(self.params),
                       {**self.settings, **settings})

    def arguments(self):
        """(args, kwargs) of the student's plan call: plain lists, the settings spelt out."""
        return ([list(self.start), list(self.goal), [list(o) for o in self.obstacles], dict(self.params)],
                dict(self.settings))

    @property
    def radius(self):
        return float(self.params["robot_radius"])

    @property
    def epsilon(self):
        return float(self.params["epsilon"])


def wall(x, half_height, radius=0.09, spacing=0.16):
    """Cylinders standing closer than the robot's diameter along x = const: no way through."""
    count = int(np.ceil(2 * half_height / spacing)) + 1
    return [(x, round(-half_height + k * 2 * half_height / (count - 1), 6), radius) for k in range(count)]


ONE_CYLINDER = Problem("one cylinder", (0.1, 0.2), (0.9, 0.26), [(0.5, 0.25, 0.06)])
TWO_CYLINDERS = Problem("two cylinders", (0.05, -0.3), (0.95, -0.15),
                        [(0.35, -0.255, 0.05), (0.66, -0.21, 0.07)])
START_NEAR = Problem("the start beside a cylinder", (0.1, 0.0), (0.9, 0.1), [(0.1, 0.13, 0.05), (0.5, 0.02, 0.06)])
WHOLE_NUMBERS = Problem("whole-number ends", (0, 0), (1, 0), [(0.5, 0.03, 0.06)])
# on the x axis exactly: every coordinate across the line is 0.0, so no rounding pushes sideways
DEAD_CENTRE = Problem("dead centre", (-0.4, 0.0), (0.4, 0.0), [(0.0, 0.0, 0.08)])
CLUTTER = Problem("clutter", (0.0, -0.05), (1.0, 0.12),
                  [(0.22, 0.06, 0.05), (0.42, -0.12, 0.06), (0.55, 0.17, 0.055), (0.78, -0.02, 0.05),
                   (0.85, 0.3, 0.06)])
WALL = Problem("a wall", (0.05, 0.02), (0.75, 0.1), wall(0.4, 0.5), settings={"restarts": 1, "max_iterations": 30})
