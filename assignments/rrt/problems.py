"""Planning problems of lab rrt as the checks use them: a start and a goal in a Scene
(geometry.py), with the rrt() options they are asked with.

The public scenes and problems are data recorded in expected.json (from_data reads them back);
oracle.py (grader-side) defines them, proves each is what it claims (solvable, solvable only
round the back, or not at all) and draws the random ones of hidden.py.
"""
from dataclasses import dataclass, field

import numpy as np

from .geometry import Scene, unpack_image


@dataclass
class Problem:
    scene: Scene
    start: np.ndarray
    goal: np.ndarray
    label: str
    step_size: float = 0.2
    max_iterations: int = 5000
    options: dict = field(default_factory=dict)

    @property
    def lengths(self):
        return self.scene.lengths

    @property
    def circles(self):
        return self.scene.circles

    def kwargs(self):
        return dict(step_size=self.step_size, max_iterations=self.max_iterations, **self.options)


def scenes_from_data(data):
    """{name: Scene} from expected.json's "scenes": {name: {lengths, circles, image}}."""
    return {name: Scene(s["lengths"], s["circles"], unpack_image(s["image"])) for name, s in data.items()}


def problem_from_data(record, scenes):
    """A Problem from its record, its scene named: {scene, start, goal, label, step_size, ...}."""
    return Problem(scenes[record["scene"]], np.asarray(record["start"], dtype=float),
                   np.asarray(record["goal"], dtype=float), record["label"], float(record["step_size"]),
                   int(record["max_iterations"]), dict(record["options"]))


def cases_from_data(records, scenes):
    """Recorded check cases, each "scene" name replaced by its Scene."""
    return [{**r, "scene": scenes[r["scene"]]} if "scene" in r else dict(r) for r in records]
