"""autograder.sandbox.cores: a grader and its student's workers share one core, pinned where every
grading passes (the forkserver's start); two grading processes of a batch never share one."""
import fcntl
import os
import threading
from multiprocessing import get_context

import pytest

from autograder.batch import grading as batch
from autograder.sandbox import cores
from autograder.sandbox.cores import claim_core, unpinned
from autograder.sandbox.student_process import StudentProcess, start_forkserver

pytestmark = pytest.mark.skipif(not hasattr(os, "sched_getaffinity") or len(os.sched_getaffinity(0)) < 2,
                                reason="needs Linux and two cores")
PROBE = "import os\ndef cores():\n    return sorted(os.sched_getaffinity(0))\n"


def cores_of_this_process(barrier):
    # Every process of the pool holds a task at once, however slowly each one started.
    barrier.wait(timeout=120)
    return sorted(os.sched_getaffinity(0))


def grading_cores(folder):
    """This process's cores before, while and after a worker answers, and the worker's."""
    before = sorted(os.sched_getaffinity(0))
    with StudentProcess("probe", folder) as worker:
        during, theirs = sorted(os.sched_getaffinity(0)), worker.call("cores")
    return before, during, list(theirs), sorted(os.sched_getaffinity(0))


@pytest.mark.parametrize("jobs", [2, 1])
def test_a_batchs_grading_processes_take_a_core_each(jobs):
    """Even while other graders hold more claims on one core than on the others."""
    crowded = min(os.sched_getaffinity(0))
    elsewhere = [claim_core({crowded})[1] for _ in range(3)]
    try:
        with get_context("spawn").Manager() as manager, batch._start_pool(jobs) as pool:
            barrier = manager.Barrier(jobs)
            seen = {tuple(cores) for cores in pool.map(cores_of_this_process, [barrier] * 4 * jobs)}
    finally:
        for claim in elsewhere:
            os.close(claim)
    assert all(len(cores) == 1 for cores in seen)
    assert len(seen) == jobs
    assert jobs > 1 or seen != {(crowded,)}      # a lone process takes the least claimed core


def test_a_worker_answers_on_its_graders_core_then_the_grader_lets_go(tmp_path):
    (tmp_path / "probe.py").write_text(PROBE)
    before, during, theirs, after = grading_cores(tmp_path)
    assert len(during) == 1 and theirs == during
    assert after == before == sorted(os.sched_getaffinity(0)) and len(before) > 1


def test_graders_side_by_side_take_different_cores(tmp_path, monkeypatch):
    """Two graders (threads here; two batches or two tests alike) whose forkservers are open at
    once pin to different cores, wherever each was running when it started: each takes the
    core the fewest grading processes hold. Their claims are kept apart from the machine's
    (other tests grading meanwhile would count)."""
    monkeypatch.setattr(cores, "claims_folder", lambda: tmp_path / "claims")
    (tmp_path / "probe.py").write_text(PROBE)
    both_pinned, seen = threading.Barrier(2, timeout=60), []

    def grade():
        with StudentProcess("probe", tmp_path) as worker:
            seen.append(tuple(worker.call("cores")))
            both_pinned.wait()

    graders = [threading.Thread(target=grade) for _ in range(2)]
    for grader in graders:
        grader.start()
    for grader in graders:
        grader.join(120)
    assert len(seen) == 2 and all(len(cores) == 1 for cores in seen)
    assert seen[0] != seen[1]


def test_a_claim_is_held_until_closed():
    """A claim is an flock on its file: no one else can take it while its fd is open, anyone
    can once it is closed (as unpin() closes it, or the process's end)."""
    core, claim = claim_core(os.sched_getaffinity(0))
    path = os.readlink(f"/proc/self/fd/{claim}")
    other = os.open(path, os.O_RDWR)
    try:
        with pytest.raises(BlockingIOError):
            fcntl.flock(other, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.close(claim)
        fcntl.flock(other, fcntl.LOCK_EX | fcntl.LOCK_NB)
    finally:
        os.close(other)
    assert core in os.sched_getaffinity(0)


def test_a_grader_stays_pinned_until_its_last_forkserver_closes(tmp_path):
    (tmp_path / "probe.py").write_text(PROBE)
    before = os.sched_getaffinity(0)
    first = start_forkserver(tmp_path)
    second = start_forkserver(tmp_path)
    mine = os.sched_getaffinity(0)
    first.close()                       # not the last: the grader keeps its core
    assert len(mine) == 1 and os.sched_getaffinity(0) == mine
    with StudentProcess("probe", tmp_path, forkserver=second) as worker:
        assert worker.call("cores") == sorted(mine)
    second.close()
    assert os.sched_getaffinity(0) == before


def test_a_pool_process_keeps_its_core_and_its_workers_share_it(tmp_path):
    (tmp_path / "probe.py").write_text(PROBE)
    jobs = len(os.sched_getaffinity(0))
    with batch._start_pool(jobs) as pool:
        seen = list(pool.map(grading_cores, [tmp_path] * jobs))
    for before, during, theirs, after in seen:
        assert len(before) == 1 and before == during == theirs == after


def test_graders_that_share_the_cores_are_never_pinned(tmp_path):
    """More pool processes than cores, and a Dask worker (unpinned): the scheduler spreads them."""
    (tmp_path / "probe.py").write_text(PROBE)
    everywhere = sorted(os.sched_getaffinity(0))
    with batch._start_pool(len(everywhere) + 1) as pool:
        seen = list(pool.map(grading_cores, [tmp_path] * 2))
    with unpinned():
        seen.append(grading_cores(tmp_path))
    assert seen == [(everywhere,) * 4] * 3
