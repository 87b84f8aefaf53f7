"""Every lab's verdicts: the reference gets full marks, the generated template zero, and each
implementation in tests/submissions/LAB/NAME/ gets what its first line declares:

    # expect: full                  full marks (another honest solution)
    # expect: fails SCEN [SCEN ...] below full in total and in each named scenario

Discovered, not registered: a new folder is a new test. `make test` grades a sample (the
reference, the template, every honest alternative and the most-failing wrong one of each lab);
the rest are marked slow, and `make test-all`, which CI runs, grades them all. The cases are named
from the folders alone (collecting imports no lab); each test loads its lab when it runs.

Pictures are checked on a sample: most cases are graded with pictures=False (nothing drawn;
the same scores, reasons and metrics, which test_grading_is_deterministic checks), while in each
lab the reference and the wrong implementation that declares the most failing scenarios draw
every figure and GIF (hidden scenarios' too), each a valid image. Those two gradings are made
once (pictured_gradings.py) and read here and by test_figures.py.
"""
import base64
import io
from pathlib import Path

import pytest
from PIL import Image

from autograder.lab.discovery import all_lab_names, load_lab
from autograder.grade.pipeline import grade_submission
from pictured_gradings import (pictured_group, SUBMISSIONS, first_line_words, pictured_result, pictured_wrong,
                               submission_folders)

ROOT = Path(__file__).resolve().parent.parent
IMAGE_FORMATS = {"data:image/png;base64,": "PNG", "data:image/gif;base64,": "GIF"}


def declared(folder, lab):
    first = (folder / f"{lab.module}.py").read_text().splitlines()[0]
    assert first.startswith("# expect:"), f"{folder}: first line must be '# expect: ...'"
    words = first.split(":", 1)[1].split()
    return words[0], words[1:]


def in_the_quick_sample(name, folders):
    """The folders `make test` grades: every honest alternative (a false failure is the worse
    bug) and the wrong one pictured (pictured_wrong); `make test-all` (CI) grades every folder
    (the others are marked slow)."""
    honest = {f.name for f in folders if first_line_words(f)[:1] == ["full"]}
    return honest | ({pictured_wrong(name)} - {None})


def cases():
    for name in all_lab_names():
        yield pytest.param(name, "reference", id=f"{name}-reference", marks=pytest.mark.xdist_group(pictured_group(name)))
        yield pytest.param(name, "template", id=f"{name}-template")
        folders = submission_folders(name)
        sample, pictured = in_the_quick_sample(name, folders), pictured_wrong(name)
        for folder in folders:
            marks = (() if folder.name in sample else (pytest.mark.slow,)) + \
                ((pytest.mark.xdist_group(pictured_group(name)),) if folder.name == pictured else ())
            yield pytest.param(name, folder.name, id=f"{name}-{folder.name}", marks=marks)


def case_folder(lab, label):
    if label == "reference":
        return lab.reference_file.parent
    if label == "template":
        return lab.template_dir
    return SUBMISSIONS / lab.name / label


def pictured_submission(lab):
    """The lab's wrong implementation graded with pictures (pictured_gradings.pictured_wrong)."""
    return pictured_wrong(lab.name)


def assert_valid_images(result):
    """Every picture is a PNG or GIF that decodes to a non-empty image; returns how many."""
    pictures = [uri for e in result.scenarios for uri in e.plots]
    for uri in pictures:
        prefix = next((p for p in IMAGE_FORMATS if uri.startswith(p)), None)
        assert prefix, f"not a PNG or GIF data URI: {uri[:40]}"
        data = base64.b64decode(uri[len(prefix):], validate=True)
        with Image.open(io.BytesIO(data)) as image:
            assert image.format == IMAGE_FORMATS[prefix]
            assert image.width > 0 and image.height > 0
            image.verify()
        with Image.open(io.BytesIO(data)) as image:
            image.load()                # verify() checks structure; load() decodes the pixels
    return len(pictures)


@pytest.mark.parametrize("lab_name, label", list(cases()))
def test_verdict(lab_name, label):
    lab = load_lab(lab_name)
    folder = case_folder(lab, label)
    pictures = label in ("reference", pictured_submission(lab))
    expectation = {"reference": ("full", []), "template": ("zero", [])}.get(label)
    kind, scenarios = expectation or declared(folder, lab)
    result = pictured_result(lab_name, label) if pictures else grade_submission(lab, folder, name=label,
                                                                               pictures=False)
    by_name = {e.name: e for e in result.scenarios}
    lost = {n: (e.score, e.points, e.reason) for n, e in by_name.items() if e.score < e.points}
    assert not [e for e in result.scenarios if e.outcome == "error"], \
        f"grader errors: {[(e.name, e.reason) for e in result.scenarios if e.outcome == 'error']}"
    if pictures:
        assert assert_valid_images(result) > 0, f"{label} drew no picture"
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
def test_every_lab_has_a_wrong_implementation_to_picture(lab_name):
    assert pictured_submission(load_lab(lab_name)), f"tests/submissions/{lab_name}/ has no '# expect: fails' case"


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


@pytest.mark.parametrize("lab_name", [pytest.param(name, marks=pytest.mark.xdist_group(pictured_group(name)))
                                      for name in all_lab_names()])
def test_grading_is_deterministic(lab_name):
    """Two gradings of the reference, the first drawing every picture (hidden scenarios' too:
    the pictured sample's grading) and the second none (pictures=False), give the same scores,
    outcomes, reasons and metrics. (Drawing the failures of a wrong implementation breaks
    nothing either: test_verdict finds no grader error in the pictured wrong one.)"""
    lab = load_lab(lab_name)
    first = pictured_result(lab_name, "reference")
    second = grade_submission(lab, lab.reference_file.parent, name="reference", pictures=False)
    assert [e.score for e in first.scenarios] == [e.score for e in second.scenarios]
    assert [e.reason for e in first.scenarios] == [e.reason for e in second.scenarios]
    assert [(e.outcome, e.metrics) for e in first.scenarios] == \
        [(e.outcome, e.metrics) for e in second.scenarios]
    assert any(e.plots for e in first.scenarios) and not any(e.plots for e in second.scenarios)


# make test re-rolls one lab's hidden cases: the seeding is one engine path for every lab; the
# other labs' hidden.py are lab content, like the verdict matrix, and test-all (CI) re-rolls them.
REROLLED_IN_MAKE_TEST = "rrt"


@pytest.mark.parametrize("lab_name", [
    pytest.param(name, marks=() if name == REROLLED_IN_MAKE_TEST else pytest.mark.slow) for name in all_lab_names()])
def test_rerolling_the_hidden_cases_does_not_pay(lab_name):
    """examples/LAB/partly_wrong over 20 secrets (20 draws of the hidden cases): its hidden
    total moves by at most 2% of the lab's points, and in every draw it earns some hidden points
    but not all. Scores only, so nothing is drawn."""
    lab = load_lab(lab_name)
    hidden = {s.name for s in lab.hidden_scenarios}
    hidden_points = lab.points(include_hidden=True) - lab.points(include_hidden=False)
    totals = [grade_submission(lab, lab.examples_dir / "partly_wrong", secret=f"secret-{i}", only=hidden,
                               pictures=False).score for i in range(20)]
    assert max(totals) - min(totals) <= 0.02 * lab.points(), totals
    assert max(totals) < hidden_points, totals
    assert 0 < min(totals), totals
