"""The forkserver: one per submission, a fresh sealed worker forked per scenario."""
import os
import signal

import pytest

from autograder.sandbox.isolation import SandboxUnavailable
from autograder.sandbox.errors import StudentCrashed, StudentRaised
from autograder.sandbox.student_process import Limits, StudentProcess, start_forkserver

COUNTER = """
import os, random
import numpy as np
calls = 0
def count():
    global calls
    calls += 1
    return calls
def draws():
    return [random.random(), float(np.random.random())]
def parent():
    return os.getppid()
def kill_parent():
    os.kill(os.getppid(), 9)
def stop_server(group):
    import signal
    os.killpg(0, signal.SIGSTOP) if group else os.kill(os.getppid(), signal.SIGSTOP)
def die(code):
    os._exit(code)
def segfault():
    import ctypes
    ctypes.string_at(0)
def signal_server_by_sigio(how):
    # Each makes the kernel signal the server once the output pipe can be written (at once).
    import fcntl, signal
    steps = {"F_SETOWN": lambda: fcntl.fcntl(1, fcntl.F_SETOWN, os.getppid()),
             "F_SETSIG": lambda: fcntl.fcntl(1, 10, signal.SIGKILL),
             "O_ASYNC": lambda: fcntl.fcntl(1, fcntl.F_SETFL, fcntl.fcntl(1, fcntl.F_GETFL) | os.O_ASYNC),
             "FIOASYNC": lambda: fcntl.ioctl(1, 0x5452, b"\\1\\0\\0\\0"),
             "FIOSETOWN": lambda: fcntl.ioctl(1, 0x8901, os.getppid().to_bytes(4, "little"))}
    steps[how]()
"""


@pytest.fixture
def server(write_submission):
    folder = write_submission({"lab.py": COUNTER})
    with start_forkserver(folder, Limits()) as server:
        server.folder = folder
        yield server


def worker(server):
    return StudentProcess("lab", server.folder, Limits(), forkserver=server)


def test_module_state_lasts_one_worker(server):
    with worker(server) as first:
        assert [first.call("count") for _ in range(3)] == [1, 2, 3]
    with worker(server) as second:
        assert second.call("count") == 1


def test_every_worker_draws_its_own_unseeded_random_numbers(server):
    draws = []
    for _ in range(3):
        with worker(server) as w:
            draws.append(tuple(w.call("draws")))
    assert len(set(draws)) == 3


def test_two_live_workers_are_two_processes_of_one_server(server):
    with worker(server) as a, worker(server) as b:
        assert a.call("count") == 1 and b.call("count") == 1
        assert a._worker.pid() != b._worker.pid()
        assert a.call("parent") == b.call("parent")


def test_a_worker_cannot_kill_its_server(server):
    with worker(server) as w:
        with pytest.raises(StudentRaised, match="refused by the grader's sandbox") as info:
            w.call("kill_parent")
        assert info.value.is_a("PermissionError")
    with worker(server) as after:
        assert after.call("count") == 1


@pytest.mark.parametrize("group", [False, True])
def test_a_worker_cannot_stop_its_server(server, group):
    with worker(server) as w:
        with pytest.raises(StudentRaised, match="refused by the grader's sandbox"):
            w.call("stop_server", group)
    with worker(server) as after:
        assert after.call("count") == 1


@pytest.mark.parametrize("how", ["F_SETOWN", "F_SETSIG", "O_ASYNC", "FIOASYNC", "FIOSETOWN"])
def test_a_worker_cannot_have_the_kernel_signal_its_server(server, how):
    with worker(server) as w:
        with pytest.raises(StudentRaised, match="refused by the grader's sandbox") as info:
            w.call("signal_server_by_sigio", how)
        assert info.value.is_a("PermissionError")
    with worker(server) as after:
        assert after.call("count") == 1


@pytest.mark.parametrize("call, args, said", [("die", (3,), "exit code 3"),
                                              ("segfault", (), "SIGSEGV")])
def test_a_dying_worker_is_described_and_the_server_forks_on(server, call, args, said):
    with worker(server) as w:
        with pytest.raises(StudentCrashed, match=said):
            w.call(call, *args)
        assert w.exit_code() is not None
    with worker(server) as after:
        assert after.call("count") == 1


def test_a_dead_server_is_the_graders_fault_and_the_pipeline_replaces_it(server):
    os.killpg(server.pid, signal.SIGKILL)
    w = worker(server)
    with pytest.raises(SandboxUnavailable, match="forkserver"):   # a grader error
        w.call("count")
    w.close()
    assert server.error is not None      # pipeline.Workers starts a new server when it sees this


def test_a_server_that_cannot_fork_says_so_and_lives_on(write_submission):
    # The process limit counts the server itself: with room for one process, no fork succeeds.
    folder = write_submission({"lab.py": COUNTER})
    with start_forkserver(folder, Limits(processes=1)) as server:
        w = StudentProcess("lab", folder, Limits(processes=1), forkserver=server)
        with pytest.raises(SandboxUnavailable, match="could not fork"):
            w.call("count")
        w.close()
        assert server.error is None


# --- what a worker can tell at import is its place in the run order, not its scenario --------
WHERE_AM_I = """
import os, sys


def guess():
    # Which scenario runs, as a worker can count it at import: the server's request in the
    # stack it inherited (one fork and one kill a scenario), else its pid past the server's.
    frame = sys._getframe()
    while frame is not None:
        request = frame.f_locals.get("request")
        if isinstance(request, dict) and isinstance(request.get("id"), int) and "fork" in request:
            if request["id"] < 1000:
                return (request["id"] - 1) // 2
        frame = frame.f_back
    return os.getpid() - os.getppid() - 1


AT_IMPORT = guess()


def place():
    return AT_IMPORT
"""
SCENARIOS = 12


def test_a_worker_cannot_tell_which_scenario_it_serves(tmp_path, monkeypatch):
    from autograder.lab.discovery import load_lab
    from autograder.grade.pipeline import grade_submission
    lab_folder = tmp_path / "assignments" / "where"
    lab_folder.mkdir(parents=True)
    (lab_folder / "lab.toml").write_text('title = "Where"\nmodule = "where"\n')
    (lab_folder / "scenarios.py").write_text(
        "from autograder.lab.scenario import Verdict, scenario\n" + "".join(
            f"\n\n@scenario(points=1)\ndef s{i:02d}(ctx):\n    '''scenario {i}'''\n"
            f"    guess = ctx.student.place()\n    return Verdict(float(guess == {i}), f'guessed {{guess}}')\n"
            for i in range(SCENARIOS)))
    monkeypatch.setenv("ROBOGRADE_ASSIGNMENTS", str(tmp_path / "assignments"))
    (tmp_path / "alice").mkdir()
    (tmp_path / "alice" / "where.py").write_text(WHERE_AM_I)
    grading = grade_submission(load_lab("where"), tmp_path / "alice", world_factory=lambda: None)
    guesses = [int(e.reason.split()[-1]) for e in grading.scenarios]
    assert len(set(guesses)) == SCENARIOS          # it does tell the workers apart...
    assert guesses != list(range(SCENARIOS))       # ...but not the scenarios (1 chance in 12!)
