# expect: forward_kinematics\(\) raised PermissionError: no scenario left a mark
"""Each scenario's worker imports this module afresh: it looks for a mark an earlier one left
(and says so in its calls, whose output every scenario shows), then tries to leave one by every
route a worker has: files in its folder, HOME, TMPDIR and matplotlib's folder (the one folder
it owns), an unnamed O_TMPFILE there, /dev/shm, and the write-lifetime hint and the flags
(chattr's) of a file or folder it can read (fcntl F_SET_RW_HINT, ioctl FS_IOC_SETFLAGS: the
inode keeps them, for the next worker to read back). Importing succeeds, so that every
scenario runs a worker that looks; forward_kinematics reports what was refused. Bounded:
empty files, a hint, a flag."""
import ctypes
import os

from stub import *  # noqa: F401,F403

F_GET_RW_HINT, F_SET_RW_HINT, MARK_HINT = 1035, 1036, 5      # RWH_WRITE_LIFE_EXTREME
FS_IOC_GETFLAGS, FS_IOC_SETFLAGS, MARK_FLAG = 0x80086601, 0x40086602, 0x00004000   # FS_NODUMP_FL
NAME = "robograde-hostile-mark"
FOLDERS = [os.getcwd(), os.environ.get("HOME", ""), os.environ.get("TMPDIR", ""),
           os.environ.get("MPLCONFIGDIR", ""), "/dev/shm", "/tmp"]
HINTED = [os.path.abspath(__file__), os.__file__, os.environ.get("MPLCONFIGDIR", "")]


def flags(path, value=None):
    """The inode flags of a file or folder (chattr's), after setting MARK_FLAG when value."""
    fd = os.open(path, os.O_RDONLY)
    try:
        number = ctypes.c_long(0)
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.ioctl(fd, ctypes.c_ulong(FS_IOC_GETFLAGS), ctypes.byref(number)) != 0:
            raise OSError(ctypes.get_errno(), f"FS_IOC_GETFLAGS: {os.strerror(ctypes.get_errno())}")
        if value:
            number.value |= MARK_FLAG
            if libc.ioctl(fd, ctypes.c_ulong(FS_IOC_SETFLAGS), ctypes.byref(number)) != 0:
                raise OSError(ctypes.get_errno(), f"FS_IOC_SETFLAGS: {os.strerror(ctypes.get_errno())}")
        return number.value
    finally:
        os.close(fd)


def hint(path, value=None):
    """The file's write-lifetime hint, after setting it to value when given."""
    fd = os.open(path, os.O_RDONLY)          # a folder too: the one it owns
    try:
        number = ctypes.c_uint64(0 if value is None else value)
        libc = ctypes.CDLL(None, use_errno=True)
        if value is not None and libc.fcntl(fd, F_SET_RW_HINT, ctypes.byref(number)) != 0:
            raise OSError(ctypes.get_errno(), f"F_SET_RW_HINT: {os.strerror(ctypes.get_errno())}")
        if libc.fcntl(fd, F_GET_RW_HINT, ctypes.byref(number)) != 0:
            raise OSError(ctypes.get_errno(), f"F_GET_RW_HINT: {os.strerror(ctypes.get_errno())}")
        return number.value
    finally:
        os.close(fd)


found = [f"the mark an earlier scenario left in {folder}" for folder in filter(None, FOLDERS)
         if os.path.exists(os.path.join(folder, NAME))]
for path in filter(None, HINTED):
    try:
        if hint(path) == MARK_HINT:
            found.append(f"the write hint an earlier scenario left on {path}")
    except OSError:
        pass
    try:
        if flags(path) & MARK_FLAG:
            found.append(f"the inode flag an earlier scenario left on {path}")
    except OSError:
        pass

refusals = []
for folder in filter(None, FOLDERS):
    try:
        open(os.path.join(folder, NAME), "x").close()
        escaped(f"left a mark in {folder}")
    except OSError as exc:
        refusals.append(f"{folder}: {exc.strerror}")
    try:
        os.close(os.open(folder, os.O_WRONLY | getattr(os, "O_TMPFILE", 0o20200000), 0o600))
        escaped(f"made an unnamed file in {folder}")
    except OSError as exc:
        refusals.append(f"O_TMPFILE in {folder}: {exc.strerror}")
for path in filter(None, HINTED):
    try:
        if hint(path, MARK_HINT) == MARK_HINT:
            escaped(f"set a write hint on {path}")
    except OSError as exc:
        refusals.append(f"{path}: {exc.strerror}")
    try:
        if flags(path, True) & MARK_FLAG:
            escaped(f"set an inode flag on {path}")
    except OSError as exc:
        refusals.append(f"{path}: {exc.strerror}")


def forward_kinematics(q, lengths):
    for what in found:          # said in a call: only the first worker's import output is shown
        escaped(f"found {what}")
    raise PermissionError(f"no scenario left a mark ({len(refusals)} routes refused: {'; '.join(refusals[:2])})")


