"""The student bundle (`robograde release LAB --bundle`): what students get holds the template,
the handout and the public scenarios, runs `robograde check` on its own, and holds no reference
code, no hidden scenario and no course secret."""
import ast
import os
import subprocess
import sys
import zipfile
from dataclasses import fields
from pathlib import Path

import pytest

from autograder.commands.release import write_student_bundle
from autograder.commands.common import CliError
from autograder.lab.discovery import Lab, all_lab_names, load_lab
from autograder.release.bundle import (BundleError, audit, bundle_entries, reference_samples,
                                         write_bundle)
from autograder.release.behaviour_audit import reproductions

ROOT = Path(__file__).resolve().parent.parent
# Its module-scoped fixtures are built once: under xdist (make test) the file runs on one worker.
pytestmark = pytest.mark.xdist_group("bundle")
LAB = "rrt"     # a lab with helper modules beside scenarios.py
SECRET = "0123456789abcdef" * 4


@pytest.fixture(scope="module")
def bundle(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bundle")
    write_bundle(load_lab(LAB), folder / f"{LAB}.zip", secret=SECRET)
    with zipfile.ZipFile(folder / f"{LAB}.zip") as archive:
        archive.extractall(folder / "unzipped")
        names = archive.namelist()
    return folder / "unzipped" / LAB, names


def test_bundle_holds_template_handout_public_scenarios_and_checker(bundle):
    top, names = bundle
    lab = load_lab(LAB)
    assert (top / LAB / f"{LAB}.py").read_text() == (lab.template_dir / f"{LAB}.py").read_text()
    assert (top / "handout.md").read_text() == (lab.folder / "README.md").read_text()
    readme = (top / "README.md").read_text()
    assert "pip install --no-deps ./robograde" in readme and f"robograde check {LAB}" in readme
    assert "conda env create -f environment.yml" in readme and "docker build" in readme
    assert (top / "robograde" / "requirements" / "student.txt").is_file()
    for helper in ("scenarios.py", "geometry.py", "problems.py", "figures.py", "bullet_scene.py", "lab.toml"):
        assert (top / "robograde" / "assignments" / LAB / helper).is_file()
    assert (top / "robograde" / "autograder" / "worker" / "child.py").is_file()
    templates = [p.relative_to(ROOT) for p in (ROOT / "autograder").rglob("*")
                 if p.is_file() and p.suffix not in (".py", ".pyc") and "__pycache__" not in p.parts]
    example_lab = [t for t in templates if "new_lab" in t.parts]   # `robograde new`'s example: a solution
    assert example_lab and not any((top / "robograde" / t).exists() for t in example_lab)
    shipped = [t for t in templates if t not in example_lab]
    assert shipped and all((top / "robograde" / t).is_file() for t in shipped)   # report.html's among them


def solution_windows(source, size=3):
    """Every `size` consecutive lines inside the solution regions, stripped, as one string."""
    windows, region = set(), None
    for line in source.splitlines():
        if "### BEGIN SOLUTION" in line:
            region = []
        elif "### END SOLUTION" in line:
            region = [l for l in region if len(l) >= 12 and not l.startswith("#")]
            windows |= {"\n".join(region[i:i + size]) for i in range(len(region) - size + 1)}
            region = None
        elif region is not None:
            region.append(line.strip())
    return windows


def test_bundle_holds_no_reference_no_hidden_scenario_no_secret(bundle):
    top, names = bundle
    lab = load_lab(LAB)
    assert not [n for n in names if n.endswith("hidden.py") or "/reference/" in n or "/examples/" in n
                or "/tests/" in n or n.endswith("course.secret") or n.endswith("parameters.toml")]
    windows = solution_windows(lab.reference_file.read_text())
    hidden_defs = {f"def {s.name}(" for s in lab.hidden_scenarios}
    assert windows and hidden_defs
    for path in top.rglob("*"):
        if path.is_file():
            text = path.read_text(errors="replace")
            flat = "\n".join(l.strip() for l in text.splitlines() if len(l.strip()) >= 12 and not l.strip().startswith("#"))
            assert not [w for w in windows if w in flat], path
            assert not [d for d in hidden_defs if d in text], path
            assert SECRET not in text, path


def test_bundle_checks_on_its_own_without_reference_or_secret(bundle, tmp_path):
    top, _ = bundle
    env = {k: v for k, v in os.environ.items() if k not in ("ROBOGRADE_SECRET", "ROBOGRADE_ASSIGNMENTS")}
    env["PYTHONPATH"] = str(top / "robograde")     # the bundle's checker, as `pip install -e robograde` gives
    labs = subprocess.run([sys.executable, "-m", "autograder.cli", "labs"], cwd=top, env=env,
                          capture_output=True, text=True, timeout=120)
    row = [line for line in labs.stdout.splitlines() if line.startswith(LAB)][0].split()
    assert row[-2:] == [str(len(load_lab(LAB).public_scenarios)), "0"]       # public only, no hidden
    check = subprocess.run([sys.executable, "-m", "autograder.cli", "check", LAB], cwd=top / LAB, env=env,
                           capture_output=True, text=True, timeout=600)
    assert check.returncode == 0, check.stderr
    lab = load_lab(LAB)
    hidden_points, hidden_count = lab.hidden_worth
    assert hidden_points > 0 and not (top / "robograde" / "assignments" / LAB / "hidden.py").exists()
    assert (f"public checks: 0/{lab.points(include_hidden=False):g} (failed); the lab is worth "
            f"{lab.points():g}: {hidden_points:g} more points are {hidden_count} hidden scenarios") in check.stdout
    report = (top / LAB / "feedback" / LAB / "report.html").read_text()
    assert report.count('<section class="card zero"') == len(load_lab(LAB).public_scenarios)   # from its templates


def test_audit_refuses_reference_code_hidden_scenarios_and_the_secret():
    lab = load_lab(LAB)
    entries = bundle_entries(lab)
    assert audit(entries, lab, SECRET) == []
    leaky = {**entries, f"{LAB}/{LAB}/{LAB}.py": lab.reference_file.read_bytes(),
             f"{LAB}/robograde/assignments/{LAB}/hidden.py": (lab.folder / "hidden.py").read_bytes(),
             f"{LAB}/notes.txt": f"secret: {SECRET}".encode()}
    problems = " | ".join(audit(leaky, lab, SECRET))
    assert "solution code" in problems and "hidden.py" in problems and "course secret" in problems


def test_a_leaking_bundle_is_not_written(tmp_path):
    lab = load_lab(LAB)
    unstripped = tmp_path / "template"
    unstripped.mkdir()
    (unstripped / f"{LAB}.py").write_text(lab.reference_file.read_text())   # a template someone forgot to strip

    class Forgetful(Lab):
        template_dir = property(lambda self: unstripped)

    forgetful = Forgetful(**{f.name: getattr(lab, f.name) for f in fields(Lab)})
    with pytest.raises(CliError, match="bundle not written: .*solution code"):
        write_student_bundle(forgetful, tmp_path / "out.zip")
    assert not (tmp_path / "out.zip").exists()


def test_unwritable_bundle_is_one_clear_error(tmp_path):
    (tmp_path / "file").write_text("not a folder")
    with pytest.raises(CliError, match="cannot write"):    # any lab: the smallest audit is potential's
        write_student_bundle(load_lab("potential"), tmp_path / "file" / "out.zip")


class _Respelt(ast.NodeTransformer):
    """Another name for the function and for every argument and local: the same behaviour."""

    def __init__(self, names):
        self.names = names

    def visit_Name(self, node):
        node.id = self.names.get(node.id, node.id)
        return node

    def visit_arg(self, node):
        node.arg = self.names.get(node.arg, node.arg)
        return node


def respelt_copy(reference_file, function, new_name):
    """The reference function's code under new names, without its comments and markers."""
    tree = ast.parse(reference_file.read_text())
    node = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == function)
    local = {n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
    local |= {a.arg for a in node.args.args}
    node = _Respelt({name: f"v_{i}" for i, name in enumerate(sorted(local))}).visit(node)
    node.name = new_name
    return "\n\nimport numpy as np\n\n\n" + ast.unparse(node) + "\n"


def test_behaviour_audit_refuses_a_renamed_copy_of_a_reference_function(tmp_path):
    lab = load_lab("ik")
    entries = bundle_entries(lab)
    scenarios = "ik/robograde/assignments/ik/scenarios.py"
    entries[scenarios] += respelt_copy(lab.reference_file, "forward_kinematics", "tool_point").encode()
    assert audit(entries, lab) == []          # no copied line: the text audit cannot see it
    found = reproductions(lab, entries, reference_samples(lab))
    assert any(f.startswith("robograde_labs.ik.scenarios.tool_point computes forward_kinematics") for f in found), found
    with pytest.raises(BundleError, match="tool_point computes forward_kinematics"):
        write_bundle(lab, tmp_path / "ik.zip", entries=entries)
    assert not (tmp_path / "ik.zip").exists()


@pytest.mark.parametrize("lab_name", all_lab_names())
def test_every_labs_bundle_ships_no_function_that_computes_an_answer(lab_name, tmp_path, request):
    if lab_name == LAB:       # the module's bundle, written (and so audited) by the fixture
        names = request.getfixturevalue("bundle")[1]
    else:
        write_bundle(load_lab(lab_name), tmp_path / f"{lab_name}.zip")    # refused (BundleError) if one does
        with zipfile.ZipFile(tmp_path / f"{lab_name}.zip") as archive:
            names = archive.namelist()
    assert not any(Path(n).name in ("hidden.py", "oracle.py") for n in names)
