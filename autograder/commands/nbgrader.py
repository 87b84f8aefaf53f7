"""`robograde nbgrader LAB --course DIR`: an nbgrader course directory for a lab."""
from autograder.lab.discovery import load_lab
from autograder.commands.common import CliError


def register(sub):
    p = sub.add_parser("nbgrader", help="instructors: write an nbgrader course (config + source notebook)")
    p.add_argument("lab")
    p.add_argument("--course", required=True, help="the nbgrader course directory (created if missing)")
    p.set_defaults(run=run)


def run(args):
    from autograder.platforms.nbgrader import NotebookError, write_course

    lab = load_lab(args.lab)
    if not lab.reference_file.is_file():
        raise CliError(f"{lab.reference_file}: no reference for lab {lab.name}")
    try:
        written, note = write_course(lab, args.course)
    except NotebookError as exc:
        raise CliError(str(exc)) from None
    except OSError as exc:
        raise CliError(f"cannot write the course in {args.course}: {exc.strerror or exc}") from None
    for path in written:
        print(f"wrote {path}")
    if note:
        print(f"note: {note}")
    print(f"next, in {args.course}: nbgrader generate_assignment {lab.name}, then release it to students; "
          f"nbgrader autograde {lab.name} and nbgrader generate_feedback {lab.name} grade what they submit")
