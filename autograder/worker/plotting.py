"""matplotlib's backend for the student's code in a worker: Agg's drawing, with show() and
savefig() to a file doing nothing, so that leftover plotting code grades as if it were not
there (no window opens in the grader, and every write is refused there).

Workers run with MPLBACKEND=module://_robograde_plotting (sandbox/forkserver.py); child.py
makes this file importable under that name alone. matplotlib is in a worker only for a
submission whose sources mention it (the forkserver imports pyplot once for all its workers:
child.preload); this backend only once the student's code draws.
"""
import os

from matplotlib.backends.backend_agg import FigureCanvasAgg, FigureManager

__all__ = ["FigureCanvas", "FigureManager", "show"]   # what matplotlib reads of a backend


class FigureCanvas(FigureCanvasAgg):
    """Agg's canvas; saving to a file name does nothing (to a file object, it saves)."""

    def print_figure(self, filename, *args, **kwargs):
        if isinstance(filename, (str, bytes, os.PathLike)):
            return None
        return super().print_figure(filename, *args, **kwargs)


def show(*args, **kwargs):
    """No window in the grader: nothing to show, nothing to wait for."""
