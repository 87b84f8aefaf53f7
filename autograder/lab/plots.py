"""Figures for reports: matplotlib's object API on the Agg canvas (no pyplot, no display).

Layout: fixed margins in inches instead of a layout engine. Constrained layout measured every
tick label of every axes (and made savefig draw the figure twice): about half of the CPU a
report's figures cost. fit_margins sets the subplot grid's margins and gaps from what the
figure holds (titles, suptitle, which axes show labels), without drawing it; figure_png calls
it just before saving, so axes added after new_figure returns get the same margins.
Before saving, figure_png also makes the figure cheaper to draw without changing what it says
(light_ticks): on an automatic linear axis TICKS_PER_INCH intervals per inch of its length
(at least MIN_TICK_BINS, at most MAX_TICK_BINS), no minor ticks on
log axes spanning two decades or more, log labels in plain text ("10⁻²") instead of mathtext,
titles placed without measuring the y tick labels when nothing can collide with them, and a
PNG of opaque RGB pixels at zlib level 3. Ticks, their labels and their gridlines were most of
a figure's draw. Only matplotlib's public API is used: figures are drawn on its own Agg
canvas, and the figures fit_margins may lay out are remembered here, not on the Figure.

Pictures given as figure functions (functools.partial of a module-level function, as the labs
write them) are drawn once per grading process for the same arguments: picture_png keys the
PNG by the function and a digest of its arguments (plain data and arrays: argument_digest),
which is everything the function draws from.
A batch grades many submissions whose public scenarios draw identical pictures (every
student who gets a scenario right sees the same figure).

matplotlib and PIL are imported by the first figure made, not with this module: a student's
check prints its first row before they are (a third of a second's CPU)."""
import base64
import dataclasses
import functools
import hashlib
import io
import re
import weakref
from collections import OrderedDict

PASS_COLOR, FAIL_COLOR, REFERENCE_COLOR = "#2e7d32", "#c62828", "#9e9e9e"

# Inches. LEFT: y tick labels and the y label; BOTTOM: x tick labels and the x label.
LEFT, RIGHT, BOTTOM, TOP = 0.7, 0.2, 0.55, 0.15
_PARS = ("left", "right", "bottom", "top", "wspace", "hspace")


@functools.cache
def text_to_path():
    """matplotlib's text measurer (made with the first figure: see the module's docstring)."""
    from matplotlib.textpath import TextToPath
    return TextToPath()


MAX_TICK_BINS = 6   # intervals on an automatic linear axis (matplotlib's own cap is 9) ...
MIN_TICK_BINS = 3   # ... and at least this many ...
TICKS_PER_INCH = 1.2   # ... from this many per inch of the axis' length
# figure -> its subplot parameters as fit_margins last set them (None: not yet); a figure
# absent here was not made by blank_figure and is never laid out
_FITTED = weakref.WeakKeyDictionary()


