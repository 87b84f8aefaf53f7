"""`robograde replay LAB DIR SCENARIO --seed N`: rerun one scenario with the seed a report shows."""
from pathlib import Path

from autograder.lab.discovery import load_lab
from autograder.commands.common import CliError, print_result


def register(sub):
    p = sub.add_parser("replay", help="instructors: rerun one scenario of a submission with a given seed")
    p.add_argument("lab")
    p.add_argument("dir", help="the submission's folder")
    p.add_argument("scenario")
    p.add_argument("--seed", type=int, default=None, help="the seed shown in the report (default: recompute)")
    p.add_argument("--name", default=None, help="the submission's name in the report (seeds follow the code, not the name)")
    p.add_argument("--out", default=None, help="where to write the replay report")
    p.set_defaults(run=run)


def run(args):
    from autograder.report.outputs import atomic_write, report_html
    from autograder.grade.pipeline import grade_submission

    lab = load_lab(args.lab)
    names = [s.name for s in lab.scenarios(include_hidden=True)]
    if args.scenario not in names:
        raise CliError(f"lab {lab.name} has no scenario '{args.scenario}' (scenarios: {', '.join(names)})")
    folder = Path(args.dir).resolve()
    if not folder.is_dir():
        raise CliError(f"{folder}: no such folder")
    overrides = {args.scenario: args.seed} if args.seed is not None else None
    result = grade_submission(lab, folder, name=args.name or folder.name, include_hidden=True,
                              only={args.scenario}, seeds_override=overrides,
                              reference=lab.load_reference(), every_picture=True)
    print_result(result)
    out = Path(args.out or folder / "feedback" / lab.name / f"replay-{args.scenario}.html")
    atomic_write(out, report_html(result))
    print(f"seed {result.scenarios[0].seed}; report: {out}")
