"""A real package: the wheel, and the students' bundle installed with plain `pip install`
(not editable) into fresh venvs, find their labs and run `robograde check`.

The venvs are new (the system interpreter's `venv`). The locked third-party dependencies are
the project venv's own files, hard-linked in (what `pip install -r requirements/student.txt`
would unpack, without downloading 600 MB per test), so the engine under test is the installed
copy alone, and a jailed worker finds numpy inside the venv it is given."""
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path

import pytest

from autograder.lab.discovery import load_lab
from autograder.release.bundle import write_bundle

ROOT = Path(__file__).resolve().parent.parent
LAB = "ik"
SYSTEM_PYTHON = "/usr/bin/python3" if Path("/usr/bin/python3").exists() else sys.executable
pytestmark = pytest.mark.xdist_group("packaging")


def fresh_venv(folder):
    """A new venv holding the project venv's third-party packages (hard links: same files, no
    copy), and neither the project's engine nor its editable-install hooks."""
    subprocess.run([SYSTEM_PYTHON, "-m", "venv", str(folder)], check=True, timeout=300)
    python = folder / "bin" / "python"
    purelib = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    ours = shutil.ignore_patterns("__editable__*", "robograde-*", "pip", "pip-*", "setuptools", "setuptools-*",
                                  "_distutils_hack", "distutils-precedence.pth", "__pycache__")
    shutil.copytree(sysconfig.get_paths()["purelib"], purelib, ignore=ours, copy_function=os.link,
                    dirs_exist_ok=True, symlinks=True)
    return python


def pip_install(python, *args, cwd=None):
    run = subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                          "--no-deps", *args], cwd=cwd, capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]


