"""DrawingAside: a check's pictures drawn in processes forked from the grader (real forks,
real matplotlib), the same bytes and the same failures as drawn in the grader itself."""
import dataclasses
import functools
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from autograder.grade.drawing import DrawingAside
from autograder.grade.pipeline import grade_submission
from autograder.lab import plots
from autograder.lab.discovery import load_lab

pytestmark = pytest.mark.skipif(not DrawingAside.available(), reason="os.fork and sched_getaffinity only")
ROOT = Path(__file__).resolve().parent.parent


def line_figure(points, pid_file):
    """A figure of `points` that writes the pid of the process drawing it to pid_file."""
    Path(pid_file).write_text(str(os.getpid()))
    figure, axes = plots.new_figure()
    axes.plot(points[:, 0], points[:, 1])
    axes.set(title="a line", xlabel="x (m)", ylabel="y (m)")
    return figure


def broken_figure(pid_file):
    Path(pid_file).write_text(str(os.getpid()))
    raise ValueError("this figure cannot be drawn")


def drawer_pid(pid_file):
    return int(Path(pid_file).read_text())


@pytest.fixture(autouse=True)
def empty_cache():
    plots.PICTURES.clear()
    yield
    plots.PICTURES.clear()


def test_a_picture_drawn_aside_is_the_one_drawn_here(tmp_path):
    pid_file = tmp_path / "pid"
    picture = functools.partial(line_figure, np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 1.5]]), str(pid_file))
    with DrawingAside() as aside:
        aside.start([picture])
        drawn_aside = aside.png(picture)
        assert drawer_pid(pid_file) != os.getpid()
    assert plots.PICTURES.has(plots.PictureCache.key("png", picture))   # kept: not drawn twice
    plots.PICTURES.clear()
    assert drawn_aside == plots.picture_png(picture)
    assert drawer_pid(pid_file) == os.getpid()


def test_a_figure_that_fails_aside_fails_here_as_it_would_without(tmp_path):
    pid_file = tmp_path / "pid"
    picture = functools.partial(broken_figure, str(pid_file))
    with DrawingAside() as aside:
        aside.start([picture])
        with pytest.raises(ValueError, match="cannot be drawn"):
            aside.png(picture)
    assert drawer_pid(pid_file) == os.getpid()


def test_nothing_forks_while_the_grader_runs_another_thread(tmp_path):
    pid_file = tmp_path / "pid"
    picture = functools.partial(line_figure, np.array([[0.0, 0.0], [1.0, 1.0]]), str(pid_file))
    release = threading.Event()
    busy = threading.Thread(target=release.wait, daemon=True)
    busy.start()
    try:
        with DrawingAside() as aside:
            aside.start([picture])
            assert aside.png(picture).startswith(b"\x89PNG")
    finally:
        release.set()
        busy.join()
    assert drawer_pid(pid_file) == os.getpid()


def test_a_check_grades_the_same_with_its_pictures_drawn_aside():
    lab = load_lab("ik")
    only = {"forward_kinematics_matches_pybullet", "gradient_descent_best_effort"}
    here = grade_submission(lab, ROOT / "examples" / "ik" / "partly_wrong", include_hidden=False, only=only)
    plots.PICTURES.clear()
    with DrawingAside() as aside:
        aside_result = grade_submission(lab, ROOT / "examples" / "ik" / "partly_wrong", include_hidden=False,
                                        only=only, aside=aside)
    timeless = lambda result: [dataclasses.replace(e, seconds=0.0) for e in result.scenarios]
    assert timeless(aside_result) == timeless(here)
    assert all(entry.plots for entry in here.scenarios)


PICTURE_LAB = {
    "lab.toml": 'title = "Drawing"\nmodule = "adder"\nfunctions = ["add"]\n',
    "scenarios.py": '''
import os
from functools import partial
from pathlib import Path

from autograder.lab import plots
from autograder.lab.scenario import Verdict, expect_scalar, scenario


def sum_figure(got, pid_file):
    Path(pid_file).write_text(f"{os.getpid()} {os.getppid()}")
    figure, axes = plots.new_figure()
    axes.bar(["yours", "expected"], [got, 3.0])
    axes.set(title="add(1, 2)", xlabel="answer", ylabel="value (1)")
    return figure


@scenario(points=2)
def adds(ctx):
    """add(1, 2) returns 3"""
    got = expect_scalar(ctx.student.add(1, 2), "add")
    return Verdict(float(got == 3), f"add(1, 2) = {got}",
                   figures=[partial(sum_figure, got, os.environ["PID_FILE"])])
''',
}


def test_check_draws_its_pictures_in_a_child_of_the_grader(tmp_path):
    for name, text in PICTURE_LAB.items():
        (tmp_path / "assignments" / "drawing" / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "assignments" / "drawing" / name).write_text(text)
    (tmp_path / "me").mkdir()
    (tmp_path / "me" / "adder.py").write_text("def add(a, b):\n    return a + b\n")
    pid_file = tmp_path / "pid"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "ROBOGRADE_ASSIGNMENTS": str(tmp_path / "assignments"),
           "PID_FILE": str(pid_file)}
    process = subprocess.Popen([sys.executable, "-m", "autograder.cli", "check", "drawing", str(tmp_path / "me")],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    stdout, stderr = process.communicate(timeout=300)
    assert process.returncode == 0, stderr
    assert "adds" in stdout and "2/2" in stdout
    drawer, its_parent = map(int, pid_file.read_text().split())
    assert its_parent == process.pid != drawer     # forked from the grader, not the grader itself
    report = (tmp_path / "me" / "feedback" / "drawing" / "report.html").read_text()
    assert report.count("data:image/png;base64,") == 1


def test_a_check_that_ends_at_once_exits_cleanly():
    """The aside's matplotlib thread is done once it is closed: a daemon thread still drawing
    while the interpreter finalizes aborts the process (a check of a lab without pictures)."""
    script = ("from autograder.grade.drawing import DrawingAside\n"
              "with DrawingAside() as aside:\n"
              "    pass\n"
              "import threading\n"
              "print(sorted(t.name for t in threading.enumerate()))\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "['MainThread']"
