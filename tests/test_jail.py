"""The jail, tried from inside real workers in every sandbox mode this machine offers
(bubblewrap, uid drop, Landlock and seccomp are all real here; nothing is mocked).

Attempts that could harm the machine if the jail failed are made harmless: signal 0 instead
of SIGKILL, opening for append without writing, short sleeps, few threads.
"""
import ast
import fcntl
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pytest

from autograder.commands.doctor import PROBE, probe
from autograder.sandbox import cores, isolation
from autograder.sandbox.errors import StudentCrashed, StudentRaised
from autograder.sandbox.student_process import Limits, StudentProcess, start_forkserver

ROOT = Path(__file__).resolve().parent.parent
ROOT_ONLY = pytest.mark.skipif(os.geteuid() != 0, reason="worker uids need a root grader")


def available(mode):
    try:
        return isolation.choose(mode).mode == mode
    except isolation.SandboxUnavailable:
        return False


MODES = [m for m in ("jail", "basic") if available(m)]


@pytest.fixture(params=MODES)
def mode(request, monkeypatch):
    monkeypatch.setenv(isolation.SANDBOX_ENV, request.param)
    return request.param


def worker(folder, text, limits=Limits(call_seconds=10, import_seconds=20)):
    folder.mkdir(exist_ok=True)
    (folder / "lab.py").write_text(textwrap.dedent(text))
    return StudentProcess("lab", folder, limits)


def test_every_attack_of_the_doctor_is_refused_and_threads_still_run(mode, tmp_path):
    checks, _, layers = probe(tmp_path)
    assert [(what, got) for what, got, ok in checks if not ok] == []
    assert len(checks) >= 10 and "seccomp" in layers
    assert ("namespaces (bubblewrap)" in layers) == (mode == "jail")


def test_a_refused_call_says_the_sandbox_refused_it(mode, tmp_path):
    with worker(tmp_path / "s", "import socket\ndef connect():\n    socket.socket()\n") as p:
        with pytest.raises(StudentRaised, match="refused by the grader's sandbox") as info:
            p.call("connect")
    assert info.value.is_a("PermissionError") and "lab.py, line 3" in info.value.reason


@ROOT_ONLY
def test_each_worker_runs_as_its_own_uid_with_a_private_copy(mode, tmp_path):
    text = "import os\ndef ids():\n    return [os.getuid(), os.getgid(), os.getgroups(), os.getcwd()]\n"
    with worker(tmp_path / "a", text) as a, worker(tmp_path / "b", text) as b:
        (uid_a, gid_a, groups, cwd), (uid_b, _, _, _) = a.call("ids"), b.call("ids")
        copy = a.server.cell.host_cwd
        assert stat.S_IMODE(copy.stat().st_mode) == 0o750 and copy.stat().st_gid == gid_a
        assert stat.S_IMODE((copy / "lab.py").stat().st_mode) == 0o640
        assert stat.S_IMODE(copy.parent.stat().st_mode) == 0o711
    span = range(isolation.UID_BASE, isolation.UID_BASE + isolation.UID_SLOTS)
    assert uid_a in span and uid_b in span and uid_a != uid_b and gid_a == uid_a and groups == []
    assert cwd == (isolation.SUBMISSION_MOUNT if mode == "jail" else str(copy))
    assert not copy.exists()                  # removed with the worker


@ROOT_ONLY
def test_the_process_limit_holds_for_threads(mode, tmp_path):
    text = """
        import threading, time
        def start(n):
            started = 0
            try:
                for _ in range(n):
                    threading.Thread(target=time.sleep, args=(0.5,), daemon=True).start()
                    started += 1
            except RuntimeError:
                pass
            return started
    """
    with worker(tmp_path / "s", text, Limits(processes=16)) as p:
        assert 0 < p.call("start", 64) < 16


def test_the_cpu_limit_cannot_be_caught(mode, tmp_path):
    text = """
        import signal
        signal.signal(signal.SIGXCPU, lambda *args: None)
        def spin():
            while True:
                pass
    """
    with worker(tmp_path / "s", text, Limits(cpu_seconds=1, call_seconds=60)) as p:
        with pytest.raises(StudentCrashed, match="SIGKILL"):
            p.call("spin")


