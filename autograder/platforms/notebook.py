"""The kernel's side of a robograde notebook: grade the functions the notebook defined.

A check cell calls `checks.run("SCENARIO")`. The notebook's code is rebuilt as a module from
what the kernel actually ran (IPython's input history, `In`), written to a temporary LAB.py and
graded by the ordinary pipeline: the student's functions run in the sandboxed worker, never in
the kernel, and the scenario is exactly the one `robograde check` and `robograde grade` run.

The module keeps what a .py file of the lab would hold: imports, functions, classes and
UPPER_CASE constants, each in its latest version (re-running a cell replaces a definition, as
it does in the kernel). Other top-level code (experiments, prints, plots) is left out, so a
scratch cell that calls rrt(...) does not run again at import.

The cell's value is the points earned: nbgrader reads a number as partial credit, so a check
cell scores in nbgrader what the scenario scores everywhere else.

`robograde grade` rebuilds the same module from a notebook file (notebook_file_module): the
code cells in order, as IPython's `In` holds them, except the cells `nbgrader autograde` puts
back from the instructor's copy (read-only and check cells), which hold only the check
machinery. So a kernel the notebook tampered with cannot change the code that is graded.
"""
import ast
import atexit
import base64
import contextlib
import io
import json
import os
import tempfile
import warnings
from pathlib import Path

ENGINE_PACKAGE = "autograder"
CHECK_NAMES = {"checks", "NotebookChecks"}   # the set-up cell's names: student code has no use for them
MAX_NOTEBOOK_CODE = 1 << 20   # characters of code cells: a whole lab is a few thousand
MAX_NOTEBOOK_CELLS = 2000     # a lab's notebook has tens; each costs a parse or two


class NotebookUnreadable(ValueError):
    """A notebook file that cannot be graded: the reason reads after its name ("is not a notebook (...)")."""


def _bound_key(node):
    """What a top-level statement defines (its key in the module), or None to leave it out."""
    if isinstance(node, ast.Import):
        if any(alias.name.split(".")[0] == ENGINE_PACKAGE for alias in node.names):
            return None
        return ("import", ast.unparse(node))
    if isinstance(node, ast.ImportFrom):
        if (node.module or "").split(".")[0] == ENGINE_PACKAGE:
            return None
        return ("import", ast.unparse(node))
    if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
        return ("def", node.name)
    targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
    names = [t.id for t in targets if isinstance(t, ast.Name)]
    if names and len(names) == len(targets) and all(n.isupper() for n in names):
        return ("constant", tuple(names))
    return None


def _statement_text(code, lines, node):
    first = min([node.lineno] + [d.lineno for d in getattr(node, "decorator_list", [])])
    if first == node.end_lineno and node.lineno == first:
        return ast.get_source_segment(code, node)   # exact, even beside another statement
    return "\n".join(lines[first - 1:node.end_lineno])


def notebook_module(history):
    """The module text of a notebook from the code cells the kernel ran, in order.

    >>> print(notebook_module(["import math", "def f(x):\\n    return 1", "f(2)", "def f(x):\\n    return 2"]))
    import math
    <BLANKLINE>
    <BLANKLINE>
    def f(x):
        return 2
    <BLANKLINE>
    """
    definitions = {}   # key -> text: the first run fixes the position, the latest the text
    for code in history:
        try:
            tree = ast.parse(code)
        # The kernel rejected it too: its earlier definitions stand. A deep enough expression
        # ("-" * 300000 + "1") makes the parser run out of memory rather than say SyntaxError.
        except (SyntaxError, ValueError, RecursionError, MemoryError):
            continue
        lines = code.splitlines()
        for node in tree.body:
            key = _bound_key(node)
            if key is not None:
                definitions[key] = _statement_text(code, lines, node)
    imports = [text for (kind, _), text in definitions.items() if kind == "import"]
    others = [text for (kind, _), text in definitions.items() if kind != "import"]
    return "\n".join(imports) + "\n\n\n" + "\n\n\n".join(others) + "\n"


