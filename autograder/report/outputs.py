"""What grading writes: grading.json (everything, for resuming and class summaries),
report.html, and grades.csv rebuilt from the per-submission files (Gradescope's results.json:
platforms/gradescope_results.py).
All files are written atomically (temporary file + rename), so a killed batch leaves either
the old file or the new one, never half of one.

Layout: OUT/FOLDER/ per submission (submission_folder: the submission's name when it is plain,
else a slug no other name and no class file can take) beside OUT's class files (CLASS_FILES).
The name itself, whatever its characters or bytes, is data: grading.json's and grades.csv's
"name", as printable text (printable(): control characters, and bytes that were not UTF-8, as
\\xNN). CSV cells that a spreadsheet would run as a formula are neutralised (csv_cell).

Whatever a submission does, each file written for it stays under FILE_BYTES: the student's
text is bounded first (bounded(): output kept as head and tail, long traceback lines cut, a
traceback shared by every scenario, such as an import failure's, shown once), and a file that
would still be larger is written again with tighter bounds, pictures shrunk or left out.
"""
import csv
import hashlib
import io
import json
import os
import re
import tempfile
from dataclasses import replace
from pathlib import Path

from autograder.grade.result import SubmissionResult
from autograder.report import page as report
from autograder.report.page import score_text

GRADING_FILE, RESULTS_FILE, REPORT_FILE = "grading.json", "results.json", "report.html"
GRADES_FILE = "grades.csv"
CLASS_FILES = {GRADES_FILE, "canvas.csv", "summary.html"}   # OUT's own: never a submission's folder
_PLAIN_NAME = re.compile(r"[^\W_][\w .@+-]{0,99}")         # a letter or digit first, then few signs


TEMPORARY_MARK = ".partial-"


def current_umask():
    """The process's umask (Linux: read from /proc, so it is never changed even for a moment)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path, text):
    """Write text to path through a temporary file and a rename, flushed to disk first, so a
    crash at any moment leaves the old file or the new one (and perhaps a .NAME.partial-*).
    The file gets the mode any new file gets (0666 less the umask: 0644 under umask 022), not
    the temporary file's 0600: the TA's reports and CSVs are theirs to share."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}{TEMPORARY_MARK}")
    try:
        if hasattr(os, "fchmod"):   # not on Windows (before Python 3.13), which has no such modes
            os.fchmod(fd, 0o666 & ~current_umask())
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def submission_folder(name):
    """The folder, under OUT, of the submission named `name` (any text, undecodable bytes too):
    the name itself when it is plain (a letter or digit, then at most 99 letters, digits,
    spaces and . _ @ + -, not ending in a space or a dot) and no class file's, else its plain
    part, "~" and a digest of the name: "~" is in no plain name, so no two names share one.

    >>> submission_folder("alice"), submission_folder("grades.csv")
    ('alice', 'grades.csv~a71edd094cac548c')
    """
    if (_PLAIN_NAME.fullmatch(name) and not name.endswith((" ", "."))
            and name.lower() not in CLASS_FILES):
        return name
    plain = re.sub(r"[^\w.@+-]+", "_", plain_text(name)).strip("._-+@")[:40] or "submission"
    return f"{plain}~{hashlib.sha256(name.encode('utf-8', 'surrogatepass')).hexdigest()[:16]}"


def remove_partial_files(folder):
    """Temporary files a killed batch left in folder (it is graded again, so they are stale)."""
    for leftover in Path(folder).glob(f".*{TEMPORARY_MARK}*"):
        leftover.unlink(missing_ok=True)


FILE_BYTES = 4_000_000            # each file written for one submission (report, results, grading)
TEXT_LIMITS = {"details": 20_000, "student_output": 40_000, "reason": 2_000}   # characters
LINE_CHARS = 400                  # a traceback line beyond this is cut: a long source line, repeated
NOTE_CHARS, MAX_NOTES = 500, 60
METRIC_CHARS = 200
TIGHTER = (1.0, 0.25, 0.05, 0.0)  # the bounds' scales tried in turn until a file fits
SAME_TRACEBACK = "(the same traceback as scenario "
CUT_MARK_CHARS = 60               # the "[... N more characters]" cut() adds