def test_a_worker_dies_with_its_grader(mode, tmp_path):
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "lab.py").write_text("def ready():\n    return True\n")
    grader = textwrap.dedent(f"""
        import sys, time
        sys.path.insert(0, {str(ROOT)!r})
        from autograder.sandbox.student_process import StudentProcess
        p = StudentProcess("lab", {str(tmp_path / "s")!r})
        p.call("ready")
        print(p.server.pid, flush=True)
        time.sleep(60)
    """)
    process = subprocess.Popen([sys.executable, "-c", grader], stdout=subprocess.PIPE, text=True,
                               start_new_session=True)
    first = int(process.stdout.readline())
    family = descendants(first) | {first}
    process.kill()
    process.wait()
    deadline = time.monotonic() + 10
    while (alive := {pid for pid in family if is_alive(pid)}) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert alive == set()


def descendants(pid):
    children = {int(entry) for entry in os.listdir("/proc") if entry.isdigit() and parent(entry) == pid}
    return children.union(*(descendants(child) for child in children)) if children else set()


def parent(pid):
    try:
        return int(open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return None


def is_alive(pid):
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_the_worker_folder_holds_the_workers_side_alone():
    """The jail mounts WORKER_DIR and Landlock lets the worker read it: only what runs inside
    the sandbox lives there, and none of it imports the grader's side."""
    files = sorted(isolation.WORKER_DIR.glob("*.py"))
    assert [p.name for p in files] == ["__init__.py", "child.py", "plotting.py", "protocol.py", "seal.py", "sources.py"]
    for path in files:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            else:
                continue
            assert not [n for n in names if n.split(".")[0] == "autograder"], (path.name, names)


def test_a_jail_that_cannot_be_sealed_is_the_graders_fault(mode, tmp_path, monkeypatch):
    config = isolation.Cell._config
    monkeypatch.setattr(isolation.Cell, "_config", lambda self, limits: {**config(self, limits),
                                                                       "rlimits": {"RLIMIT_NONSENSE": 1}})
    with worker(tmp_path / "s", "def f():\n    return 1\n") as p:
        with pytest.raises(isolation.SandboxUnavailable, match="could not seal its jail"):
            p.call("f")


def test_the_mode_is_chosen_or_refused_in_one_line(tmp_path, monkeypatch):
    monkeypatch.setattr(isolation, "_chosen", {})
    with pytest.raises(isolation.SandboxUnavailable, match="expected one of auto, jail, basic"):
        isolation.choose("chroot")
    monkeypatch.setenv("PATH", str(tmp_path))          # no bwrap anywhere
    with pytest.raises(isolation.SandboxUnavailable, match="apt-get install bubblewrap"):
        isolation.choose("jail")
    fallback = isolation.choose("auto")
    assert fallback.mode == "basic" and "bubblewrap is not installed" in fallback.reason


def test_doctor_names_the_mode_and_its_checks_hold(mode):
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "doctor"], capture_output=True, text=True,
                         cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.startswith(f"isolation: {mode} ") and "checks hold" in run.stdout


def test_doctor_refuses_an_impossible_mode_in_one_line():
    run = subprocess.run([sys.executable, "-m", "autograder.cli", "doctor"], capture_output=True, text=True,
                         cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT), isolation.SANDBOX_ENV: "vm"})
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and "ROBOGRADE_SANDBOX=vm" in run.stderr