def blank_figure(width=6.4, height=4.2, dpi=100):
    """A Figure with no axes yet, for panels of your own (add_subplot, subplots), on the Agg
    canvas; they get new_figure's fixed margins (see fit_margins) unless the caller sets its
    own with subplots_adjust."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    figure = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(figure)
    _FITTED[figure] = None
    return figure


def new_figure(width=6.4, height=4.2, **subplot_kw):
    """A Figure and one Axes, styled alike across labs, with fixed margins (see fit_margins)."""
    figure = blank_figure(width, height)
    axes = figure.add_subplot(1, 1, 1, **subplot_kw)
    axes.grid(True, alpha=0.3)
    fit_margins(figure)
    return figure, axes


# figure -> inches added under its axes for the legend legend_below put there
_LEGEND_ROOM = weakref.WeakKeyDictionary()
LEGEND_FONT = 8   # points: legends are read, not glimpsed


def legend_below(figure, handles=None, columns=None, fontsize=LEGEND_FONT):
    """One legend for the whole figure, centred under its axes, outside every one of them (so
    it hides no data), in place of a legend per panel. handles: artists with labels (default:
    every labelled artist of every axes, each label once); columns: default as many as fit in
    the figure's width. The figure grows by the legend's height, so the axes keep their size:
    fit_margins leaves that room under a subplot grid, and axes placed with add_axes keep
    their place from the top. Returns the Legend (None without handles)."""
    if handles is None:
        seen = {}
        for axes in figure.axes:
            for handle, label in zip(*axes.get_legend_handles_labels()):
                seen.setdefault(label, handle)
        handles = list(seen.values())
        labels = list(seen)
    else:
        labels = [h.get_label() for h in handles]
    if not handles:
        return None
    width, height = figure.get_size_inches()
    widest = max(len(label) for label in labels) * 0.55 * fontsize / 72 + 0.5
    columns = columns or max(1, min(len(handles), int(width * 0.95 // widest)))
    rows = -(-len(handles) // columns)
    room = rows * fontsize * 1.45 / 72 + 0.25
    grown = height + room - _LEGEND_ROOM.get(figure, 0.0)
    for axes in figure.axes:   # axes placed by hand keep their size and place from the top
        if axes.get_subplotspec() is None:
            x0, y0, w, h = axes.get_position(original=True).bounds
            axes.set_position([x0, 1 - (1 - y0) * height / grown, w, h * height / grown])
    figure.set_size_inches(width, grown)
    _LEGEND_ROOM[figure] = room
    for legend in list(figure.legends):
        legend.remove()
    return figure.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.02), ncol=columns,
                         fontsize=fontsize, frameon=False, handlelength=1.8, columnspacing=1.2)


def _text_inches(text, lines=None):
    """Height of a Text artist (0 when empty or hidden), from its font size: no drawing."""
    if text is None or not text.get_visible() or not text.get_text():
        return 0.0
    lines = text.get_text().count("\n") + 1 if lines is None else lines
    return text.get_fontsize() * (1.2 * lines - 0.1) / 72


def _title_inches(axes):
    """Room above an axes for its titles: the centre title's font size, as many lines as the
    tallest of the centre, left and right titles, and axes.titlepad (6 points)."""
    lines = max(axes.get_title(loc).count("\n") + 1 if axes.get_title(loc) else 0
                for loc in ("center", "left", "right"))
    return _text_inches(axes.title, lines) + 6 / 72 if lines else 0.0


def _suptitle(figure):
    """The figure's suptitle Text (None without one): the figure text holding get_suptitle()."""
    label = figure.get_suptitle()
    return next((t for t in reversed(figure.texts) if label and t.get_text() == label), None)


def _x_labels_inches(axes):
    """Room under an axes for its x tick labels and x label (0 when both are hidden)."""
    label = _text_inches(axes.xaxis.label)
    ticks = 0.3 if axes.xaxis.get_tick_params().get("labelbottom", True) else 0.08
    return ticks + (label + 0.02 if label else 0.0)


def _y_tick_labels_inches(axes):
    """Width of the widest y tick label an automatic or fixed axis will show, laid out with
    TextToPath from the locator's ticks in the current view and the formatter's strings (no
    drawing), plus the tick and its pad; 0.45 inch when they cannot be told beforehand."""
    axis = axes.yaxis
    try:
        if axes.get_aspect() != "auto":
            axes.apply_aspect()   # an equal aspect may widen the limits, and so the labels
        low, high = sorted(axis.get_view_interval())
        locs = [loc for loc in axis.get_major_locator()() if low <= loc <= high]
        labels = axis.get_major_formatter().format_ticks(locs)
    except Exception:  # noqa: BLE001  (a locator or formatter of its own: matplotlib's room)
        return 0.45
    from matplotlib import rcParams
    from matplotlib.font_manager import FontProperties
    font = FontProperties(size=rcParams["ytick.labelsize"])
    widths = [text_to_path().get_text_width_height_descent(label, font, ismath="$" in label)[0]
              for label in labels if label]
    return max(widths, default=0.0) / 72 + 0.15


def _y_labels_inches(axes):
    """Room left of an axes for its y tick labels and y label."""
    label = _text_inches(axes.yaxis.label)
    ticks = _y_tick_labels_inches(axes) if axes.yaxis.get_tick_params().get("labelleft", True) else 0.08
    return ticks + (label + 0.06 if label else 0.0)


def _subplot_pars(figure):
    return tuple(getattr(figure.subplotpars, name) for name in _PARS)


def _text_width_inches(line, text):
    """Width of one line in `text`'s font, laid out (not drawn) by matplotlib's TextToPath."""
    width, _, _ = text_to_path().get_text_width_height_descent(line, text.get_fontproperties(), ismath=False)
    return width / 72