def cut(text, limit, one_line=False):
    """text within about `limit` characters: its head and its tail (one line: its head) and how
    much was left out. Idempotent: what it returns is not cut again."""
    if len(text) <= limit + CUT_MARK_CHARS:
        return text
    if one_line:
        return f"{text[:limit]} [... {len(text) - limit} more characters]"
    head, tail = limit * 2 // 3, limit // 3
    return (f"{text[:head]}\n[... {len(text) - head - tail} characters not shown ...]\n"
            + (text[-tail:] if tail else ""))


def _cut_lines(text, limit=LINE_CHARS):
    return "\n".join(cut(line, limit, one_line=True) for line in text.split("\n"))


_SURROGATE = re.compile("[\ud800-\udfff]")


def plain_text(text):
    """str(text) as UTF-8 can write it: a byte that was not UTF-8 (a file name's) as \\xNN,
    any other lone surrogate as U+FFFD."""
    return _SURROGATE.sub(lambda m: f"\\x{ord(m[0]) - 0xdc00:02x}" if "\udc80" <= m[0] <= "\udcff"
                          else "\ufffd", str(text))


# C0 and C1 controls, DEL, the bidirectional overrides and isolates, and lone surrogates (bytes
# of a name that were not UTF-8): what could retitle a terminal, move its cursor or reorder text.
_UNPRINTABLE = re.compile("[\x00-\x1f\x7f-\x9f\u202a-\u202e\u2066-\u2069\ud800-\udfff]")


def printable(text):
    r"""str(text) with every control character escaped (ESC as \x1b, a byte that was not UTF-8
    as \xNN): a submission's name or reason stays text on the TA's terminal, and a
    name is this text in every file (batch.grade_batch).

    >>> printable("alice\x1b]0;hi\x07")
    'alice\\x1b]0;hi\\x07'
    """
    def escaped(match):
        code = ord(match[0])
        code = code - 0xdc00 if 0xdc80 <= code <= 0xdcff else code
        return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"
    return _UNPRINTABLE.sub(escaped, str(text))


def _metric(value):
    if isinstance(value, str):
        return cut(plain_text(value), METRIC_CHARS, one_line=True)
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 2 ** 63:
        return "an integer too large to show"
    return value


def bounded(result, scale=1.0):
    """The SubmissionResult with everything the student controls bounded and writable as UTF-8
    (scale: a fraction of the limits; 0 keeps the one-line reasons alone): notes, reasons,
    metrics, tracebacks (each line cut at LINE_CHARS) and output (head and tail). A traceback
    equal to an earlier scenario's (an import failure fails them all) is shown once: the later
    scenarios point to it."""
    limit = lambda key: int(TEXT_LIMITS[key] * scale)
    notes = [cut(plain_text(note), NOTE_CHARS, one_line=True) for note in result.notes]
    if len(notes) > MAX_NOTES:
        notes = notes[:MAX_NOTES - 1] + [f"... and {len(notes) - MAX_NOTES + 1} more notes"]
    entries, first_seen = [], {}
    for entry in result.scenarios:
        details = entry.details or ""
        if details in first_seen:
            details = f"{SAME_TRACEBACK}{first_seen[details]})"
        elif details and not details.startswith(SAME_TRACEBACK):   # bounded() already
            first_seen[details] = entry.name
            details = cut(_cut_lines(plain_text(details)), limit("details"))
        entries.append(replace(
            entry, details=details if scale else "",
            student_output=cut(plain_text(entry.student_output or ""), limit("student_output")),
            reason=cut(plain_text(entry.reason), max(300, limit("reason")), one_line=True),
            metrics={_metric(str(k)): _metric(v) for k, v in (entry.metrics or {}).items()},
            plots=entry.plots if scale else ()))
    return replace(result, name=printable(result.name), notes=tuple(notes), scenarios=tuple(entries),
                   problem=cut(plain_text(result.problem), max(300, limit("reason")), one_line=True),
                   import_output=cut(plain_text(result.import_output), limit("student_output")))