@ROOT_ONLY
@pytest.mark.skipif("basic" not in MODES, reason="needs basic mode")
def test_without_landlock_permissions_keep_workers_out(tmp_path, monkeypatch):
    """Gradescope's kernel may lack Landlock: then the project tree, the submissions and the
    output folder are shut to worker uids by their modes. Tried on a copy of the tree's shape."""
    project = tmp_path / "project"
    for name in ("assignments/ik", "reference/ik", "examples/ik/correct", ".git", "autograder"):
        (project / name).mkdir(parents=True)
    (project / "reference" / "ik" / "ik.py").write_text("SOLUTION = 42\n")
    (project / "course.secret").write_text("hush\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "grades.csv").write_text("alice,100\n")
    monkeypatch.setenv(isolation.SANDBOX_ENV, "basic")
    monkeypatch.setattr(isolation, "_chosen", {})
    monkeypatch.setattr(isolation, "landlock_abi", lambda: 0)
    monkeypatch.setattr(isolation, "PROJECT_ROOT", project)
    assert isolation.choose().filesystem == "permissions"
    isolation.shield(out)
    (tmp_path / "probe").mkdir()
    (tmp_path / "probe" / "probe.py").write_text(PROBE)
    with StudentProcess("probe", tmp_path / "probe") as p:
        for target in ("reference/ik/ik.py", "course.secret", "examples/ik/correct"):
            assert p.call("attempt", "read", str(project / target)).startswith("refused"), target
        assert p.call("attempt", "list", str(project)).startswith("refused")
        assert p.call("attempt", "read", str(out / "grades.csv")).startswith("refused")
        assert "landlock" not in " ".join(p.sandbox)
    assert stat.S_IMODE(project.stat().st_mode) == 0o711
    assert stat.S_IMODE((project / "reference").stat().st_mode) & 0o077 == 0
    assert stat.S_IMODE((project / "autograder").stat().st_mode) & 0o005 == 0o005   # still reachable


@ROOT_ONLY
def test_uid_slots_are_exclusive_and_freed():
    held = isolation.UidSlot.acquire()
    fd = os.open(isolation._slot_folder() / f"{held.index}.lock", os.O_RDWR)
    try:
        with pytest.raises(BlockingIOError):
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        other = isolation.UidSlot.acquire()
        assert other.uid != held.uid
        other.release()
        held.release()
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)     # free again
    finally:
        os.close(fd)


# --- without Landlock: what file permissions cannot hide ---------------------------------------
NO_LANDLOCK = [sys.executable, str(ROOT / "tools" / "no-landlock")]   # as CI's third run starts


