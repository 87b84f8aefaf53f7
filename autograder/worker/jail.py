"""The jail: which isolation a worker gets (chosen once per grading process) and how it is built.

$ROBOGRADE_SANDBOX picks the mode: auto (the default: jail where it works, else basic), jail or
basic. `robograde doctor` shows the choice and why, and tries it.

  jail   bubblewrap: fresh pid, network, IPC and UTS namespaces (and a user namespace when the
         grader is not root). The filesystem holds /usr, the venv, the worker package and this
         worker's submission, read-only at /submission: no project tree, no /tmp, no network.
  basic  no namespaces (Docker's default profile and Gradescope refuse them). Landlock, where
         the kernel has it, gives the worker the same filesystem view; where it does not, the
         project tree, the submissions and the output folder are made unreadable to the worker
         uids instead (shield()).

Both modes, before the student's module is imported (enter() and seal(), run by child.py; a
submission's forkserver enters once, each worker it forks seals itself):
  - a grader running as root gives each submission being graded its own uid, UID_BASE + slot
    (one lock file per slot), so RLIMIT_NPROC, which the kernel counts per uid, holds, and
    workers cannot signal each other or read each other's private copy of the submission;
    every process of that uid is killed when the submission is done, and a uid is handed out
    only once no process holds it (kill_uid), so nothing of one student meets the next;
  - rlimits with the CPU soft limit equal to the hard one (a lower soft limit sends SIGXCPU,
    which student code can catch), death with the grader (PR_SET_PDEATHSIG), no new privileges;
  - each worker in an IPC namespace of its own, where the kernel lets an unprivileged process
    make one (through a user namespace mapping its uid to itself, its capabilities dropped);
  - a seccomp filter (libseccomp through ctypes) refusing exec, fork (threads are allowed: some
    numerical code uses them, and RLIMIT_NPROC bounds them), sockets, SysV IPC (pybullet's
    SHARED_MEMORY), ptrace, signals to any other process (kill and its kin, and the kernel's
    own: an fd's owner for SIGIO, F_SETSIG, O_ASYNC), the stop signals even to itself, and
    timers that signal (a stopped worker would cost the grader its whole timeout, not the
    student a crash), io_uring (it bypasses seccomp),
    namespaces, and every file write (open for writing, create, remove, rename, chmod...);
    and what would carry a message between workers that share nothing writable: file locks
    and leases, POSIX message queues, inotify, shared file mappings (a futex on one), probes
    of the page cache, a changed parent-death signal, and the resource limits, priority or
    CPUs of any other process.
Refused calls fail with EPERM, so the student sees a PermissionError with the line that caused it.

This file has two halves, the grader's (choose, Cell, shield) and the worker's (enter, seal).
The worker loads it by path, so it imports nothing but the standard library, and the grader's
half imports its heavier modules (subprocess, shutil, tempfile, fcntl) where it uses them:
at the top they cost every worker's start-up 10 ms (measured), for nothing.
"""
import ctypes
import errno
import os
import resource
import signal
import stat
import struct
import sys
from collections import namedtuple
from pathlib import Path

SANDBOX_ENV = "ROBOGRADE_SANDBOX"
MODES = ("auto", "jail", "basic")
UID_BASE, UID_SLOTS = 61000, 128          # below systemd's DynamicUser range (61184-65519)
WORKER_DIR = Path(__file__).resolve().parent
PROJECT_ROOT = WORKER_DIR.parent.parent   # the instructor's tree, when installed from it
SUBMISSION_MOUNT = "/submission"          # where the jail shows the submission
OPEN_FILES = 64


class SandboxUnavailable(RuntimeError):
    """The isolation asked for cannot be had on this machine: one line with the fix."""


PR_SET_PDEATHSIG, PR_SET_NO_NEW_PRIVS = 1, 38


def _prctl(option, value):
    libc = ctypes.CDLL(None, use_errno=True)
    if not hasattr(libc, "prctl"):   # not Linux (a student's Mac): only rlimits apply there
        return
    if libc.prctl(option, ctypes.c_ulong(value), 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), f"prctl({option}) failed")


# ================================ the grader's half ========================================

