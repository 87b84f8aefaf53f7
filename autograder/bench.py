"""make bench: seconds per submission per lab (1 and 2 workers) and the worker's costs.

    python -m autograder.bench [--copies N] [--write docs/benchmarks.md]

Timings live here and in docs/benchmarks.md, never in tests.
"""
import argparse
import io
import os
import platform
import shutil
import statistics
import sys
import tempfile
import time
from contextlib import redirect_stderr
from pathlib import Path

from .batch import grade_batch
from .labs import all_lab_names, load_lab
from .worker.sandbox import StudentProcess


def worker_costs(rounds=2000):
    """(start-up to ready in ms, round trip of a 6-float call in us)."""
    with tempfile.TemporaryDirectory() as folder:
        Path(folder, "bench.py").write_text("def f(*a):\n    return a[:2]\n")
        starts = []
        for _ in range(5):
            started = time.perf_counter()
            with StudentProcess("bench", folder) as process:
                process.wait_ready()
                starts.append(time.perf_counter() - started)
        with StudentProcess("bench", folder) as process:
            process.call("f", 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
            started = time.perf_counter()
            for _ in range(rounds):
                process.call("f", 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
            per_call = (time.perf_counter() - started) / rounds
    return 1000 * statistics.median(starts), 1e6 * per_call


def seconds_per_submission(lab, copies, jobs):
    sample = next((f for f in sorted(lab.examples_dir.glob("*/")) if f.name == "correct"), None)
    if sample is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        batch = Path(tmp, "class")
        for i in range(copies):
            shutil.copytree(sample, batch / f"student{i:03d}")
        started = time.perf_counter()
        with redirect_stderr(io.StringIO()):
            grade_batch(lab, batch, Path(tmp, "out"), jobs=jobs, force=True)
        return (time.perf_counter() - started) / copies


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--copies", type=int, default=4, help="submissions per batch")
    parser.add_argument("--write", help="also write the table to this Markdown file")
    args = parser.parse_args(argv)
    os.environ.setdefault("ROBOGRADE_SECRET", "bench")
    start_ms, call_us = worker_costs()
    rows = []
    for name in all_lab_names():
        lab = load_lab(name)
        one = seconds_per_submission(lab, args.copies, 1)
        if one is None:
            continue
        two = seconds_per_submission(lab, args.copies, 2)
        rows.append(f"| {name} | {len(lab.scenarios())} | {one:.2f} | {two:.2f} | {one / two:.2f}x |")
    text = "\n".join([
        "# Benchmarks",
        "",
        f"Measured by `make bench` on {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, {time.strftime('%Y-%m-%d')}. A batch of {args.copies} copies of "
        "examples/LAB/correct, all scenarios (public and hidden), reports included.",
        "",
        "| lab | scenarios | s/submission, 1 worker | s/submission, 2 workers | speed-up |",
        "|---|---|---|---|---|",
        *rows,
        "",
        "| worker cost | value |",
        "|---|---|",
        f"| start to ready (interpreter + numpy + student import) | {start_ms:.0f} ms |",
        f"| call round trip, 6 floats in, 2 out (JSON frames) | {call_us:.0f} us |",
        "",
    ])
    print(text)
    if args.write:
        Path(args.write).parent.mkdir(parents=True, exist_ok=True)
        Path(args.write).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