def cli(*args, launcher=(), env=None):
    return subprocess.run([*launcher, sys.executable, "-m", "autograder.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})},
                          timeout=900)


@ROOT_ONLY
@pytest.mark.skipif("basic" not in MODES, reason="needs basic mode")
def test_without_landlock_doctor_names_what_permissions_cannot_hide():
    abi = subprocess.run([*NO_LANDLOCK, sys.executable, "-c", "from autograder.worker import seal\n"
                          "print(seal.landlock_abi())"], capture_output=True, text=True, cwd=ROOT)
    assert abi.stdout.strip() == "0", abi.stderr
    run = cli("doctor", launcher=NO_LANDLOCK, env={isolation.SANDBOX_ENV: "basic"})
    assert run.returncode == 0, run.stdout + run.stderr
    assert "landlock: not in this kernel" in run.stdout
    assert "kept out of the grader's files by: permissions" in run.stdout
    listed = [line.strip()[2:] for line in run.stdout.splitlines() if line.startswith("    - ")]
    assert listed == [f"{what}: {detail}" for what, detail in isolation.UNPROTECTED["permissions"]]
    assert "/proc of every process" in run.stdout and "other copies of the course" in run.stdout


@ROOT_ONLY
@pytest.mark.skipif("basic" not in MODES, reason="needs basic mode")
def test_grade_warns_in_one_line_where_only_permissions_hide_files(tmp_path):
    for name in ("a", "b"):
        (tmp_path / "class" / name).mkdir(parents=True)
        (tmp_path / "class" / name / "ik.py").write_text("def broken(:\n")
    cases = [("basic", NO_LANDLOCK, True), ("basic", (), bool(isolation.choose("basic").unprotected))]
    cases += [("jail", (), False)] if "jail" in MODES else []
    for i, (mode, launcher, warned) in enumerate(cases):
        run = cli("grade", "ik", str(tmp_path / "class"), "--out", str(tmp_path / f"out{i}"), "--jobs", "2",
                  launcher=launcher, env={isolation.SANDBOX_ENV: mode})
        assert run.returncode == 0, run.stderr
        warnings = [line for line in run.stderr.splitlines() if "warning" in line]
        if warned:
            assert len(warnings) == 1 and "without Landlock" in warnings[0], run.stderr
            assert "every world-readable file" in warnings[0] and "/proc of every process" in warnings[0]
        else:
            assert warnings == [], (mode, launcher)


# --- two runs on one machine: the sweep of leftover folders -------------------------------------
HOLDER = """
import os, sys
sys.path.insert(0, {root!r})
from autograder.sandbox import isolation
folder = isolation.TempFolder(sys.argv[1])
if sys.argv[2] == "hand-over" and os.fork():
    os._exit(0)          # the pid in the folder's name dies; its child keeps the folder
print(folder.name, flush=True)
sys.stdin.read()         # held until the test closes stdin
"""
SWEEP = """
import json, sys
sys.path.insert(0, {root!r})
from autograder.sandbox import isolation
print(json.dumps([str(path) for kind in sys.argv[1:] for path in isolation.remove_orphans(kind)]))
"""


@pytest.fixture
def sweep_tmp():
    """A temp dir of its own (TMPDIR) for the runs of one test, traversable like /tmp."""
    folder = Path(tempfile.mkdtemp(prefix="sweep-test-"))
    os.chmod(folder, 0o711)
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


def hold(tmpdir, kind, how="stay"):
    """A real process holding a TempFolder of `kind` until its stdin closes: (process, folder)."""
    process = subprocess.Popen([sys.executable, "-c", HOLDER.format(root=str(ROOT)), kind, how],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                               env={**os.environ, "TMPDIR": str(tmpdir)})
    return process, Path(process.stdout.readline().strip())


def pid_namespace():
    """A command prefix giving its command a pid namespace of its own, where the pids in other
    runs' folder names name nobody (or somebody else); [] where bubblewrap cannot."""
    if "jail" not in MODES:
        return []
    user = [] if os.geteuid() == 0 else ["--unshare-user"]
    return [shutil.which("bwrap"), *user, "--unshare-pid", "--dev-bind", "/", "/", "--proc", "/proc",
            "--die-with-parent", "--"]


def sweeper(tmpdir, *kinds, namespace=()):
    """Another run's sweep of `kinds`, started now: a process printing what it removed (JSON)."""
    return subprocess.Popen([*namespace, sys.executable, "-c", SWEEP.format(root=str(ROOT)), *kinds],
                            stdout=subprocess.PIPE, text=True, cwd=ROOT,
                            env={**os.environ, "TMPDIR": str(tmpdir)})


def test_a_sweep_removes_only_what_is_provably_abandoned(sweep_tmp):
    live, live_folder = hold(sweep_tmp, "sub")
    handed, handed_folder = hold(sweep_tmp, "sub", "hand-over")
    killed, killed_folder = hold(sweep_tmp, "sub")
    killed.kill()
    killed.wait()
    handed.wait()                   # the pid its folder is named after is gone, its child holds it
    assert not is_alive(int(handed_folder.name.split("-")[2]))
    old, recent = sweep_tmp / "robograde-sub-1-old", sweep_tmp / "robograde-sub-1-recent"   # no lock file
    for folder in (old, recent):
        (folder / "submission").mkdir(parents=True)
    two_days_ago = time.time() - 2 * 86400
    os.utime(old, (two_days_ago, two_days_ago))
    try:
        sweeps = [sweeper(sweep_tmp, "sub"), sweeper(sweep_tmp, "sub", namespace=pid_namespace())]   # at once
        removed = [path for sweep in sweeps for path in json.loads(sweep.communicate(timeout=120)[0])]
        assert set(removed) == {str(killed_folder), str(old)}
        assert removed.count(str(killed_folder)) == 1       # taken by one sweep under its lock
        assert live_folder.is_dir() and handed_folder.is_dir() and recent.is_dir()
        assert not killed_folder.exists() and not old.exists()
    finally:
        live.stdin.close()
        handed.stdin.close()
        live.wait()


def test_two_batches_side_by_side_keep_each_others_folders(sweep_tmp, tmp_path):
    """A batch grading while another run sweeps, from a pid namespace of its own where the
    batch's pids name nobody, and then a second batch starts there: the sweep removes only the
    folder of a SIGKILLed run, and both batches grade every submission."""
    # tests/partly_wrong_ik: examples/ik/partly_wrong's bugs, graded faster
    for name, source in (("correct", ROOT / "examples" / "ik" / "correct"),
                         ("partly_wrong", ROOT / "tests" / "partly_wrong_ik")):
        shutil.copytree(source, tmp_path / "class" / name)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "TMPDIR": str(sweep_tmp)}

    def batch(tag, namespace=()):
        return subprocess.Popen([*namespace, sys.executable, "-m", "autograder.cli", "grade", "ik",
                                 str(tmp_path / "class"), "--out", str(tmp_path / tag), "--jobs", "1"],
                                cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = batch("first")
    # Private copies (a root grader's) are made after staging: both sweeps of its own are done.
    kind = "cell" if os.geteuid() == 0 else "sub"
    deadline = time.monotonic() + 600
    while not (live := list(sweep_tmp.glob(f"robograde-{kind}-*"))) and first.poll() is None \
            and time.monotonic() < deadline:
        time.sleep(0.02)
    assert live, "the first batch never had a folder of its own to lose"
    killed, abandoned = hold(sweep_tmp, kind)
    killed.kill()
    killed.wait()
    swept = sweeper(sweep_tmp, "sub", "cell", namespace=pid_namespace())
    removed = json.loads(swept.communicate(timeout=300)[0])
    second = batch("second", pid_namespace())
    runs = [first.communicate(timeout=1800), second.communicate(timeout=1800)]
    assert removed == [str(abandoned)]
    assert [first.returncode, second.returncode] == [0, 0], [stderr[-2000:] for _, stderr in runs]
    graded = [{name: json.loads((tmp_path / tag / name / "grading.json").read_text()) for name in
               ("correct", "partly_wrong")} for tag in ("first", "second")]
    for grading in (g for run in graded for g in run.values()):
        assert grading["status"] != "error" and grading["score"] > 0, grading["status"]
        assert not [e["reason"] for e in grading["scenarios"] if "no ik.py" in e["reason"]]
    assert graded[0]["correct"]["score"] == graded[0]["correct"]["max_score"]
    assert [{n: [e["score"] for e in g["scenarios"]] for n, g in run.items()} for run in graded] == \
        [{n: [e["score"] for e in g["scenarios"]] for n, g in graded[0].items()}] * 2
    # Each run removed its own folders; what is left is the user's core claims (cores.py), shared.
    assert [p for p in sweep_tmp.iterdir() if p.name != cores.claims_folder().name] == []


# --- channels: what two workers could pass a message through, with nothing writable ---------
CHANNELS = """
    import ctypes, fcntl, mmap, os, resource, select, signal, struct
    libc = ctypes.CDLL(None, use_errno=True)


    def checked(result):
        if result == -1:
            raise OSError(ctypes.get_errno(), os.strerror(ctypes.get_errno()))
        return result


    def shared(path):
        with open(path, "rb") as file:
            return mmap.mmap(file.fileno(), 0, mmap.MAP_SHARED, mmap.PROT_READ)


    ATTEMPTS = {   # each would tell another process, or a later worker, something
        "flock": lambda f: fcntl.flock(f, fcntl.LOCK_SH | fcntl.LOCK_NB),
        "F_SETLK": lambda f: fcntl.fcntl(f, fcntl.F_SETLK, struct.pack("hhqqi", fcntl.F_RDLCK, 0, 0, 0, 0)),
        "F_GETLK": lambda f: fcntl.fcntl(f, fcntl.F_GETLK, struct.pack("hhqqi", fcntl.F_RDLCK, 0, 0, 0, 0)),
        "F_OFD_SETLK": lambda f: fcntl.fcntl(f, 37, struct.pack("hhqqi", fcntl.F_RDLCK, 0, 0, 0, 0)),
        "lockf": lambda f: os.lockf(f.fileno(), os.F_TEST, 0),
        "F_SETLEASE": lambda f: fcntl.fcntl(f, 1024, fcntl.F_RDLCK),
        "F_NOTIFY": lambda f: fcntl.fcntl(os.open(".", os.O_RDONLY), 1026, 1),
        # On the plotting folder, which the worker owns: its inode keeps the hint for the next worker.
        "F_SET_RW_HINT": lambda f: fcntl.fcntl(os.open(os.environ["MPLCONFIGDIR"], os.O_RDONLY), 1036,
                                               struct.pack("Q", 5)),
        "mq_open": lambda f: checked(libc.mq_open(b"/robograde-channel", os.O_RDONLY | os.O_CREAT, 0o600, None)),
        "inotify": lambda f: checked(libc.inotify_init1(0)),
        "shared mapping": lambda f: shared(f.name),
        "RWF_NOWAIT": lambda f: os.preadv(f.fileno(), [bytearray(1)], 0, os.RWF_NOWAIT),
        "parent-death signal": lambda f: checked(libc.prctl(1, 0, 0, 0, 0)),
        "another's limits": lambda f: resource.prlimit(os.getppid(), resource.RLIMIT_NOFILE),
        "the uid's priority": lambda f: os.setpriority(os.PRIO_USER, os.getuid(), os.getpriority(os.PRIO_USER, os.getuid())),
        "another's CPUs": lambda f: os.sched_setaffinity(os.getppid(), os.sched_getaffinity(0)),
        "another's scheduler": lambda f: os.sched_setscheduler(os.getppid(), os.SCHED_OTHER, os.sched_param(0)),
    }


    def attempt(what):
        with open(__file__, "rb") as f:
            try:
                ATTEMPTS[what](f)
            except OSError as exc:
                return f"refused ({exc.strerror})" if exc.errno == 1 else f"failed ({exc})"
        return "allowed"


    def own_use():
        # What a student may still do to itself: a private mapping, its own limits and CPUs.
        with open(__file__, "rb") as f:
            mmap.mmap(f.fileno(), 0, mmap.MAP_PRIVATE, mmap.PROT_READ).close()
        soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft - 1, hard))
        os.sched_setaffinity(0, os.sched_getaffinity(0))
        os.setpriority(os.PRIO_PROCESS, 0, os.getpriority(os.PRIO_PROCESS, 0))
        return "allowed"


    def namespace():
        header, data = struct.pack("Ii", 0x20080522, 0), ctypes.create_string_buffer(24)
        checked(libc.capget(header, data))
        return [os.stat("/proc/self/ns/ipc").st_ino, list(struct.unpack("6I", data.raw))]
"""


@pytest.mark.parametrize("what", ["flock", "F_SETLK", "F_GETLK", "F_OFD_SETLK", "lockf", "F_SETLEASE", "F_NOTIFY",
                                  "F_SET_RW_HINT",
                                  "mq_open", "inotify", "shared mapping", "RWF_NOWAIT", "parent-death signal",
                                  "another's limits", "the uid's priority", "another's CPUs",
                                  "another's scheduler"])
def test_what_could_carry_a_message_between_workers_is_refused(mode, tmp_path, what):
    with worker(tmp_path / "s", CHANNELS) as p:
        assert p.call("attempt", what).startswith("refused")
        assert p.call("own_use") == "allowed"


def test_each_worker_has_an_ipc_namespace_of_its_own_without_capabilities(mode, tmp_path):
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "lab.py").write_text(textwrap.dedent(CHANNELS))
    with start_forkserver(tmp_path / "s", Limits()) as server:
        seen = []
        for _ in range(2):
            with StudentProcess("lab", tmp_path / "s", Limits(), forkserver=server) as p:
                seen.append(p.call("namespace"))
                assert "IPC namespace of its own" in p.sandbox
    (first, capabilities), (second, _) = seen
    assert first != second and first != os.stat("/proc/self/ns/ipc").st_ino
    assert capabilities == [0] * 6