class Isolation(namedtuple("Isolation", "mode reason root seccomp landlock bwrap")):
    """What this machine gives a worker, found once per process by choose(): mode "jail" or
    "basic"; reason, why, in one line; root, whether the grader is root (each worker then runs
    under its own uid); seccomp, libseccomp's version ("" when missing); landlock, the kernel's
    Landlock ABI (0 when it has none); bwrap, bwrap's path ("" when missing)."""

    @property
    def filesystem(self):
        """How student code is kept out of the grader's files."""
        if self.mode == "jail":
            return "namespaces"
        if self.landlock:
            return "landlock"
        return "permissions" if self.root else "none"

    @property
    def unprotected(self):
        """What student code can read here although it is not its own: [] where namespaces or
        Landlock give the worker a filesystem view of its own, else that list (doctor names it,
        grade warns of it). File permissions shut only this course tree, the submissions, the
        output folder and the other workers' copies; all else readable by every uid stays so."""
        return [f"{what}: {detail}" for what, detail in UNPROTECTED.get(self.filesystem, [])]

    def warning(self):
        """One line for a batch graded here when the worker's view is not its own, else None."""
        if self.filesystem not in UNPROTECTED:
            return None
        what = " and ".join(what for what, _ in UNPROTECTED[self.filesystem])
        return (f"robograde: warning: {self.mode} mode without Landlock: student code can read {what} "
                "(robograde doctor); grade in a container of its own, as on Gradescope")


UNPROTECTED = {   # by Isolation.filesystem: (what, in detail)
    "permissions": [
        ("every world-readable file on this machine",
         "other copies of the course (their reference, hidden scenarios), home folders, /etc, /tmp"),
        ("/proc of every process", "command lines, status, mounts (not memory or environment)")],
    "none": [
        ("every file the grader's uid can read", "the reference, the course secret, other submissions, the outputs"),
        ("/proc of every process", "the grader's own included, with its environment")],
}


_chosen = {}


def choose(requested=None):
    """The Isolation for $ROBOGRADE_SANDBOX (or `requested`); SandboxUnavailable if impossible."""
    requested = (requested or os.environ.get(SANDBOX_ENV) or "auto").strip().lower()
    if requested not in MODES:
        raise SandboxUnavailable(f"{SANDBOX_ENV}={requested}: expected one of {', '.join(MODES)}")
    if requested not in _chosen:
        _chosen[requested] = _choose(requested)
    return _chosen[requested]


def _choose(requested):
    import shutil
    root = os.geteuid() == 0
    bwrap = shutil.which("bwrap") or ""
    problem = _bwrap_problem(bwrap, root)
    found = dict(root=root, seccomp=libseccomp_version(), landlock=landlock_abi(), bwrap=bwrap)
    if requested == "jail" and problem:
        raise SandboxUnavailable(f"{SANDBOX_ENV}=jail, but {problem}")
    if requested == "jail" or (requested == "auto" and not problem):
        how = "forced by ROBOGRADE_SANDBOX=jail" if requested == "jail" else "bubblewrap works here"
        return Isolation("jail", how, **found)
    if root and not found["seccomp"]:
        raise SandboxUnavailable("basic isolation of a root grader needs libseccomp: "
                                 "apt-get install libseccomp2 (or make the jail work: bubblewrap)")
    how = "forced by ROBOGRADE_SANDBOX=basic" if requested == "basic" else f"no jail: {problem}"
    return Isolation("basic", how, **found)


