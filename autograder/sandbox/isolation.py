"""The sandbox, as the grader builds it: which isolation a worker gets (chosen once per grading
process) and the cell each worker is started in. The worker seals itself (autograder/worker/seal.py).

$ROBOGRADE_SANDBOX picks the mode: auto (the default: jail where it works, else basic, else
process), jail, basic or process. `robograde doctor` shows the choice and why, and tries it.

  jail   bubblewrap: fresh pid, network, IPC and UTS namespaces (and a user namespace when the
         grader is not root). The filesystem holds /usr, the venv, the worker package and this
         worker's submission, read-only at /submission: no project tree, no /tmp, no network.
  basic  no namespaces (Docker's default profile and Gradescope refuse them). Landlock, where
         the kernel has it, gives the worker the same filesystem view; where it does not, the
         project tree, the submissions and the output folder are made unreadable to the worker
         uids instead (shield()).
  process  no sandbox: a fresh interpreter per scenario's worker (processes.py), started without
         fork, speaking the same data-only protocol over its standard pipes, stopped by the
         grader's timeouts, with whatever resource limits the platform has. For a student's
         own machine where the other two cannot work (Windows; anything without fork, fcntl,
         resource or Unix-socket fd passing); auto never picks it where basic works.

In jail and basic mode a grader running as root gives each submission being graded its own uid,
UID_BASE + slot (one lock file per slot), so RLIMIT_NPROC, which the kernel counts per uid,
holds, and workers cannot signal each other or read each other's private copy of the
submission; every process of that uid is killed when the submission is done, and a uid is
handed out only once no process holds it (kill_uid), so nothing of one student meets the next.

Each cell also holds the workers' plotting folder (MPLCONFIGDIR, mounted at SCRATCH_MOUNT in
the jail): a folder the worker uid owns, so that matplotlib, which refuses to import without
a writable configuration folder, imports there, and holding the grader's list of fonts when
the submission mentions matplotlib, so that no worker builds its own. Writing to it stays
refused (seccomp), and the forkserver empties it of anything else before each worker it forks
(child.py): nothing of one scenario's worker reaches the next.

The worker package (WORKER_DIR), which the jail mounts and Landlock lets the worker read, holds
the worker's side alone: nothing of this module runs inside the sandbox. Temporary folders
(TempFolder: a cell's private copy, a staged submission, a simulation's scratch) are locked by
their owner and swept once abandoned (remove_orphans).
"""
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
import weakref
from collections import namedtuple
from pathlib import Path

from autograder import PROJECT_ROOT
from autograder.worker.seal import landlock_abi, libseccomp_version

try:   # POSIX only: without it (Windows) temp folders are not locked and only process mode runs
    import fcntl
except ImportError:
    fcntl = None

SANDBOX_ENV = "ROBOGRADE_SANDBOX"
MODES = ("auto", "jail", "basic", "process")
UID_BASE, UID_SLOTS = 61000, 128          # below systemd's DynamicUser range (61184-65519)
WORKER_DIR = Path(__file__).resolve().parent.parent / "worker"   # mounted in the sandbox
SUBMISSION_MOUNT = "/submission"          # where the jail shows the submission
SCRATCH_MOUNT = "/mplconfig"              # where the jail shows the cell's plotting folder
OPEN_FILES = 64


class SandboxUnavailable(RuntimeError):
    """The isolation asked for cannot be had on this machine: one line with the fix."""