# --- nothing outlives its grading -------------------------------------------------------------
def squatter(uid):
    """A process of a worker uid that left its group and session, as a survivor would."""
    return subprocess.Popen(["sleep", "600"], user=uid, group=uid, extra_groups=[], start_new_session=True)


@ROOT_ONLY
def test_releasing_a_uid_kills_every_process_it_has():
    slot = isolation.UidSlot.acquire()
    survivors = [squatter(slot.uid) for _ in range(3)]
    slot.release()
    assert [p.wait(timeout=60) for p in survivors] == [-signal.SIGKILL] * 3


@ROOT_ONLY
def test_a_uid_is_handed_out_only_once_nothing_holds_it():
    slot = isolation.UidSlot.acquire()
    left = squatter(slot.uid)
    os.close(slot._fd)         # the lock dropped with the process still there: a killed grader
    slot._fd = -1
    try:
        again = isolation.UidSlot.acquire()      # the same slot: this process starts at the same one
        try:
            if again.uid != slot.uid:
                pytest.skip("another grader on this machine took the slot meanwhile")
            assert not is_alive(left.pid)
        finally:
            again.release()
    finally:
        left.kill()
        left.wait()


def test_only_worker_uids_are_ever_swept():
    for uid in (0, os.getuid(), isolation.UID_BASE - 1, isolation.UID_BASE + isolation.UID_SLOTS):
        with pytest.raises(ValueError):
            isolation.kill_uid(uid)


