"""`robograde release LAB [--check] [--bundle ZIP]`: regenerate the student template and the
public scenarios' recorded answers (expected.json, from the grader-side oracle.py), verify them,
and optionally pack the students' bundle (template, handout, public scenarios, checker)."""
from autograder import PROJECT_ROOT
from autograder.lab.discovery import load_lab
from autograder.commands.common import CliError


def register(sub):
    p = sub.add_parser("release", help="instructors: regenerate the student template and verify it")
    p.add_argument("lab")
    p.add_argument("--check", action="store_true", help="only check that the template is up to date")
    p.add_argument("--bundle", metavar="ZIP", help="also write the students' zip (e.g. dist/LAB.zip)")
    p.set_defaults(run=run)


def run(args):
    from autograder.grade.pipeline import grade_submission
    from autograder.lab.recorded import stale_expected, write_expected
    from autograder.release.templates import stale_templates, verify_release, write_template

    lab = load_lab(args.lab)
    if not lab.reference_file.is_file():
        raise CliError(f"{lab.reference_file}: no reference for lab {lab.name}")
    if args.check:
        stale = stale_templates(lab) + stale_expected(lab)
        if stale:
            raise CliError(f"out of date: {', '.join(stale)} (run: robograde release {lab.name})")
        print(f"{lab.name}: template and recorded answers up to date")
        return
    for path in write_template(lab) + [write_expected(lab)]:
        if path is not None:
            print(f"wrote {_shown(path)}")
    check = verify_release(lab, lambda folder: grade_submission(lab, folder, name="release-check"))
    print(f"reference {check.reference_score:g}/{check.max_score:g}, template {check.template_score:g}, "
          f"solution lines in template: {len(check.leaks)}")
    if not check.ok:
        raise CliError("release check failed: " + "; ".join(check.problems))
    if args.bundle:
        write_student_bundle(lab, args.bundle)


def _shown(path):
    try:
        return path.relative_to(PROJECT_ROOT)
    except ValueError:   # a lab of another course tree
        return path


def write_student_bundle(lab, out):
    from autograder.release.bundle import BundleError, write_bundle
    from autograder.grade.seeds import MissingSecret, course_secret

    try:
        secret = course_secret()
    except MissingSecret:   # nothing to leak then
        secret = None
    try:
        count = write_bundle(lab, out, secret=secret)
    except BundleError as exc:
        raise CliError(str(exc)) from None
    print(f"bundle: {out} ({count} files: template, handout, public scenarios, checker; "
          "audited: no reference, no hidden scenarios, no secret, no function that computes "
          "a graded answer)")
