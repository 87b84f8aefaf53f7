"""robograde: the command line.

    robograde labs                                   the labs, their points and scenario counts
    robograde check LAB [DIR]                        students: public scenarios, terminal table + report
    robograde grade LAB SUBMISSIONS --out OUT        TAs: all scenarios, a whole class, resumable
    robograde release LAB [--check]                  instructors: regenerate and verify the template
    robograde replay LAB DIR SCENARIO --seed N       instructors: rerun one scenario with a report's seed
    robograde demo                                   grade the bundled examples of every lab

Bad input gets one line on stderr and exit status 2.
"""
import argparse
import os
import shutil
import sys
import textwrap
from pathlib import Path

from . import PROJECT_ROOT
from .labs import UnknownLab, all_lab_names, load_lab
from .seeds import MissingSecret

EXIT_BAD_INPUT = 2


class CliError(Exception):
    pass


def _table(rows, headers):
    widths = [max(len(str(r[i])) for r in rows + [headers]) for i in range(len(headers))]
    line = lambda r: "  ".join(str(c).ljust(w) for c, w in zip(r, widths)).rstrip()
    return "\n".join([line(headers), line(["-" * w for w in widths])] + [line(r) for r in rows])


def cmd_labs(args):
    rows = []
    for name in all_lab_names():
        lab = load_lab(name)
        try:
            rows.append([name, lab.title, f"{lab.points():g}", len(lab.public_scenarios),
                         len(lab.hidden_scenarios)])
        except Exception as exc:  # a lab being written must not hide the others
            rows.append([name, f"(cannot load: {type(exc).__name__}: {exc})"[:70], "-", "-", "-"])
    if args.names:
        print("\n".join(r[0] for r in rows))
    else:
        print(_table(rows, ["lab", "title", "points", "public", "hidden"]))


def print_result(result, stream=sys.stdout):
    width = shutil.get_terminal_size((100, 20)).columns
    rows = []
    for e in result["scenarios"]:
        reason = textwrap.shorten(e["reason"], width=max(30, width - 50), placeholder=" ...")
        rows.append([e["name"], f"{e['score']:g}/{e['points']:g}", reason])
    print(_table(rows, ["scenario", "score", "reason"]), file=stream)
    print(f"\ntotal: {result['score']:g}/{result['max_score']:g} ({result['status']})", file=stream)


def cmd_check(args):
    from .outputs import atomic_write
    from .pipeline import grade_submission
    from .report import render
    from .submission import SubmissionError

    lab = load_lab(args.lab)
    folder = Path(args.dir).resolve()
    if not folder.is_dir():
        raise CliError(f"{folder}: no such folder")
    try:
        result = grade_submission(lab, folder, name=folder.name, include_hidden=False)
    except SubmissionError as exc:
        raise CliError(str(exc)) from None
    print_result(result)
    report = folder / "feedback" / lab.name / "report.html"
    try:
        atomic_write(report, render(result))
        print(f"report: {report}")
    except OSError as exc:
        print(f"robograde: could not write the report ({exc})", file=sys.stderr)


def cmd_grade(args):
    from .batch import BatchError, grade_batch

    lab = load_lab(args.lab)
    try:
        results = grade_batch(lab, args.submissions, args.out, jobs=args.jobs, force=args.force)
    except BatchError as exc:
        raise CliError(str(exc)) from None
    out = Path(args.out)
    statuses = {}
    for r in results:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    summary = ", ".join(f"{n} {s}" for s, n in sorted(statuses.items()))
    print(f"graded {len(results)} submissions of {lab.name} ({summary}); "
          f"grades: {out / 'grades.csv'}; reports: {out}/NAME/report.html")


def cmd_replay(args):
    from .outputs import atomic_write
    from .pipeline import grade_submission
    from .report import render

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
                              reference=lab.load_reference())
    print_result(result)
    out = Path(args.out or folder / "feedback" / lab.name / f"replay-{args.scenario}.html")
    atomic_write(out, render(result))
    print(f"seed {result['scenarios'][0]['seed']}; report: {out}")


