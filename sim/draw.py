"""Drawing robot models onto matplotlib Axes, top-down (x right, y up)."""
import numpy as np


def draw_planar_arm(axes, points, color="#1565c0", alpha=1.0, label=None, linewidth=3):
    """Links as thick segments, joints as dots, the tool as a ring."""
    points = np.asarray(points)
    axes.plot(points[:, 0], points[:, 1], "-", color=color, alpha=alpha, linewidth=linewidth,
              solid_capstyle="round", label=label)
    axes.plot(points[:-1, 0], points[:-1, 1], "o", color=color, alpha=alpha, markersize=4)
    axes.plot(points[-1, 0], points[-1, 1], "o", markerfacecolor="white", markeredgecolor=color,
              alpha=alpha, markersize=6)
    axes.set_aspect("equal", adjustable="datalim")
