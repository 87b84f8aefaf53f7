"""OUT/summary.html: where the class struggled, for the TA (never shown to students).

One standalone page (no external assets) built from the batch's SubmissionResults (plots not
needed): the score histogram, per-scenario pass rates, the most common failure reasons, the
submissions not graded cleanly (status failed, timeout or error: result.py), those not graded or
graded without some of their files because they were links (status "skipped", or a note
of submission.LINK_NOTES; the statistics leave the skipped out), the slowest ones, the
copy groups (similarity.copy_groups), the students whose nbgrader score differs from
robograde's (a kernel the notebook tampered with, a manual grade, a notebook changed since
autograde) and a link to every report (FOLDER/report.html, outputs.submission_folder).
The page is templates/summary.html with style.css and summary.css; this module computes
what they show. Every name and reason is student-controlled text: the templates escape all of it.
"""
import re
import statistics
from collections import Counter, defaultdict
from urllib.parse import quote

from autograder.report.outputs import REPORT_FILE, score_text
from autograder.report.page import TEMPLATES
from autograder.grade.result import STATUSES
from autograder.grade.staging import LINK_NOTES

SUMMARY_FILE = "summary.html"
HISTOGRAM_BINS = 10
TOP_REASONS = 12
TOP_SLOWEST = 10
MAX_LISTED = 100   # rows of the "not graded cleanly" list before "and N more"
SCORE_TOLERANCE = 0.005   # points: nbgrader shows scores to two decimals


def break_pieces(text, run=24):
    """text cut after each _ / - and inside any run of `run` characters: the summary joins the
    pieces with <wbr>, so a long submission or scenario name wraps instead of pushing a table
    wider than the screen.

    >>> break_pieces("hidden_best_effort")
    ['hidden_', 'best_', 'effort']
    """
    return [piece[i:i + run] for piece in re.split(r"(?<=[_/-])", text) for i in range(0, len(piece), run)]


def report_href(result):
    """The link to the submission's report, relative to OUT (in its folder: the name, or a slug)."""
    return f"{quote(result.name if result.folder is None else result.folder)}/{REPORT_FILE}"


def histogram_counts(results, bins=HISTOGRAM_BINS):
    """Counts of score/max in [0, 1/bins), ..., [(bins-1)/bins, 1]: full marks join the last bin."""
    counts = [0] * bins
    for r in results:
        fraction = r.score / r.max_score if r.max_score else 0.0
        counts[min(bins - 1, max(0, int(fraction * bins)))] += 1
    return counts


def histogram(results, max_score):
    """The score histogram as an SVG chart's geometry (drawn by the template: no figure to
    render, crisp at any zoom): the frame's width and height, the axis's left end and height,
    and per bin its bar's rectangle (x, y, width, height), the bar's middle, its score range
    [low, high] and its count."""
    counts = histogram_counts(results)
    width, height, left, bottom, top = 900, 240, 20, 40, 18   # SVG units
    tallest = max(counts) or 1
    bar = (width - left - 10) / len(counts)
    bars = []
    for i, count in enumerate(counts):
        h = (height - bottom - top) * count / tallest
        x, y = left + i * bar, height - bottom - h
        bars.append({"x": x + 2, "y": y, "width": bar - 4, "height": h, "middle": x + bar / 2, "count": count,
                     "low": max_score * i / len(counts), "high": max_score * (i + 1) / len(counts)})
    return {"width": width, "height": height, "left": left, "axis": height - bottom, "bars": bars}


def scenario_rates(results):
    """Per scenario, in the lab's order: points, mean score, share of full marks and of zeros,
    and how many runs did not end in a verdict (raised, crashed, timed out, grader error)."""
    rows = {}
    for r in results:
        for e in r.scenarios:
            row = rows.setdefault(e.name, {"name": e.name, "title": e.title, "points": e.points,
                                           "hidden": e.hidden, "scores": [], "not_ok": 0})
            row["scores"].append(e.score)
            row["not_ok"] += e.outcome != "ok"
    for row in rows.values():
        scores, points = row.pop("scores"), row["points"] or 1
        row["n"] = len(scores)
        row["mean"] = statistics.fmean(scores)
        row["full"] = sum(s >= points - 1e-9 for s in scores) / len(scores)
        row["zero"] = sum(s <= 1e-9 for s in scores) / len(scores)
    return list(rows.values())


_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?", re.IGNORECASE)


def reason_pattern(reason):
    """The reason with its numbers blanked, so "off by 0.12 m" and "off by 0.3 m" group together."""
    return _NUMBER.sub("#", reason)


def failure_groups(result):
    """(scenario, reason) pairs of the scenarios scored below their points; a submission whose
    every scenario failed alike (no file, a syntax error) counts once, as "every scenario"."""
    below = [(e.name, e.reason) for e in result.scenarios if e.score < e.points - 1e-9]
    reasons = {reason for _, reason in below}
    if len(below) == len(result.scenarios) > 1 and len(reasons) == 1:
        return [("every scenario", reasons.pop())]
    return below


