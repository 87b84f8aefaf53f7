"""Every lab's verdicts: the reference gets full marks, the generated template zero, and each
implementation in tests/submissions/LAB/NAME/ gets what its first line declares:

    # expect: full                  full marks (another honest solution)
    # expect: fails SCEN [SCEN ...] below full in total and in each named scenario

Discovered, not registered: a new folder is a new test.
"""
from pathlib import Path

import pytest

from autograder.lab.discovery import all_lab_names, load_lab
from autograder.grade.pipeline import grade_submission

ROOT = Path(__file__).resolve().parent.parent
SUBMISSIONS = Path(__file__).resolve().parent / "submissions"


def declared(folder, lab):
    first = (folder / f"{lab.module}.py").read_text().splitlines()[0]
    assert first.startswith("# expect:"), f"{folder}: first line must be '# expect: ...'"
    words = first.split(":", 1)[1].split()
    return words[0], words[1:]


def cases():
    for name in all_lab_names():
        lab = load_lab(name)
        yield pytest.param(name, "reference", lab.reference_file.parent, ("full", []), id=f"{name}-reference")
        yield pytest.param(name, "template", lab.template_dir, ("zero", []), id=f"{name}-template")
        for folder in sorted((SUBMISSIONS / name).glob("*/")) if (SUBMISSIONS / name).is_dir() else []:
            yield pytest.param(name, folder.name, folder, None, id=f"{name}-{folder.name}")


@pytest.mark.parametrize("lab_name, label, folder, expectation", list(cases()))
def test_verdict(lab_name, label, folder, expectation):
    lab = load_lab(lab_name)
    kind, scenarios = expectation or declared(folder, lab)
    result = grade_submission(lab, folder, name=label)
    by_name = {e.name: e for e in result.scenarios}
    lost = {n: (e.score, e.points, e.reason) for n, e in by_name.items() if e.score < e.points}
    assert not [e for e in result.scenarios if e.outcome == "error"], \
        f"grader errors: {[(e.name, e.reason) for e in result.scenarios if e.outcome == 'error']}"
    if kind == "full":
        assert result.score == pytest.approx(result.max_score), f"{label} lost points: {lost}"
    elif kind == "zero":
        won = {n: e.score for n, e in by_name.items() if e.score > 0}
        assert result.score == 0, f"{label} scored {won}"
    else:
        assert kind == "fails", f"unknown expectation {kind!r}"
        assert scenarios, f"{folder}: name the scenarios that must catch the bug"
        assert result.score < result.max_score
        for name in scenarios:
            assert name in by_name, f"{folder}: no scenario {name} in lab {lab_name}"
            entry = by_name[name]
            assert entry.score < entry.points, f"{name} did not catch {label}: {entry.reason}"
            assert entry.reason, f"{name} gives no reason"


@pytest.mark.parametrize("lab_name", all_lab_names())
def test_committed_template_is_generated_from_reference(lab_name):
    from autograder.release.templates import leaked_lines, stale_templates
    lab = load_lab(lab_name)
    assert stale_templates(lab) == [], f"run: robograde release {lab_name}"
    for path in lab.reference_file.parent.glob("*.py"):
        assert leaked_lines(path.read_text(), (lab.template_dir / path.name).read_text()) == []


@pytest.mark.parametrize("lab_name", all_lab_names())
def test_committed_expected_answers_are_what_the_oracle_computes(lab_name):
    from autograder.lab.recorded import GRADER_ONLY_MODULES
    from autograder.release.bundle import public_modules
    from autograder.lab.recorded import stale_expected
    lab = load_lab(lab_name)
    assert stale_expected(lab) == [], f"run: robograde release {lab_name}"
    assert not public_modules(lab) & set(GRADER_ONLY_MODULES), "public scenarios import grader-only code"


@pytest.mark.parametrize("lab_name", all_lab_names())
def test_grading_is_deterministic(lab_name):
    lab = load_lab(lab_name)
    examples = sorted(lab.examples_dir.glob("*/")) or [lab.reference_file.parent]
    folder = next((f for f in examples if "partly" in f.name), examples[0])
    first = grade_submission(lab, folder, name="same-student")
    second = grade_submission(lab, folder, name="same-student")
    assert [e.score for e in first.scenarios] == [e.score for e in second.scenarios]
    assert [e.reason for e in first.scenarios] == [e.reason for e in second.scenarios]
