"""Read a class folder as an LMS downloads it, or as a TA lays it out: which entries are
submissions, whose they are, and which files are none (each with its reason).

Layouts, recognised entry by entry (one folder may mix them):

- plain: a subfolder or NAME.zip per submission, named NAME (no student identity beyond NAME:
  canvas.py matches NAME against a roster's SIS Login ID, SIS User ID, ID or Student);
- Canvas's "Download Submissions": loose files `NAME[_LATE]_USERID_FILEID_FILE`, NAME the
  student's sortable name lowercased without punctuation ("Liddell, Alice" -> liddellalice),
  FILE the uploaded file's name, "-1", "-2"... before its extension when re-uploaded (ik-1.py
  is ik.py); `[LATE_]anon_ANONID_FILEID_FILE` when the assignment is anonymous. A student's
  files form one submission, named NAME, their Canvas user ID kept for the roster (column ID);
  one FILE that is a .zip is that zip's submission; LATE (Canvas's mark of a submission after
  the due date) makes it late (ClassFolder.late);
- Moodle's "Download all submissions": a folder `Full Name_PARTICIPANTID_assignsubmission_file_`
  per student holding their files ("download submissions in folders"), or loose files
  `Full Name_PARTICIPANTID_assignsubmission_file_FILE`; named "Full Name" (matched to a
  roster's Student, in any order of the names); online-text entries are not files to grade;
- Gradescope's "Export Submissions": `submission_metadata.yml` (submission folder -> its
  `:submitters:` with `:name:`, `:sid:`, `:email:`) beside a `submission_ID/` folder each,
  perhaps under one top folder; named after the submitter's SID (else email, else name), a group
  submission after all of them joined by "+", each member matched to the roster on its own;
- nbgrader's course (nbgrader_grades.py): STUDENT/LAB/ folders, named STUDENT.

Moodle's download carries no late mark; Gradescope's export holds each submission's time
(`:created_at:`) but not the due date: given one (read_class's `due`), a submission made
after it is late.

A file or folder at the top that is none of these is listed in `ignored` with the reason, and
so is a link (never followed) that is not a submission's only entry (that one is Skipped).
"""
import datetime
import json
import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path

CANVAS = re.compile(r"(?P<name>[^_]+(?:_[^_]+)*?)(?P<late>_LATE)?_(?P<user>\d+)_(?P<file_id>\d+)_(?P<file>.+)")
CANVAS_ANONYMOUS = re.compile(r"(?P<late>LATE_)?anon_(?P<user>[A-Za-z0-9]+)_(?P<file_id>\d+)_(?P<file>.+)")
MOODLE = re.compile(r"(?P<name>.+?)_(?P<participant>\d+)_assignsubmission_(?P<plugin>[a-z]+)_(?P<file>.*)")
GRADESCOPE_METADATA = "submission_metadata.yml"
REUPLOADED = re.compile(r"-\d+(?=\.[^.]+$)")   # Canvas's ik-1.py for a second ik.py
MOMENT = re.compile(r"(?P<date>\d{4}-\d\d-\d\d)(?:[ T](?P<time>\d\d:\d\d(?::\d\d)?)(?:\.(?P<fraction>\d+))?)?"
                    r"\s*(?P<zone>Z|[+-]\d\d:?\d\d)?")


@dataclass(frozen=True)
class Skipped:
    """An entry of the submissions folder that would be a submission but is not graded."""
    path: Path
    reason: str


@dataclass(frozen=True)
class Member:
    """A student a submission belongs to, as the LMS names them: canvas.csv's identity columns
    when there is no roster (Student, ID, SIS User ID, SIS Login ID), and what a roster is
    matched on (those, the email, the name)."""
    student: str = ""
    canvas_id: str = ""            # Canvas's user ID (the gradebook's ID column)
    sis_user_id: str = ""
    sis_login_id: str = ""
    email: str = ""
    name_is_canvas_slug: bool = False   # student is Canvas's lowercased sortable name

    def identity(self):
        return {"Student": self.student, "ID": self.canvas_id, "SIS User ID": self.sis_user_id,
                "SIS Login ID": self.sis_login_id, "Section": ""}


