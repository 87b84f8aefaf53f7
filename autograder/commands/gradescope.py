"""`robograde gradescope LAB --out autograder.zip`: the lab as a Gradescope autograder."""
from autograder.lab.discovery import load_lab
from autograder.grade.seeds import course_secret
from autograder.commands.common import CliError


def register(sub):
    p = sub.add_parser("gradescope", help="instructors: build a Gradescope autograder.zip for a lab")
    p.add_argument("lab")
    p.add_argument("--out", default="autograder.zip", help="where to write the zip (default: autograder.zip)")
    p.set_defaults(run=run)


def run(args):
    from autograder.platforms.gradescope import build_autograder_zip

    lab = load_lab(args.lab)
    secret = course_secret()   # hidden cases on Gradescope must be the ones a batch draws
    try:
        names = build_autograder_zip(lab, args.out, secret)
    except OSError as exc:
        raise CliError(f"cannot write {args.out}: {exc.strerror or exc}") from None
    hidden = len(lab.hidden_scenarios)
    print(f"wrote {args.out}: {len(names)} files, {len(lab.public_scenarios)} public and {hidden} hidden "
          f"scenarios ({lab.points():g} points), no reference")
    print("it holds the course secret: upload it to Gradescope only (Configure Autograder, zip file)")
