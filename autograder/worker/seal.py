"""Sealing the sandbox, from inside the worker, before the student's module is imported.

child.py loads this file by path inside the sandbox: a forkserver enter()s once (as the grader
started it), each worker it forks enter_forked()s and seal()s itself once numpy is loaded. What
the worker applies, in both modes of the grader's sandbox (autograder/sandbox/isolation.py):
  - the uid the grader gave it (a root grader gives each submission its own), dropped first;
  - rlimits with the CPU soft limit equal to the hard one (a lower soft limit sends SIGXCPU,
    which student code can catch), death with the grader (PR_SET_PDEATHSIG), no new privileges;
  - each worker in an IPC namespace of its own, where the kernel lets an unprivileged process
    make one (through a user namespace mapping its uid to itself, its capabilities dropped);
  - Landlock in basic mode, where the kernel has it: an allow-list of readable paths;
  - a seccomp filter (libseccomp through ctypes) refusing exec, fork (threads are allowed: some
    numerical code uses them, and RLIMIT_NPROC bounds them), sockets, SysV IPC (pybullet's
    SHARED_MEMORY), ptrace, signals to any other process (kill and its kin, and the kernel's
    own: an fd's owner for SIGIO, F_SETSIG, O_ASYNC), the stop signals even to itself, and
    timers that signal (a stopped worker would cost the grader its whole timeout, not the
    student a crash), io_uring (it bypasses seccomp),
    namespaces, and every file write (open for writing, create, remove, rename, chmod...);
    and what would carry a message between workers that share nothing writable: file locks
    and leases, POSIX message queues, inotify, shared file mappings (a futex on one), probes
    of the page cache, a file's write-lifetime hint (its owner may set it without writing), a changed parent-death signal, and the resource limits, priority or
    CPUs of any other process.
Refused calls fail with EPERM, so the student sees a PermissionError with the line that caused it.

Standard library only, and nothing of the grader's: the grader imports this module (for
die_with_parent and the probes landlock_abi and libseccomp_version), never the other way round.
"""
import ctypes
import errno
import os
import signal
import stat
import struct
import sys

try:   # POSIX only: on Windows a worker runs without resource limits (process mode)
    import resource
except ImportError:
    resource = None

PR_SET_PDEATHSIG, PR_SET_NO_NEW_PRIVS = 1, 38
SIGKILL = getattr(signal, "SIGKILL", 9)


def _prctl(option, value):
    if not sys.platform.startswith("linux"):   # a student's Mac or Windows: only rlimits, if any
        return
    libc = ctypes.CDLL(None, use_errno=True)
    if not hasattr(libc, "prctl"):
        return
    if libc.prctl(option, ctypes.c_ulong(value), 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), f"prctl({option}) failed")


def die_with_parent(parent_pid):
    """For a batch's grading processes: SIGKILL when the batch process dies, even by SIGKILL,
    so no grading (and no worker) outlives it."""
    _prctl(PR_SET_PDEATHSIG, SIGKILL)
    if os.getppid() != parent_pid:
        os._exit(1)


def enter(config, cpu=True):
    """Become the worker's uid, die with the grader, cap resources (a forkserver leaves the CPU
    limit to each worker it forks: enter_forked)."""
    _prctl(PR_SET_NO_NEW_PRIVS, 1)
    if config.get("uid") is not None:
        os.setgroups([])
        os.setresgid(config["gid"], config["gid"], config["gid"])
        os.setresuid(config["uid"], config["uid"], config["uid"])
    _prctl(PR_SET_PDEATHSIG, SIGKILL)   # after the uid change, which clears it
    if config.get("parent") and os.getppid() != config["parent"]:
        os._exit(1)                             # the grader died before we could notice
    for name, value in config.get("rlimits", {}).items():
        if cpu or name != "RLIMIT_CPU":
            resource.setrlimit(getattr(resource, name), (value, value))


def enter_forked(config, server_pid):
    """In a worker forked by the forkserver: die with it (fork clears the death signal), and
    the CPU limit, counted from the fork."""
    _prctl(PR_SET_PDEATHSIG, SIGKILL)
    if os.getppid() != server_pid:
        os._exit(1)
    value = config.get("rlimits", {}).get("RLIMIT_CPU")
    if value is not None:
        resource.setrlimit(resource.RLIMIT_CPU, (value, value))


def enter_process(config):
    """In a worker of process mode (a fresh interpreter per scenario, on any platform): die with
    the grader where Linux offers it, then every resource limit of config["rlimits"] this
    platform has (none on Windows; RLIMIT_AS is left alone on macOS, which does not apply it to
    what a process maps). A limit above the process's hard limit is lowered to it; one the
    system refuses is skipped, since the student's own code on their own machine needs no more
    to be graded. Returns the layers applied, in words ("resource limits (cpu, fsize, ...)")."""
    layers = []
    if sys.platform.startswith("linux"):
        _prctl(PR_SET_PDEATHSIG, SIGKILL)
        if config.get("parent") and os.getppid() != config["parent"]:
            os._exit(1)                         # the grader died before we could notice
        layers.append("death with the grader")
    applied = []
    for name, value in (config.get("rlimits", {}) if resource is not None else {}).items():
        number = getattr(resource, name, None)
        if number is None or (name == "RLIMIT_AS" and sys.platform == "darwin"):
            continue
        try:
            hard = resource.getrlimit(number)[1]
            value = value if hard == resource.RLIM_INFINITY else min(value, hard)
            resource.setrlimit(number, (value, value))
        except (ValueError, OSError):
            continue
        applied.append(name[len("RLIMIT_"):].lower())
    if applied:
        layers.append(f"resource limits ({', '.join(applied)})")
    return layers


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
    """The kernel's Landlock ABI version, 0 when it has none (and on every system but Linux,
    where the syscall's number is another call's)."""
    if not sys.platform.startswith("linux"):
        return 0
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
# Windows has none of these: seccomp never runs there, the numbers only fill the table.
STOP_SIGNALS = tuple(getattr(signal, name, number) for name, number in
                     (("SIGSTOP", 19), ("SIGTSTP", 20), ("SIGTTIN", 21), ("SIGTTOU", 22)))
REFUSED_ARGUMENT = {       # (syscall, argument): the values refused, whatever the others
    # An fd's owner gets SIGIO (or F_SETSIG's signal) from the kernel, past the kill() rules.
    ("fcntl", 1): (8, 10, 15,                        # F_SETOWN, F_SETSIG, F_SETOWN_EX
                   5, 6, 7, 36, 37, 38,              # F_GETLK, F_SETLK(W), F_OFD_GETLK, F_OFD_SETLK(W)
                   1024, 1026,                       # F_SETLEASE, F_NOTIFY
                   1036),                            # F_SET_RW_HINT: kept by the inode, read back by the next worker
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


def libseccomp_version():
    """libseccomp's version ("2.5.4"), "" when it is missing."""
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
        # Imported here: ctypes.util imports subprocess and shutil, which every worker's
        # start would pay for at the top, for a fallback that is rarely needed.
        from ctypes.util import find_library
        name = find_library("seccomp")
        try:
            return ctypes.CDLL(name, use_errno=True) if name else None
        except OSError:
            return None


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
