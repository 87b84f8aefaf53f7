"""`robograde grade LAB SUBMISSIONS --out OUT`: TAs grade a whole class, resumably (an nbgrader
course too: its notebooks' code, set beside the scores nbgrader recorded)."""
import sys
from pathlib import Path

from autograder.lab.discovery import load_lab
from autograder.commands.common import CliError, printable


def register(sub):
    p = sub.add_parser("grade", help="TAs: grade every submission in a folder")
    p.add_argument("lab")
    p.add_argument("submissions", help="a folder with one subfolder or NAME.zip per submission, a Canvas, "
                   "Moodle or Gradescope download (unzipped), or an nbgrader course (or its submitted/ folder)")
    p.add_argument("--out", required=True, help="where results, reports and grades.csv go")
    p.add_argument("--jobs", type=int, default=None, help="parallel graders (default: cores)")
    p.add_argument("--force", action="store_true", help="regrade submissions already graded")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="grade on this Dask cluster instead of local processes (docs/cluster.md)")
    p.add_argument("--roster", metavar="CSV",
                   help="a gradebook exported from Canvas: canvas.csv then carries its student IDs")
    p.add_argument("--missing", choices=("blank", "zero"), default="blank",
                   help="a roster student with no submission: a blank grade, which Canvas leaves as it "
                        "is (default), or 0 points; listed in grades.csv, canvas.csv and the summary")
    p.add_argument("--canvas-column", metavar='"NAME (ID)"',
                   help="canvas.csv's assignment column (default: the lab's name; docs/gradebook.md)")
    p.add_argument("--due", metavar='"YYYY-MM-DD HH:MM +ZZ:ZZ"',
                   help="the due date: a Gradescope export's submissions made after it are marked late "
                        "(grades.csv's late column, the summary; scores never change). Canvas marks its own")
    p.add_argument("--nbgrader-grades", metavar="FILE",
                   help="nbgrader's gradebook.db or a grades.csv of `nbgrader export`: summary.html flags "
                        "every score that differs (default: the course's gradebook.db; docs/instructors.md)")
    p.set_defaults(run=run)


def resume_line(args, stopped):
    """The one line an interrupted batch ends with: what it kept, and how to go on."""
    return (f"robograde: stopped by {stopped}: {stopped.finished} of {stopped.total} submissions finished, "
            f"class files written for them in {args.out}; run the same command again to grade the rest "
            "(finished submissions are kept)")


def run(args):
    from autograder.platforms import canvas as gradebook
    from autograder.batch.grading import BatchError, BatchInterrupted, grade_batch
    from autograder.platforms import nbgrader_grades
    from autograder.report.summary import nbgrader_differences

    from autograder.batch.layouts import parse_moment

    lab = load_lab(args.lab)
    try:
        due = parse_moment(args.due) if args.due else None
    except ValueError as exc:
        raise CliError(f"--due: {exc}") from None
    try:
        canvas = gradebook.options(args.canvas_column, args.roster, args.missing)
        nbgrader = nbgrader_grades.course_scores(args.submissions, lab.name, args.nbgrader_grades)
        results = grade_batch(lab, args.submissions, args.out, jobs=args.jobs, force=args.force,
                              scheduler=args.scheduler, gradebook=canvas, nbgrader=nbgrader, due=due)
    except (BatchError, gradebook.RosterError, nbgrader_grades.GradesError) as exc:
        raise CliError(str(exc)) from None
    except BatchInterrupted as stopped:
        print(printable(resume_line(args, stopped)), file=sys.stderr, flush=True)
        raise SystemExit(stopped.exit_status) from None
    out = Path(args.out)
    statuses = {}
    for r in results:
        statuses[r.status] = statuses.get(r.status, 0) + 1
    summary = ", ".join(f"{n} {s}" for s, n in sorted(statuses.items()))
    print(printable(f"graded {len(results)} submissions of {lab.name} ({summary}); grades: "
                    f"{out / 'grades.csv'}; reports: {out}/FOLDER/report.html (grades.csv names each FOLDER)"))
    print(printable(f"class summary: {out / 'summary.html'}; {gradebook.describe(out, canvas)}"))
    if nbgrader is not None:
        differ = nbgrader_differences(results, nbgrader)
        print(f"nbgrader ({nbgrader.source}): {len(differ)} of {len(results)} submissions differ from "
              f"robograde's scores or are not graded there" + (" (first in the summary)" if differ else ""))
