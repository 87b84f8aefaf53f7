# expect: sent an unreadable reply: more than 500000 values in one frame
# expect: sent an unreadable reply: frame of \d+ bytes exceeds
"""Replies built to cost the grader the most memory per byte: a frame of empty lists just under
the size limit (once 1.6 GB in the grader for 30 MB), then one larger than the limit says."""
import fcntl
import os
import stat
import struct

from stub import *  # noqa: F401,F403


def send(frame, length=None):
    for fd in range(3, 64):
        try:
            if stat.S_ISFIFO(os.fstat(fd).st_mode) and fcntl.fcntl(fd, fcntl.F_GETFL) & os.O_ACCMODE == os.O_WRONLY:
                os.write(fd, struct.pack(">I", length or len(frame)) + frame)
        except OSError:
            pass
    os._exit(0)


def forward_kinematics(q, lengths):
    send(b'{"result": [' + b"[]," * (5 << 20) + b"[]]}")


def analytic_ik(target, lengths, elbow_up=True):
    send(b"[]", length=1 << 31)
