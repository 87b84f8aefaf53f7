"""Text on the Agg canvas drawn once per process: every string is rasterised into one bitmap,
the way matplotlib drew text up to 3.10, and the bitmap and the string's metrics are kept.

Why: a report's figures draw the same few hundred strings again and again (tick labels "0",
"-2", "0.5", axis labels, legend entries), in every figure of every submission. matplotlib 3.11
lays out and renders each glyph of each string on every draw, in Python (a font size, a numpy
transform and a FreeType call per glyph), and measures each string once per figure (its metrics
cache is keyed by the figure's renderer). That was a quarter to a third of a figure's drawing.

What is drawn: the string's bitmap, unrotated, placed at whole pixels and rotated in raster
space by Agg, exactly as matplotlib <= 3.10 did (3.11 places each glyph at 1/64 pixel): the
same glyphs in the same places to within a pixel, rotated strings within 4 pixels (where 3.10
put them). Mathtext, TeX and text with font features or a language set go through
matplotlib's own code. A line's least height (ascent, descent, gap), which matplotlib 3.11's
text layout asks the renderer for on every layout, is kept per process too. Only FreeType
calls matplotlib has long had are used (tests/test_agg_text.py passes with matplotlib 3.9.4,
3.10.9 and 3.11.2).

    >>> from matplotlib.figure import Figure
    >>> figure = Figure(figsize=(2, 1), dpi=100)
    >>> canvas = CachedTextCanvasAgg(figure)
    >>> _ = figure.text(0.5, 0.5, "0.5")
    >>> canvas.draw(); "0.5" in {key[0] for key in _BITMAPS}
    True
"""
import math

import matplotlib as mpl
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg, get_hinting_flag
from matplotlib.font_manager import fontManager, get_font

MAX_STRINGS = 2048    # entries per cache; a full cache is emptied (titles carry numbers)

# (string, font, dpi, antialiased, font settings) -> (bitmap, x offset, y offset, descent)
_BITMAPS = {}
# (string, font, dpi, font settings) -> (width, height, descent), in pixels
_METRICS = {}
# (font, dpi, font settings) -> (ascent, descent, line gap) of a line, in pixels
_LINE_HEIGHTS = {}
# the rcParams a generic family ("sans-serif") is resolved through, as matplotlib's findfont reads them
_FAMILY_LISTS = ("font.family", "font.serif", "font.sans-serif", "font.monospace", "font.cursive",
                 "font.fantasy")


def _remember(cache, key, value):
    if len(cache) >= MAX_STRINGS:
        cache.clear()
    cache[key] = value
    return value


def _font_settings():
    """The rcParams that change which font draws a string and how it is rasterised (part of
    every key): a FontProperties of family "sans-serif" names a different font when
    rcParams["font.sans-serif"] changes."""
    rc = mpl.rcParams
    return (get_hinting_flag(), rc.get("text.hinting_factor"), rc.get("text.kerning_factor"),
            tuple(tuple(rc.get(name)) for name in _FAMILY_LISTS))


def _line_height_metrics(prop, dpi):
    """(ascent, descent, line gap) in pixels from the font's OS/2 table, else its hhea table, as
    matplotlib 3.11's Text measures a line: value * size [pt] * dpi / 72 / units per em.
    (None, None, None) when the font has neither: Text then measures "lp" instead."""
    font = get_font(fontManager._find_fonts_by_props(prop))
    for table_name, gap, ascent, descent in (("OS/2", "sTypoLineGap", "sTypoAscender", "sTypoDescender"),
                                             ("hhea", "lineGap", "ascent", "descent")):
        table = font.get_sfnt_table(table_name)
        # matplotlib <= 3.10's tables name fewer fields (its layout never asks for this)
        if table is not None and {gap, ascent, descent} <= table.keys():
            # in matplotlib's order of operations, so that every layout is bit for bit its own
            scale = 1 / font.get_sfnt_table("head")["unitsPerEm"] * prop.get_size_in_points() * dpi / 72
            return table[ascent] * scale, -table[descent] * scale, table[gap] * scale
    return None, None, None


def _plain(mtext):
    """True when matplotlib's per-glyph layout would not change the string: no font features,
    no language (matplotlib 3.11's options for the layout engine)."""
    if mtext is None:
        return True
    features = getattr(mtext, "get_fontfeatures", lambda: None)()
    language = getattr(mtext, "get_language", lambda: None)()
    return not features and not language


class CachedTextRendererAgg(RendererAgg):
    """RendererAgg whose plain text comes from the process's bitmap and metrics caches."""

    def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
        if ismath or not _plain(mtext):
            return super().draw_text(gc, x, y, s, prop, angle, ismath, mtext)
        antialiased = bool(gc.get_antialiased())
        key = (s, prop, self.dpi, antialiased, _font_settings())
        entry = _BITMAPS.get(key)
        if entry is None:
            font = self._prepare_font(prop)
            font.set_text(s, 0, flags=get_hinting_flag())   # angle 0: Agg rotates the bitmap
            font.draw_glyphs_to_bitmap(antialiased=antialiased)
            x_offset, y_offset = font.get_bitmap_offset()
            entry = _remember(_BITMAPS, (s, prop.copy(), *key[2:]),
                              (np.array(font.get_image()), x_offset / 64, y_offset / 64,
                               font.get_descent() / 64))
        bitmap, x_offset, y_offset, descent = entry
        # the baseline sits `descent` above the bitmap's bottom, along the rotated vertical
        x = round(x + x_offset + descent * math.sin(math.radians(angle)))
        y = round(y + y_offset + descent * math.cos(math.radians(angle)))
        self._renderer.draw_text_image(bitmap, x, y + 1, angle, gc)

    def get_text_width_height_descent(self, s, prop, ismath):
        if ismath:
            return super().get_text_width_height_descent(s, prop, ismath)
        key = (s, prop, self.dpi, _font_settings())
        metrics = _METRICS.get(key)
        if metrics is None:
            metrics = _remember(_METRICS, (s, prop.copy(), *key[2:]),
                                super().get_text_width_height_descent(s, prop, ismath))
        return metrics

    def _get_font_height_metrics(self, prop):
        """matplotlib 3.11's hook for a line's least ascent, descent and gap (Text._get_layout
        asks for them on every layout of every string and otherwise finds the font and reads
        two of its tables each time); older matplotlib never calls it."""
        key = (prop, self.dpi, _font_settings())
        metrics = _LINE_HEIGHTS.get(key)
        if metrics is None:
            metrics = _remember(_LINE_HEIGHTS, (prop.copy(), *key[1:]), _line_height_metrics(prop, self.dpi))
        return metrics


class CachedTextCanvasAgg(FigureCanvasAgg):
    """FigureCanvasAgg drawing with CachedTextRendererAgg (same renderer reuse rule)."""

    def get_renderer(self):
        width, height = self.get_width_height(physical=True)
        key = width, height, self.figure.dpi
        if getattr(self, "_lastKey", None) != key:
            self.renderer = CachedTextRendererAgg(width, height, self.figure.dpi)
            self._lastKey = key
        return self.renderer
