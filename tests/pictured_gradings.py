"""The pictured sample of the verdict matrix, graded once per test process and read by every
test that looks at it: test_verdict (scores and valid images), test_figures (what matplotlib
drew) and test_grading_is_deterministic (the same scores without pictures).

Each lab's sample is its reference and a wrong implementation that fails many scenarios
(pictured_wrong), graded with every picture, hidden scenarios' too.
The tests that read a lab's grading carry its xdist group (pictured_group(lab)), so under
xdist (make test) they run on one worker and the cache serves them all, while the labs' groups
spread over the workers.
"""
import functools
from pathlib import Path
from types import SimpleNamespace

from autograder.grade import pipeline
from autograder.lab.discovery import load_lab

SUBMISSIONS = Path(__file__).resolve().parent / "submissions"


def pictured_group(lab_name):
    """The xdist group of the tests that read lab_name's pictured gradings."""
    return f"pictured-{lab_name}"


def first_line_words(folder):
    """The words after '# expect:' of the folder's first .py file (read without loading a lab)."""
    path = next(iter(sorted(folder.glob("*.py"))), None)
    first = path.read_text().splitlines()[0] if path else ""
    return first.split(":", 1)[1].split() if first.startswith("# expect:") else []


def submission_folders(lab_name):
    folder = SUBMISSIONS / lab_name
    return sorted(folder.glob("*/")) if folder.is_dir() else []


def most_failing(lab_name):
    """The name of the lab's wrong implementation that declares the most failing scenarios
    (ties: the first by name), or None: `# expect: fails a b` beats `# expect: fails c`."""
    wrong = [(-len(words), f.name) for f in submission_folders(lab_name)
             for words in [first_line_words(f)] if words[:1] == ["fails"]]
    return min(wrong)[1] if wrong else None


# Where most_failing's pick spends its grading in its own slow code (trajopt's gradient ascent
# runs every iteration, potential's flipped attraction every step of its budget), another
# that loses points in about as many scenarios is pictured instead.
PICTURED_WRONG = {"trajopt": "disc_radius_left_out", "potential": "flipped_repulsive_sign"}


def pictured_wrong(lab_name):
    """The wrong implementation pictured for lab_name: PICTURED_WRONG's, else most_failing's."""
    return PICTURED_WRONG.get(lab_name) or most_failing(lab_name)


@functools.cache
def _grading(lab_name, label):
    lab = load_lab(lab_name)
    folder = lab.reference_file.parent if label == "reference" else SUBMISSIONS / lab_name / label
    figures = []
    report_pictures = pipeline.report_pictures

    def keeping_figures(spec, verdict, score, every_picture=False):
        drawn = [picture() if callable(picture) else picture for picture in verdict.figures]
        figures.extend((spec.name, verdict, figure) for figure in drawn)
        return report_pictures(spec, SimpleNamespace(figures=drawn, animations=verdict.animations),
                               score, every_picture)

    pipeline.report_pictures = keeping_figures
    try:
        result = pipeline.grade_submission(lab, folder, name=label, every_picture=True)
    finally:
        pipeline.report_pictures = report_pictures
    return SimpleNamespace(result=result, figures=figures)


def pictured_result(lab_name, label):
    """The SubmissionResult of the reference ("reference") or of tests/submissions/LAB/label,
    graded with every picture: its figures and animations as the report's data URIs."""
    return _grading(lab_name, label).result


def drawn_figures(lab_name, label):
    """[(scenario name, its verdict, the Figure as the report drew it)] of the same grading;
    handed out once (the figures are let go then: a grading draws dozens)."""
    graded = _grading(lab_name, label)
    figures, graded.figures = graded.figures, []
    return figures