class Isolation(namedtuple("Isolation", "mode reason root seccomp landlock bwrap")):
    """What this machine gives a worker, found once per process by choose(): mode "jail",
    "basic" or "process"; reason, why, in one line; root, whether the grader is root (each
    worker then runs under its own uid, but in process mode); seccomp, libseccomp's version ("" when missing); landlock, the kernel's
    Landlock ABI (0 when it has none); bwrap, bwrap's path ("" when missing)."""

    @property
    def filesystem(self):
        """How student code is kept out of the grader's files."""
        if self.mode == "jail":
            return "namespaces"
        if self.mode == "process":
            return "none"
        if self.landlock:
            return "landlock"
        return "permissions" if self.root else "none"

    @property
    def unprotected(self):
        """What student code can read here although it is not its own: [] where namespaces or
        Landlock give the worker a filesystem view of its own, else that list (doctor names it,
        grade warns of it). File permissions shut only this course tree, the submissions, the
        output folder and the other workers' copies; all else readable by every uid stays so."""
        extra = UNPROTECTED_PROCESS if self.mode == "process" else []
        return [f"{what}: {detail}" for what, detail in [*UNPROTECTED.get(self.filesystem, []), *extra]]

    def warning(self):
        """One line for a batch graded here when the worker's view is not its own, else None."""
        if self.filesystem not in UNPROTECTED:
            return None
        what = " and ".join(what for what, _ in UNPROTECTED[self.filesystem])
        if self.mode == "process":
            return (f"robograde: warning: process mode (no sandbox: {self.reason}): student code runs "
                    f"as this user and can read {what}, start programs and use the network "
                    "(robograde doctor); grade in a container of its own, as on Gradescope")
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
UNPROTECTED_PROCESS = [   # what process mode leaves open besides the files
    ("programs, the network, other processes", "no seccomp filter: it may start programs, open "
     "sockets and signal every process of its user"),
    ("resource limits where the platform has none", "Windows: no CPU, memory or file size limit "
     "beyond the grader's timeouts")]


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
    root = _is_root()
    missing = forkserver_problem()
    if requested == "process" or (requested == "auto" and missing):
        how = "forced by ROBOGRADE_SANDBOX=process" if requested == "process" else missing
        return Isolation("process", how, root=root, seccomp="", landlock=0, bwrap="")
    if missing:
        raise SandboxUnavailable(f"{SANDBOX_ENV}={requested}, but {missing} "
                                 f"(here only {SANDBOX_ENV}=process or auto can run)")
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


def _is_root():
    return hasattr(os, "geteuid") and os.geteuid() == 0


def forkserver_problem():
    """None where the forkserver of jail and basic mode can run, else why not (one line): it
    needs fork, fcntl, resource and file descriptors passed over Unix sockets."""
    if os.name == "nt":
        return "Windows has no fork"
    missing = [what for what, there in (
        ("os.fork", hasattr(os, "fork")), ("fcntl", fcntl is not None), ("resource", _importable("resource")),
        ("Unix-socket fd passing", _unix_fd_passing())) if not there]
    return f"this Python has no {', '.join(missing)}" if missing else None


def _importable(name):
    try:
        __import__(name)
    except ImportError:
        return False
    return True


def _unix_fd_passing():
    import socket
    return all(hasattr(socket, name) for name in ("AF_UNIX", "socketpair", "send_fds", "recv_fds"))


def _bwrap_problem(bwrap, root):
    """None when bwrap can build our namespaces here, else why not (one line)."""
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


class UidSlot:
    """A worker uid held by this process: slot i is uid UID_BASE + i while /run/robograde-slots/i
    is flock()ed (the kernel drops the lock if the grader dies, so a crash never leaks a slot).
    A slot is handed out with no process of its uid alive, and released after killing them all."""

    def __init__(self, index, fd):
        self.index, self._fd = index, fd
        self.uid = self.gid = UID_BASE + index

    @classmethod
    def acquire(cls):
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
        # Process mode runs workers as the grader's user: switching needs fork (kill_uid).
        self.slot = UidSlot.acquire() if isolation.root and isolation.mode != "process" else None
        self._copy = self._copy_folder = self._scratch_folder = None
        try:
            # The worker's own copy, readable by its uid alone (the original may be unreadable
            # to it, or readable by every other worker).
            if self.slot is not None:
                self._copy_folder = private_copy(self.source, self.slot.gid)
                self._copy = self._copy_folder.path / "submission"
            self.host_cwd = self._copy or self.source
            self.submission = SUBMISSION_MOUNT if isolation.mode == "jail" else self.host_cwd
            self.plots = mentions_matplotlib(self.source)
            self._scratch_folder, self.scratch_host = plotting_folder(self.slot, self.plots)
            self.scratch = SCRATCH_MOUNT if isolation.mode == "jail" else str(self.scratch_host)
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
            "scratch": self.scratch, "scratch_keep": sorted(os.listdir(self.scratch_host)),
            # The forkserver imports pyplot for workers whose student code will (child.py).
            "preload": ["matplotlib.pyplot"] if self.plots else [],
        }

    def _readable(self):
        """Landlock's allow-list: the interpreter, its libraries, the worker, the submission."""
        return ["/usr", *map(str, _interpreter_dirs()), str(WORKER_DIR), str(self.submission),
                self.scratch, "/etc/ld.so.cache", "/dev/null", "/dev/urandom"]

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
                   "--ro-bind", str(self.host_cwd), SUBMISSION_MOUNT,
                   "--bind", str(self.scratch_host), SCRATCH_MOUNT, "--proc", "/proc", "--dev", "/dev"]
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
        if self._scratch_folder is not None:
            self._scratch_folder.cleanup()
            self._scratch_folder = None
        if self.slot is not None:
            self.slot.release()
            self.slot = None


