"""Figures for reports: matplotlib's object API on the Agg canvas (no pyplot, no display)."""
import base64
import io

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

PASS_COLOR, FAIL_COLOR, REFERENCE_COLOR = "#2e7d32", "#c62828", "#9e9e9e"


def new_figure(width=6.4, height=4.2, **subplot_kw):
    """A Figure and one Axes, styled alike across labs."""
    figure = Figure(figsize=(width, height), dpi=100, layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.add_subplot(1, 1, 1, **subplot_kw)
    axes.grid(True, alpha=0.3)
    return figure, axes


def figure_png(figure):
    """PNG bytes of a figure."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()


def png_data_uri(png_bytes):
    return "data:image/png;base64," + base64.b64encode(png_bytes).decode()


def gif_data_uri(gif_bytes):
    return "data:image/gif;base64," + base64.b64encode(gif_bytes).decode()
