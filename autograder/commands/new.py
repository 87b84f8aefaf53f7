"""`robograde new LAB [--title T]`: scaffold a lab that grades out of the box."""
from autograder.lab.discovery import load_lab
from autograder.commands.common import CliError


def register(sub):
    p = sub.add_parser("new", help="instructors: scaffold a new lab (handout, scenarios, reference, test)")
    p.add_argument("lab", help="the lab's name, also the student's module (lowercase)")
    p.add_argument("--title", default=None)
    p.set_defaults(run=run)


def run(args):
    from autograder.grade.pipeline import grade_submission
    from autograder.release.scaffold import ScaffoldError, scaffold

    try:
        paths = scaffold(args.lab, title=args.title)
    except ScaffoldError as exc:
        raise CliError(str(exc)) from None
    except OSError as exc:
        raise CliError(f"cannot write the lab: {exc.strerror or exc}") from None
    for path in paths.values():
        print(f"wrote {path}")
    lab = load_lab(args.lab)
    reference = grade_submission(lab, paths["reference"].parent, name="scaffold-check")
    template = grade_submission(lab, paths["template"].parent, name="scaffold-check")
    print(f"reference {reference.score:g}/{reference.max_score:g}, template {template.score:g}")
    if not all(e.full_marks for e in reference.scenarios) or template.score > 1e-9:   # to float rounding
        raise CliError("the scaffold does not grade as it should: reference full, template zero")
    print(f"next: write the handout, the contract and its scenarios, then `robograde release {lab.name}` "
          "(see assignments/README.md)")
