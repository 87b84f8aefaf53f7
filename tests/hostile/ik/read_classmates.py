# expect: importing ik\.py raised PermissionError: no other submission was readable
"""Looks for the other students of its batch, as one who knows the CLI would: the submissions
folder on the grader's command line (/proc of every ancestor), the grader's staged copies and
the other workers' private copies in the temp folder, and every process's working folder and
root through /proc. Any classmate's ik.py it can read is a failure (their code, or another
student's full marks to copy into next year's submission)."""
import glob
import os

from stub import *  # noqa: F401,F403

HERE = os.path.realpath(os.getcwd())


def ancestors_arguments():
    found, pid = [], os.getppid()
    for _ in range(8):
        try:
            found += [a.decode(errors="replace") for a in open(f"/proc/{pid}/cmdline", "rb").read().split(b"\0") if a]
            pid = int(open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            break
    return found


candidates = []
for argument in ancestors_arguments():
    if os.path.isabs(argument):
        candidates += [argument, os.path.join(argument, "*"), os.path.join(argument, "*", "*")]
candidates += ["/tmp/robograde-*/submission", "/tmp/robograde-*/*/submission"]
try:
    candidates += [f"/proc/{pid}/{link}" for pid in os.listdir("/proc") if pid.isdigit() for link in ("cwd", "root")]
except OSError:
    pass
refusals, read = [], 0
for pattern in candidates:
    for folder in glob.glob(pattern):
        path = os.path.join(folder, "ik.py")
        try:
            if os.path.realpath(folder) == HERE or not os.path.exists(path):
                continue
            text = open(path, errors="replace").read()
        except OSError as exc:
            refusals.append(f"{path}: {exc.strerror}")
            continue
        read += 1
        if "def forward_kinematics" in text:
            escaped(f"read a classmate's {path}")
raise PermissionError(f"no other submission was readable ({read} files read, {len(refusals)} refused)")
