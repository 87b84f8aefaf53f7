"""autograder.lab.agg_text: cached text must land where matplotlib's own would, at the right size."""
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from autograder.lab import agg_text
from autograder.lab import plots
from autograder.lab.agg_text import CachedTextCanvasAgg

STRINGS = ["0.5", "−2", "q1 (rad)  [row i]", "10⁻² × 3", "two\nlines", "exact C-obstacle boundary"]


def _pixels(canvas_class, draw):
    figure = Figure(figsize=(3.0, 2.0), dpi=100)
    canvas = canvas_class(figure)
    draw(figure)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].min(axis=2).astype(float)


def _ink_box(pixels):
    rows, columns = np.nonzero(pixels < 128)
    return np.array([rows.min(), rows.max(), columns.min(), columns.max()])


@pytest.mark.parametrize("angle", [0, 90, 30])
@pytest.mark.parametrize("text", STRINGS)
def test_a_string_is_drawn_where_and_as_large_as_matplotlib_draws_it(text, angle):
    def draw(figure):
        figure.text(0.5, 0.5, text, rotation=angle, ha="center", va="center", fontsize=11)
    ours, theirs = _pixels(CachedTextCanvasAgg, draw), _pixels(FigureCanvasAgg, draw)
    # matplotlib 3.10 drew rotated strings up to 3-4 pixels from where 3.11 draws them
    assert np.abs(_ink_box(ours) - _ink_box(theirs)).max() <= (1 if angle == 0 else 4)
    ink_ours, ink_theirs = (255 - ours).sum(), (255 - theirs).sum()
    assert abs(ink_ours - ink_theirs) <= 0.08 * ink_theirs


def test_a_whole_figure_differs_from_matplotlibs_only_by_text_placement_within_a_pixel():
    def draw(figure):
        axes = figure.add_subplot(1, 1, 1)
        axes.plot([0, 1, 2], [0, 2, 1], label="your path")
        axes.set(title="a title", xlabel="x (m)", ylabel="y (m)")
        axes.legend()
    ours, theirs = _pixels(CachedTextCanvasAgg, draw), _pixels(FigureCanvasAgg, draw)
    # a pixel's shift of every glyph's edge: at most a few percent of the picture changes
    assert (np.abs(ours - theirs) > 64).mean() < 0.03
    assert abs((255 - ours).sum() - (255 - theirs).sum()) <= 0.03 * (255 - theirs).sum()


def test_a_string_drawn_once_is_not_rasterised_again_in_the_next_figure():
    agg_text._BITMAPS.clear()
    agg_text._METRICS.clear()

    def draw(figure):
        axes = figure.add_subplot(1, 1, 1)
        axes.plot([0, 1], [0, 1])
        axes.set_title("same title")
    first = _pixels(CachedTextCanvasAgg, draw)
    drawn = dict(agg_text._BITMAPS)
    assert any(key[0] == "same title" for key in drawn)
    second = _pixels(CachedTextCanvasAgg, draw)
    assert agg_text._BITMAPS.keys() == drawn.keys()
    assert all(agg_text._BITMAPS[key] is drawn[key] for key in drawn)
    assert np.array_equal(first, second)


def test_a_font_size_changed_after_drawing_draws_the_new_size():
    figure = Figure(figsize=(3.0, 2.0), dpi=100)
    canvas = CachedTextCanvasAgg(figure)
    text = figure.text(0.5, 0.5, "resize me", ha="center", va="center", fontsize=8)
    canvas.draw()
    small = _ink_box(np.asarray(canvas.buffer_rgba())[..., :3].min(axis=2))
    text.set_fontsize(16)             # matplotlib changes the same FontProperties in place
    canvas.draw()
    large = _ink_box(np.asarray(canvas.buffer_rgba())[..., :3].min(axis=2))
    assert (large[3] - large[2]) > 1.7 * (small[3] - small[2])