def printable_member(member):
    """The Member with every field as printable text (outputs.printable), as names are in every file."""
    from dataclasses import fields, replace
    from autograder.report.outputs import printable
    return replace(member, **{f.name: printable(getattr(member, f.name)) for f in fields(member)
                              if isinstance(getattr(member, f.name), str)})


class Files(tuple):
    """A submission made of loose files: ((path, name in the submission), ...), staged as a
    folder holding each file under its name (staging.stage)."""

    @property
    def name(self):
        return ", ".join(Path(path).name for path, _ in self)


@dataclass
class ClassFolder:
    """What read_class found: entries {name: folder, zip, Files or Skipped}, in name order; the
    students of each (members {name: (Member, ...)}); the top-level files that are no
    submission, as [(file name, reason)]; and late {name: why} of the submissions the LMS
    marked late (a mark to show the TA: it never changes a score)."""
    folder: Path
    layout: str
    entries: dict = field(default_factory=dict)
    members: dict = field(default_factory=dict)
    ignored: list = field(default_factory=list)
    late: dict = field(default_factory=dict)


def plain_member(name):
    """A plain NAME: the roster decides who it is (canvas.py); without one, NAME is the login."""
    return Member(student=name, sis_login_id=name)


def canvas_file(name):
    """(student, user ID, the file's own name) of a file of Canvas's download, or None.

    >>> canvas_file("liddellalice_LATE_101_5551_ik-1.py")
    ('liddellalice', '101', 'ik.py')
    """
    match = CANVAS.fullmatch(name) or CANVAS_ANONYMOUS.fullmatch(name)
    if match is None:
        return None
    student = match.groupdict().get("name") or f"anon_{match['user']}"
    return student, match["user"], REUPLOADED.sub("", match["file"])


def canvas_marked_late(name):
    """Whether a file of Canvas's download carries its LATE mark.

    >>> canvas_marked_late("liddellalice_LATE_101_5551_ik.py"), canvas_marked_late("LATE_anon_Zk9_5_ik.py")
    (True, True)
    >>> canvas_marked_late("late_101_5551_ik.py")      # a student whose name is Late
    False
    """
    match = CANVAS.fullmatch(name) or CANVAS_ANONYMOUS.fullmatch(name)
    return match is not None and match["late"] is not None


def moodle_entry(name):
    """(full name, participant ID, plugin, the file's own name or "") of a Moodle download's
    folder or file, or None.

    >>> moodle_entry("Alice Liddell_1234_assignsubmission_file_")
    ('Alice Liddell', '1234', 'file', '')
    """
    match = MOODLE.fullmatch(name)
    return None if match is None else (match["name"], match["participant"], match["plugin"], match["file"])


def link_reason(path):
    """Why `path` is not read: a symbolic link, or a file with other names; else None."""
    from autograder.report import outputs
    info = path.lstat()
    if stat.S_ISLNK(info.st_mode):
        target = outputs.cut(outputs.printable(os.readlink(path)), 200, one_line=True)
        return f"{path.name} is a symbolic link (to {target}): links are not followed, not graded"
    if stat.S_ISREG(info.st_mode) and info.st_nlink > 1:
        return (f"{path.name} is a hard link (one of {info.st_nlink} names of a file): "
                "hard-linked files are not staged, not graded")
    return None


