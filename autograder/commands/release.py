"""`robograde release LAB [--check] [--bundle ZIP]`: regenerate the student template, verify
it, and optionally pack the students' bundle (template, handout, public scenarios, checker)."""
from .. import PROJECT_ROOT
from ..labs import load_lab
from .common import CliError


def register(sub):
    p = sub.add_parser("release", help="instructors: regenerate the student template and verify it")
    p.add_argument("lab")
    p.add_argument("--check", action="store_true", help="only check that the template is up to date")
    p.add_argument("--bundle", metavar="ZIP", help="also write the students' zip (e.g. dist/LAB.zip)")
    p.set_defaults(run=run)


def run(args):
    from ..pipeline import grade_submission
    from ..release import stale_templates, verify_release, write_template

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
    check = verify_release(lab, lambda folder: grade_submission(lab, folder, name="release-check"))
    print(f"reference {check.reference_score:g}/{check.max_score:g}, template {check.template_score:g}, "
          f"solution lines in template: {len(check.leaks)}")
    if not check.ok:
        raise CliError("release check failed: " + "; ".join(check.problems))
    if args.bundle:
        write_student_bundle(lab, args.bundle)


def write_student_bundle(lab, out):
    from ..platforms.bundle import BundleError, write_bundle
    from ..seeds import MissingSecret, course_secret

    try:
        secret = course_secret()
    except MissingSecret:   # nothing to leak then
        secret = None
    try:
        count = write_bundle(lab, out, secret=secret)
    except BundleError as exc:
        raise CliError(str(exc)) from None
    print(f"bundle: {out} ({count} files: template, handout, public scenarios, checker; "
          "audited: no reference, no hidden scenarios, no secret)")
