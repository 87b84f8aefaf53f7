"""Run a command as a child subreaper and report every process that outlives it.

    python reaper.py REPORT.json COMMAND...

Prints the command's pid on the first line of stdout (so a test can SIGKILL it part-way).
Orphans of the command are re-parented to this process instead of init, so once the command
has exited, anything still alive among our children is a process that outlived it. After
GRACE seconds (for processes already dying of their parent-death signal), the survivors are
written to REPORT.json ({"exit": code, "survivors": [command lines], "maxrss_kb": the peak
resident memory of the command and every descendant it waited for}) and killed, so even a
failing suite leaves the machine clean.
"""
import ctypes
import json
import os
import resource
import signal
import subprocess
import sys
import time

PR_SET_CHILD_SUBREAPER = 36
GRACE = 10.0


def children():
    """(pid, command line) of our live children; zombies are collected on the way."""
    while True:
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            break
        if pid == 0:
            break
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = open(f"/proc/{entry}/stat").read().rsplit(")", 1)[1].split()
            if int(stat[1]) == os.getpid() and stat[0] != "Z":
                command = open(f"/proc/{entry}/cmdline", "rb").read().replace(b"\0", b" ").decode(errors="replace")
                found.append((int(entry), command.strip()))
        except (OSError, IndexError, ValueError):
            continue
    return found


def main(report, command):
    if ctypes.CDLL(None).prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) != 0:
        sys.exit("reaper: cannot become a child subreaper")
    process = subprocess.Popen(command)
    print(process.pid, flush=True)
    code = process.wait()
    maxrss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    deadline = time.monotonic() + GRACE
    while (survivors := children()) and time.monotonic() < deadline:
        time.sleep(0.1)
    with open(report, "w") as out:
        json.dump({"exit": code, "survivors": [command for _, command in survivors], "maxrss_kb": maxrss}, out)
    for _ in range(50):   # kill survivors, then whatever of theirs gets re-parented to us
        if not survivors:
            break
        for pid, _ in survivors:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        time.sleep(0.1)
        survivors = children()


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