def plotting_folder(slot, plots):
    """(its TempFolder, the folder): a cell's MPLCONFIGDIR, owned by the worker's uid (mode
    700), holding the grader's font list when plots (the submission's sources mention
    matplotlib: mentions_matplotlib)."""
    root = TempFolder("plotting", 0o711)
    folder = root.path / "mplconfig"
    try:
        folder.mkdir(mode=0o700)
        fonts = matplotlib_fonts() if plots else None
        if fonts is not None:
            shutil.copyfile(fonts, folder / fonts.name)
            os.chmod(folder / fonts.name, 0o644)
        if slot is not None:
            os.chown(folder, slot.uid, slot.gid)
    except BaseException:
        root.cleanup()
        raise
    return root, folder


def mentions_matplotlib(folder):
    """Whether a graded source file of the submission names matplotlib (or pylab)."""
    from autograder.worker.sources import module_files
    try:
        for path in module_files(folder).values():
            text = Path(path).read_bytes()
            if b"matplotlib" in text or b"pylab" in text:
                return True
    except OSError:
        pass
    return False


_fonts = []


def matplotlib_fonts():
    """The grader's matplotlib font list (fontlist-vVERSION.json, as matplotlib caches it), made
    once per process; None without matplotlib. A worker that reads it imports matplotlib without
    scanning the system's fonts, which it could not save."""
    if not _fonts:
        try:
            from matplotlib import font_manager
        except ImportError:
            _fonts.append(None)
            return None
        holder = TempFolder("fonts", 0o711)
        path = holder.path / f"fontlist-v{font_manager.FontManager.__version__}.json"
        font_manager.json_dump(font_manager.fontManager, path)
        os.chmod(path, 0o644)
        _fonts.append((holder, path) if path.is_file() else None)
    return _fonts[0][1] if _fonts[0] else None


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
    folder. The first TempFolder of each kind in a process sweeps that kind first. Where there
    is no flock (no fcntl: Windows) the folder has no LOCK_FILE, which every sweep, with flock
    or without, takes for a live folder until it is OLD_LAYOUT_DAYS old."""

    def __init__(self, kind, mode=0o700):
        remove_orphans(kind)
        self.name = tempfile.mkdtemp(prefix=f"robograde-{kind}-{os.getpid()}-")
        self.path = Path(self.name)
        fd = None
        try:
            if fcntl is not None:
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
    if os.getpid() == owner:     # a forked child exiting leaves its parent's folder alone
        shutil.rmtree(path, ignore_errors=True)
    if fd is not None:
        os.close(fd)             # released only once the folder is gone


_swept = set()


def remove_orphans(kind):
    """Remove the abandoned folders robograde-KIND-* of this uid in the temp dir, once per
    process and kind; returns the folders removed. A folder is abandoned when its lock file
    (TempFolder) can be locked: its owner died, even by SIGKILL, and a SIGKILLed batch cannot
    clean up (an orphaned private copy would stay readable to the next worker given its slot's
    uid). A folder without a lock file (the layout of older versions) is abandoned once it is
    more than OLD_LAYOUT_DAYS old, and so is every folder where there is no flock (no fcntl:
    Windows; such a run makes no lock files). The pid in a name proves nothing: from another
    pid namespace, or once the pid is reused, a live owner looks dead and a dead one alive."""
    if kind in _swept:
        return []
    _swept.add(kind)
    removed = []
    for path in Path(tempfile.gettempdir()).glob(f"robograde-{kind}-*-*"):
        try:
            info = path.lstat()
            ours = not hasattr(os, "geteuid") or info.st_uid == os.geteuid()
            if stat.S_ISDIR(info.st_mode) and ours and _remove_if_abandoned(path, info):
                removed.append(path)
        except FileNotFoundError:   # another sweep, or its owner, removed it meanwhile
            pass
    return removed


def _remove_if_abandoned(path, info):
    try:
        if fcntl is None:        # no flock here: a lock file proves nothing, the age does
            raise FileNotFoundError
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


def unshield(path, mode):
    """Give a shielded folder its mode back (`mode`, read before shield()): once a batch's
    workers are gone, its output is the TA's again, as their umask made it."""
    path = Path(path)
    if path.resolve() in _shielded:
        _shielded.discard(path.resolve())
        os.chmod(path, mode)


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
