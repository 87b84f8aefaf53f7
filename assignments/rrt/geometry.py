"""What the checks of lab rrt measure a student's answers with: configurations along a path
taken the short way round the torus, and a scene's exact clearance.

The contract's answers are not computed here: oracle.py (grader-side, never shipped) computes
them, and the public scenarios read them recorded in expected.json. What stays is what judging
any path a student returns needs:

* path_configurations: each edge of a path is the shortest turn from one configuration to the
  next, interpolated linearly in the turn.
* Scene.clearance: min over both link segments and every circle of (distance from the centre
  to the segment) - r, in metres, negative for penetration; exact, vectorised over any number
  of configurations. A method of the scene, not a function of the contract's (q, lengths,
  obstacles).
"""
from dataclasses import dataclass

import numpy as np

TWO_PI = 2 * np.pi


@dataclass(eq=False)
class Scene:
    """A 2-link arm (lengths l1, l2) among circular pillars (k, 3) of (cx, cy, r), and the picture
    of its C-obstacles: image is an (m, m) bool array (row i: q1, column j: q2, at cell centres
    q = -pi + (i + 0.5) 2 pi / m; True where occupied), or a function of no argument that makes
    it (a hidden scene's picture is drawn only when a report shows it)."""
    lengths: np.ndarray
    circles: np.ndarray
    image: object = None

    def __post_init__(self):
        self.lengths = np.asarray(self.lengths, dtype=float)
        self.circles = np.asarray(self.circles, dtype=float).reshape(-1, 3)

    def cspace_image(self):
        if callable(self.image):
            self.image = self.image()
        return self.image

    def clearance(self, configurations):
        """The arm's clearance (m) at each configuration of (..., 2); negative: penetration."""
        q = np.asarray(configurations, dtype=float)
        l1, l2 = (float(v) for v in self.lengths)
        q1, q12 = q[..., 0], q[..., 0] + q[..., 1]
        elbow = l1 * np.stack([np.cos(q1), np.sin(q1)], axis=-1)
        tip = elbow + l2 * np.stack([np.cos(q12), np.sin(q12)], axis=-1)
        if len(self.circles) == 0:
            return np.full(elbow.shape[:-1], np.inf)
        link1 = _segment_clearance(np.zeros_like(elbow), elbow, self.circles).min(axis=-1)
        link2 = _segment_clearance(elbow, tip, self.circles).min(axis=-1)
        return np.minimum(link1, link2)


def _segment_clearance(a, b, circles):
    """(distance from each circle's centre to the segment a-b) - r: (..., k) for a, b (..., 2)."""
    # x and y apart: the same sums as over a last axis of 2, without the (..., k, 2) temporaries
    cx, cy, radii = circles[:, 0], circles[:, 1], circles[:, 2]
    ax, ay = a[..., 0, None], a[..., 1, None]
    abx, aby = b[..., 0, None] - ax, b[..., 1, None] - ay
    t = np.clip(((cx - ax) * abx + (cy - ay) * aby) / np.maximum(abx * abx + aby * aby, 1e-300), 0.0, 1.0)
    dx, dy = ax + t * abx - cx, ay + t * aby - cy
    return np.sqrt(dx * dx + dy * dy) - radii


def path_configurations(path, max_step):
    """Every configuration along a path's edges (k, 2), each edge the shortest turn, at most
    max_step apart (torus distance), both ends of every edge included: (m, 2), wrapped but for
    the path's own last configuration."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(path) < 2:
        return path
    pieces = []
    for a, b in zip(path[:-1], path[1:]):
        delta = np.pi - np.mod(np.pi - (b - a), TWO_PI)
        count = max(1, int(np.ceil(np.linalg.norm(delta) / max_step)))
        t = np.linspace(0.0, 1.0, count + 1)[:-1, None]
        pieces.append(np.pi - np.mod(np.pi - (a + t * delta), TWO_PI))
    return np.vstack(pieces + [path[-1:]])


def pack_image(occupied):
    """An (m, m) bool picture as m hex strings (expected.json's form); unpack_image inverts it."""
    return [np.packbits(row).tobytes().hex() for row in np.asarray(occupied, dtype=bool)]


def unpack_image(rows):
    bits = [np.unpackbits(np.frombuffer(bytes.fromhex(row), dtype=np.uint8)) for row in rows]
    return np.array(bits, dtype=bool)[:, :len(rows)]