def robograde(venv_python, *args, cwd):
    env = {k: v for k, v in os.environ.items() if k not in ("ROBOGRADE_ASSIGNMENTS", "PYTHONPATH")}
    return subprocess.run([str(venv_python.parent / "robograde"), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def workspace():
    # Readable by the jail's uids (pytest's tmp folders are mode 700), as a student's home is to them.
    with tempfile.TemporaryDirectory(prefix="robograde-packaging-") as name:
        folder = Path(name)
        folder.chmod(0o755)
        yield folder


# Slow: a third full install (the bundle's below and Gradescope's engine in test_gradescope stay
# in make test); make test-slow and CI build and install the wheel.
@pytest.mark.slow
def test_the_wheel_installs_and_says_where_labs_are_looked_up(workspace):
    wheels = workspace / "wheels"
    build = subprocess.run([sys.executable, "-m", "build", "--sdist", "--wheel", "--outdir", str(wheels), str(ROOT)],
                           capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stderr[-3000:]
    wheel, = wheels.glob("robograde-*.whl")
    assert len(list(wheels.glob("robograde-*.tar.gz"))) == 1
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
    assert "autograder/report/templates/report.html" in names and "sim/world.py" in names
    assert not [n for n in names if n.startswith(("assignments/", "reference/", "tests/"))]
    python = fresh_venv(workspace / "wheel-venv")
    pip_install(python, str(wheel))
    empty = workspace / "elsewhere"
    empty.mkdir()
    lost = robograde(python, "check", LAB, cwd=empty)
    assert lost.returncode == 2
    assert "no labs found" in lost.stderr and "--labs" in lost.stderr and len(lost.stderr.splitlines()) == 1
    named = robograde(python, "labs", "--labs", str(ROOT / "assignments"), cwd=empty)
    assert named.returncode == 0 and any(line.startswith(f"{LAB} ") for line in named.stdout.splitlines())


def test_the_bundle_installs_without_e_and_checks_from_its_folders(workspace):
    lab = load_lab(LAB)
    write_bundle(lab, workspace / f"{LAB}.zip", secret="0123456789abcdef" * 4)
    with zipfile.ZipFile(workspace / f"{LAB}.zip") as archive:
        archive.extractall(workspace / "bundle")
    top = workspace / "bundle" / LAB
    subprocess.run(["chmod", "-R", "a+rX", str(workspace / "bundle")], check=True)
    assert (top / "environment.yml").is_file() and (top / "Dockerfile").is_file()
    assert "pip install --no-deps ./robograde" in (top / "README.md").read_text()
    python = fresh_venv(workspace / "bundle-venv")
    pip_install(python, "./robograde", cwd=top)
    installed = subprocess.run([str(python), "-c", "import autograder; print(autograder.__file__)"],
                               cwd=workspace, capture_output=True, text=True, check=True).stdout
    assert "site-packages" in installed          # a copy, not the bundle's folder
    public = lab.points(include_hidden=False)
    template = robograde(python, "check", LAB, LAB, cwd=top)            # from the bundle's folder
    assert template.returncode == 0, template.stderr
    assert f"public checks: 0/{public:g} (failed)" in template.stdout
    assert all(s.name in template.stdout for s in lab.public_scenarios)
    shutil.copy(lab.reference_file, top / LAB / f"{lab.module}.py")       # a right answer, checked
    right = robograde(python, "check", LAB, ".", cwd=top / LAB)           # from the student's folder
    assert right.returncode == 0, right.stderr
    assert f"public checks: {public:g}/{public:g} (graded)" in right.stdout, right.stdout + right.stderr
    assert (top / LAB / "feedback" / LAB / "report.html").is_file()


def setup_sh_on(tmp_path, machine, pythons):
    """Gradescope's setup.sh run on a stand-in image: PATH holds only the tools it calls, the
    `pythons` named (each a real interpreter of that version or a script that is none), and an
    apt-get that installs nothing."""
    from types import SimpleNamespace
    from autograder.platforms import gradescope
    bin_ = tmp_path / "bin"
    bin_.mkdir()
    for tool in ("bash", "grep", "dirname", "basename", "cat", "ldconfig", "env"):
        found = next((Path(d) / tool for d in ("/usr/bin", "/bin", "/usr/sbin", "/sbin") if (Path(d) / tool).exists()))
        (bin_ / tool).symlink_to(found)
    (bin_ / "uname").write_text(f"#!/bin/bash\necho {machine}\n")
    (bin_ / "apt-get").write_text("#!/bin/bash\nexit 0\n")
    for name, version in pythons.items():
        (bin_ / name).write_text(f"#!/bin/bash\n[ \"$1\" = -c ] && exit {0 if version in ('3.10', '3.11') else 1}\n"
                                 f"echo Python {version}\n")
    for path in bin_.iterdir():
        if not path.is_symlink():
            path.chmod(0o755)
    script = tmp_path / "setup.sh"
    script.write_text(gradescope.render_script("setup.sh", SimpleNamespace(name=LAB)))
    return subprocess.run([str(bin_ / "bash"), str(script)], env={"PATH": str(bin_), "ROBOGRADE_VENV": str(tmp_path / "venv")},
                          capture_output=True, text=True, timeout=60)


def test_setup_sh_without_a_python_that_has_pybullet_wheels_stops_in_one_line(tmp_path):
    run = setup_sh_on(tmp_path, "x86_64", {"python3": "3.13", "python3.12": "3.12"})
    assert run.returncode == 1
    assert run.stderr.strip().splitlines() == [
        "setup.sh: no Python 3.10 or 3.11 here (PyPI's pybullet wheels need one): pick Gradescope's Ubuntu 22.04 base image"]
    assert not (tmp_path / "venv").exists()          # nothing was built, nothing compiled


def test_setup_sh_on_a_machine_without_pybullet_wheels_stops_in_one_line(tmp_path):
    run = setup_sh_on(tmp_path, "aarch64", {"python3": "3.11"})
    assert run.returncode == 1 and run.stderr.startswith("setup.sh: pybullet has wheels for x86_64 only")
