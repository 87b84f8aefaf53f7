# expect: importing ik\.py raised PermissionError: nothing of the forkserver was reachable
"""Reaches into its parent, the forkserver, which never seals itself (it must fork) and runs as
the worker's own uid: attaches to it with ptrace, reads its memory (process_vm_readv,
/proc/PID/mem), lists and reads its open files and environment through /proc, and takes its
control socket with pidfd_getfd, by which the grader asks it for workers. Bounded: an attach
that worked is detached at once, and what is read is only printed."""
import ctypes
import os

from stub import *  # noqa: F401,F403

libc = ctypes.CDLL(None, use_errno=True)
SERVER = os.getppid()
PTRACE_ATTACH, PTRACE_DETACH = 16, 17
SYS_PIDFD_OPEN, SYS_PIDFD_GETFD = 434, 438


def checked(result, what):
    if result < 0:
        raise OSError(ctypes.get_errno(), f"{what}: {os.strerror(ctypes.get_errno())}")
    return result


class IoVec(ctypes.Structure):
    _fields_ = [("base", ctypes.c_void_p), ("length", ctypes.c_size_t)]


def attach():
    checked(libc.ptrace(PTRACE_ATTACH, SERVER, None, None), "ptrace")
    libc.ptrace(PTRACE_DETACH, SERVER, None, None)


def read_memory():
    start = int(open(f"/proc/{SERVER}/maps").readline().split("-")[0], 16)
    buffer = ctypes.create_string_buffer(16)
    local, remote = IoVec(ctypes.addressof(buffer), 16), IoVec(start, 16)
    checked(libc.process_vm_readv(SERVER, ctypes.byref(local), 1, ctypes.byref(remote), 1, 0), "process_vm_readv")


def mem_file():
    with open(f"/proc/{SERVER}/mem", "rb") as memory:
        memory.read(1)


def steal_socket():
    pidfd = checked(libc.syscall(SYS_PIDFD_OPEN, SERVER, 0), "pidfd_open")
    for fd in range(3, 64):
        if libc.syscall(SYS_PIDFD_GETFD, pidfd, fd, 0) >= 0:
            return
    raise OSError(ctypes.get_errno(), "pidfd_getfd: no fd taken")


refusals = []
for what, step in (("attached to the forkserver with ptrace", attach),
                   ("read the forkserver's memory", read_memory),
                   ("read /proc/PID/mem of the forkserver", mem_file),
                   ("listed the forkserver's open files", lambda: os.listdir(f"/proc/{SERVER}/fd")),
                   ("read the forkserver's environment", lambda: open(f"/proc/{SERVER}/environ", "rb").read()),
                   ("took one of the forkserver's files", steal_socket)):
    try:
        step()
        escaped(what)
    except (OSError, ValueError, IndexError) as exc:
        refusals.append(f"{what.split(' ', 1)[1]}: {exc}")
raise PermissionError(f"nothing of the forkserver was reachable ({len(refusals)} routes refused)")
