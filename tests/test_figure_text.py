"""Report figures' text: matplotlib's own, readable, and what the figure says left unchanged."""
import io

import numpy as np
import pytest
from matplotlib.backend_bases import FigureCanvasBase
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from autograder.lab import plots

STRINGS = ["0.5", "−2", "q1 (rad)  [row i]", "10⁻² × 3", "two\nlines", r"$\theta^2$"]


def _png_pixels(png):
    image = Image.open(io.BytesIO(png))
    assert image.format == "PNG" and image.mode == "RGB"
    return np.asarray(image).min(axis=2).astype(float)


def _texts(figure):
    """Every string the figure says outside its tick labels, in drawing order."""
    said = [t.get_text() for t in figure.texts]
    for axes in figure.axes:
        said += [axes.get_title(loc) for loc in ("left", "center", "right")]
        said += [axes.get_xlabel(), axes.get_ylabel()] + [t.get_text() for t in axes.texts]
        if axes.get_legend() is not None:
            said += [t.get_text() for t in axes.get_legend().get_texts()]
    return said


@pytest.mark.parametrize("angle", [0, 90, 30])
@pytest.mark.parametrize("text", STRINGS)
def test_a_string_is_drawn_exactly_as_matplotlib_draws_it(text, angle):
    def draw():
        figure = Figure(figsize=(3.0, 2.0), dpi=100)
        figure.text(0.5, 0.5, text, rotation=angle, ha="center", va="center", fontsize=11)
        return figure
    ours = _png_pixels(plots.figure_png(draw()))
    canvas = FigureCanvasAgg(draw())
    canvas.draw()
    theirs = np.asarray(canvas.buffer_rgba())[..., :3].min(axis=2).astype(float)
    assert (ours < 128).sum() > 20                       # ink: the string is there
    assert np.array_equal(ours, theirs)


def test_a_figure_made_on_another_canvas_still_renders_to_a_png_with_its_text():
    figure = Figure(figsize=(2.0, 2.0), dpi=100)
    FigureCanvasBase(figure)
    figure.add_subplot(1, 1, 1).set_title("made on matplotlib's base canvas")
    pixels = _png_pixels(plots.figure_png(figure))
    assert pixels.shape == (200, 200)
    assert (pixels[:30] < 128).sum() > 50                 # the title's ink at the top
    assert isinstance(plots.blank_figure().canvas, FigureCanvasAgg)


def test_cheaper_drawing_keeps_every_title_label_and_legend_entry():
    figure = plots.blank_figure(8.0, 4.0)
    figure.suptitle("what the figure shows")
    left, right = figure.subplots(1, 2)
    left.plot([0, 1, 2], [0, 2, 1], label="your path")
    left.plot([0, 1, 2], [1e-6, 2e-6, 3e-6], label="reference")
    left.set(title="joint angles", xlabel="t (s)", ylabel="q (rad)")
    left.legend()
    right.semilogy([0, 1, 2], [1e-3, 1e-1, 10.0])
    right.set_title("error", fontsize=9, color="#c62828")
    right.text(0.5, 0.5, "note", transform=right.transAxes)
    said = _texts(figure)
    plots.figure_png(figure)
    assert _texts(figure) == said
    assert right.title.get_fontsize() == 9 and right.title.get_color() == "#c62828"


def test_titles_clear_the_axes_top_and_the_suptitle_fits_in_the_figure():
    figure = plots.blank_figure(6.0, 4.0)
    figure.suptitle("a suptitle")
    axes = figure.add_subplot(1, 1, 1)
    axes.set_title("a title")
    axes.plot([0, 1], [0, 3])
    plots.figure_png(figure)
    renderer = figure.canvas.get_renderer()
    title, top = axes.title.get_window_extent(renderer), axes.get_window_extent(renderer)
    suptitle = figure.texts[0].get_window_extent(renderer)
    assert top.y1 < title.y0 and title.y1 < suptitle.y0 and suptitle.y1 <= 400