def _wrapped(text, room):
    """text's string broken at spaces into lines at most `room` inches wide (a word longer
    than that keeps its own line); the string itself when it fits or holds mathtext."""
    string = text.get_text()
    if "$" in string or not string or all(_text_width_inches(line, text) <= room for line in string.split("\n")):
        return string
    lines = []
    for paragraph in string.split("\n"):
        line = ""
        for word in paragraph.split(" "):
            longer = f"{line} {word}" if line else word
            if line and _text_width_inches(longer, text) > room:
                lines.append(line)
                line = word
            else:
                line = longer
        lines.append(line)
    return "\n".join(lines)


def wrap_titles(figure):
    """Break the suptitle and the axes' centre titles that would not fit at spaces, so that
    no title runs past the figure's edge: the suptitle within the figure's width, a title
    within its axes' width plus 0.3 inch."""
    width = figure.get_size_inches()[0]
    suptitle = _suptitle(figure)
    if suptitle is not None:
        suptitle.set_text(_wrapped(suptitle, width - 0.2))
    for axes in figure.axes:
        if axes.get_visible() and axes.get_title():
            room = min(width - 0.2, axes.get_position().width * width + 0.3)
            axes.title.set_text(_wrapped(axes.title, room))


def fit_margins(figure):
    """Margins and gaps of the figure's subplot grid in inches: left LEFT or the first
    column's y tick labels (measured: _y_tick_labels_inches) and y label if wider, right
    RIGHT, bottom BOTTOM plus legend_below's room, top TOP plus the suptitle and the top row's
    titles; between columns the next column's y labels, between rows the upper row's x labels
    and the lower row's titles. Titles too wide for their room are wrapped first (wrap_titles).
    Only for new_figure figures whose subplot parameters nobody else set (subplots_adjust
    after new_figure wins); axes placed with add_axes keep their rectangles."""
    if figure not in _FITTED or figure.get_layout_engine() is not None:
        return
    wrap_titles(figure)
    current = _subplot_pars(figure)
    if current not in (_FITTED[figure], _default_pars()):
        return
    grid = [a for a in figure.axes if a.get_subplotspec() is not None and a.get_visible()]
    if not grid:
        return
    rows, columns = grid[0].get_subplotspec().get_gridspec().get_geometry()
    width, height = figure.get_size_inches()
    spans = [(a, a.get_subplotspec().rowspan, a.get_subplotspec().colspan) for a in grid]
    top_titles = max((_title_inches(a) for a, r, c in spans if r.start == 0), default=0.0)
    suptitle = _suptitle(figure)
    top = top_titles
    if suptitle is not None and _text_inches(suptitle):
        top += (1 - suptitle.get_position()[1]) * height + _text_inches(suptitle) + 0.04
    top = max(TOP, top + 0.03)
    hspace = (max([_x_labels_inches(a) for a, r, c in spans if r.stop < rows], default=0)
              + max([_title_inches(a) for a, r, c in spans if r.start > 0], default=0) + 0.12)
    wspace = max([_y_labels_inches(a) for a, r, c in spans if c.start > 0], default=0) + 0.2
    left = max([LEFT] + [_y_labels_inches(a) + 0.05 for a, r, c in spans if c.start == 0])
    right, bottom = RIGHT, BOTTOM + _LEGEND_ROOM.get(figure, 0.0)
    cell_w = (width - left - right - (columns - 1) * wspace) / columns
    cell_h = (height - bottom - top - (rows - 1) * hspace) / rows
    if cell_w <= 0.2 or cell_h <= 0.2:   # a figure too small for the margins: leave it be
        return
    figure.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height,
                           top=1 - top / height, wspace=wspace / cell_w, hspace=hspace / cell_h)
    _FITTED[figure] = _subplot_pars(figure)
    titles = _titles(figure)
    wrap_titles(figure)   # the axes' final widths may leave a title less room than before
    if _titles(figure) != titles:
        fit_margins(figure)


def _titles(figure):
    return [figure.get_suptitle()] + [axes.get_title() for axes in figure.axes]


