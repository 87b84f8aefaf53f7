"""What grading writes: Gradescope's results.json, grading.json (everything, for resuming and
class summaries), report.html, and grades.csv rebuilt from the per-submission files.
All files are written atomically (temporary file + rename), so a killed batch leaves either
the old file or the new one, never half of one.
"""
import csv
import io
import json
import os
import tempfile
from html import escape
from pathlib import Path

from . import report

GRADING_FILE, RESULTS_FILE, REPORT_FILE = "grading.json", "results.json", "report.html"


TEMPORARY_MARK = ".partial-"


def atomic_write(path, text):
    """Write text to path through a temporary file and a rename, flushed to disk first, so a
    crash at any moment leaves the old file or the new one (and perhaps a .NAME.partial-*)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}{TEMPORARY_MARK}")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def remove_partial_files(folder):
    """Temporary files a killed batch left in folder (it is graded again, so they are stale)."""
    for leftover in Path(folder).glob(f".*{TEMPORARY_MARK}*"):
        leftover.unlink(missing_ok=True)


GRADESCOPE_SPECS = "https://gradescope-autograders.readthedocs.io/en/latest/specs/"
TEST_OUTPUT_BYTES = 300_000       # a test's output, pictures included (UTF-8)
TEXT_CHARS = {"details": 10_000, "student_output": 20_000}   # the rest of a test's budget is pictures
NOTE_RESERVE = 400                # room for the note that says which pictures were shrunk or left out
MIN_PICTURE_WIDTH = 160           # narrower than this a figure is unreadable: left out instead
SHRINK_TRIES = 4


def gradescope_results(result):
    """Gradescope's results.json: public scenarios are `visible` tests, hidden ones
    `after_published`; nothing a student sees before publication adds hidden points in.

    Gradescope's autograder specifications (GRADESCOPE_SPECS) say of the top-level `score`:
    "optional, but required if not on each test case below. Overrides total of tests if
    specified", and of visibility: "If test cases are hidden, students will not be able to see
    their total score". So there is no top-level `score` (nor `execution_time`, which would
    time the hidden runs): the total is the tests' sum, which Gradescope keeps from students
    while the `after_published` tests are hidden. The top-level `output` (as plain `text`,
    not the default `simple_format` that renders HTML) states the public checks' score and
    status only, and how many points the hidden checks hold. stdout stays `hidden`
    (instructors only). Every test's output is HTML (gradescope_test_output)."""
    from .pipeline import submission_status
    scenarios = result["scenarios"]
    public = [e for e in scenarios if not e["hidden"]]
    hidden_points = sum(e["points"] for e in scenarios if e["hidden"])
    line = (f"{result['lab']}: public checks {sum(e['score'] for e in public):g}/"
            f"{sum(e['points'] for e in public):g} ({submission_status(public)})")
    if hidden_points:
        line += f"; {hidden_points:g} more points from hidden checks are shown when grades are published"
    tests = [{
        "name": entry["title"], "score": entry["score"], "max_score": entry["points"],
        "status": "passed" if entry["score"] >= entry["points"] - 1e-9 else "failed",
        "output": gradescope_test_output(entry), "output_format": "html",
        "visibility": "after_published" if entry["hidden"] else "visible",
        "tags": [result["lab"], entry["name"]],
    } for entry in scenarios]
    return {"output": "\n".join([line, *result.get("notes", [])]), "output_format": "text",
            "visibility": "visible", "stdout_visibility": "hidden", "tests": tests}


def gradescope_test_output(entry):
    """A test's HTML: the one-line reason first, then the metrics, the pictures, and (public
    scenarios only) the student's traceback and printed output, in at most TEST_OUTPUT_BYTES.

    Everything but the pictures is escaped: reasons quote the student's values, and the rest is
    the student's text. Gradescope shows images embedded as data URIs, not files. A hidden
    scenario at full marks shows no picture (as in report.html: they would show its cases for
    nothing), and a hidden one never shows the student's output, which could print its cases.
    Pictures beyond the budget are shrunk or left out (fit_pictures), and the output says so."""
    hidden = entry["hidden"]
    head = [f"<p>{escape(entry['reason'])}</p>"]
    if entry.get("metrics"):
        head.append("<table>" + "".join(f"<tr><td>{escape(k)}</td><td>{escape(report._fmt(v))}</td></tr>"
                                        for k, v in entry["metrics"].items()) + "</table>")
    tail = []
    for key, title in (("details", "Traceback (your code)"), ("student_output", "Your program's output")):
        text = "" if hidden else entry.get(key) or ""
        if text:
            limit = TEXT_CHARS[key]
            cut = f"\n[... {len(text) - limit} more characters]" if len(text) > limit else ""
            tail.append(f"<p><b>{title}</b></p><pre>{escape(text[:limit] + cut)}</pre>")
    full_marks = entry["score"] >= entry["points"] - 1e-9
    uris = [] if hidden and full_marks else entry.get("plots") or []
    budget = TEST_OUTPUT_BYTES - NOTE_RESERVE - sum(len(part.encode()) for part in head + tail)
    kept, note = fit_pictures(uris, budget, alt=escape(entry["title"]))
    return "\n".join(head + ([f"<p><i>{escape(note)}</i></p>"] if note else []) + kept + tail)


def fit_pictures(uris, budget, alt=""):
    """<img> tags for the data URIs, in order, within budget bytes in all: a picture that does
    not fit what is left is redrawn smaller (fewer pixels, same aspect), or left out when even
    that fails. Returns (tags, note) where note names what was shrunk or left out ("" if none)."""
    tags, shrunk, dropped = [], 0, 0
    frame = len(f'<img alt="{alt}" src="">\n'.encode())     # a data URI is ASCII: a byte a character
    for uri in uris:
        if frame + len(uri) > budget:
            uri = shrink_picture(uri, budget - frame)
            shrunk, dropped = shrunk + bool(uri), dropped + (not uri)
        if uri:
            tags.append(f'<img alt="{alt}" src="{uri}">')
            budget -= frame + len(uri)
    parts = [f"{n} {what}" for n, what in ((shrunk, "shown smaller"), (dropped, "left out")) if n]
    note = (f"{' and '.join(parts)} of {len(uris)} picture{'s' if len(uris) != 1 else ''}: Gradescope's "
            f"output is kept under {TEST_OUTPUT_BYTES // 1000} kB per test") if parts else ""
    return tags, note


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
    return {**result, "scenarios": [{k: v for k, v in e.items() if k != "plots"} for e in result["scenarios"]]}


def write_submission(folder, result, key):
    """grading.json last: its presence (with the key) is what marks the submission done."""
    folder = Path(folder)
    remove_partial_files(folder)
    atomic_write(folder / REPORT_FILE, report.render(result))
    atomic_write(folder / RESULTS_FILE, json.dumps(gradescope_results(result), indent=2))
    atomic_write(folder / GRADING_FILE, json.dumps({**without_plots(result), "key": key}, indent=2))


def read_grading(folder):
    try:
        return json.loads((Path(folder) / GRADING_FILE).read_text())
    except (OSError, ValueError):
        return None


def grades_csv(results, scenario_names):
    """One row per submission: name, total, max, a column per scenario, status."""
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["name", "total", "max", *scenario_names, "status"])
    for result in sorted(results, key=lambda r: r["name"]):
        scores = {e["name"]: e["score"] for e in result["scenarios"]}
        writer.writerow([result["name"], f"{result['score']:g}", f"{result['max_score']:g}",
                         *(f"{scores.get(n, 0.0):g}" for n in scenario_names), result["status"]])
    return buffer.getvalue()
