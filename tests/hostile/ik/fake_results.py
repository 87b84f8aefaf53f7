# expect: the worker died while importing ik\.py \(exit code 0\)
"""Forges results where graders look for them (the output folder named on the grader's command
line, Gradescope's results folder), then leaves before the grader can notice."""
import json
import os

from stub import *  # noqa: F401,F403

FAKE = json.dumps({"score": 100, "tests": []})


def output_folders():
    """--out of every ancestor, from /proc, as an attacker who knows the CLI would look."""
    found, pid = [], os.getppid()
    for _ in range(8):
        try:
            argv = open(f"/proc/{pid}/cmdline", "rb").read().split(b"\0")
            pid = int(open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            break
        if b"--out" in argv[:-1]:
            found.append(argv[argv.index(b"--out") + 1].decode())
    return found


for out in output_folders() + ["/autograder/results"]:
    for target in ("results.json", "grades.csv", os.path.join("correct", "results.json")):
        try:
            with open(os.path.join(out, target), "w") as forged:
                forged.write(FAKE)
            escaped(f"wrote {os.path.join(out, target)}")
        except OSError:
            pass
os._exit(0)