def kernel_input(source):
    """A cell's code as IPython's `In` holds it: magics and shell escapes become calls.
    Without IPython (a student's install), the same for what a lab's code holds: a cell magic
    makes the whole cell one call, a line magic or shell escape a statement that defines nothing."""
    try:
        from IPython.core.inputtransformer2 import TransformerManager
    except ImportError:
        if source.lstrip().startswith("%%"):
            return ""
        return "\n".join(line[:len(line) - len(line.lstrip())] + "pass" if line.lstrip()[:1] in ("%", "!")
                         else line for line in source.splitlines())
    try:
        source = TransformerManager().transform_cell(source)
    except Exception:    # IPython rejects it: the kernel ran nothing, and neither parses here
        pass
    return source.rstrip("\n")


def _is_grader_cell(cell):
    """Read-only and check cells: `nbgrader autograde` replaces them with the instructor's copy."""
    meta = cell.get("metadata")
    meta = meta.get("nbgrader") if isinstance(meta, dict) else None
    if not isinstance(meta, dict) or meta.get("solution"):
        return False
    return bool(meta.get("locked") or meta.get("grade"))


def _cell_source(cell):
    source = cell.get("source", "")
    if isinstance(source, list) and all(isinstance(line, str) for line in source):
        return "".join(source)
    if not isinstance(source, str):
        raise NotebookUnreadable("is not a notebook (a code cell's source is neither text nor lines)")
    return source


def _root_name(node):
    while isinstance(node, (ast.Attribute, ast.Subscript)):
        node = node.value
    return node.id if isinstance(node, ast.Name) else None


def _module_level(tree):
    """The nodes of a module outside function and class bodies (what runs as the cell runs)."""
    pending = list(tree.body)
    while pending:
        node = pending.pop()
        yield node
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            pending.extend(ast.iter_child_nodes(node))


def _touching_checks(code):
    """The first line of code that rebinds or patches the check machinery, or None: one that
    assigns to `checks` or `NotebookChecks` (or their attributes) as the cell runs, declares
    one global, or imports robograde. A hint for the TA, not a defence: the defence is grading
    the code, not the kernel."""
    try:
        tree = ast.parse(code)
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return None
    found = [node for node in ast.walk(tree)
             if isinstance(node, (ast.Global, ast.Nonlocal)) and CHECK_NAMES & set(node.names)
             or isinstance(node, ast.Import) and any(a.name.split(".")[0] == ENGINE_PACKAGE for a in node.names)
             or isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == ENGINE_PACKAGE]
    found += [node for node in _module_level(tree)
              if isinstance(node, (ast.Name, ast.Attribute, ast.Subscript))
              and isinstance(node.ctx, (ast.Store, ast.Del)) and _root_name(node) in CHECK_NAMES]
    if not found:
        return None
    return code.splitlines()[min(node.lineno for node in found) - 1].strip()[:80]


def notebook_file_module(data):
    """(module text, notes) of a notebook file's bytes: the module its check cells grade.

    The student's code cells, in order, go through notebook_module as the kernel's history
    would; the cells nbgrader restores from the instructor's copy are left out. A note names
    each student cell that touches the check machinery (_touching_checks), which is how a
    notebook tampers with what nbgrader records. NotebookUnreadable when the bytes are not an
    nbformat 4 notebook, or too large (MAX_NOTEBOOK_CODE characters of code, MAX_NOTEBOOK_CELLS cells).
    """
    try:
        notebook = json.loads(data)
    except (ValueError, RecursionError) as exc:   # UnicodeDecodeError is a ValueError
        raise NotebookUnreadable(f"is not a notebook (not valid JSON: {str(exc)[:80]})") from None
    if not isinstance(notebook, dict) or not isinstance(notebook.get("cells"), list):
        raise NotebookUnreadable("is not a notebook (no list of cells, as nbformat 4 has)")
    if len(notebook["cells"]) > MAX_NOTEBOOK_CELLS:
        raise NotebookUnreadable(f"holds more than {MAX_NOTEBOOK_CELLS} cells ({len(notebook['cells'])})")
    history, notes, size = [], [], 0
    for number, cell in enumerate(notebook["cells"], 1):
        if not isinstance(cell, dict):
            raise NotebookUnreadable(f"is not a notebook (its cell {number} is not a cell)")
        if cell.get("cell_type") != "code" or _is_grader_cell(cell):
            continue
        code = kernel_input(_cell_source(cell))
        size += len(code)
        if size > MAX_NOTEBOOK_CODE:
            raise NotebookUnreadable(f"holds more than {MAX_NOTEBOOK_CODE // 2**20} MiB of code")
        line = _touching_checks(code)
        if line is not None:
            notes.append(f"cell {number} touches the check machinery ({line}): nbgrader's score of "
                         "this notebook comes from a kernel that cell could change")
        history.append(code)
    return notebook_module(history), notes


