"""Every lab's report figures can be read: checked on what matplotlib drew, for the reference
(every picture, hidden scenarios' too) and for the lab's most-failing wrong implementation.

- each axes has a title (one axes alone may rely on the figure's suptitle) and a label on
  every axis that shows tick labels, with its unit in parentheses unless it counts something;
- no text (titles, labels, tick labels, legends, annotations) is cut by the figure's edge;
- a value the scenario's reason names as failing (a target, a goal, an angle) lies inside the
  limits of one of the scenario's axes that plot such values;
- a legend hides no data: no plotted point (line vertices, markers, scatter offsets) and no
  image lies under it.

The figures are the ones the report draws: the grading of pictured_gradings.py, which
test_lab_verdicts.py reads too, keeps each figure it draws with its scenario's verdict.
"""
import re

import numpy as np
import pytest
from matplotlib.image import AxesImage
from matplotlib.legend import Legend
from matplotlib.text import Text

from autograder.lab.discovery import all_lab_names
from pictured_gradings import drawn_figures, pictured_group, pictured_wrong


NUMBER = r"(-?\d+(?:\.\d+)?(?:e[-+]?\d+)?)"
# (pattern in a reason, the axes it must fall in): "x" the value on x, "xy" the point (x, y)
FAILING_VALUES = [
    (re.compile(rf"wrap_angle\({NUMBER}\)"), "x"),
    (re.compile(rf"target \({NUMBER}, {NUMBER}\)"), "xy"),
    (re.compile(rf"goal \[{NUMBER}, {NUMBER}, {NUMBER}\]"), "xy"),
    (re.compile(rf"\bp=\({NUMBER}, {NUMBER}\)"), "xy"),
]
# Axis labels that count things or name a unitless score (an objective, a cost), so need no unit
UNITLESS = re.compile(r"^(case|cases|count|iteration|iterations|step|steps|samples|waypoint|problem|"
                      r"index|fraction|share|objective|cost|U_\w+)\b", re.IGNORECASE)
UNIT = re.compile(r"\([^()]*\)\s*$|\[[^\[\]]*\]\s*$")


def visible_axes(figure):
    return [a for a in figure.axes if a.get_visible() and a.axison]


def shown_tick_labels(axis, renderer):
    bbox = axis.get_tightbbox(renderer)
    return bbox is not None and any(t.get_visible() and t.get_text() for t in axis.get_ticklabels())


def label_problems(figure, renderer):
    problems = []
    axes_list = visible_axes(figure)
    for index, axes in enumerate(axes_list):
        name = f"axes {index} ({axes.get_title() or 'untitled'})"
        if not any(axes.get_title(loc) for loc in ("center", "left", "right")) and not (
                len(axes_list) == 1 and figure.get_suptitle()):
            problems.append(f"{name}: no title")
        for axis, which in ((axes.xaxis, "x"), (axes.yaxis, "y")):
            if not shown_tick_labels(axis, renderer):
                continue
            text = axis.get_label().get_text() if axis.get_label().get_visible() else ""
            if not text:
                problems.append(f"{name}: no {which} label")
            elif not UNIT.search(text) and not UNITLESS.match(text):
                problems.append(f"{name}: {which} label {text!r} names no unit")
    return problems


def cut_problems(figure, renderer):
    edge = figure.bbox.padded(1)
    problems = []
    texts = [t for t in figure.findobj(Text) if t.get_visible() and t.get_text().strip()]
    ticks = {id(t) for a in figure.axes for axis in (a.xaxis, a.yaxis)
             for t in axis.get_ticklabels(minor=False) + axis.get_ticklabels(minor=True)}
    drawn_ticks = {id(t) for a in figure.axes for axis in (a.xaxis, a.yaxis)
                   for t in _drawn_tick_labels(axis)}
    for text in texts:
        if id(text) in ticks and id(text) not in drawn_ticks:
            continue                       # a tick outside the view: matplotlib does not draw it
        box = text.get_window_extent(renderer)
        if box.width and (box.x0 < edge.x0 or box.y0 < edge.y0 or box.x1 > edge.x1 or box.y1 > edge.y1):
            problems.append(f"text {text.get_text()!r} cut by the figure's edge")
    return problems