def within_budget(render, limit=FILE_BYTES):
    """render(scale) for the first scale of TIGHTER whose text fits in `limit` bytes."""
    for scale in TIGHTER:
        text = render(scale)
        if len(text.encode("utf-8", errors="replace")) <= limit:
            break
    return text


NOTE_RESERVE = 400                # room for the note that says which pictures were shrunk or left out
MIN_PICTURE_WIDTH = 160           # narrower than this a figure is unreadable: left out instead
SHRINK_TRIES = 4


def picture_bytes(alt):
    """The bytes a picture's tag (templates/macros.html) takes beside its data URI, newline included."""
    return len(str(report.TEMPLATES.get_template("macros.html").module.picture(alt, "")).encode()) + 1


def fit_uris(uris, budget, frame=0):
    """(the data URIs that fit in budget bytes, each taking `frame` more, some redrawn
    smaller; how many were shrunk; how many left out)."""
    kept, shrunk, dropped = [], 0, 0
    for uri in uris:                      # a data URI is ASCII: a byte a character
        if frame + len(uri) > budget:
            uri = shrink_picture(uri, budget - frame)
            shrunk, dropped = shrunk + bool(uri), dropped + (not uri)
        if uri:
            kept.append(uri)
            budget -= frame + len(uri)
    return kept, shrunk, dropped


