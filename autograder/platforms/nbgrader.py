"""An nbgrader course for a lab: nbgrader_config.py and source/LAB/LAB.ipynb.

The notebook, in order:
    the handout (assignments/LAB/README.md), read-only markdown, a cell per section;
    a read-only set-up cell: `checks = NotebookChecks("LAB")` (autograder/platforms/notebook.py);
    the reference as code cells, one per top-level definition; those holding
        ### BEGIN SOLUTION / ### END SOLUTION are nbgrader solution cells, which
        `nbgrader generate_assignment` clears exactly as `robograde release` clears LAB.py;
    a check cell per scenario, worth its points: `checks.run("SCENARIO")` grades the notebook's
        own functions in the sandboxed worker and returns the points earned (nbgrader's partial
        credit); hidden scenarios sit between ### BEGIN HIDDEN TESTS / ### END HIDDEN TESTS, so
        students see the cell and its points but the check runs only in `nbgrader autograde`.

So the source notebook scores full marks, the released one zero, and any notebook the sum the
same submission scores with `robograde grade` (hidden seeds come from nbgrader's student id).
"""
import ast
import json
from pathlib import Path

from autograder.release.templates import BEGIN

CONFIG_FILE = "nbgrader_config.py"
CONFIG_MARK = "# written by `robograde nbgrader`"
NBGRADER_SCHEMA = 3
CHECK_CELL_SECONDS = 600   # one cell grades a whole scenario: pybullet runs and the student's code

CONFIG = f'''{CONFIG_MARK}: the settings robograde's notebooks need.
c = get_config()
c.CourseDirectory.course_id = "robograde"
# A check cell grades one scenario (simulations, the student's code in a sandboxed worker):
# give it minutes, not nbgrader's default 30 s.
c.Execute.timeout = {CHECK_CELL_SECONDS}
'''


def _metadata(grade_id, *, grade=False, solution=False, locked=False, points=None):
    meta = {"grade": grade, "solution": solution, "locked": locked, "grade_id": grade_id,
            "schema_version": NBGRADER_SCHEMA}
    if points is not None:
        meta["points"] = float(points)
    return {"nbgrader": meta}


def handout_sections(text):
    """The handout split before each `## ` heading (fenced code blocks are never split)."""
    sections, current, fenced = [], [], False
    for line in text.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        if line.startswith("## ") and not fenced and current:
            sections.append("\n".join(current).strip())
            current = []
        current.append(line)
    sections.append("\n".join(current).strip())
    return [s for s in sections if s]


def code_chunks(source):
    """(name, text) per top-level definition of a module, the module docstring left out;
    consecutive imports and constants stay together in one chunk named None."""
    tree = ast.parse(source)
    lines = source.splitlines()
    body = tree.body[1:] if ast.get_docstring(tree) else tree.body
    firsts = []
    for node in body:
        first = min([node.lineno] + [d.lineno for d in getattr(node, "decorator_list", [])])
        while first > 1 and lines[first - 2].lstrip().startswith("#"):   # its comment block
            first -= 1
        firsts.append(first)
    chunks = []
    for index, node in enumerate(body):
        end = firsts[index + 1] - 1 if index + 1 < len(body) else len(lines)
        text = "\n".join(lines[firsts[index] - 1:end]).rstrip()
        name = getattr(node, "name", None)
        if name is None and chunks and chunks[-1][0] is None:
            chunks[-1] = (None, chunks[-1][1] + "\n" + text)
        else:
            chunks.append((name, text))
    return chunks


class NotebookError(ValueError):
    """The lab cannot become a notebook (one clear reason)."""


def lab_notebook(lab):
    """The instructor's source notebook of a lab (nbformat NotebookNode)."""
    import nbformat   # a second to import: not for the commands that only read a course
    helpers = sorted(p.name for p in lab.reference_file.parent.glob("*.py") if p != lab.reference_file)
    if helpers:   # a notebook is one module: the check cells could not import them
        raise NotebookError(f"the reference of {lab.name} has more modules than {lab.reference_file.name} "
                            f"({', '.join(helpers)}): a notebook holds one")
    new_md, new_code = nbformat.v4.new_markdown_cell, nbformat.v4.new_code_cell
    cells = []

    def add(cell, grade_id, **flags):
        cell.metadata.update(_metadata(grade_id, **flags))
        cell.id = grade_id.replace(".", "-")[:64]
        cells.append(cell)

    add(new_md(f"# {lab.title}\n\nThis notebook is lab `{lab.name}`. Write your code in the cells marked "
               "`# YOUR CODE HERE` (replace the `raise NotImplementedError()`), run them, then run the "
               "checks at the end. Each check runs the same pybullet scenario as `robograde check "
               f"{lab.name}`: it takes the functions this notebook defined, runs them in a separate, "
               "restricted process, prints its verdict and shows its plots. Hidden checks run when "
               "your notebook is graded, on random cases of your own."), "intro", locked=True)
    for index, section in enumerate(handout_sections((lab.folder / "README.md").read_text())):
        add(new_md(section), f"handout-{index}", locked=True)
    reference = lab.reference_file.read_text()
    docstring = ast.get_docstring(ast.parse(reference))
    add(new_md("## Your code" + (f"\n\n{docstring}" if docstring else "")), "code-intro", locked=True)
    add(new_code(f'# Read-only: connects this notebook to the grader.\n'
                 f'from autograder.platforms.notebook import NotebookChecks\n'
                 f'checks = NotebookChecks("{lab.name}")'), "setup", locked=True)
    for index, (name, text) in enumerate(code_chunks(reference)):
        grade_id = f"{lab.module}-{name or f'given-{index}'}"
        if BEGIN in text:
            add(new_code(text), grade_id, solution=True)
        else:
            cells.append(new_code(text, id=f"cell-{grade_id}"[:64]))
    add(new_md("## Checks\n\nRun each cell: it prints the scenario's verdict and plots and ends with "
               "the points you earned."), "checks-intro", locked=True)
    for spec in lab.scenarios(include_hidden=True):
        call = f'checks.run("{spec.name}")'
        header = f"# {spec.title} ({spec.points:g} points)"
        if spec.hidden:
            text = (f"{header}, hidden: runs when your notebook is graded, on cases of your own.\n"
                    f"### BEGIN HIDDEN TESTS\n{call}\n### END HIDDEN TESTS")
        else:
            text = f"{header}\n{call}"
        add(new_code(text), spec.name, grade=True, locked=True, points=spec.points)
    notebook = nbformat.v4.new_notebook(cells=cells)
    notebook.metadata.update({
        "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
        "language_info": {"name": "python"},
    })
    nbformat.validate(notebook)
    return notebook


def write_course(lab, course_dir):
    """Write (or refresh) the course's config and source/LAB/LAB.ipynb; returns
    (paths written, a note about a config that was kept)."""
    course = Path(course_dir)
    notebook_path = course / "source" / lab.name / f"{lab.name}.ipynb"
    notebook_path.parent.mkdir(parents=True, exist_ok=True)
    written, note = [], None
    config = course / CONFIG_FILE
    if not config.exists() or config.read_text().startswith(CONFIG_MARK):
        config.write_text(CONFIG)
        written.append(config)
    elif f"Execute.timeout" not in config.read_text():
        note = (f"{config} is your own and was kept: add `c.Execute.timeout = {CHECK_CELL_SECONDS}` "
                "(a check cell runs for more than nbgrader's default 30 s)")
    notebook_path.write_text(json.dumps(lab_notebook(lab), indent=1) + "\n")
    written.append(notebook_path)
    return written, note