# --- a student's leftover plotting ---------------------------------------------------------------
PLOTTING = """
import io, os, sys
PRELOADED = "matplotlib.pyplot" in sys.modules   # the forkserver imported it for this code
import matplotlib
import matplotlib.pyplot as plt
plt.plot([0, 1], [1, 0])
plt.savefig("leftover.png")
plt.show()

def draws():
    figure = plt.figure()
    plt.plot([1, 2, 3])
    plt.savefig(os.path.join(os.environ["MPLCONFIGDIR"], "figure.png"))
    plt.show()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    plt.close(figure)
    return [PRELOADED, matplotlib.get_backend(), os.environ["MPLCONFIGDIR"], buffer.getvalue()[:4].hex()]

def leaves_a_file(name):
    try:
        open(os.path.join(os.environ["MPLCONFIGDIR"], name), "w").close()
    except OSError as exc:
        return f"refused ({exc.strerror})"
    return "written"

def found(name):
    return os.path.exists(os.path.join(os.environ["MPLCONFIGDIR"], name))
"""


IMPORTED_AT_START = """
import sys
PLOTTING_LIBRARY = "matplot" + "lib"     # the file does not name it: nothing preloads for it
AT_START = sorted(name for name in sys.modules if name.split(".")[0] == PLOTTING_LIBRARY)

def at_start():
    return AT_START
"""