def common_failures(results, top=TOP_REASONS):
    """[(count, scenario, an example reason, results)], the largest groups first."""
    groups = defaultdict(list)
    examples = {}
    for r in results:
        for scenario, reason in failure_groups(r):
            key = (scenario, reason_pattern(reason))
            groups[key].append(r)
            examples.setdefault(key, reason)
    ranked = sorted(groups.items(), key=lambda item: (-len(item[1]), item[0]))
    return [(len(found), key[0], examples[key], sorted(found, key=lambda r: r.name))
            for key, found in ranked[:top]]


def first_problem(result):
    """The first scenario without a verdict as "SCENARIO: REASON", else the first note, or ""."""
    for e in result.scenarios:
        if e.outcome != "ok":
            return f"{e.name}: {e.reason}"
    return result.notes[0] if result.notes else ""


def nbgrader_differences(results, nbgrader):
    """[(name, nbgrader score or None, robograde score)] of each submission whose nbgrader
    score differs by more than SCORE_TOLERANCE, or which nbgrader has not graded; the largest
    gain under nbgrader first, the ungraded last."""
    differ = []
    for r in results:
        theirs = nbgrader.scores.get(r.name)
        if theirs is None or abs(theirs - r.score) > SCORE_TOLERANCE:
            differ.append((r.name, theirs, r.score))
    return sorted(differ, key=lambda d: (d[1] is None, d[2] - (d[1] or 0.0), d[0]))


def render(lab, results, groups=(), nbgrader=None, pending=(), ignored=(), absent=(), late=None):
    """The whole page (templates/summary.html). results: the batch's SubmissionResults (plots
    not needed), each with its folder under OUT; groups: similarity.copy_groups() of the
    submissions by folder; nbgrader: the course's nbgrader_grades.NbgraderScores, if any; pending: the names
    of the submissions an interrupted batch had not finished; ignored: [(file, reason)] of the
    class folder's files that are no submission; absent: the roster's students without one;
    late: {name: why} of the submissions the LMS marked late (a tile and a column: the scores
    are what the code earns, late or not)."""
    results = list(results)
    late = dict(late or {})
    graded = [r for r in results if r.status != "skipped"]   # the class's statistics
    max_score = lab.points(include_hidden=True)
    totals = [r.score for r in graded] or [0.0]
    statuses = Counter(r.status for r in results)
    tiles = [("submissions", str(len(results))), ("mean", f"{score_text(statistics.fmean(totals))} / {score_text(max_score)}"),
             ("median", score_text(statistics.median(totals))),
             *((status, str(statuses[status])) for status in STATUSES
               if statuses[status]),
             ("copy groups", str(len(groups))), *((("no submission", str(len(absent))),) if absent else ()),
             *((("late", str(sum(r.name in late for r in results))),) if late else ())]
    if nbgrader is not None:
        tiles.append(("nbgrader differs", str(len(nbgrader_differences(results, nbgrader)))))
    linked = [(r, "not graded", r.notes[0] if r.notes else "") for r in results if r.status == "skipped"]
    linked += [(r, "graded without it", note) for r in results if r.status != "skipped"
               for note in r.notes if any(mark in note for mark in LINK_NOTES)]
    by_folder = {r.name if r.folder is None else r.folder: r for r in results}   # groups name submissions by folder
    return TEMPLATES.get_template("summary.html").render(
        lab=lab, results=results, tiles=tiles, max_score=max_score, histogram=histogram(graded, max_score),
        scenarios=scenario_rates(graded), failures=common_failures(graded),
        trouble=sorted((r for r in graded if r.status != "graded"), key=lambda r: (r.status, r.name)),
        linked=linked, slowest=sorted(graded, key=lambda r: -r.execution_time)[:TOP_SLOWEST],
        groups=[[(by_folder[m["name"]], by_folder[m["closest"]], m) for m in g["members"]] for g in groups],
        everyone=sorted(results, key=lambda r: r.name), nbgrader=_nbgrader_view(results, nbgrader),
        max_listed=MAX_LISTED, break_pieces=break_pieces, report_href=report_href, first_problem=first_problem,
        pending=list(pending), ignored=list(ignored), absent=list(absent), late=late)


def _nbgrader_view(results, nbgrader):
    """What the nbgrader section shows: where its scores come from, the students it graded
    that are not among the results, and a row per difference (nbgrader_differences)."""
    if nbgrader is None:
        return None
    by_name = {r.name: r for r in results}
    return {"source": nbgrader.source, "unseen": sorted(set(nbgrader.scores) - set(by_name)),
            "rows": [{"result": by_name[name], "theirs": theirs, "ours": ours}
                     for name, theirs, ours in nbgrader_differences(results, nbgrader)]}
