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

What keeps the hidden scenarios and the secret from the student's code, which Gradescope would
run as root in the same container: the worker (autograder/worker/) runs it as its own uid, under
seccomp, and (no namespaces there) with Landlock or, without it, plain permissions limiting what
it reads; /autograder/source is mode 700 root, the venv world-readable because the worker needs
it; results.json is written by the grader, in a folder only root may write.

results.json (outputs.gradescope_results): a test per scenario, HTML with its pictures; hidden
scenarios are `after_published` tests, and no top-level score or output shows a total before
grades are published.

Hidden seeds mix the course secret with the submission's name, here the submitters' e-mail
addresses (sorted, joined by "+"): a resubmission gets the same hidden cases, and a plain batch
reproduces the score when its folder has that name. ROBOGRADE_GRADESCOPE_ROOT moves /autograder
(the tests run the script in a temporary tree laid out like the container).
"""
import argparse
import json
import os
import sys
import traceback
from pathlib import Path

from autograder.release.archive import write_zip
from autograder.release.bundle import engine_files, lab_files

ROOT_ENV = "ROBOGRADE_GRADESCOPE_ROOT"
PYTHON_ENV = "ROBOGRADE_GRADESCOPE_PYTHON"
VENV = "/opt/robograde"
PROJECT = "robograde"          # the folder of the zip (and of /autograder/source) holding the grader
SECRET_FILE = "course.secret"
EXECUTABLE = 0o755

SETUP_SH = f"""#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image.
set -euo pipefail
SOURCE="$(cd "$(dirname "${{BASH_SOURCE[0]}}")" && pwd)"
VENV="${{ROBOGRADE_VENV:-{VENV}}}"
# robograde needs Python 3.11 or newer (tomllib); Gradescope's Ubuntu images ship older ones.
# The worker's isolation without namespaces (Gradescope refuses them) needs libseccomp.
PYTHON=""
for candidate in python3.13 python3.12 python3.11 python3; do
    if command -v "$candidate" >/dev/null && "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
        PYTHON="$(command -v "$candidate")"; break
    fi
done
PACKAGES=""
[ -n "$PYTHON" ] || PACKAGES="python3.11 python3.11-venv"
ldconfig -p | grep -q 'libseccomp[.]so[.]2' || PACKAGES="$PACKAGES libseccomp2"
if [ -n "$PACKAGES" ]; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $PACKAGES
    [ -n "$PYTHON" ] || PYTHON="$(command -v python3.11)"
fi
# The venv lives outside /autograder/source and is world-readable: the student's uid runs
# this interpreter. The engine is copied in (no editable install), so nothing of it is read
# from the locked source folder.
"$PYTHON" -m venv "$VENV"
"$VENV/bin/pip" install --quiet --disable-pip-version-check "$SOURCE/{PROJECT}"
chmod -R a+rX "$VENV"
chmod 700 "$SOURCE"
chmod 600 "$SOURCE/{PROJECT}/{SECRET_FILE}"
"""

RUN_AUTOGRADER = """#!/usr/bin/env bash
# Gradescope runs this as root for every submission; it writes results/results.json.
set -uo pipefail
ROOT="${{{root_env}:-/autograder}}"
PYTHON="${{{python_env}:-{venv}/bin/python}}"
RESULTS="$ROOT/results/results.json"
chmod 700 "$ROOT/source"          # hidden scenarios and the course secret: root only
mkdir -p "$ROOT/results" && chmod 755 "$ROOT/results" && rm -f "$RESULTS"
export ROBOGRADE_ASSIGNMENTS="$ROOT/source/{project}/assignments"
cd "$ROOT"
"$PYTHON" -m autograder.platforms.gradescope {lab} --root "$ROOT"
status=$?
if [ ! -s "$RESULTS" ]; then      # the grader died without a word: Gradescope still needs results
    printf '{{"score": 0, "output": "the autograder failed (exit status %s) before writing results", "tests": []}}\\n' \\
        "$status" > "$RESULTS"
fi
exit "$status"
"""


def build_autograder_zip(lab, out, secret):
    """Write autograder.zip for the lab; returns the names it holds."""
    run_script = RUN_AUTOGRADER.format(root_env=ROOT_ENV, python_env=PYTHON_ENV, venv=VENV, project=PROJECT,
                                       lab=lab.name)
    entries = {"setup.sh": (SETUP_SH, EXECUTABLE), "run_autograder": (run_script, EXECUTABLE),
               f"{PROJECT}/{SECRET_FILE}": (secret + "\n", 0o600),
               f"{PROJECT}/README.md": (f"The grader of lab {lab.name} for Gradescope (see ../setup.sh).\n", 0o644)}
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
    """Grade root/submission with every scenario; returns the result (plain data)."""
    from autograder.lab.discovery import load_lab
    from autograder.grade.pipeline import failed_submission, grade_submission
    from autograder.grade.staging import SubmissionError

    root = Path(root)
    lab = load_lab(lab_name)
    name = submission_name(read_metadata(root))
    secret = (root / "source" / PROJECT / SECRET_FILE).read_text().strip()
    try:
        return grade_submission(lab, root / "submission", name=name, include_hidden=True, secret=secret,
                                reference=None)
    except SubmissionError as exc:
        return failed_submission(lab, name, str(exc))


def write_results(root, result):
    from autograder.report.outputs import atomic_write, results_json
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
    print(f"total, hidden checks included: {result['score']:g}/{result['max_score']:g} ({result['status']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