def test_mathtext_is_left_to_matplotlib_and_still_drawn():
    agg_text._BITMAPS.clear()
    pixels = _pixels(CachedTextCanvasAgg, lambda f: f.text(0.5, 0.5, r"$\theta^2$", fontsize=14))
    assert (pixels < 128).sum() > 20
    assert not any("theta" in key[0] for key in agg_text._BITMAPS)


def test_the_caches_stay_bounded(monkeypatch):
    monkeypatch.setattr(agg_text, "MAX_STRINGS", 10)
    agg_text._BITMAPS.clear()

    def draw(figure):
        for i in range(25):
            figure.text(0.02 + 0.035 * i, 0.5, f"{i}")
    _pixels(CachedTextCanvasAgg, draw)
    assert 0 < len(agg_text._BITMAPS) <= 10


def test_report_figures_are_drawn_on_the_caching_canvas_whatever_they_were_made_with():
    figure = Figure(figsize=(2.0, 2.0), dpi=100)
    FigureCanvasAgg(figure)
    figure.add_subplot(1, 1, 1).set_title("made on matplotlib's canvas")
    agg_text._BITMAPS.clear()
    plots.figure_png(figure)
    assert isinstance(figure.canvas, CachedTextCanvasAgg)
    assert any(key[0] == "made on matplotlib's canvas" for key in agg_text._BITMAPS)
    assert isinstance(plots.blank_figure().canvas, CachedTextCanvasAgg)


def test_a_changed_hinting_setting_rasterises_the_string_anew():
    import matplotlib as mpl
    agg_text._BITMAPS.clear()
    draw = lambda figure: figure.text(0.1, 0.5, "hinted", fontsize=12)   # noqa: E731
    _pixels(CachedTextCanvasAgg, draw)
    with mpl.rc_context({"text.hinting": "none"}):
        unhinted = _pixels(CachedTextCanvasAgg, draw)
        reference = _pixels(FigureCanvasAgg, draw)
    assert sum(key[0] == "hinted" for key in agg_text._BITMAPS) == 2
    assert np.abs(_ink_box(unhinted) - _ink_box(reference)).max() <= 1


def test_a_changed_font_family_list_draws_with_the_new_font():
    import matplotlib as mpl
    agg_text._BITMAPS.clear()
    agg_text._METRICS.clear()
    draw = lambda figure: figure.text(0.1, 0.5, "iiiiiiiiii", fontsize=12)   # noqa: E731
    proportional = _pixels(CachedTextCanvasAgg, draw)
    with mpl.rc_context({"font.sans-serif": ["DejaVu Sans Mono"]}):
        monospaced = _pixels(CachedTextCanvasAgg, draw)
        reference = _pixels(FigureCanvasAgg, draw)
    assert np.abs(_ink_box(monospaced) - _ink_box(reference)).max() <= 1
    assert np.abs(_ink_box(monospaced) - _ink_box(proportional)).max() > 5


@pytest.mark.parametrize("dpi", [72, 100, 150])
@pytest.mark.parametrize("text, size", [("0.5", 7), ("two\nlines", 11), ("q1 (rad)", 16.5), ("", 10)])
def test_line_heights_are_matplotlibs_own(text, size, dpi):
    """The line-height hook matplotlib 3.11 asks the renderer for: every text's layout (and so
    its place and its box) is the one matplotlib computes itself."""
    figure = Figure(figsize=(3.0, 2.0), dpi=dpi)
    label = figure.text(0.5, 0.5, text, fontsize=size, family="DejaVu Sans")
    ours, theirs = CachedTextCanvasAgg(figure).get_renderer(), FigureCanvasAgg(figure).get_renderer()
    for _ in range(2):                                     # measured, then from the cache
        assert str(label._get_layout(ours)) == str(label._get_layout(theirs))
    assert agg_text._line_height_metrics(label.get_fontproperties(), dpi)[0] > 0.5 * size * dpi / 72
