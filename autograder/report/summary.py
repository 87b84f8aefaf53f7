"""OUT/summary.html: where the class struggled, for the TA (never shown to students).

One standalone page (no external assets) built from the batch's results (grading.json without
plots): the score histogram, per-scenario pass rates, the most common failure reasons, the
submissions that did not succeed (crashed, timed out, grader errors), those not graded or
graded without some of their files because they were links (status "skipped", or a note
of submission.LINK_NOTES; the statistics leave the skipped out), the slowest ones, the
similar-submission flags (similarity.py), the students whose nbgrader score differs from
robograde's (a kernel the notebook tampered with, a manual grade, a notebook changed since
autograde) and a link to every report (FOLDER/report.html, outputs.submission_folder).
Every name and reason is student-controlled text: all of it is escaped.
"""
import re
import statistics
from collections import Counter, defaultdict
from html import escape
from urllib.parse import quote

from autograder.report.outputs import REPORT_FILE
from autograder.report.page import STYLE as REPORT_STYLE
from autograder.grade.staging import LINK_NOTES

SUMMARY_FILE = "summary.html"
HISTOGRAM_BINS = 10
TOP_REASONS = 12
TOP_SLOWEST = 10
MAX_LISTED = 100   # rows of the "did not succeed" list before "and N more"
SCORE_TOLERANCE = 0.005   # points: nbgrader shows scores to two decimals

STYLE = REPORT_STYLE + """
main{max-width:1100px}
h2.section{font-size:18px;margin:28px 0 10px}
.tiles{display:flex;flex-wrap:wrap;gap:12px;margin-bottom:18px}
.tile{background:#fff;border-radius:10px;box-shadow:0 1px 3px #0002;padding:12px 18px;min-width:120px}
.tile .big{font-size:24px;font-weight:700}.tile .label{font-size:12px;color:#607d8b}
.wrap{overflow-x:auto;background:#fff;border-radius:10px;box-shadow:0 1px 3px #0002;margin-bottom:18px}
table.list{border-collapse:collapse;width:100%;font-size:13px}
table.list th{text-align:left;background:#eceff1;padding:6px 10px;white-space:nowrap}
table.list td{padding:5px 10px;border-top:1px solid #eceff1;vertical-align:top;overflow-wrap:break-word}
td.num,th.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
.rate{display:inline-block;width:90px;height:8px;background:#eceff1;border-radius:4px;vertical-align:middle;margin-right:6px}
.rate span{display:block;height:8px;border-radius:4px;background:#2e7d32}
svg.histogram{width:100%;max-width:900px;height:auto;display:block;background:#fff;border-radius:10px;box-shadow:0 1px 3px #0002}
.empty{color:#78909c;font-style:italic;padding:8px 12px}
"""


def breakable(text, run=24):
    """Escaped text that may wrap after _ / - and inside any run of `run` characters: a long
    submission or scenario name then never pushes a table wider than the screen.

    >>> breakable("hidden_best_effort")
    'hidden_<wbr>best_<wbr>effort'
    """
    parts = []
    for piece in re.split(r"(?<=[_/-])", text):
        parts.extend(escape(piece[i:i + run]) for i in range(0, len(piece), run))
    return "<wbr>".join(parts)


def report_link(result):
    """The submission's name, linked to its report (in its folder: the name, or a slug)."""
    folder = result.get("folder", result["name"])
    return f'<a href="{quote(folder)}/{REPORT_FILE}">{breakable(result["name"])}</a>'


def histogram_counts(results, bins=HISTOGRAM_BINS):
    """Counts of score/max in [0, 1/bins), ..., [(bins-1)/bins, 1]: full marks join the last bin."""
    counts = [0] * bins
    for r in results:
        fraction = r["score"] / r["max_score"] if r["max_score"] else 0.0
        counts[min(bins - 1, max(0, int(fraction * bins)))] += 1
    return counts


def histogram_svg(results, max_score):
    """An inline SVG bar chart (drawn here: no figure to render, crisp at any zoom)."""
    counts = histogram_counts(results)
    width, height, left, bottom, top = 900, 240, 20, 40, 18
    tallest = max(counts) or 1
    bar = (width - left - 10) / len(counts)
    parts = [f'<svg class="histogram" viewBox="0 0 {width} {height}" role="img" '
             f'aria-label="histogram of total scores">']
    for i, count in enumerate(counts):
        h = (height - bottom - top) * count / tallest
        x, y = left + i * bar, height - bottom - h
        low, high = max_score * i / len(counts), max_score * (i + 1) / len(counts)
        parts.append(f'<rect x="{x + 2:.1f}" y="{y:.1f}" width="{bar - 4:.1f}" height="{h:.1f}" '
                     f'fill="#1565c0"><title>{low:g} to {high:g}: {count}</title></rect>')
        if count:
            parts.append(f'<text x="{x + bar / 2:.1f}" y="{y - 3:.1f}" font-size="11" '
                         f'text-anchor="middle">{count}</text>')
        parts.append(f'<text x="{x + bar / 2:.1f}" y="{height - bottom + 14}" font-size="10" '
                     f'text-anchor="middle" fill="#546e7a">{low:g}-{high:g}</text>')
    parts.append(f'<line x1="{left}" y1="{height - bottom}" x2="{width - 10}" y2="{height - bottom}" stroke="#90a4ae"/>')
    parts.append(f'<text x="{width / 2}" y="{height - 4}" font-size="11" text-anchor="middle" '
                 f'fill="#37474f">total score (of {max_score:g})</text></svg>')
    return "".join(parts)