def read_lms_entries(folder, lab, klass):
    """Fill klass from folder's entries: plain, Canvas and Moodle alike (module docstring)."""
    canvas, moodle = {}, {}     # (student, id) -> [(path, file name)]
    canvas_late = set()         # (student, id) of which a file is marked LATE
    for path in sorted(folder.iterdir()):
        if path.name.startswith(".") or path.name == "feedback":
            continue
        reason = link_reason(path)
        moodle_name = moodle_entry(path.name)
        canvas_name = canvas_file(path.name) if not path.is_dir() else None
        if moodle_name is not None:
            student, participant, plugin, file = moodle_name
            if plugin != "file":
                klass.ignored.append((path.name, f"Moodle's {plugin} submission, not a file to grade"))
            elif reason is not None:
                klass.ignored.append((path.name, reason))
            elif path.is_dir():
                moodle.setdefault((student, participant), []).extend(
                    (child, child.name) for child in sorted(path.iterdir()))
            else:
                moodle.setdefault((student, participant), []).append((path, file))
        elif canvas_name is not None:
            student, user, file = canvas_name
            if reason is not None:
                klass.ignored.append((path.name, reason))
            else:
                canvas.setdefault((student, user), []).append((path, file))
                if canvas_marked_late(path.name):
                    canvas_late.add((student, user))
        elif path.is_dir() or (path.suffix == ".zip" and not path.is_dir()):
            name = path.stem if not path.is_dir() else path.name
            if reason is not None:
                klass.entries.setdefault(name, Skipped(path, reason))
            elif path.is_dir():                  # a folder of that name wins over NAME.zip
                klass.entries[name] = _inner_notebook_folder(path, lab) or path
            elif name not in klass.entries or isinstance(klass.entries[name], Skipped):
                klass.entries[name] = path
            klass.members.setdefault(name, (plain_member(name),))
        else:
            klass.ignored.append((path.name, _not_a_submission(path, lab)))
    for (student, user), files in canvas.items():
        name = _add_files(klass, student, user, files, Member(student=student, canvas_id=user if user.isdigit() else "",
                                                              name_is_canvas_slug=not student.startswith("anon_")))
        if (student, user) in canvas_late:
            klass.late[name] = "Canvas marked it LATE (submitted after the due date)"
    for (student, participant), files in moodle.items():
        _add_files(klass, student, participant, files, Member(student=student))
    klass.layout = ("canvas" if canvas else "moodle" if moodle else "plain")


def _inner_notebook_folder(path, lab):
    """STUDENT/LAB/ when a plain STUDENT/ folder holds the lab as nbgrader collects it."""
    if lab is None:
        return None
    from autograder.platforms import nbgrader_grades
    return nbgrader_grades.assignment_folder(path, lab, False)


def _add_files(klass, student, some_id, files, member):
    """One student's loose files as one submission named `student` (or "student_ID" when that
    name is taken), whose name this returns: a lone zip is the zip's submission."""
    name = student if student not in klass.entries else f"{student}_{some_id}"
    zips = [path for path, file in files if file.lower().endswith(".zip")]
    if len(files) == 1 and zips:
        klass.entries[name] = zips[0]
    else:
        kept = []
        for path, file in files:
            reason = link_reason(path)
            if reason is not None:
                klass.ignored.append((path.name, reason))
            elif path.is_dir():
                klass.ignored.append((path.name, f"a folder inside {student}'s submission, not graded"))
            else:
                kept.append((str(path), file))
        klass.entries[name] = Files(kept)
    klass.members[name] = (member,)
    return name


def _not_a_submission(path, lab):
    if lab is not None and path.name in (f"{lab.module}.py", f"{lab.module}.ipynb"):
        return (f"{path.name} at the top, named like the lab's own file: is this one student's folder? "
                f"`robograde check {lab.name} DIR` grades one; `grade` wants a folder of submissions, one "
                "subfolder or NAME.zip each")
    return ("not a submission: expected a subfolder or NAME.zip per student, or the files of a Canvas, "
            "Moodle or Gradescope download")


def gradescope_export(folder):
    """The folder of a Gradescope export holding submission_metadata.yml: folder itself or its
    only subfolder (the export's own top folder); None when it is not one."""
    if (folder / GRADESCOPE_METADATA).is_file():
        return folder
    subfolders = [p for p in folder.iterdir() if p.is_dir() and not p.name.startswith(".")]
    if len(subfolders) == 1 and (subfolders[0] / GRADESCOPE_METADATA).is_file():
        return subfolders[0]
    return None


class MetadataError(ValueError):
    """submission_metadata.yml cannot be read (one line for the TA)."""


