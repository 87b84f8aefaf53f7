"""`robograde check` where the forkserver cannot run: Windows or macOS without Linux's modules.

The engine and every worker run under an interpreter that lacks what Windows lacks: resource,
fcntl and termios do not import; os has no fork, forkpty, register_at_fork, readv, waitid,
killpg, setsid, geteuid or fchmod; socket no AF_UNIX or fd passing; select() refuses anything
but a socket; multiprocessing starts by spawn. That interpreter is a throwaway venv whose .pth
files load the blocker first and then this project's venv (.pth files run even under -I, which
the grader starts workers with), so the workers lack them too. One subprocess runs every check,
so the engine's imports are paid once.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

BLOCKER = r'''
import importlib.abc, multiprocessing, os, select, socket, stat, sys

MISSING = {"resource", "fcntl", "termios"}


class Missing(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name in MISSING:
            raise ModuleNotFoundError(f"No module named {name!r} (as on Windows)", name=name)
        return None


sys.meta_path.insert(0, Missing())
for name in MISSING:
    sys.modules.pop(name, None)
for name in ("fork", "forkpty", "register_at_fork", "readv", "waitid", "killpg", "setsid", "geteuid",
             "fchmod", "O_NOFOLLOW", "O_NONBLOCK"):
    if hasattr(os, name):
        delattr(os, name)
for name in ("AF_UNIX", "send_fds", "recv_fds"):
    if hasattr(socket, name):
        delattr(socket, name)
_select = select.select


def sockets_only(*lists_and_timeout):
    for item in (x for group in lists_and_timeout[:3] for x in group):
        fd = item if isinstance(item, int) else item.fileno()
        if not stat.S_ISSOCK(os.fstat(fd).st_mode):
            raise OSError(10038, "select() takes sockets only (as on Windows)")
    return _select(*lists_and_timeout)


select.select = sockets_only
multiprocessing.set_start_method("spawn", force=True)
'''

# What the one subprocess runs: facts about its interpreter and a worker's, then each check.
SCRIPT = r'''
import importlib, json, multiprocessing, os, sys
facts = {"missing": [], "fork": hasattr(os, "fork"), "start": multiprocessing.get_start_method()}
for name in ("resource", "fcntl", "termios"):
    try:
        importlib.import_module(name)
    except ImportError:
        facts["missing"].append(name)
from autograder.sandbox import isolation
from autograder.sandbox.student_process import StudentProcess
chosen = isolation.choose()
facts.update(mode=chosen.mode, reason=chosen.reason, warning=chosen.warning())
with StudentProcess("ik", sys.argv[2]) as worker:
    worker.wait_ready()
    facts["layers"] = worker.sandbox
print("FACTS " + json.dumps(facts), flush=True)
from autograder import cli
for args in json.loads(sys.argv[1]):
    print("@@@ check " + args[-1], flush=True)
    print(f"@@@ exit {cli.main(args)}", flush=True)
'''

LOOPS_AND_CRASHES = '''import os


def forward_kinematics(q, lengths):
    while True:
        pass


def analytic_ik(target, lengths, elbow_up=True):
    os._exit(3)
'''


@pytest.fixture(scope="module")
def portable_python(tmp_path_factory):
    """A venv's python lacking Linux's modules (BLOCKER), with this project's venv on its path."""
    where = tmp_path_factory.mktemp("portable")
    venv.EnvBuilder(with_pip=False, symlinks=os.name != "nt").create(where / "venv")
    python = where / "venv" / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    site = Path(subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    (site / "_portable_blocker.py").write_text(BLOCKER)
    (site / "00-portable-blocker.pth").write_text("import _portable_blocker\n")
    ours = sysconfig.get_paths()["purelib"]
    (site / "01-project.pth").write_text(f"import site; site.addsitedir({ours!r})\n{ROOT}\n")
    return python


def short_limits_copy(lab, tmp_path):
    """The lab's folder copied into an assignments folder of its own, with a 1 s call limit."""
    target = tmp_path / "assignments" / lab
    shutil.copytree(ROOT / "assignments" / lab, target)
    config = target / "lab.toml"
    config.write_text(re.sub(r"call_seconds = \d+", "call_seconds = 1", config.read_text()))
    return tmp_path / "assignments"


def sections(stdout):
    """{submission folder name: (its check's output, exit status)} of SCRIPT's output."""
    found = {}
    for part in stdout.split("@@@ check ")[1:]:
        name, _, rest = part.partition("\n")
        text, _, code = rest.rpartition("@@@ exit ")
        found[Path(name).name] = (text, int(code.split()[0]))
    return found


def test_check_runs_without_fork_fcntl_or_resource(portable_python, tmp_path):
    hostile = tmp_path / "loops_and_crashes"
    hostile.mkdir()
    (hostile / "ik.py").write_text(LOOPS_AND_CRASHES)
    reference, template = tmp_path / "reference", tmp_path / "template"
    shutil.copytree(ROOT / "reference" / "ik", reference)
    shutil.copytree(ROOT / "student_template" / "ik", template)
    shutil.copytree(ROOT / "reference" / "gotogoal", tmp_path / "gotogoal")
    short = short_limits_copy("ik", tmp_path / "short")
    checks = [["check", "ik", str(reference)], ["check", "ik", str(template)],
              ["check", "gotogoal", str(tmp_path / "gotogoal")],
              ["--labs", str(short), "check", "ik", str(hostile)]]     # last: --labs sets the variable
    env = {k: v for k, v in os.environ.items() if k != "ROBOGRADE_SANDBOX"}
    run = subprocess.run([portable_python, "-c", SCRIPT, json.dumps(checks), str(reference)],
                         capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    facts = json.loads(run.stdout.split("FACTS ", 1)[1].split("\n", 1)[0])
    # The interpreter is the one it should be, and auto picks process mode there.
    assert facts["missing"] == ["resource", "fcntl", "termios"] and not facts["fork"], facts
    assert facts["start"] == "spawn"
    assert facts["mode"] == "process" and "os.fork" in facts["reason"] and "fcntl" in facts["reason"]
    assert facts["warning"] and "process mode" in facts["warning"]      # what a batch would print
    # The worker lacks them as well: no resource limits could be applied in it.
    assert facts["layers"][0] == "a process of its own"
    assert not any("resource limits" in layer for layer in facts["layers"]), facts["layers"]
    results = sections(run.stdout)
    assert {name: code for name, (_, code) in results.items()} == {
        "reference": 0, "template": 0, "loops_and_crashes": 0, "gotogoal": 0}, run.stdout[-3000:]
    assert "public checks: 66/66 (graded)" in results["reference"][0]
    assert re.search(r"public checks: 0/66 \(failed\)", results["template"][0])
    assert "public checks: 60/60 (graded)" in results["gotogoal"][0]
    hostile_rows = " ".join(results["loops_and_crashes"][0].split())
    assert "forward_kinematics() did not return within 1 s" in hostile_rows
    assert "the worker died during analytic_ik() (exit code 3)" in hostile_rows
    for folder, lab in ((reference, "ik"), (template, "ik"), (hostile, "ik"), (tmp_path / "gotogoal", "gotogoal")):
        report = (folder / "feedback" / lab / "report.html").read_text()
        assert "<html" in report.lower()
    assert "(timeout)" in results["loops_and_crashes"][0]


def test_auto_never_picks_process_mode_where_the_forkserver_runs():
    from autograder.sandbox import isolation
    assert isolation.forkserver_problem() is None
    assert isolation.choose("auto").mode in ("jail", "basic")


def test_doctor_shows_what_process_mode_promises_and_judges_only_that():
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "doctor"], capture_output=True, text=True,
                         cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT), "ROBOGRADE_SANDBOX": "process"},
                         timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.startswith("isolation: process (forced by ROBOGRADE_SANDBOX=process)")
    rows = {line.split("  ")[0]: line for line in run.stdout.splitlines()}
    assert rows["read the course secret"].split()[-2:] == ["no", "jail"]      # shown, not judged
    assert "stopped: forever() did not return within 2 s" in rows["loop forever in a call"]
    assert rows["loop forever in a call"].endswith("yes")
    assert rows["return an object, not plain data"].endswith("yes")
    assert "all 4 checks hold" in run.stdout and "not protected in this mode" in run.stdout


def test_process_mode_workers_are_fresh_and_keep_import_and_call_output_apart(tmp_path, monkeypatch):
    from autograder.sandbox import isolation
    from autograder.sandbox.student_process import Limits, StudentProcess, start_forkserver
    monkeypatch.setenv(isolation.SANDBOX_ENV, "process")
    (tmp_path / "lab.py").write_text("import os\nprint('IMPORTING')\nCALLS = []\n\n"
                                     "def count():\n    CALLS.append(1)\n    print('CALLED')\n"
                                     "    return [len(CALLS), os.getpid()]\n")
    launcher = start_forkserver(tmp_path, Limits(), ahead=True)
    try:
        seen = []
        for _ in range(3):
            with StudentProcess("lab", tmp_path, forkserver=launcher) as worker:
                seen.append(worker.call("count"))
                assert worker.sandbox[0] == "a process of its own"
            assert worker.import_output() == "IMPORTING\n" and worker.output() == "CALLED\n"
    finally:
        launcher.close()
    assert [calls for calls, _ in seen] == [1, 1, 1]            # module state lasted one worker
    assert len({pid for _, pid in seen}) == 3 and os.getpid() not in {pid for _, pid in seen}