def _drawn_tick_labels(axis):
    low, high = sorted(axis.get_view_interval())
    span = (high - low) or 1.0
    kept = []
    for locs, labels in ((axis.get_majorticklocs(), axis.get_majorticklabels()),
                         (axis.get_minorticklocs(), axis.get_minorticklabels())):
        kept += [t for loc, t in zip(locs, labels) if low - 1e-9 * span <= loc <= high + 1e-9 * span]
    return kept


def failing_value_problems(verdict, figures):
    """Values the reason names as failing, outside every axes of the scenario's figures."""
    problems = []
    axes_list = [a for figure in figures for a in visible_axes(figure)]
    failure = verdict.reason.split("first failure", 1)
    if len(failure) < 2 or not axes_list:
        return problems
    for pattern, kind in FAILING_VALUES:
        for match in pattern.finditer(failure[1]):
            x, y = float(match.group(1)), float(match.group(2)) if kind == "xy" else None
            inside = [a for a in axes_list if _within(a.get_xlim(), x) and (y is None or _within(a.get_ylim(), y))]
            if not inside:
                problems.append(f"failing value {match.group(0)!r} outside every axes' limits")
    return problems


def _within(limits, value):
    low, high = sorted(limits)
    return low <= value <= high


def legend_problems(figure, renderer):
    problems = []
    legends = [(a, a.get_legend()) for a in figure.axes if a.get_legend() is not None]
    legends += [(None, legend) for legend in figure.legends]
    for owner, legend in legends:
        if not legend.get_visible():
            continue
        box = legend.get_window_extent(renderer).padded(-2)
        for axes in [owner] if owner is not None else figure.axes:
            hidden = _hidden_points(axes, box, renderer)
            if hidden:
                problems.append(f"legend {[t.get_text() for t in legend.get_texts()][:3]} hides {hidden}")
    return problems


def _hidden_points(axes, box, renderer):
    frame = axes.get_window_extent(renderer)
    hidden = 0
    for line in axes.lines:
        if not line.get_visible() or line.get_transform() != axes.transData or isinstance(line, Legend):
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
        hidden += _inside(xy, box, frame)
    for collection in axes.collections:
        offsets = np.asarray(collection.get_offsets(), float)
        if collection.get_visible() and offsets.size and collection.get_offset_transform() == axes.transData:
            hidden += _inside(collection.get_offset_transform().transform(offsets), box, frame)
    for image in axes.get_images():
        if isinstance(image, AxesImage) and image.get_visible() and image.get_window_extent(renderer).overlaps(box):
            hidden += 1
    return hidden


def _inside(xy, box, frame):
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    within = ((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1) & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1)
              & (xy[:, 0] >= frame.x0) & (xy[:, 0] <= frame.x1) & (xy[:, 1] >= frame.y0) & (xy[:, 1] <= frame.y1))
    return int(within.sum())


def figure_problems(kept):
    """Every problem of every figure, as 'scenario #k: problem' lines."""
    problems, by_scenario = [], {}
    for name, verdict, figure in kept:
        by_scenario.setdefault(name, (verdict, []))[1].append(figure)
        renderer = figure.canvas.get_renderer()
        number = len(by_scenario[name][1])
        for problem in (label_problems(figure, renderer) + cut_problems(figure, renderer)
                        + legend_problems(figure, renderer)):
            problems.append(f"{name} #{number}: {problem}")
    for name, (verdict, figures) in by_scenario.items():
        problems += [f"{name}: {problem}" for problem in failing_value_problems(verdict, figures)]
    return problems


def graded_cases():
    for name in all_lab_names():
        group = pytest.mark.xdist_group(pictured_group(name))
        yield pytest.param(name, "reference", id=f"{name}-reference", marks=group)
        yield pytest.param(name, "wrong", id=f"{name}-wrong", marks=group)


@pytest.mark.parametrize("lab_name, which", list(graded_cases()))
def test_report_figures_can_be_read(lab_name, which):
    label = "reference" if which == "reference" else pictured_wrong(lab_name)
    kept = drawn_figures(lab_name, label)
    assert kept, f"{label} drew no figure"
    problems = figure_problems(kept)
    assert not problems, f"{lab_name} {label}:\n" + "\n".join(problems)
