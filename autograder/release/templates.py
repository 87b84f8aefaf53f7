"""Generate a lab's student template from its reference with nbgrader's own ClearSolutions.

Each `### BEGIN SOLUTION` ... `### END SOLUTION` region becomes `# YOUR CODE HERE` and
`raise NotImplementedError()`. Then the release is verified: the reference scores full
marks, the fresh template zero, and no solution line survives in the template.
"""
from dataclasses import dataclass, field

BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"
MIN_LEAK_CHARS = 12   # shorter solution lines ("return q") may legitimately recur


def strip_solutions(source):
    """The template text of one reference .py file (nbgrader ClearSolutions on a code cell)."""
    import nbformat
    from nbgrader.preprocessors import ClearSolutions

    cell = nbformat.v4.new_code_cell(source)
    cell, _ = ClearSolutions(enforce_metadata=False).preprocess_cell(cell, {"language": "python"}, 0)
    text = cell.source
    return text if text.endswith("\n") else text + "\n"


def solution_lines(source):
    """The stripped, non-trivial lines inside solution regions."""
    lines, inside = set(), False
    for raw in source.splitlines():
        line = raw.strip()
        if line.startswith(BEGIN):
            inside = True
        elif line.startswith(END):
            inside = False
        elif inside and len(line) >= MIN_LEAK_CHARS and not line.startswith("#"):
            lines.add(line)
    return lines


def leaked_lines(reference_source, template_source):
    template = {line.strip() for line in template_source.splitlines()}
    return sorted(solution_lines(reference_source) & template)


def template_files(lab):
    """{template path: generated text} for every .py file of reference/LAB/."""
    reference_dir = lab.reference_file.parent
    return {lab.template_dir / path.name: strip_solutions(path.read_text())
            for path in sorted(reference_dir.glob("*.py"))}


def stale_templates(lab):
    """Template files that differ from what the reference generates now."""
    return [str(path) for path, text in template_files(lab).items()
            if not path.is_file() or path.read_text() != text]


@dataclass
class ReleaseCheck:
    reference_score: float
    template_score: float
    max_score: float
    leaks: list = field(default_factory=list)
    problems: list = field(default_factory=list)

    @property
    def ok(self):
        return not self.problems


def write_template(lab):
    lab.template_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path, text in template_files(lab).items():
        path.write_text(text)
        written.append(path)
    return written


def verify_release(lab, grade):
    """grade(source_dir) -> SubmissionResult. Full marks, zero, and no leaked solution line."""
    reference = grade(lab.reference_file.parent)
    template = grade(lab.template_dir)
    leaks = []
    for path in lab.reference_file.parent.glob("*.py"):
        template_path = lab.template_dir / path.name
        if template_path.is_file():
            leaks += leaked_lines(path.read_text(), template_path.read_text())
    problems = []
    for which, result in (("reference", reference), ("template", template)):
        errors = [e.name for e in result.scenarios if e.outcome == "error"]
        if errors:   # a template at zero because the grader broke proves nothing
            problems.append(f"grader errors grading the {which} in {', '.join(errors)}")
    lost = [f"{e.name} ({e.reason})" for e in reference.scenarios if not e.full_marks]   # to float rounding
    if lost:
        problems.append(f"the reference scores {reference.score:g}/{reference.max_score:g}: " + "; ".join(lost))
    won = [e.name for e in template.scenarios if e.score > 1e-9]
    if won:
        problems.append(f"the template scores {template.score:g}, not 0 (in {', '.join(won)})")
    if leaks:
        problems.append(f"{len(leaks)} solution lines survive in the template, e.g. {leaks[0]!r}")
    return ReleaseCheck(reference.score, template.score, reference.max_score, leaks, problems)
