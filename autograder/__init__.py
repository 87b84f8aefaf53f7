"""robograde: autograded robotics labs.

The grading pipeline, one step per module:
    labs      find a lab folder and its scenarios (discover, don't register)
    worker    isolate: student code runs in a restricted subprocess, plain data over pipes
    pipeline  run every scenario against a submission, measure and score it
    report    render the standalone report.html
    batch     grade a class: parallel, resumable, grades.csv
    release   generate the student template from the reference (nbgrader's ClearSolutions)
"""
from pathlib import Path

__version__ = "0.1.0"

# The instructor's repository: assignments/, reference/, student_template/ live beside the package.
PROJECT_ROOT = Path(__file__).resolve().parent.parent
