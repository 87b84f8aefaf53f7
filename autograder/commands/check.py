"""`robograde check LAB [DIR]`: students run the public scenarios on their submission.

Works from a student install: no reference, no hidden scenarios, no course secret needed.
"""
import contextlib
import sys
from pathlib import Path

from autograder.lab.discovery import load_lab
from autograder.commands.common import CliError, ScenarioTable


def register(sub):
    p = sub.add_parser("check", help="students: run the public scenarios on your submission")
    p.add_argument("lab")
    p.add_argument("dir", nargs="?", default=".",
                   help="the folder holding LAB.py, or LAB.py itself (default: here)")
    p.set_defaults(run=run)


def submission_folder(path, module):
    """The folder to check: `path` itself, or the folder of `path` when it names the lab's
    file (MODULE.py or MODULE.ipynb); CliError saying what to pass otherwise."""
    path = path.resolve()
    if path.is_dir():
        return path
    expected = (f"{module}.py", f"{module}.ipynb")
    if path.is_file() and path.name in expected:
        return path.parent
    if path.is_file():
        raise CliError(f"{path}: robograde checks the folder that holds your {module}.py "
                       f"(name your file {module}.py, then: robograde check LAB {path.parent})")
    raise CliError(f"{path}: no such folder (pass the folder that holds your {module}.py)")


def run(args):
    from autograder.report.outputs import atomic_write, report_html
    from autograder.report.page import worth_line
    from autograder.grade.drawing import DrawingAside
    from autograder.grade.pipeline import grade_submission
    from autograder.sandbox import cores
    from autograder.grade.staging import SubmissionError

    lab = load_lab(args.lab)
    folder = submission_folder(Path(args.dir), lab.module)
    table = ScenarioTable(lab.scenarios(include_hidden=False))
    # One student's run owns the machine: its pictures are drawn on the other cores while the
    # scenarios run, and nothing is pinned (cores.py pins for a batch's fairness).
    aside = DrawingAside() if DrawingAside.available() else contextlib.nullcontext()
    try:
        with cores.unpinned(), aside:
            result = grade_submission(lab, folder, name=folder.name, include_hidden=False, progress=table.row,
                                      aside=aside if isinstance(aside, DrawingAside) else None)
    except SubmissionError as exc:
        raise CliError(str(exc)) from None
    table.total(result, worth_line(result, *lab.hidden_worth))
    report = folder / "feedback" / lab.name / "report.html"
    try:
        atomic_write(report, report_html(result, hidden_worth=lab.hidden_worth))
        print(f"report: {report}")
    except OSError as exc:
        print(f"robograde: could not write the report ({exc})", file=sys.stderr)