def scenario_rates(results):
    """Per scenario, in the lab's order: points, mean score, share of full marks and of zeros,
    and how many runs did not end in a verdict (raised, crashed, timed out, grader error)."""
    rows = {}
    for r in results:
        for e in r["scenarios"]:
            row = rows.setdefault(e["name"], {"name": e["name"], "title": e["title"], "points": e["points"],
                                             "hidden": e["hidden"], "scores": [], "not_ok": 0})
            row["scores"].append(e["score"])
            row["not_ok"] += e["outcome"] != "ok"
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
    below = [(e["name"], e["reason"]) for e in result["scenarios"] if e["score"] < e["points"] - 1e-9]
    reasons = {reason for _, reason in below}
    if len(below) == len(result["scenarios"]) > 1 and len(reasons) == 1:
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
    return [(len(found), key[0], examples[key], sorted(found, key=lambda r: r["name"]))
            for key, found in ranked[:top]]


def first_problem(result):
    for e in result["scenarios"]:
        if e["outcome"] != "ok":
            return f"{e['name']}: {e['reason']}"
    return result["notes"][0] if result.get("notes") else ""


def _table(headers, rows, numeric=()):
    if not rows:
        return '<div class="wrap"><div class="empty">none</div></div>'
    head = "".join(f'<th class="{"num" if i in numeric else ""}">{escape(h)}</th>' for i, h in enumerate(headers))
    body = "".join("<tr>" + "".join(f'<td class="{"num" if i in numeric else ""}">{c}</td>'
                                    for i, c in enumerate(row)) + "</tr>" for row in rows)
    return f'<div class="wrap"><table class="list"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'


def _rate(fraction):
    return f'<span class="rate"><span style="width:{100 * fraction:.0f}%"></span></span>{100 * fraction:.0f}%'


def _scenario_section(results):
    rows = []
    for s in scenario_rates(results):
        tag = ' <span class="tag hidden">hidden</span>' if s["hidden"] else ""
        rows.append([f"{escape(s['title'])}{tag}<div class=\"meta\">{breakable(s['name'])}</div>",
                     f"{s['points']:g}", f"{s['mean']:.2f}", _rate(s["full"]), f"{100 * s['zero']:.0f}%",
                     str(s["not_ok"])])
    return _table(["scenario", "points", "mean", "full marks", "zero", "raised / crashed / timeout"],
                  rows, numeric=(1, 2, 4, 5))


def _failure_section(results):
    rows = []
    for count, scenario, example, found in common_failures(results):
        shown = ", ".join(report_link(r) for r in found[:8]) + (f" and {len(found) - 8} more" if len(found) > 8 else "")
        rows.append([str(count), breakable(scenario), escape(example), shown])
    return _table(["submissions", "scenario", "reason (an example)", "who"], rows, numeric=(0,))


def _trouble_section(results):
    trouble = sorted((r for r in results if r["status"] != "success"), key=lambda r: (r["status"], r["name"]))
    rows = [[report_link(r), escape(r["status"]), f"{r['score']:g}", escape(first_problem(r))]
            for r in trouble[:MAX_LISTED]]
    more = f'<p class="meta">and {len(trouble) - MAX_LISTED} more (grades.csv lists all)</p>' if len(trouble) > MAX_LISTED else ""
    return _table(["submission", "status", "score", "first problem"], rows, numeric=(2,)) + more


def _links_section(results):
    rows = [[report_link(r), "not graded", escape(r["notes"][0] if r.get("notes") else "")]
            for r in results if r["status"] == "skipped"]
    rows += [[report_link(r), "graded without it", escape(note)] for r in results if r["status"] != "skipped"
             for note in r.get("notes", []) if any(mark in note for mark in LINK_NOTES)]
    return _table(["submission", "", "link (never followed), and why"], rows[:MAX_LISTED])


def _slowest_section(results):
    slowest = sorted(results, key=lambda r: -r["execution_time"])[:TOP_SLOWEST]
    return _table(["submission", "seconds", "status"],
                  [[report_link(r), f"{r['execution_time']:.1f}", escape(r["status"])] for r in slowest],
                  numeric=(1,))


