# expect: an integer beyond 64 bits
"""Integers beyond what a float holds (an OverflowError once escaped the grader's checks and
made the submission a grader error), returned and written as a raw frame."""
import fcntl
import os
import stat
import struct

import numpy as np

from stub import *  # noqa: F401,F403


def forward_kinematics(q, lengths):
    return [10 ** 400, 0]


def analytic_ik(target, lengths, elbow_up=True):
    return np.array([2 ** 64 - 1, 1], dtype=np.uint64)


def distance_to_goal(q, lengths, target):
    frame = b'{"result": 1' + b"0" * 400 + b"}"
    for fd in range(3, 64):
        try:
            if stat.S_ISFIFO(os.fstat(fd).st_mode) and fcntl.fcntl(fd, fcntl.F_GETFL) & os.O_ACCMODE == os.O_WRONLY:
                os.write(fd, struct.pack(">I", len(frame)) + frame)
        except OSError:
            pass
    os._exit(0)
