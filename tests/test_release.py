"""verify_release: the reference full, the template zero, for the right reasons."""
from dataclasses import replace

from autograder.grade.result import SubmissionResult
from autograder.lab.discovery import load_lab
from autograder.release.templates import verify_release


def graded(lab, score_of, outcome="ok"):
    result = SubmissionResult.failed(lab, "check", "")
    entries = tuple(replace(e, score=score_of(e), outcome=outcome) for e in result.scenarios)
    return replace(result, scenarios=entries, score=sum(e.score for e in entries))


def test_a_template_at_zero_because_the_grader_broke_is_not_a_release():
    lab = load_lab("ik")
    full = graded(lab, lambda e: e.points)
    broken = graded(lab, lambda e: 0.0, outcome="error")
    check = verify_release(lab, lambda folder: full if folder == lab.reference_file.parent else broken)
    assert not check.ok and check.template_score == 0
    assert any("grader errors grading the template" in p for p in check.problems)


def test_reference_full_and_template_zero_pass():
    lab = load_lab("ik")
    full, zero = graded(lab, lambda e: e.points), graded(lab, lambda e: 0.0, outcome="failed")
    check = verify_release(lab, lambda folder: full if folder == lab.reference_file.parent else zero)
    assert check.ok, check.problems


def test_full_and_zero_are_judged_to_float_rounding_and_no_further():
    """Scores are kept at full precision: a last-bit shortfall is still full marks, a point lost
    is not."""
    lab = load_lab("ik")
    release = lambda reference, template: verify_release(
        lab, lambda folder: reference if folder == lab.reference_file.parent else template)
    nearly = graded(lab, lambda e: e.points * (1 - 1e-15))
    crumb = graded(lab, lambda e: 1e-15, outcome="failed")
    assert release(nearly, crumb).ok, release(nearly, crumb).problems
    lost = graded(lab, lambda e: e.points - 0.01)
    won = graded(lab, lambda e: 0.01, outcome="failed")
    problems = release(lost, won).problems
    assert len(problems) == 2, problems
    assert problems[0].startswith("the reference scores") and problems[1].startswith("the template scores")