def _grade_for_release(lab):
    from .pipeline import grade_submission
    return lambda folder: grade_submission(lab, folder, name="release-check", include_hidden=True)


def cmd_release(args):
    from .release import stale_templates, verify_release, write_template

    lab = load_lab(args.lab)
    if not lab.reference_file.is_file():
        raise CliError(f"{lab.reference_file}: no reference for lab {lab.name}")
    if args.check:
        stale = stale_templates(lab)
        if stale:
            raise CliError(f"template out of date: {', '.join(stale)} (run: robograde release {lab.name})")
        print(f"{lab.name}: template up to date")
        return
    for path in write_template(lab):
        print(f"wrote {path.relative_to(PROJECT_ROOT)}")
    check = verify_release(lab, _grade_for_release(lab))
    print(f"reference {check.reference_score:g}/{check.max_score:g}, template {check.template_score:g}, "
          f"solution lines in template: {len(check.leaks)}")
    if not check.ok:
        raise CliError("release check failed: " + "; ".join(check.problems))


def cmd_demo(args):
    from .batch import grade_batch

    out_root = Path(args.out)
    done = []
    for name in all_lab_names():
        lab = load_lab(name)
        if not lab.examples_dir.is_dir():
            continue
        print(f"== {name}: grading {lab.examples_dir.relative_to(PROJECT_ROOT)}/")
        results = grade_batch(lab, lab.examples_dir, out_root / name, jobs=args.jobs, force=True)
        for r in results:
            print(f"   {r['name']:<16} {r['score']:>6g}/{r['max_score']:g}  {r['status']}")
        done.append(name)
    if not done:
        raise CliError("no lab has examples/ to grade")
    print(f"\nreports: {out_root.resolve()}/LAB/NAME/report.html, grades: {out_root.resolve()}/LAB/grades.csv")


def build_parser():
    parser = argparse.ArgumentParser(prog="robograde", description="Autograded robotics labs.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("labs", help="list the labs")
    p.add_argument("--names", action="store_true", help="lab names only, one a line")
    p.set_defaults(run=cmd_labs)
    p = sub.add_parser("check", help="students: run the public scenarios on your submission")
    p.add_argument("lab")
    p.add_argument("dir", nargs="?", default=".", help="the folder holding LAB.py (default: here)")
    p.set_defaults(run=cmd_check)
    p = sub.add_parser("grade", help="TAs: grade every submission in a folder")
    p.add_argument("lab")
    p.add_argument("submissions", help="a folder with one subfolder or NAME.zip per submission")
    p.add_argument("--out", required=True, help="where results, reports and grades.csv go")
    p.add_argument("--jobs", type=int, default=None, help="parallel graders (default: cores)")
    p.add_argument("--force", action="store_true", help="regrade submissions already graded")
    p.set_defaults(run=cmd_grade)
    p = sub.add_parser("release", help="instructors: regenerate the student template and verify it")
    p.add_argument("lab")
    p.add_argument("--check", action="store_true", help="only check that the template is up to date")
    p.set_defaults(run=cmd_release)
    p = sub.add_parser("replay", help="instructors: rerun one scenario of a submission with a given seed")
    p.add_argument("lab")
    p.add_argument("dir", help="the submission's folder")
    p.add_argument("scenario")
    p.add_argument("--seed", type=int, default=None, help="the seed shown in the report (default: recompute)")
    p.add_argument("--name", default=None, help="the submission's name, to recompute its hidden seed")
    p.add_argument("--out", default=None, help="where to write the replay report")
    p.set_defaults(run=cmd_replay)
    p = sub.add_parser("demo", help="grade the bundled example submissions of every lab")
    p.add_argument("--out", default=str(PROJECT_ROOT / "demo-out"))
    p.add_argument("--jobs", type=int, default=None)
    p.set_defaults(run=cmd_demo)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    if getattr(args, "jobs", None) is not None and args.jobs < 1:
        print("robograde: --jobs must be at least 1", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        args.run(args)
    except (CliError, UnknownLab, MissingSecret) as exc:
        print(f"robograde: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("robograde: interrupted; finished submissions are kept", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
