"""autograder.sandbox.cores: a grading process and its student's workers share one core; two grading
processes of a batch never share one."""
import os
from multiprocessing import get_context

import pytest

from autograder.batch import grading as batch
from autograder.sandbox.cores import one_core
from autograder.sandbox.student_process import StudentProcess

pytestmark = pytest.mark.skipif(not hasattr(os, "sched_getaffinity") or len(os.sched_getaffinity(0)) < 2,
                                reason="needs Linux and two cores")


def cores_of_this_process(barrier):
    # Every process of the pool holds a task at once, however slowly each one started.
    barrier.wait(timeout=120)
    return sorted(os.sched_getaffinity(0))


@pytest.mark.parametrize("jobs", [2, 1])
def test_a_batchs_grading_processes_take_a_core_each(jobs):
    with get_context("spawn").Manager() as manager, batch._start_pool(jobs) as pool:
        barrier = manager.Barrier(jobs)
        seen = {tuple(cores) for cores in pool.map(cores_of_this_process, [barrier] * 4 * jobs)}
    assert all(len(cores) == 1 for cores in seen)
    assert len(seen) == jobs


def test_one_core_pins_this_process_and_its_workers_then_lets_go(tmp_path):
    before = os.sched_getaffinity(0)
    (tmp_path / "probe.py").write_text("import os\ndef cores():\n    return sorted(os.sched_getaffinity(0))\n")
    with one_core():
        mine = os.sched_getaffinity(0)
        with StudentProcess("probe", str(tmp_path)) as worker:
            theirs = worker.call("cores")
    assert len(mine) == 1 and list(theirs) == sorted(mine)
    assert os.sched_getaffinity(0) == before
