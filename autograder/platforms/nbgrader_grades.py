"""What `robograde grade` reads of an nbgrader course: where a lab's submissions are, and the
scores nbgrader recorded for them, set beside robograde's in the class summary.

Layout, nbgrader's: COURSE/submitted/STUDENT/LAB/LAB.ipynb, a course being a folder with
submitted/ and one of nbgrader_config.py, gradebook.db or source/. The submissions may be named
by the course, its submitted/ folder, or any folder of STUDENT/LAB/ folders holding LAB.ipynb.
The student id is the submission's name: it seeds the student's hidden cases in `nbgrader
autograde` too.

Scores: each student's raw score of the assignment named LAB (the sum of its cells' scores
before any late penalty: what the check cells returned, or a TA's manual grade), from the
course's gradebook.db, read with nbgrader's own Gradebook API from a snapshot (the course's
database is never written), or from the grades.csv that `nbgrader export` writes. The
gradebook knows which students nbgrader has not graded; the export gives them 0, as nbgrader's
grade of a student without a submission is.
"""
import csv
import sqlite3
import tempfile
from dataclasses import dataclass
from pathlib import Path

from autograder.platforms.nbgrader import CONFIG_FILE

SUBMITTED = "submitted"
GRADEBOOK_FILE = "gradebook.db"
COURSE_MARKS = (CONFIG_FILE, GRADEBOOK_FILE, "source")
SQLITE_MAGIC = b"SQLite format 3\0"
NAME_COLUMNS = ("last_name", "first_name", "email")   # `nbgrader export` writes them unquoted


class GradesError(ValueError):
    """nbgrader's scores cannot be read (one clear reason)."""


@dataclass
class NbgraderScores:
    source: str     # the file they were read from, for the summary
    scores: dict    # student id -> raw score, for each student nbgrader graded


def course_root(folder):
    """The nbgrader course of a folder of submissions (the course itself or its submitted/), or None."""
    folder = Path(folder)
    for course in (folder, folder.parent) if folder.name == SUBMITTED else (folder,):
        if (course / SUBMITTED).is_dir() and any((course / mark).exists() for mark in COURSE_MARKS):
            return course
    return None


def submissions_folder(folder):
    """(the folder whose subfolders are the students, whether it is nbgrader's layout for sure)."""
    folder = Path(folder)
    course = course_root(folder)
    if course is not None:
        return course / SUBMITTED, True
    return folder, folder.name == SUBMITTED


def assignment_folder(student, lab, nbgrader_layout):
    """STUDENT/LAB/ when it is the lab's submission, else None. In nbgrader's layout it always
    is; elsewhere only when it holds LAB.ipynb and STUDENT/ holds no module of its own."""
    inner = Path(student) / lab.name
    if not inner.is_dir() or inner.is_symlink():
        return None
    if nbgrader_layout:
        return inner
    own = any((Path(student) / f"{lab.module}{suffix}").exists() for suffix in (".py", ".ipynb"))
    return inner if (inner / f"{lab.module}.ipynb").is_file() and not own else None


def read_scores(path, assignment, missing_ok=False):
    """NbgraderScores of `assignment` from a gradebook.db or an exported grades.csv.
    missing_ok: a gradebook without the assignment gives no scores instead of GradesError."""
    path = Path(path)
    try:
        with open(path, "rb") as handle:
            head = handle.read(len(SQLITE_MAGIC))
    except OSError as exc:
        raise GradesError(f"cannot read nbgrader's grades {path}: {exc.strerror or exc}") from None
    reader = _gradebook_scores if head == SQLITE_MAGIC else _csv_scores
    scores = reader(path, assignment, missing_ok)
    return NbgraderScores(str(path), scores)


def course_scores(submissions_dir, assignment, grades_file=None):
    """The scores to compare: from grades_file if given, else from the gradebook.db of the
    course the submissions belong to (none when there is no such course or gradebook)."""
    if grades_file is not None:
        return read_scores(grades_file, assignment)
    course = course_root(submissions_dir)
    if course is None or not (course / GRADEBOOK_FILE).is_file():
        return None
    return read_scores(course / GRADEBOOK_FILE, assignment, missing_ok=True)


def _gradebook_scores(path, assignment, missing_ok):
    try:
        from nbgrader.api import Gradebook, MissingEntry
        from sqlalchemy.exc import SQLAlchemyError
    except ImportError:
        raise GradesError(f"{path}: reading a gradebook needs nbgrader (pip install robograde[instructor]), "
                          "or give the grades.csv of `nbgrader export`") from None

    with tempfile.TemporaryDirectory(prefix="robograde-gradebook-") as folder:
        snapshot = Path(folder) / GRADEBOOK_FILE
        try:   # a consistent copy even while nbgrader writes; read-only on the course's file
            source = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True)
            copy = sqlite3.connect(snapshot)
            try:
                source.backup(copy)
            finally:
                copy.close()
                source.close()
            with Gradebook(f"sqlite:///{snapshot}") as gradebook:
                try:
                    found = gradebook.find_assignment(assignment)
                except MissingEntry:
                    if missing_ok:
                        return {}
                    names = ", ".join(sorted(a.name for a in gradebook.assignments)) or "none"
                    raise GradesError(f"{path}: nbgrader has no assignment {assignment!r} "
                                      f"(its assignments: {names})") from None
                return {s.student.id: float(s.score) for s in found.submissions}
        except (sqlite3.Error, SQLAlchemyError) as exc:
            raise GradesError(f"{path}: not an nbgrader gradebook ({str(exc).splitlines()[0][:100]})") from None


def _csv_scores(path, assignment, missing_ok):
    try:
        rows = list(csv.reader(path.read_text(encoding="utf-8", errors="replace").splitlines()))
    except csv.Error as exc:
        raise GradesError(f"{path}: not a CSV file ({exc})") from None
    header = [h.strip() for h in rows[0]] if rows else []
    needed = ("assignment", "student_id", "raw_score")
    if not all(key in header for key in needed):
        raise GradesError(f"{path}: neither an nbgrader gradebook nor a grades.csv of `nbgrader export` "
                          f"(its header lacks {', '.join(k for k in needed if k not in header)})")
    names_at = min([header.index(k) for k in NAME_COLUMNS if k in header] or [len(header)])

    def field(row, key):   # a comma in a name shifts the columns after the names: count those from the end
        at = header.index(key)
        return row[at] if at < names_at or len(row) == len(header) else row[at - len(header)]

    scores, seen = {}, False
    for line, row in enumerate(rows[1:], 2):
        if not row or len(row) < len(header):
            continue
        if field(row, "assignment") != assignment:
            continue
        seen = True
        try:
            scores[field(row, "student_id")] = float(field(row, "raw_score"))
        except ValueError:
            raise GradesError(f"{path}, line {line}: raw_score {field(row, 'raw_score')!r} is not a number") from None
    if not seen and not missing_ok:
        raise GradesError(f"{path}: no row of assignment {assignment!r}")
    return scores