_SUPERSCRIPT = str.maketrans("-−0123456789", "⁻⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


@functools.cache
def _plain_log_formatter():
    from matplotlib.ticker import LogFormatterSciNotation

    class PlainLogFormatter(LogFormatterSciNotation):
        """LogFormatterSciNotation's labels as plain text: "10⁻²", "2×10⁻³". Mathtext parses every
        label with pyparsing (a tenth of a figure with log axes); labels it cannot turn into plain
        text stay mathtext.

            >>> PlainLogFormatter()(0.01)
            '10⁻²'
        """

        def __call__(self, x, pos=None):
            label = super().__call__(x, pos)
            match = re.fullmatch(r"\$\\mathdefault\{(?:(\d+(?:\.\d+)?)\\times)?10\^\{([-−]?\d+)\}\}\$", label)
            if match is None:
                return label
            mantissa, exponent = match.groups()
            return (f"{mantissa}×" if mantissa else "") + "10" + exponent.translate(_SUPERSCRIPT)

    PlainLogFormatter.__module__ = __name__
    return PlainLogFormatter


def __getattr__(name):
    """PlainLogFormatter, made (matplotlib imported) on first use."""
    if name == "PlainLogFormatter":
        return _plain_log_formatter()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _title_can_stay(axes):
    """True when nothing can rise into an axes' title: no x ticks or x label on top, no twin
    (another axes in the same place), no inset, no offset text ("1e-5") over the y axis. Then
    the title need not be placed by measuring every y tick label, which matplotlib does on
    every draw of a title whose y was not given."""
    if axes.xaxis.get_ticks_position() in ("top", "unknown") or axes.xaxis.get_label_position() == "top":
        return False
    place = axes.get_position().bounds
    if axes.child_axes or any(other is not axes and other.get_position().bounds == place
                              for other in axes.figure.axes):
        return False
    from matplotlib.ticker import ScalarFormatter
    formatter = axes.yaxis.get_major_formatter()
    if isinstance(formatter, ScalarFormatter):
        formatter.set_locs(axes.yaxis.get_majorticklocs())
        if formatter.get_offset():
            return False
    return True


def light_ticks(figure):
    """Fewer, cheaper ticks and labels for the same picture (see the module docstring)."""
    from matplotlib.ticker import AutoLocator, LogFormatterSciNotation, NullLocator
    PlainLogFormatter = _plain_log_formatter()
    for axes in figure.axes:
        for axis in (axes.xaxis, axes.yaxis):
            if axis.get_scale() == "log":
                low, high = sorted(axis.get_view_interval())
                if low > 0 and high / low >= 100:
                    axis.set_minor_locator(NullLocator())
                if type(axis.get_major_formatter()) is LogFormatterSciNotation:
                    axis.set_major_formatter(PlainLogFormatter())
                if type(axis.get_minor_formatter()) is LogFormatterSciNotation:
                    axis.set_minor_formatter(PlainLogFormatter(labelOnlyBase=False))
            elif type(axis.get_major_locator()) is AutoLocator:
                axis.get_major_locator().set_params(nbins=_tick_bins(axes, axis))
        _fix_title(axes)


def _tick_bins(axes, axis):
    """Intervals for an automatic linear axis: TICKS_PER_INCH per inch of its length, within
    [MIN_TICK_BINS, MAX_TICK_BINS] and no more than matplotlib's room for labels."""
    width, height = axes.get_position().size * axes.figure.get_size_inches()
    length = width if axis is axes.xaxis else height
    wanted = min(MAX_TICK_BINS, max(MIN_TICK_BINS, round(TICKS_PER_INCH * length)))
    return max(1, min(wanted, axis.get_tick_space()))


def _fix_title(axes):
    """Give a lone centre title at the top (its y not set) y=1 through set_title, which places
    it at the axes' top plus axes.titlepad without measuring anything, when nothing can rise
    into it. Its text, font and colour stay; a pad of its own would return to axes.titlepad
    (no lab sets one)."""
    title = axes.title
    if (not title.get_text() or title.get_position()[1] != 1.0 or axes.get_title("left")
            or axes.get_title("right") or not _title_can_stay(axes)):
        return
    axes.set_title(title.get_text(), y=1.0, fontproperties=title.get_fontproperties().copy(),
                   color=title.get_color(), horizontalalignment=title.get_horizontalalignment(),
                   verticalalignment=title.get_verticalalignment())


def figure_png(figure):
    """PNG bytes of a figure (new_figure's margins fitted to its final contents first), drawn
    on the Agg canvas whatever canvas it was made with."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image
    fit_margins(figure)
    light_ticks(figure)
    fit_margins(figure)   # after light_ticks: it measures the tick labels light_ticks chose
    canvas = figure.canvas if isinstance(figure.canvas, FigureCanvasAgg) else FigureCanvasAgg(figure)
    canvas.draw()
    pixels = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
    buffer = io.BytesIO()
    pixels.convert("RGB").save(buffer, format="png", compress_level=3)
    return buffer.getvalue()


@functools.cache
def _default_pars():
    """matplotlib's default subplot parameters, as _subplot_pars gives a figure's."""
    from matplotlib.figure import SubplotParams
    return tuple(getattr(SubplotParams(), name) for name in _PARS)


def argument_digest(digest, value):
    """Feed `value` (None, bool, int, float, str, bytes, numpy arrays and scalars, and tuples,
    lists, dicts and dataclasses of them) into the hashlib object `digest`, its types and shapes included;
    TypeError for anything else."""
    import numpy as np
    if value is None or isinstance(value, (bool, int, float, complex, str, bytes)):
        digest.update(f"{type(value).__name__}:{value!r};".encode())
    elif isinstance(value, np.ndarray):
        if value.dtype.hasobject:
            raise TypeError("an object array")
        digest.update(f"ndarray:{value.dtype.str}:{value.shape};".encode())
        digest.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, np.generic):
        argument_digest(digest, value.item())
    elif isinstance(value, (tuple, list)):
        digest.update(f"{type(value).__name__}:{len(value)}(".encode())
        for item in value:
            argument_digest(digest, item)
        digest.update(b")")
    elif isinstance(value, dict):
        digest.update(f"dict:{len(value)}(".encode())
        for key, item in value.items():
            argument_digest(digest, key)
            argument_digest(digest, item)
        digest.update(b")")
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        digest.update(f"{type(value).__module__}.{type(value).__qualname__}(".encode())
        for item in dataclasses.fields(value):
            argument_digest(digest, item.name)
            argument_digest(digest, getattr(value, item.name))
        digest.update(b")")
    else:
        raise TypeError(f"not plain data: {type(value).__name__}")


class PictureCache:
    """The pictures drawn in this process, by what they draw: key -> bytes, the most recently
    used first out when they hold more than `limit` bytes."""

    def __init__(self, limit=64 * 2 ** 20):
        self.limit, self._pictures, self._size = limit, OrderedDict(), 0

    @staticmethod
    def key(kind, picture):
        """A digest of (kind, the function, its arguments) for a functools.partial of a
        module-level function whose arguments are plain data (argument_digest); None for
        anything else (a Figure, a lambda, arguments holding a simulator handle), which is then
        drawn every time."""
        if not isinstance(picture, functools.partial):
            return None
        function = picture.func
        name = getattr(function, "__qualname__", "")
        if "<" in name or not getattr(function, "__module__", None):   # a lambda or closure
            return None
        code = getattr(function, "__code__", None)
        digest = hashlib.sha256(repr((kind, function.__module__, name, getattr(code, "co_filename", ""),
                                      getattr(code, "co_firstlineno", 0))).encode())
        try:
            argument_digest(digest, (picture.args, sorted(picture.keywords.items())))
        except TypeError:            # something that is not plain data: simply not cached
            return None
        return digest.digest()

    def get(self, key, make):
        if key is None:
            return make()
        if key in self._pictures:
            self._pictures.move_to_end(key)
            return self._pictures[key]
        return self.put(key, make())

    def has(self, key):
        return key is not None and key in self._pictures

    def put(self, key, picture):
        """Keep `picture` under `key` (None: not kept); returns it."""
        if key is None or key in self._pictures:
            return picture
        self._pictures[key] = picture
        self._size += len(picture)
        while self._size > self.limit and len(self._pictures) > 1:
            self._size -= len(self._pictures.popitem(last=False)[1])
        return picture

    def clear(self):
        self._pictures.clear()
        self._size = 0


PICTURES = PictureCache()


def picture_png(picture):
    """PNG bytes of a Figure, or of what a figure function (no arguments) returns; a figure
    function that PictureCache.key names is drawn once per process for the same arguments."""
    if not callable(picture):
        return figure_png(picture)
    return PICTURES.get(PictureCache.key("png", picture), lambda: figure_png(picture()))


def animation_gif(animation):
    """GIF bytes, or what an animation function (no arguments) returns, cached like picture_png."""
    if not callable(animation):
        return animation
    return PICTURES.get(PictureCache.key("gif", animation), animation)


def png_data_uri(png_bytes):
    return "data:image/png;base64," + base64.b64encode(png_bytes).decode()


def gif_data_uri(gif_bytes):
    return "data:image/gif;base64," + base64.b64encode(gif_bytes).decode()