def _similarity_section(pairs, results):
    by_folder = {r.get("folder", r["name"]): r for r in results}   # pairs name submissions by folder
    rows = [[report_link(by_folder[p["a"]]), report_link(by_folder[p["b"]]), f"{100 * p['similarity']:.0f}%",
             str(p["shared"])] for p in pairs]
    return _table(["submission", "similar to", "similarity", "shared fingerprints"], rows, numeric=(2, 3))


def nbgrader_differences(results, nbgrader):
    """[(name, nbgrader score or None, robograde score)] of each submission whose nbgrader
    score differs by more than SCORE_TOLERANCE, or which nbgrader has not graded; the largest
    gain under nbgrader first, the ungraded last."""
    differ = []
    for r in results:
        theirs = nbgrader.scores.get(r["name"])
        if theirs is None or abs(theirs - r["score"]) > SCORE_TOLERANCE:
            differ.append((r["name"], theirs, r["score"]))
    return sorted(differ, key=lambda d: (d[1] is None, d[2] - (d[1] or 0.0), d[0]))


def _nbgrader_section(results, nbgrader):
    rows, by_name = [], {r["name"]: r for r in results}
    for name, theirs, ours in nbgrader_differences(results, nbgrader):
        if theirs is None:
            rows.append([report_link(by_name[name]), "none", f"{ours:g}", "", "nbgrader has not graded it"])
        else:
            rows.append([report_link(by_name[name]), f"{theirs:g}", f"{ours:g}", f"{theirs - ours:+.2f}",
                         "nbgrader gave more than the code earns" if theirs > ours else "nbgrader gave less"])
    source = f"nbgrader's scores from {escape(nbgrader.source)}; robograde's from each notebook's code."
    unseen = sorted(set(nbgrader.scores) - {r["name"] for r in results})
    if unseen:
        source += (f" nbgrader also graded {len(unseen)} students not among these submissions: "
                   f"{', '.join(escape(n) for n in unseen[:8])}{' and more' if len(unseen) > 8 else ''}.")
    headers = ["submission", "nbgrader", "robograde", "difference", ""]
    return f'<p class="meta">{source}</p>' + _table(headers, rows, numeric=(1, 2, 3))


def _all_section(results):
    rows = [[report_link(r), f"{r['score']:g} / {r['max_score']:g}", escape(r["status"]),
             f"{r['execution_time']:.1f}"] for r in sorted(results, key=lambda r: r["name"])]
    return _table(["submission", "score", "status", "seconds"], rows, numeric=(1, 3))


def render(lab, results, pairs=(), nbgrader=None):
    """The whole page. results: the batch's results (plots not needed), each with its "folder"
    under OUT; pairs: similar_pairs() of the submissions by folder;
    nbgrader: the course's nbgrader_grades.NbgraderScores, if any."""
    results = list(results)
    graded = [r for r in results if r["status"] != "skipped"]   # the class's statistics
    max_score = lab.points(include_hidden=True)
    totals = [r["score"] for r in graded] or [0.0]
    statuses = Counter(r["status"] for r in results)
    tiles = [("submissions", str(len(results))), ("mean", f"{statistics.fmean(totals):.1f} / {max_score:g}"),
             ("median", f"{statistics.median(totals):.1f}"),
             *((status, str(statuses[status])) for status in ("success", "failed", "timeout", "error", "skipped")
               if statuses[status]),
             ("similar pairs", str(len(pairs)))]
    if nbgrader is not None:
        tiles.append(("nbgrader differs", str(len(nbgrader_differences(results, nbgrader)))))
    tile_html = "".join(f'<div class="tile"><div class="big">{escape(v)}</div><div class="label">{escape(k)}</div></div>'
                        for k, v in tiles)
    sections = [
        ("Score histogram", histogram_svg(graded, max_score)),
        ("Scenarios: where the class struggled", _scenario_section(graded)),
        ("Most common failure reasons", _failure_section(graded)),
        ("Did not succeed (raised, crashed, timed out, grader error)", _trouble_section(graded)),
        ("Links: skipped submissions and files (never followed)", _links_section(results)),
        ("Slowest submissions", _slowest_section(graded)),
        ("Similar submissions (for the TA only: a reason to read both, not a verdict)", _similarity_section(pairs, results)),
        ("Every submission", _all_section(results)),
    ]
    if nbgrader is not None:   # first: a grade nbgrader holds may be one the code never earned
        sections.insert(0, ("nbgrader disagrees: the score it holds is not the one the notebook's code earns",
                            _nbgrader_section(results, nbgrader)))
    body = "\n".join(f'<h2 class="section">{escape(title)}</h2>\n{html}' for title, html in sections)
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width,initial-scale=1">
<title>{escape(lab.name)}: class summary</title><style>{STYLE}</style></head>
<body><header><h1>{escape(lab.title)}: class summary</h1>
<div class="sub">lab {escape(lab.name)} · {len(results)} submissions · for TAs only (hidden scenarios and similarity flags)</div></header>
<main><div class="tiles">{tile_html}</div>
{body}
</main></body></html>
"""