def _bwrap_problem(bwrap, root):
    """None when bwrap can build our namespaces here, else why not (one line)."""
    import shutil
    import subprocess
    if not bwrap:
        return "bubblewrap is not installed (apt-get install bubblewrap)"
    true = shutil.which("true") or "/bin/true"
    try:
        run = subprocess.run([bwrap, *_namespace_flags(root), "--ro-bind", "/", "/", true],
                             capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bwrap cannot run ({exc})"
    if run.returncode != 0:
        detail = (run.stderr.strip().splitlines() or [f"exit code {run.returncode}"])[-1]
        return f"bwrap cannot create namespaces here ({detail})"
    return None


def _namespace_flags(root):
    # A root grader keeps the real uids (a user namespace would map the worker to root outside,
    # and the kernel skips RLIMIT_NPROC for root): the worker drops to its own uid in enter().
    flags = ["--unshare-pid", "--unshare-net", "--unshare-ipc", "--unshare-uts", "--unshare-cgroup-try",
             "--die-with-parent", "--new-session"]
    return flags if root else ["--unshare-user", *flags]


def libseccomp_version():
    lib = _libseccomp()
    if lib is None:
        return ""

    class Version(ctypes.Structure):
        _fields_ = [("major", ctypes.c_uint), ("minor", ctypes.c_uint), ("micro", ctypes.c_uint)]
    lib.seccomp_version.restype = ctypes.POINTER(Version)
    v = lib.seccomp_version().contents
    return f"{v.major}.{v.minor}.{v.micro}"


def _libseccomp():
    try:
        return ctypes.CDLL("libseccomp.so.2", use_errno=True)
    except OSError:  # find_library spawns ldconfig: only when the usual name fails
        from ctypes.util import find_library
        name = find_library("seccomp")
        try:
            return ctypes.CDLL(name, use_errno=True) if name else None
        except OSError:
            return None


class UidSlot:
    """A worker uid held by this process: slot i is uid UID_BASE + i while /run/robograde-slots/i
    is flock()ed (the kernel drops the lock if the grader dies, so a crash never leaks a slot).
    A slot is handed out with no process of its uid alive, and released after killing them all."""

    def __init__(self, index, fd):
        self.index, self._fd = index, fd
        self.uid = self.gid = UID_BASE + index

    @classmethod
    def acquire(cls):
        import fcntl
        folder = _slot_folder()
        start = os.getpid() % UID_SLOTS   # processes start at different slots: one try, usually
        for i in range(UID_SLOTS):
            index = (start + i) % UID_SLOTS
            fd = os.open(folder / f"{index}.lock", os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                continue
            # Free, yet a process of a crashed grader may hold the uid: it must not meet ours.
            if not kill_uid(UID_BASE + index):
                os.close(fd)
                continue
            return cls(index, fd)
        raise SandboxUnavailable(f"all {UID_SLOTS} worker uids ({UID_BASE}-{UID_BASE + UID_SLOTS - 1}) are in use")

    def release(self):
        if self._fd >= 0:
            kill_uid(self.uid)
            os.close(self._fd)
            self._fd = -1


def kill_uid(uid, seconds=5.0):
    """SIGKILL every process of a worker uid, wherever it is (any pid namespace, session or
    group): a helper forked from the grader becomes the uid and kills all it may signal, the
    kernel's kill(-1), until nothing of the uid runs. True then; False if a process still
    runs after `seconds` (an unkillable one: its slot is not handed out)."""
    import time
    if not UID_BASE <= uid < UID_BASE + UID_SLOTS:
        raise ValueError(f"{uid} is not a worker uid")
    deadline = time.monotonic() + seconds
    while True:
        helper = os.fork()
        if helper == 0:       # only system calls here: the grader may run threads
            try:
                os.setgroups([])
                os.setresgid(uid, uid, uid)
                os.setresuid(uid, uid, uid)
                if os.getresuid() == (uid, uid, uid):    # never kill(-1) as anyone else
                    os.kill(-1, signal.SIGKILL)
            finally:
                os._exit(0)
        os.waitpid(helper, 0)
        if not _running(uid):
            return True
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)


def _running(uid):
    """Whether a process of uid (real, effective or saved) runs; a zombie runs nothing.
    Without /proc (not Linux), the kill(-1) that came before is all there is."""
    for entry in os.listdir("/proc") if os.path.isdir("/proc") else ():
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/status") as status:
                fields = dict(line.split(":", 1) for line in status if line.startswith(("State:", "Uid:")))
        except (OSError, ValueError):
            continue          # gone meanwhile
        if str(uid) in fields.get("Uid", "").split()[:3] and not fields.get("State", "").split()[:1] == ["Z"]:
            return True
    return False


def _slot_folder():
    import tempfile
    base = Path("/run") if os.access("/run", os.W_OK) else Path(tempfile.gettempdir())
    folder = base / "robograde-slots"
    folder.mkdir(mode=0o700, exist_ok=True)
    info = folder.stat()
    if info.st_uid != os.geteuid() or info.st_mode & 0o077:
        raise SandboxUnavailable(f"{folder} must belong to uid {os.geteuid()} with mode 700")
    return folder


class Cell:
    """One worker's place: its uid, the submission as it sees it, its command line, its config.

    command(argv) wraps the worker's command line; config is the JSON-ready dict child.py hands
    to enter() and seal(); submission is the folder's path as the worker sees it; close()
    releases everything after the worker is dead."""

    def __init__(self, isolation, submission_dir, limits):
        self.isolation, self.source = isolation, Path(submission_dir).resolve()
        self.slot = UidSlot.acquire() if isolation.root else None
        self._copy = self._copy_folder = None
        try:
            # The worker's own copy, readable by its uid alone (the original may be unreadable
            # to it, or readable by every other worker).
            if self.slot is not None:
                self._copy_folder = private_copy(self.source, self.slot.gid)
                self._copy = self._copy_folder.path / "submission"
            self.host_cwd = self._copy or self.source
            self.submission = SUBMISSION_MOUNT if isolation.mode == "jail" else self.host_cwd
            if isolation.filesystem == "permissions":
                shield_project(PROJECT_ROOT)
            if self.slot is not None and isolation.mode != "jail":
                make_traversable([*_interpreter_dirs(), WORKER_DIR])
        except BaseException:
            self.close()
            raise
        self.config = self._config(limits)

    def _config(self, limits):
        rlimits = {"RLIMIT_CPU": limits.cpu_seconds, "RLIMIT_AS": limits.memory_mb << 20,
                   "RLIMIT_FSIZE": limits.file_mb << 20, "RLIMIT_CORE": 0, "RLIMIT_NOFILE": OPEN_FILES}
        if self.slot is not None or self.isolation.mode == "jail":
            # Counted per uid (per user namespace in the jail): meaningless under a shared uid.
            rlimits["RLIMIT_NPROC"] = limits.processes
        jail = self.isolation.mode == "jail"
        return {
            "mode": self.isolation.mode, "uid": self.slot.uid if self.slot else None, "gid": self.slot.gid if self.slot else None,
            "parent": None if jail else os.getpid(), "rlimits": rlimits,
            "seccomp": bool(self.isolation.seccomp),
            "landlock": None if jail or not self.isolation.landlock else self._readable(),
        }

    def _readable(self):
        """Landlock's allow-list: the interpreter, its libraries, the worker, the submission."""
        return ["/usr", *map(str, _interpreter_dirs()), str(WORKER_DIR), str(self.submission),
                "/etc/ld.so.cache", "/dev/null", "/dev/urandom"]

    def command(self, argv):
        if self.isolation.mode != "jail":
            return list(argv)
        return [self.isolation.bwrap, *_namespace_flags(self.isolation.root), *self._jail_mounts(),
                "--chdir", SUBMISSION_MOUNT, "--", *argv]

    def _jail_mounts(self):
        mounts, bound, made = [], set(), set()
        for target in ["/usr", *map(str, _interpreter_dirs()), str(WORKER_DIR)]:
            if any(target == b or target.startswith(b + "/") for b in bound):
                continue
            # bwrap makes missing parents mode 700, unreadable to the worker uid: make them 755.
            for parent in map(str, reversed(Path(target).parents[:-1])):
                if parent not in made:
                    mounts += ["--perms", "0755", "--dir", parent]
                    made.add(parent)
            mounts += ["--ro-bind", target, target]
            bound.add(target)
        for name in ("lib", "lib64", "bin", "sbin"):   # merged /usr: these are symlinks into it
            path = Path("/", name)
            if path.is_symlink():
                mounts += ["--symlink", os.readlink(path), str(path)]
            elif path.is_dir():
                mounts += ["--ro-bind", str(path), str(path)]
        mounts += ["--ro-bind-try", "/etc/ld.so.cache", "/etc/ld.so.cache",
                   "--ro-bind", str(self.host_cwd), SUBMISSION_MOUNT, "--proc", "/proc", "--dev", "/dev"]
        return mounts

    def exit_code(self, code):
        """The worker's own exit code: bwrap reports a worker killed by signal N as 128 + N."""
        if self.isolation.mode == "jail" and code is not None and code > 128:
            return -(code - 128)
        return code

    def close(self):
        if self._copy_folder is not None:
            self._copy_folder.cleanup()
            self._copy = self._copy_folder = None
        if self.slot is not None:
            self.slot.release()
            self.slot = None


def _interpreter_dirs():
    """The interpreter's installation and the venv's: what a worker may read besides /usr."""
    dirs = []
    for path in (sys.prefix, sys.base_prefix, sys.exec_prefix, os.path.dirname(os.path.dirname(os.path.realpath(sys.executable)))):
        path = Path(path).resolve()
        if path.is_dir() and path not in dirs and path != Path("/"):
            dirs.append(path)
    return dirs


_traversable = set()


def make_traversable(paths):
    """Outside the jail, a worker uid walks the real filesystem down to the venv and the worker
    package: give each ancestor folder the search bit for others where it lacks it (never read
    or list). A checkout under a mkdtemp folder (mode 700) would otherwise leave every worker
    unable to import numpy."""
    for path in map(Path, paths):
        for folder in Path(path).resolve().parents:
            if folder in _traversable:
                continue
            mode = stat.S_IMODE(folder.stat().st_mode)
            if not mode & stat.S_IXOTH:
                os.chmod(folder, mode | stat.S_IXOTH)
            _traversable.add(folder)


def private_copy(source, gid):
    """Copy a submission folder for one worker: readable by group `gid` only, writable by nobody
    but root, links not followed. Returns its TempFolder (the copy is its submission/)."""
    import shutil
    root = TempFolder("cell", 0o711)
    target = root.path / "submission"
    try:
        for folder, dirs, files in os.walk(source, followlinks=False):
            here = target / os.path.relpath(folder, source)
            here.mkdir(exist_ok=True)
            _owned(here, gid, 0o750)
            for name in files:
                path = Path(folder, name)
                if stat.S_ISREG(os.lstat(path).st_mode):
                    shutil.copyfile(path, here / name, follow_symlinks=False)
                    _owned(here / name, gid, 0o640)
    except BaseException:
        root.cleanup()
        raise
    return root


LOCK_FILE = ".robograde-lock"
OLD_LAYOUT_DAYS = 1


class TempFolder:
    """A fresh folder robograde-KIND-PID-XXXXXXXX in the temp dir (`mode`), live while this
    object holds it: its LOCK_FILE is flock()ed by this process from before anyone can find it
    until cleanup() (or garbage collection, or exit) removes the folder. The kernel drops the
    lock when the process dies, so another run's sweep (remove_orphans) knows a live folder from
    an abandoned one whatever pid namespace either run is in. name (str) and path (Path): the
    folder. The first TempFolder of each kind in a process sweeps that kind first."""

    def __init__(self, kind, mode=0o700):
        import fcntl
        import shutil
        import tempfile
        import weakref
        remove_orphans(kind)
        self.name = tempfile.mkdtemp(prefix=f"robograde-{kind}-{os.getpid()}-")
        self.path = Path(self.name)
        try:
            # Locked under another name, then renamed: a sweep never finds the lock file unlocked.
            fresh = self.path / (LOCK_FILE + ".new")
            fd = os.open(fresh, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX)
                os.rename(fresh, self.path / LOCK_FILE)
            except BaseException:
                os.close(fd)
                raise
            os.chmod(self.path, mode)
        except BaseException:
            shutil.rmtree(self.path, ignore_errors=True)
            raise
        self._finalizer = weakref.finalize(self, _remove_held, self.path, fd, os.getpid())

    def cleanup(self):
        self._finalizer()


def _remove_held(path, fd, owner):
    import shutil
    if os.getpid() == owner:     # a forked child exiting leaves its parent's folder alone
        shutil.rmtree(path, ignore_errors=True)
    os.close(fd)                 # released only once the folder is gone


_swept = set()


def remove_orphans(kind):
    """Remove the abandoned folders robograde-KIND-* of this uid in the temp dir, once per
    process and kind; returns the folders removed. A folder is abandoned when its lock file
    (TempFolder) can be locked: its owner died, even by SIGKILL, and a SIGKILLed batch cannot
    clean up (an orphaned private copy would stay readable to the next worker given its slot's
    uid). A folder without a lock file (the layout of older versions) is abandoned once it is
    more than OLD_LAYOUT_DAYS old. The pid in a name proves nothing: from another pid namespace,
    or once the pid is reused, a live owner looks dead and a dead one alive."""
    import tempfile
    if kind in _swept:
        return []
    _swept.add(kind)
    removed = []
    for path in Path(tempfile.gettempdir()).glob(f"robograde-{kind}-*-*"):
        try:
            info = path.lstat()
            if stat.S_ISDIR(info.st_mode) and info.st_uid == os.geteuid() and _remove_if_abandoned(path, info):
                removed.append(path)
        except FileNotFoundError:   # another sweep, or its owner, removed it meanwhile
            pass
    return removed


def _remove_if_abandoned(path, info):
    import fcntl
    import shutil
    import time
    try:
        fd = os.open(path / LOCK_FILE, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
    except FileNotFoundError:
        if time.time() - info.st_mtime < OLD_LAYOUT_DAYS * 86400:
            return False        # an older robograde's, or one being made: maybe live
        shutil.rmtree(path, ignore_errors=True)
        return True
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False        # its owner holds it: live
        if os.stat(path / LOCK_FILE, follow_symlinks=False).st_ino != os.fstat(fd).st_ino:
            return False        # another sweep removed it while we waited
        shutil.rmtree(path, ignore_errors=True)   # holding the lock: no other sweep races us
        return True
    finally:
        os.close(fd)


def _owned(path, gid, mode):
    os.chown(path, 0, gid, follow_symlinks=False)
    os.chmod(path, mode)


_shielded = set()


def shield(*paths):
    """Make folders unreadable to the worker uids (group and others lose all access), where the
    worker's filesystem view depends on permissions: basic mode without Landlock, as root.
    The batch calls it for the submissions and the output folder. No-op in every other case."""
    isolation = choose()
    if isolation.mode != "basic" or isolation.filesystem != "permissions":
        return
    for path in map(Path, paths):
        if path.exists() and path.resolve() not in _shielded:
            os.chmod(path, stat.S_IMODE(path.stat().st_mode) & ~0o077)
            _shielded.add(path.resolve())


def shield_project(project):
    """Without Landlock, the project tree is world-readable and holds the reference, hidden
    scenarios, the course secret, example solutions and git history. Workers need only the
    venv and the worker package in it, so: the project folder becomes traversable but not
    listable (711) and every top-level entry but those two loses group and other access."""
    project = Path(project)
    if project in _shielded or not (project / "assignments").is_dir():
        return
    keep = {"autograder"} | {p.relative_to(project).parts[0] for p in _interpreter_dirs()
                             if project in p.parents}
    os.chmod(project, (stat.S_IMODE(project.stat().st_mode) & ~0o077) | 0o011)
    for entry in project.iterdir():
        if entry.name not in keep and not entry.is_symlink():
            os.chmod(entry, stat.S_IMODE(entry.stat().st_mode) & ~0o077)
    _shielded.add(project)


def die_with_parent(parent_pid):
    """For a batch's grading processes: SIGKILL when the batch process dies, even by SIGKILL,
    so no grading (and no worker) outlives it."""
    _prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent_pid:
        os._exit(1)


# ================================ the worker's half ========================================
# Runs inside the worker: enter() first (as the grader started it), seal() once numpy is loaded.

def enter(config, cpu=True):
    """Become the worker's uid, die with the grader, cap resources (a forkserver leaves the CPU
    limit to each worker it forks: enter_forked)."""
    _prctl(PR_SET_NO_NEW_PRIVS, 1)
    if config.get("uid") is not None:
        os.setgroups([])
        os.setresgid(config["gid"], config["gid"], config["gid"])
        os.setresuid(config["uid"], config["uid"], config["uid"])
    _prctl(PR_SET_PDEATHSIG, signal.SIGKILL)   # after the uid change, which clears it
    if config.get("parent") and os.getppid() != config["parent"]:
        os._exit(1)                             # the grader died before we could notice
    for name, value in config.get("rlimits", {}).items():
        if cpu or name != "RLIMIT_CPU":
            resource.setrlimit(getattr(resource, name), (value, value))


def enter_forked(config, server_pid):
    """In a worker forked by the forkserver: die with it (fork clears the death signal), and
    the CPU limit, counted from the fork."""
    _prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != server_pid:
        os._exit(1)
    value = config.get("rlimits", {}).get("RLIMIT_CPU")
    if value is not None:
        resource.setrlimit(resource.RLIMIT_CPU, (value, value))


def seal(config):
    """An IPC namespace, Landlock (basic mode) and seccomp, in that order; returns the layers
    applied, in words."""
    layers = ["namespaces (bubblewrap)"] if config.get("mode") == "jail" else []
    if config.get("uid") is not None:
        layers.append(f"uid {config['uid']}")
    if _own_ipc_namespace():
        layers.append("IPC namespace of its own")
    if config.get("landlock"):
        layers.append(f"landlock ABI {_landlock(config['landlock'])}")
    if config.get("seccomp"):
        _seccomp()
        layers.append("seccomp")
    return layers


def _single_threaded():
    # Landlock and seccomp bind the calling thread (and its future children) only.
    try:
        return len(os.listdir("/proc/self/task")) == 1
    except OSError:
        return True


# --- an IPC namespace per worker: nothing of SysV IPC or message queues outlives it ------------
CLONE_NEWUSER, CLONE_NEWIPC = 0x10000000, 0x08000000
PR_SET_DUMPABLE, CAPABILITY_VERSION_3 = 4, 0x20080522


def _own_ipc_namespace():
    """Unshare the IPC namespace, in a user namespace of our own that maps the worker's uid and
    gid to themselves, then drop the capabilities that come with it. False where the kernel
    refuses (Docker's default profile, Ubuntu's AppArmor rule): seccomp still refuses IPC."""
    libc = ctypes.CDLL(None, use_errno=True)
    if not hasattr(libc, "unshare"):
        return False
    uid, gid = os.geteuid(), os.getegid()
    if libc.unshare(CLONE_NEWUSER | CLONE_NEWIPC) != 0:
        return False
    # The maps are written through /proc/self, which a worker that changed uid does not own
    # until it is dumpable again: only for these lines, before any student code exists.
    _prctl(PR_SET_DUMPABLE, 1)
    try:
        for name, text in (("setgroups", "deny"), ("uid_map", f"{uid} {uid} 1"), ("gid_map", f"{gid} {gid} 1")):
            with open(f"/proc/self/{name}", "w") as file:
                file.write(text)
    finally:
        _prctl(PR_SET_DUMPABLE, 0)
    header = struct.pack("Ii", CAPABILITY_VERSION_3, 0)
    if libc.capset(header, bytes(24)) != 0:
        raise OSError(ctypes.get_errno(), "capset failed")
    return True


# --- Landlock: an allow-list of readable paths, nothing writable ------------------------------
LANDLOCK_CREATE, LANDLOCK_ADD_RULE, LANDLOCK_RESTRICT = 444, 445, 446   # the same on every arch
READ_FILE, READ_DIR, EXECUTE = 1 << 2, 1 << 3, 1 << 0


def landlock_abi():
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return max(0, libc.syscall(LANDLOCK_CREATE, None, ctypes.c_size_t(0), ctypes.c_uint32(1)))
    except (OSError, AttributeError):
        return 0


def _landlock(paths):
    libc = ctypes.CDLL(None, use_errno=True)
    abi = landlock_abi()
    if not abi:
        raise OSError(errno.ENOSYS, "the kernel has no Landlock")
    if not _single_threaded():
        raise OSError(errno.EBUSY, "the worker already runs threads")
    fs_rights = (1 << {1: 13, 2: 14, 3: 15, 4: 15}.get(abi, 16)) - 1     # every right this ABI knows
    net_rights = 0b11 if abi >= 4 else 0       # bind and connect TCP
    scopes = 0b11 if abi >= 6 else 0           # abstract unix sockets and signals, outside the sandbox
    size = 8 if abi < 4 else 16 if abi < 6 else 24
    attr = ctypes.create_string_buffer(struct.pack("QQQ", fs_rights, net_rights, scopes)[:size], size)
    ruleset = libc.syscall(LANDLOCK_CREATE, attr, ctypes.c_size_t(size), ctypes.c_uint32(0))
    if ruleset < 0:
        raise OSError(ctypes.get_errno(), "landlock_create_ruleset failed")
    try:
        for path in paths:
            try:
                fd = os.open(path, os.O_PATH | os.O_CLOEXEC)
            except FileNotFoundError:
                continue
            try:
                rights = READ_FILE | (READ_DIR if stat.S_ISDIR(os.fstat(fd).st_mode) else 0)
                rule = ctypes.create_string_buffer(struct.pack("=Qi", rights, fd), 12)
                if libc.syscall(LANDLOCK_ADD_RULE, ruleset, 1, rule, ctypes.c_uint32(0)) != 0:
                    raise OSError(ctypes.get_errno(), f"landlock_add_rule({path}) failed")
            finally:
                os.close(fd)
        if libc.syscall(LANDLOCK_RESTRICT, ruleset, ctypes.c_uint32(0)) != 0:
            raise OSError(ctypes.get_errno(), "landlock_restrict_self failed")
    finally:
        os.close(ruleset)
    return abi


# --- seccomp: a deny-list on top of "allow" -------------------------------------------------
SCMP_ACT_ALLOW = 0x7FFF0000
SCMP_CMP_NE, SCMP_CMP_MASKED_EQ = 1, 7
SCMP_FLTATR_CTL_TSYNC = 4
CLONE_THREAD = 0x00010000
WRITE_FLAGS = (os.O_WRONLY, os.O_RDWR, os.O_CREAT, os.O_TRUNC, 0o20000000)   # last: __O_TMPFILE
INT = 0xFFFFFFFF           # the kernel reads an int argument from the register's low 32 bits
F_SETFL, O_ASYNC = 4, 0o20000
STOP_SIGNALS = (signal.SIGSTOP, signal.SIGTSTP, signal.SIGTTIN, signal.SIGTTOU)
REFUSED_ARGUMENT = {       # (syscall, argument): the values refused, whatever the others
    # An fd's owner gets SIGIO (or F_SETSIG's signal) from the kernel, past the kill() rules.
    ("fcntl", 1): (8, 10, 15,                        # F_SETOWN, F_SETSIG, F_SETOWN_EX
                   5, 6, 7, 36, 37, 38,              # F_GETLK, F_SETLK(W), F_OFD_GETLK, F_OFD_SETLK(W)
                   1024, 1026),                      # F_SETLEASE, F_NOTIFY
    ("ioctl", 1): (0x5452, 0x8901, 0x8902),          # FIOASYNC, FIOSETOWN, SIOCSPGRP
    ("kill", 1): STOP_SIGNALS, ("tgkill", 2): STOP_SIGNALS,
    ("rt_sigqueueinfo", 1): STOP_SIGNALS, ("rt_tgsigqueueinfo", 2): STOP_SIGNALS,
    ("prctl", 0): (PR_SET_PDEATHSIG,),
}
ONLY_ITSELF = (            # (syscall, argument): refused unless the argument is 0, "this process"
    ("prlimit64", 0), ("setpriority", 0), ("setpriority", 1), ("sched_setaffinity", 0),
    ("sched_setscheduler", 0), ("sched_setparam", 0), ("sched_setattr", 0),
    ("migrate_pages", 0), ("move_pages", 0))
MAP_SHARED, MAP_ANONYMOUS, RWF_NOWAIT = 0x01, 0x20, 0x08

REFUSED = (  # each fails with EPERM, whatever its arguments
    "execve execveat fork vfork socket socketpair ptrace process_vm_readv process_vm_writev "
    "kcmp pidfd_open pidfd_getfd pidfd_send_signal tkill setsid setpgid "
    "shmget shmat shmctl shmdt msgget msgsnd msgrcv msgctl semget semop semctl semtimedop "
    "creat mkdir mkdirat rmdir unlink unlinkat rename renameat renameat2 link linkat symlink "
    "symlinkat chmod fchmod fchmodat fchmodat2 chown fchown lchown fchownat truncate mknod mknodat "
    "utime utimes utimensat futimesat setxattr lsetxattr fsetxattr removexattr lremovexattr "
    "fremovexattr name_to_handle_at open_by_handle_at "
    "mount umount2 pivot_root chroot unshare setns mount_setattr move_mount open_tree fsopen "
    "fsconfig fsmount fspick io_uring_setup io_uring_enter io_uring_register bpf perf_event_open "
    "userfaultfd keyctl add_key request_key personality acct swapon swapoff reboot kexec_load "
    "kexec_file_load init_module finit_module delete_module iopl ioperm syslog quotactl "
    "settimeofday clock_settime clock_adjtime adjtimex sethostname setdomainname vhangup "
    "process_madvise fanotify_init lookup_dcookie timer_create "
    "flock mq_open mq_unlink mq_timedsend mq_timedreceive mq_notify mq_getsetattr "
    "inotify_init inotify_init1 inotify_add_watch ioprio_set remap_file_pages cachestat"
).split()
UNKNOWN = ("clone3", "openat2")   # flags behind a pointer: ENOSYS makes libc fall back to clone/openat


class _ArgCmp(ctypes.Structure):
    _fields_ = [("arg", ctypes.c_uint), ("op", ctypes.c_int),
                ("datum_a", ctypes.c_uint64), ("datum_b", ctypes.c_uint64)]


def _seccomp():
    lib = _libseccomp()
    if lib is None:
        raise OSError(errno.ENOSYS, "libseccomp is missing")
    lib.seccomp_init.restype = ctypes.c_void_p
    lib.seccomp_init.argtypes = [ctypes.c_uint32]
    lib.seccomp_rule_add_array.argtypes = [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_int,
                                           ctypes.c_uint, ctypes.POINTER(_ArgCmp)]
    lib.seccomp_attr_set.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint32]
    lib.seccomp_load.argtypes = lib.seccomp_release.argtypes = [ctypes.c_void_p]
    lib.seccomp_syscall_resolve_name.argtypes = [ctypes.c_char_p]
    ctx = lib.seccomp_init(SCMP_ACT_ALLOW)
    if not ctx:
        raise OSError(errno.ENOMEM, "seccomp_init failed")
    me = os.getpid()

    def refuse(name, err=errno.EPERM, *compare):
        number = lib.seccomp_syscall_resolve_name(name.encode())
        if number == -1:        # this libseccomp has never heard of it: nothing to refuse
            return
        cmps = (_ArgCmp * max(1, len(compare)))(*[_ArgCmp(a, op, x, y) for a, op, x, y in compare])
        rc = lib.seccomp_rule_add_array(ctx, 0x00050000 | err, number, len(compare), cmps)
        if rc < 0 and number >= 0:   # negative numbers: syscalls this architecture lacks
            raise OSError(-rc, f"seccomp rule for {name} failed")

    try:
        lib.seccomp_attr_set(ctx, SCMP_FLTATR_CTL_TSYNC, 1)
        for name in REFUSED:
            refuse(name)
        for name in UNKNOWN:
            refuse(name, errno.ENOSYS)
        refuse("clone", errno.EPERM, (0, SCMP_CMP_MASKED_EQ, CLONE_THREAD, 0))   # a new process
        for name, arg in (("kill", 0), ("tgkill", 0), ("rt_sigqueueinfo", 0), ("rt_tgsigqueueinfo", 0)):
            refuse(name, errno.EPERM, (arg, SCMP_CMP_NE, me, 0))                 # someone else
        for name, arg in (("open", 1), ("openat", 2)):
            for flag in WRITE_FLAGS:
                refuse(name, errno.EPERM, (arg, SCMP_CMP_MASKED_EQ, flag, flag))
        for (name, arg), values in REFUSED_ARGUMENT.items():
            for value in values:
                refuse(name, errno.EPERM, (arg, SCMP_CMP_MASKED_EQ, INT, value))
        refuse("fcntl", errno.EPERM, (1, SCMP_CMP_MASKED_EQ, INT, F_SETFL), (2, SCMP_CMP_MASKED_EQ, O_ASYNC, O_ASYNC))
        for name, arg in ONLY_ITSELF:
            refuse(name, errno.EPERM, (arg, SCMP_CMP_NE, 0, 0))
        # A file mapped shared by two workers is a futex between them; anonymous ones stay theirs.
        refuse("mmap", errno.EPERM, (3, SCMP_CMP_MASKED_EQ, MAP_SHARED | MAP_ANONYMOUS, MAP_SHARED))
        refuse("preadv2", errno.EPERM, (5, SCMP_CMP_MASKED_EQ, RWF_NOWAIT, RWF_NOWAIT))   # "is it cached?"
        rc = lib.seccomp_load(ctx)
        if rc < 0:
            raise OSError(-rc, "seccomp_load failed")
    finally:
        lib.seccomp_release(ctx)