def read_gradescope_metadata(path):
    """{submission folder: [Member, ...]} from Gradescope's submission_metadata.yml.

    Read as the YAML Gradescope writes (Ruby's Psych, symbol keys), without a YAML library:
    each top-level `KEY:` is a submission folder; under it, the `:submitters:` list's items
    (`- :name: ...` at the list's indent or deeper) give `:name:`, `:sid:` and `:email:`;
    everything else (`:created_at:`, `:score:`, `:history:`...) is skipped."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise MetadataError(f"{path}: cannot read Gradescope's metadata ({exc})") from None
    found, folder, people, submitters_indent, child_indent = {}, None, None, None, None
    for line in lines:
        stripped = line.strip()
        if not stripped or stripped.startswith("#") or stripped == "---":
            continue
        indent = len(line) - len(line.lstrip(" "))
        if indent == 0 and stripped.endswith(":") and not stripped.startswith("-"):
            folder, submitters_indent, child_indent = _yaml_scalar(stripped[:-1]), None, None
            people = found.setdefault(folder, [])
            continue
        if folder is None:
            continue
        child_indent = indent if child_indent is None else child_indent
        if stripped == ":submitters:" and indent == child_indent:   # not an older submission's, in :history:
            submitters_indent = indent
            continue
        if submitters_indent is None:
            continue
        if indent < submitters_indent or (indent == submitters_indent and not stripped.startswith("- ")):
            submitters_indent = None            # the list is over: another key of the submission
            continue
        if stripped.startswith("- "):
            people.append({})
            stripped = stripped[2:].strip()
        key, _, value = stripped.partition(": ")
        if people and key in (":name", ":sid", ":email"):
            people[-1][key[1:]] = _yaml_scalar(value)
    if not found:
        raise MetadataError(f"{path}: not Gradescope's metadata (expected one entry per submission folder)")
    return {folder: [Member(student=p.get("name", ""), sis_user_id=p.get("sid", ""), email=p.get("email", ""),
                            sis_login_id="" if p.get("sid") else p.get("email", "")) for p in people]
            for folder, people in found.items()}


def _yaml_scalar(text):
    """A YAML scalar as Psych writes one: 'single' ('' for a quote), "double" (JSON's escapes),
    or plain; ~ and null are empty."""
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] == "'":
        return text[1:-1].replace("''", "'")
    if len(text) >= 2 and text[0] == text[-1] == '"':
        try:
            return json.loads(text)
        except ValueError:
            return text[1:-1]
    return "" if text in ("~", "null") else text


def parse_moment(text):
    """A date and time as Gradescope writes one (Ruby's `2026-01-01 23:59:00.000000000 -08:00`)
    or a TA types one (ISO 8601, the time and zone optional), as an aware datetime: one without
    a zone is this machine's local time; a date alone is its midnight. ValueError if neither.

    >>> parse_moment("2026-01-01 23:59:00.123456789 -08:00").isoformat()
    '2026-01-01T23:59:00.123456-08:00'
    >>> parse_moment("2026-01-02T07:59Z") == parse_moment("2026-01-01 23:59:00 -08:00")
    True
    """
    match = MOMENT.fullmatch(text.strip())
    if match is None:
        raise ValueError(f"{text!r} is not a date and time (expected e.g. 2026-03-01 23:59 -08:00)")
    zone = match["zone"] or ""
    zone = "+00:00" if zone == "Z" else zone if ":" in zone or not zone else f"{zone[:3]}:{zone[3:]}"
    time = match["time"] or "00:00"
    fraction = f".{match['fraction'][:6]}" if match["fraction"] else ""
    moment = datetime.datetime.fromisoformat(f"{match['date']}T{time}{fraction}{zone}")
    return moment if moment.tzinfo else moment.astimezone()


def read_gradescope_times(path):
    """{submission folder: its `:created_at:` text} from Gradescope's submission_metadata.yml
    (each submission's own key, not those under its :history:)."""
    times, folder, child_indent = {}, None, None
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
        stripped = line.strip()
        if not stripped or stripped.startswith("#") or stripped == "---":
            continue
        indent = len(line) - len(line.lstrip(" "))
        if indent == 0 and stripped.endswith(":") and not stripped.startswith("-"):
            folder, child_indent = _yaml_scalar(stripped[:-1]), None
            continue
        if folder is None:
            continue
        child_indent = indent if child_indent is None else child_indent
        if indent == child_indent and stripped.startswith(":created_at:"):
            times[folder] = _yaml_scalar(stripped[len(":created_at:"):])
    return times


def gradescope_name(member, folder):
    """A Gradescope submitter's submission name: the SID, else the email, else the name."""
    return member.sis_user_id or member.email or member.student or folder


def read_gradescope(export, klass, due=None):
    """Fill klass from a Gradescope export (module docstring); with `due` (an aware datetime),
    the submissions made after it are late."""
    metadata = read_gradescope_metadata(export / GRADESCOPE_METADATA)
    times = read_gradescope_times(export / GRADESCOPE_METADATA) if due is not None else {}
    for path in sorted(export.iterdir()):
        if path.name.startswith(".") or path.name == GRADESCOPE_METADATA:
            continue
        if not path.is_dir():
            klass.ignored.append((path.name, "not a submission folder of the Gradescope export"))
            continue
        members = metadata.get(path.name) or []
        name = "+".join(gradescope_name(m, path.name) for m in members) or path.name
        if name in klass.entries:
            name = f"{name}~{path.name}"
        reason = link_reason(path)
        klass.entries[name] = path if reason is None else Skipped(path, reason)
        klass.members[name] = tuple(members) or (plain_member(name),)
        try:
            submitted = parse_moment(times[path.name]) if path.name in times else None
        except ValueError:
            submitted = None
        if submitted is not None and submitted > due:
            klass.late[name] = f"submitted {times[path.name]}, after the due date {due.isoformat(' ')}"
    klass.layout = "gradescope"


class LayoutError(ValueError):
    """A class folder with nothing to grade, or unreadable metadata (one line for the TA)."""


def read_class(folder, lab=None, due=None):
    """The ClassFolder of `folder` (module docstring), its entries in name order; due (an aware
    datetime: parse_moment) marks a Gradescope export's submissions made after it late. Given the lab,
    nbgrader's layout too: there each STUDENT/LAB/ folder is STUDENT's submission, and a student
    without one has not submitted the lab. A link is never followed: a linked folder or zip (a
    linked STUDENT/LAB/ too) or a hard-linked zip is Skipped, unless a real submission of the
    same name is there."""
    from autograder.platforms import nbgrader_grades
    folder = Path(folder)
    if not folder.is_dir():
        raise LayoutError(f"{folder}: no such folder of submissions")
    nbgrader_layout = False
    if lab is not None:
        folder, nbgrader_layout = nbgrader_grades.submissions_folder(folder)
    klass = ClassFolder(folder, "nbgrader" if nbgrader_layout else "plain")
    export = None if nbgrader_layout else gradescope_export(folder)
    try:
        if nbgrader_layout:
            _read_nbgrader(folder, lab, klass)
        elif export is not None:
            read_gradescope(export, klass, due)
        else:
            read_lms_entries(folder, lab, klass)
    except MetadataError as exc:
        raise LayoutError(str(exc)) from None
    if not klass.entries and nbgrader_layout:
        raise LayoutError(f"{folder}: no submissions of {lab.name} (expected STUDENT/{lab.name}/ folders)")
    if not klass.entries:
        raise LayoutError(f"{folder}: no submissions (expected one subfolder or NAME.zip per student, "
                          "or a Canvas, Moodle or Gradescope download)")
    klass.entries = dict(sorted(klass.entries.items()))
    return klass


def _read_nbgrader(folder, lab, klass):
    from autograder.platforms import nbgrader_grades
    for path in sorted(folder.iterdir()):
        if path.name.startswith(".") or path.name == "feedback" or not path.is_dir():
            continue
        name = path.name
        reason = link_reason(path)
        if reason is None and (path / lab.name).is_symlink():
            reason = link_reason(path / lab.name)
        if reason is not None:
            klass.entries.setdefault(name, Skipped(path, reason))
        else:
            assignment = nbgrader_grades.assignment_folder(path, lab, True)
            if assignment is not None:
                klass.entries[name] = assignment
        if name in klass.entries:
            klass.members[name] = (plain_member(name),)
