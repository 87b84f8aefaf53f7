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


def gradescope_results(result):
    """Gradescope's results.json schema: hidden scenarios become visible after publishing."""
    tests = []
    for entry in result["scenarios"]:
        lines = [entry["reason"]] + [f"{k}: {v}" for k, v in entry["metrics"].items()]
        tests.append({
            "name": entry["title"], "score": entry["score"], "max_score": entry["points"],
            "status": "passed" if entry["score"] >= entry["points"] - 1e-9 else "failed",
            "output": "\n".join(lines), "output_format": "text",
            "visibility": "after_published" if entry["hidden"] else "visible",
            "tags": [result["lab"], entry["name"]],
        })
    return {"score": result["score"], "execution_time": result["execution_time"],
            "output": f"{result['lab']}: {result['score']:g}/{result['max_score']:g} ({result['status']})",
            "visibility": "visible", "stdout_visibility": "hidden", "tests": tests}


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
