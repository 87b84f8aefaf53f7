"""Gradescope: build autograder.zip, and grade one submission inside Gradescope's container.

The zip (`robograde gradescope LAB --out autograder.zip`):
    setup.sh         Gradescope runs it once, as root, when it builds the image: a venv at
                     /opt/robograde with the engine installed from robograde/ (a copy, not an
                     editable install, so the student's uid can run the interpreter and the
                     worker without reading /autograder/source), then /autograder/source is
                     locked to root.
    run_autograder   Gradescope runs it as root for every submission: it grades
                     /autograder/submission into /autograder/results/results.json.
    robograde/       pyproject.toml, autograder/, sim/, assignments/LAB/ (hidden scenarios
                     included) and course.secret (the seed of hidden cases). Never the reference.
The two scripts are templates/setup.sh and templates/run_autograder, rendered by render_script.

What keeps the hidden scenarios and the secret from the student's code, which Gradescope would
run as root in the same container: the worker (autograder/worker/) runs it as its own uid, under
seccomp, and (no namespaces there) with Landlock or, without it, plain permissions limiting what
it reads; /autograder (the source, and submission_metadata.json, which holds every earlier
submission's results) is mode 700 root, the venv world-readable because the worker needs it;
results.json is written by the grader, in a folder only root may write.

results.json (gradescope_results.gradescope_results): a test per scenario, HTML with its pictures; hidden
scenarios are `after_published` tests, and no top-level score or output shows a total before
grades are published.

Hidden seeds mix the course secret with the graded code (grade/seeds.py), as everywhere: a
resubmission of the same files gets the same hidden cases, and a plain batch reproduces the
score under any name. The submission is named by the submitters' e-mail addresses (sorted,
joined by "+"). ROBOGRADE_GRADESCOPE_ROOT moves /autograder
(the tests run the script in a temporary tree laid out like the container).
"""
import argparse
import json
import os
import shlex
import sys
import traceback
from pathlib import Path

import jinja2

from autograder.release.archive import write_zip
from autograder.release.bundle import engine_files, lab_files

ROOT_ENV = "ROBOGRADE_GRADESCOPE_ROOT"
PYTHON_ENV = "ROBOGRADE_GRADESCOPE_PYTHON"
VENV = "/opt/robograde"
PROJECT = "robograde"          # the folder of the zip (and of /autograder/source) holding the grader
SECRET_FILE = "course.secret"
EXECUTABLE = 0o755

# Shell scripts: no HTML escaping; render_script quotes every value for the shell instead.
TEMPLATES = jinja2.Environment(loader=jinja2.FileSystemLoader(Path(__file__).with_name("templates")),
                               undefined=jinja2.StrictUndefined, trim_blocks=True, keep_trailing_newline=True)


def render_script(name, lab):
    """templates/NAME (setup.sh or run_autograder) for the lab, every value quoted for the
    shell (shlex.quote); ROOT_ENV and PYTHON_ENV go in as they are, as variable names."""
    values = {"venv": VENV, "project": PROJECT, "secret_file": SECRET_FILE, "lab": lab.name}
    return TEMPLATES.get_template(name).render(root_env=ROOT_ENV, python_env=PYTHON_ENV,
                                               **{key: shlex.quote(value) for key, value in values.items()})


def build_autograder_zip(lab, out, secret):
    """Write autograder.zip for the lab; returns the names it holds."""
    entries = {script: (render_script(script, lab), EXECUTABLE) for script in ("setup.sh", "run_autograder")}
    entries[f"{PROJECT}/{SECRET_FILE}"] = (secret + "\n", 0o600)
    entries[f"{PROJECT}/README.md"] = (f"The grader of lab {lab.name} for Gradescope (see ../setup.sh).\n", 0o644)
    for relative, path in engine_files() + lab_files(lab, include_hidden=True):
        entries[f"{PROJECT}/{relative}"] = (path.read_bytes(), 0o644)
    write_zip(out, entries)
    return sorted(entries)


# --- inside the container -------------------------------------------------------------------
def submission_name(metadata):
    """The submitters' e-mail addresses (sorted, "+"-joined), else Gradescope's submission id."""
    users = [u for u in metadata.get("users") or [] if isinstance(u, dict)]
    emails = sorted(str(u.get("email") or u.get("id") or "") for u in users)
    emails = [e for e in emails if e]
    return "+".join(emails) if emails else str(metadata.get("id") or "gradescope-submission")


def read_metadata(root):
    try:
        return json.loads((Path(root) / "submission_metadata.json").read_text())
    except (OSError, ValueError):
        return {}


def grade_in_container(lab_name, root):
    """Grade root/submission with every scenario; returns its SubmissionResult."""
    from autograder.lab.discovery import load_lab
    from autograder.grade.pipeline import grade_submission
    from autograder.grade.result import SubmissionResult
    from autograder.grade.staging import SubmissionError

    root = Path(root)
    lab = load_lab(lab_name)
    name = submission_name(read_metadata(root))
    secret = (root / "source" / PROJECT / SECRET_FILE).read_text().strip()
    try:
        return grade_submission(lab, root / "submission", name=name, include_hidden=True, secret=secret,
                                reference=None)
    except SubmissionError as exc:
        return SubmissionResult.failed(lab, name, str(exc))


def write_results(root, result):
    from autograder.platforms.gradescope_results import results_json
    from autograder.report.outputs import atomic_write
    text = results_json(result)   # within outputs.FILE_BYTES, whatever the student printed
    atomic_write(Path(root) / "results" / "results.json", text)
    return json.loads(text)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Grade a Gradescope submission (run_autograder calls this).")
    parser.add_argument("lab")
    parser.add_argument("--root", default=os.environ.get(ROOT_ENV, "/autograder"))
    args = parser.parse_args(argv)
    try:
        result = grade_in_container(args.lab, args.root)
    except Exception as exc:  # the grader's fault: Gradescope still needs a results.json
        reason = f"the autograder failed: {type(exc).__name__}: {exc}"
        print(traceback.format_exc(), file=sys.stderr)
        from autograder.report.outputs import atomic_write
        atomic_write(Path(args.root) / "results" / "results.json",
                     json.dumps({"score": 0.0, "output": reason, "tests": [], "visibility": "visible"}, indent=2))
        return 1
    results = write_results(args.root, result)
    # stdout is for instructors only (stdout_visibility "hidden"): it may hold the total.
    print(results["output"])
    from autograder.report.page import points
    print(f"total, hidden checks included: {points(result.score, result.max_score)} ({result.status})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
