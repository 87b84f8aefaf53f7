"""robograde: autograded robotics labs.

One folder per step of grading, so a change has one obvious room:

    lab        what a lab is made of: its scenarios, verdicts, plots, recorded answers, and
               how the engine finds lab folders (discover, don't register)
    grade      one submission through the pipeline: stage, seed, run every scenario, score
    sandbox    the grader's side of isolation: the worker's process, its forkserver, the cell
               it runs in, the errors its code can cause
    worker     what runs inside the sandbox (standard library only, loaded by path)
    report     what people read: report.html, grading.json, grades.csv, the class summary
    batch      a class at once: parallel and resumable on this machine or a Dask cluster,
               similarity between submissions
    platforms  nbgrader, Gradescope, Canvas: the same pipeline inside each
    release    what instructors hand out: templates, the students' bundle and its audit,
               `robograde new`'s scaffold
    commands   the command line, one module per command
"""
from pathlib import Path

__version__ = "0.1.0"

# The instructor's repository: assignments/, reference/, student_template/ live beside the package.
PROJECT_ROOT = Path(__file__).resolve().parent.parent