def shrink_picture(uri, max_chars):
    """The PNG or GIF data URI redrawn with fewer pixels so that it is at most max_chars long,
    or None if that takes it under MIN_PICTURE_WIDTH (or it is not a picture we can read)."""
    import base64
    from PIL import Image, ImageSequence
    kind, _, data = uri.partition(";base64,")
    if kind not in ("data:image/png", "data:image/gif") or max_chars <= len(kind) + 8:
        return None
    try:
        image = Image.open(io.BytesIO(base64.b64decode(data)))
        frames = [frame.convert("RGB") for frame in ImageSequence.Iterator(image)]
        duration, loop = image.info.get("duration", 100), image.info.get("loop", 0)
    except Exception:   # a picture PIL cannot read is left out, not the reason for a crash
        return None
    payload = (max_chars - len(kind) - 8) * 3 // 4          # base64 turns 3 bytes into 4 chars
    scale = min(1.0, (payload / max(1, len(data) * 3 // 4)) ** 0.5)
    for _ in range(SHRINK_TRIES):
        width, height = (max(1, round(side * scale)) for side in frames[0].size)
        if width < MIN_PICTURE_WIDTH:
            return None
        buffer = io.BytesIO()
        resized = [frame.resize((width, height), Image.LANCZOS) for frame in frames]
        if kind == "data:image/gif":
            resized[0].save(buffer, format="gif", save_all=True, append_images=resized[1:],
                            duration=duration, loop=loop, optimize=True)
        else:
            resized[0].save(buffer, format="png", optimize=True)
        smaller = f"{kind};base64,{base64.b64encode(buffer.getvalue()).decode()}"
        if len(smaller) <= max_chars:
            return smaller
        scale *= 0.8 * (max_chars / len(smaller)) ** 0.5
    return None


def without_plots(result):
    return result.without_plots()


def report_html(result, limit=FILE_BYTES, hidden_worth=(0.0, 0)):
    """report.html of the SubmissionResult within `limit` bytes: its text bounded (bounded()),
    and its pictures shrunk or left out where all of them would not fit (the notes then say so).
    hidden_worth: (points, scenarios) the result leaves out (page.render)."""
    made = report.made_at()
    render = lambda fitted: report.render(fitted, hidden_worth, made)
    return within_budget(lambda scale: render(_fit_report_pictures(bounded(result, scale), limit, render)),
                         limit)


def _fit_report_pictures(result, limit, render=report.render):
    """The result with its scenarios' pictures within what the page's text leaves of `limit`:
    each scenario gets an equal share of it, or less if it needs less."""
    frame = lambda entry: picture_bytes(entry.title)
    need = {i: sum(len(u) + frame(e) for u in e.plots) for i, e in enumerate(result.scenarios)}
    bare = result.without_plots()
    room = limit - len(render(bare).encode()) - NOTE_RESERVE
    if sum(need.values()) <= room:
        return result
    entries, shrunk, dropped = list(bare.scenarios), 0, 0
    waiting = sorted((i for i in need if need[i]), key=need.get)
    for count, i in enumerate(waiting):
        share = max(0, room) // (len(waiting) - count)
        entry = result.scenarios[i]
        kept, fewer, none = fit_uris(entry.plots, share, frame(entry))
        entries[i] = replace(entries[i], plots=tuple(kept))
        room -= sum(len(u) + frame(entry) for u in kept)
        shrunk, dropped = shrunk + fewer, dropped + none
    parts = [f"{n} {what}" for n, what in ((shrunk, "shown smaller"), (dropped, "left out")) if n]
    note = f"pictures {' and '.join(parts)}: the report is kept under {limit // 1_000_000} MB"
    return replace(bare, scenarios=tuple(entries), notes=(*result.notes, note))


def read_grading(folder):
    """The SubmissionResult in folder's grading.json (its key too), or None when there is none
    or it is not one."""
    try:
        return SubmissionResult.from_json(json.loads((Path(folder) / GRADING_FILE).read_text()))
    except (OSError, ValueError, KeyError, TypeError):
        return None


_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def csv_cell(value):
    """A CSV cell no spreadsheet runs as a formula (OWASP's rule): text that begins with = + - @,
    a tab or a carriage return gets a leading single quote; numbers stay numbers.

    >>> csv_cell("=HYPERLINK(0)"), csv_cell("-1.5"), csv_cell("alice")
    ("'=HYPERLINK(0)", '-1.5', 'alice')
    """
    text = plain_text(value)
    if text.startswith(FORMULA_STARTS) and not _NUMBER.fullmatch(text):
        return "'" + text
    return text


def csv_text(rows):
    """The rows as CSV text, every cell through csv_cell."""
    buffer = io.StringIO()
    csv.writer(buffer).writerows([csv_cell(cell) for cell in row] for row in rows)
    return buffer.getvalue()


MISSING_STATUS = "missing"   # a roster's student with no submission: a grades.csv row, no folder


def grades_csv(results, scenario_names, absent=(), max_score=None, missing="blank", late=()):
    """One row per submission: name, total, max, a column per scenario (scores to two decimals:
    score_text), status, late ("yes" when its name is in `late`, the submissions the LMS marked
    late; else blank: lateness never changes a score), and the submission's folder under OUT
    (submission_folder); then one per roster student with no submission (absent: names), status
    "missing", their scores blank or 0 (missing: "blank" or "zero") and no folder."""
    rows = [["name", "total", "max", *scenario_names, "status", "late", "folder"]]
    for result in sorted(results, key=lambda r: r.name):
        scores = {e.name: e.score for e in result.scenarios}
        rows.append([result.name, score_text(result.score), score_text(result.max_score),
                     *(score_text(scores.get(n, 0.0)) for n in scenario_names), result.status,
                     "yes" if result.name in late else "", result.folder or result.name])
    nothing = "0" if missing == "zero" else ""
    for name in absent:
        rows.append([printable(name), nothing, "" if max_score is None else score_text(max_score),
                     *(nothing for _ in scenario_names), MISSING_STATUS, "", ""])
    return csv_text(rows)