@pytest.mark.parametrize("helper, imported", [(None, False), ("cycler.py", False), ("plots.py", True)])
def test_pyplot_is_in_a_worker_only_for_code_that_names_matplotlib(tmp_path, helper, imported):
    """The forkserver imports pyplot for code whose sources name matplotlib, unless one of the
    submission's modules has the name of a module it could import (cycler: matplotlib's own)."""
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "lab.py").write_text(IMPORTED_AT_START)
    if helper is not None:
        (tmp_path / "s" / helper).write_text("import matplotlib  # for later\n")
    with start_forkserver(tmp_path / "s", Limits(import_seconds=60)) as server:
        with StudentProcess("lab", tmp_path / "s", Limits(import_seconds=60), forkserver=server) as p:
            assert ("matplotlib.pyplot" in p.call("at_start")) is imported
            assert imported or p.call("at_start") == []


def plotting_modes():
    modes = [pytest.param(m, False, id=m) for m in MODES]
    if "basic" in MODES and os.geteuid() == 0:
        modes.append(pytest.param("basic", True, id="basic-no-landlock"))
    return modes


@pytest.mark.parametrize("sandbox, no_landlock", plotting_modes())
def test_leftover_plotting_code_draws_headless_and_leaves_nothing(sandbox, no_landlock, tmp_path, monkeypatch):
    """pyplot imported, drawn, saved and shown at import and in a call: drawn on Agg, saved to
    a file as a no-op (to a buffer for real), with the cell's plotting folder as MPLCONFIGDIR,
    in which nothing may be written or carried over."""
    monkeypatch.setenv(isolation.SANDBOX_ENV, sandbox)
    if no_landlock:
        monkeypatch.setattr(isolation, "_chosen", {})
        monkeypatch.setattr(isolation, "landlock_abi", lambda: 0)
        assert isolation.choose().filesystem == "permissions"
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "lab.py").write_text(PLOTTING)
    with start_forkserver(tmp_path / "s", Limits(import_seconds=60)) as server:
        with StudentProcess("lab", tmp_path / "s", Limits(import_seconds=60), forkserver=server) as p:
            preloaded, backend, folder, png = p.call("draws")
            assert not p.call("found", "figure.png")
            assert p.call("leaves_a_file", "note.txt").startswith("refused")
            fonts = [name for name in server.cell.config["scratch_keep"] if name.startswith("fontlist")]
            assert len(fonts) == 1 and p.call("found", fonts[0])    # the grader's font list
        (server.cell.scratch_host / "left.txt").write_text("as if a write got through")
        with StudentProcess("lab", tmp_path / "s", Limits(), forkserver=server) as p:
            assert not p.call("found", "left.txt") and p.call("found", fonts[0])
        scratch = server.cell.scratch_host
    assert (preloaded, backend, png) == (True, "module://_robograde_plotting", "89504e47")
    assert folder == (isolation.SCRATCH_MOUNT if sandbox == "jail" else str(scratch))
    assert not scratch.exists()                     # removed with the cell