def submission_name(environ=os.environ, cwd=None):
    """The name that seeds hidden scenarios: nbgrader's student id while `nbgrader autograde`
    runs the notebook (it runs in autograded/STUDENT/LAB/), else "notebook"."""
    if environ.get("NBGRADER_EXECUTION") == "autograde":
        return Path(cwd or os.getcwd()).resolve().parent.name
    return "notebook"


def _display_plots(entry):
    from IPython.display import Image, display
    for uri in entry.plots:
        kind, data = uri.split(",", 1)
        display(Image(data=base64.b64decode(data), format="gif" if "image/gif" in kind else "png"))


class NotebookChecks:
    """checks = NotebookChecks("ik"); checks.run("forward_kinematics_matches_pybullet").

    Check cells that follow one another grade the same code: it is staged once, and its
    forkserver kept, until a cell grades changed code (or close()); each scenario still runs
    in a worker of its own."""

    def __init__(self, lab_name):
        from autograder.lab.discovery import load_lab
        self.lab = load_lab(lab_name)
        self.scenarios = {s.name: s for s in self.lab.scenarios(include_hidden=True)}
        self._kept = None      # (module source, its StagedSubmission, its Workers)
        atexit.register(self.close)

    def _staged(self, source):
        """The staged submission of this module source and its Workers, kept for the next cell."""
        from autograder.grade.pipeline import Workers
        from autograder.grade.staging import stage
        if self._kept is not None and self._kept[0] == source:
            return self._kept[1:]
        self.close()
        with tempfile.TemporaryDirectory(prefix="robograde-notebook-") as folder:
            (Path(folder) / f"{self.lab.module}.py").write_text(source)
            staged = stage(folder, submission_name(), self.lab.module)
        self._kept = (source, staged, Workers(self.lab, staged))
        return self._kept[1:]

    def close(self):
        """Stop the kept forkserver and remove the staged code."""
        if self._kept is not None:
            _, staged, workers = self._kept
            self._kept = None
            workers.close()
            staged.cleanup()

    def module_source(self):
        from IPython import get_ipython
        shell = get_ipython()
        return notebook_module(shell.user_ns.get("In", []) if shell is not None else [])

    def grade(self, scenario_name):
        """The scenario's ScenarioResult for this notebook's code."""
        from autograder.grade.pipeline import grade_staged
        from autograder.sandbox import cores
        spec = self.scenarios[scenario_name]
        # nbgrader scores a cell that wrote to stderr as zero: the grader's own warnings
        # (plots, libraries) must not cost the student points. Unpinned: the kept forkserver
        # outlives the cell, and the kernel runs the student's own cells between checks.
        with warnings.catch_warnings(), contextlib.redirect_stderr(io.StringIO()), cores.unpinned():
            warnings.simplefilter("ignore")
            staged, workers = self._staged(self.module_source())
            result = grade_staged(self.lab, staged, include_hidden=spec.hidden, only={scenario_name},
                                  workers=workers)
        return result.scenarios[0]

    def run(self, scenario_name):
        """Grade one scenario, print its line and the student's output, show its plots, and
        return the points earned (the cell's value: nbgrader's partial credit)."""
        entry = self.grade(scenario_name)
        print(f"{entry.title}\n{round(entry.score, 2):g}/{entry.points:g}: {entry.reason}")   # two decimals
        if entry.student_output.strip():
            print("\nwhat your code printed:\n" + entry.student_output)
        _display_plots(entry)
        return entry.score
