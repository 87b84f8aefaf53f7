"""Load a submission: copy its files into a folder the grader owns, and fingerprint them. A
submission is a folder, a .zip, or loose files given as (path, name) pairs (an LMS's download:
batch/layouts.py), each copied under its name with the folder's rules.

The copy (mode 700, the grader's alone) is what each worker's private copy is made from, so
the student's original folder is never written, and no link is followed: symbolic links, and
files with more than one hard link (another name of a file anywhere on the disk, one only
root may read perhaps), are skipped and noted, never copied. Zips are extracted entry by entry with the same rules: no
absolute or `..` paths, no links, at most MAX_FILES files, MAX_TOTAL_BYTES and MAX_DEPTH
folders deep, and an entry that inflates past the size it declares stops the extraction; a
name given to several entries is noted (the last is extracted).
A zip is refused from its end-of-central-directory record alone when that declares more
than MAX_ZIP_ENTRIES entries or a central directory of more than MAX_CENTRAL_DIRECTORY_BYTES,
before the directory itself is read; a folder, once it lists more than MAX_ZIP_ENTRIES
entries of any kind.

What is graded is the top-level .py files (worker/sources.py: module_files): compiled code
(anything in a __pycache__ folder, .pyc, extension modules, shared libraries) and .pth files
are removed from the copy, so no worker can load them, and .py files in subfolders stay as
plain files that are never imported. Each is named in the notes, with the reason.

A notebook submission (MODULE.ipynb and no MODULE.py, as nbgrader collects them) is graded as
the MODULE.py its check cells would grade (platforms/notebook.py): the staged copy then holds
that file alone, so the fingerprint, the similarity check and the worker all see the rebuilt
code, never the notebook's outputs or the kernel it ran in.
"""
import hashlib
import os
import shutil
import stat
import struct
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from autograder.sandbox.isolation import TempFolder
from autograder.worker.sources import RULE, module_files

MAX_FILES = 200
MAX_ZIP_ENTRIES = 10 * MAX_FILES   # skipped entries too: the central directory itself is bounded
MAX_CENTRAL_DIRECTORY_BYTES = 512 * MAX_ZIP_ENTRIES   # an entry is 46 bytes and its name
MAX_TOTAL_BYTES = 20 * 1024 * 1024
MAX_DEPTH = 16
# What a damaged or hostile zip raises besides BadZipFile: encrypted entries (RuntimeError),
# unknown compression (NotImplementedError), truncated or corrupt data (EOFError, zlib.error).
ZIP_ERRORS = (zipfile.BadZipFile, zipfile.LargeZipFile, RuntimeError, NotImplementedError,
              EOFError, zlib.error, ValueError)
SKIPPED_DIRS = {"feedback", ".git", ".ipynb_checkpoints", "__MACOSX"}
NEVER_KEPT = {".pyc", ".pyo", ".pyd", ".so", ".dylib", ".dll", ".pth"}   # code with no source to read
LINK_NOTES = (": a symbolic link, not ", ": a hard link (")   # how the notes name a link left out
# POSIX flags Windows lacks (where symbolic links are listed and left out before any open), and
# Windows' own, without which a file opens as text.
NOFOLLOW, NONBLOCK, BINARY = (getattr(os, name, 0) for name in ("O_NOFOLLOW", "O_NONBLOCK", "O_BINARY"))


class SubmissionError(Exception):
    """The submission cannot be graded at all (one clear reason)."""


@dataclass
class StagedSubmission:
    name: str
    folder: Path                # the grader's copy
    sha256: str
    notes: list = field(default_factory=list)   # files skipped, and why
    from_notebook: bool = False                 # the module was rebuilt from MODULE.ipynb
    _tmp: object = None

    def cleanup(self):
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None


def _safe_relative(name):
    """A zip or folder entry as a relative path inside the submission, or None if it escapes."""
    path = PurePosixPath(name.replace("\\", "/"))
    if path.is_absolute() or any(part in ("..", "") for part in path.parts) or not path.parts:
        return None
    if any(part in SKIPPED_DIRS or part.startswith(".") for part in path.parts):
        return None
    return path


def _fingerprint(folder):
    digest = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        # fsencode: a file name need not be UTF-8 (str.encode would fail on its surrogates)
        digest.update(os.fsencode(path.relative_to(folder)) + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def stage(source, name=None, module=None):
    """Copy a folder, a .zip or loose files ((path, name in the submission) pairs: an LMS's
    download, batch/layouts.py) into a fresh temporary folder; returns a StagedSubmission.
    module: the lab's module name, for reading a notebook submission (MODULE.ipynb)."""
    files = source if isinstance(source, (tuple, list)) else None
    source = Path(source) if files is None else Path(files[0][0] if files else ".")
    tmp = TempFolder("sub")             # mode 700: worker uids make their own copy
    folder = tmp.path / "submission"
    folder.mkdir()
    notes = []
    try:
        if files is not None:
            _copy_files(files, folder, notes)
        elif source.is_file() and source.suffix == ".zip":
            _extract_zip(source, folder, notes)
        elif source.is_dir():
            _copy_folder(source, folder, notes)
        else:
            raise SubmissionError(f"{source} is neither a folder nor a .zip")
        _flatten_single_folder(folder)
        from_notebook = module is not None and _rebuild_from_notebook(folder, module, notes)
        _set_aside_code_without_source(folder, notes)
        sha256 = _fingerprint(folder)
    except SubmissionError:
        tmp.cleanup()
        raise
    except (*ZIP_ERRORS, OSError, RecursionError) as exc:
        tmp.cleanup()
        raise SubmissionError(f"cannot read {source.name}: {exc}"[:300]) from None
    return StagedSubmission(name or source.stem, folder, sha256, notes, from_notebook, _tmp=tmp)


def _copy_files(files, folder, notes):
    """Loose files as one submission: each (path, name) copied to folder/name, under the
    folder's rules (no link, no other hard link, the same budgets); a .zip among them is
    extracted there. A name that would leave the folder, or comes twice, is noted and not copied."""
    count, total = 0, 0
    for path, name in files:
        relative = _safe_relative(name)
        if relative is None or len(relative.parts) != 1 or (folder / relative).exists():
            notes.append(f"{name}: not a file name of its own in the submission, not copied")
            continue
        if name.lower().endswith(".zip"):
            _extract_zip(Path(path), folder, notes)
            continue
        if os.path.islink(path):
            notes.append(f"{name}: a symbolic link, not copied")
            continue
        count += 1
        _budget_check(count, total)
        total += _copy_file(Path(path), folder, relative, MAX_TOTAL_BYTES - total, notes)
        _budget_check(count, total)


def _budget_check(count, total):
    if count > MAX_FILES:
        raise SubmissionError(f"more than {MAX_FILES} files in the submission")
    if total > MAX_TOTAL_BYTES:
        raise SubmissionError(f"the submission is larger than {MAX_TOTAL_BYTES // 2**20} MiB")


def _listing(path, seen):
    """The entries of one folder, sorted; seen: [entries listed so far], bounded."""
    entries = []
    with os.scandir(path) as found:
        for entry in found:   # counted as they come: a folder of a million is never listed whole
            seen[0] += 1
            if seen[0] > MAX_ZIP_ENTRIES:
                raise SubmissionError(f"more than {MAX_ZIP_ENTRIES} files and folders in the submission")
            entries.append(entry)
    return sorted(entries, key=lambda e: e.name)


def _copy_folder(source, folder, notes):
    count, total, seen = 0, 0, [0]
    pending = [Path()]                         # folders still to copy, relative to source
    while pending:
        here = pending.pop()
        if len(here.parts) >= MAX_DEPTH:
            notes.append(f"{here}: more than {MAX_DEPTH} folders deep, not copied")
            continue
        subfolders = []
        for entry in _listing(source / here, seen):
            relative = here / entry.name
            if entry.is_dir():                 # a link to a folder too: noted below
                if entry.name in SKIPPED_DIRS or entry.name.startswith("."):
                    continue
                if entry.is_symlink():
                    notes.append(f"{relative}/: a symbolic link, not copied")
                else:
                    subfolders.append(relative)
                continue
            if _safe_relative(str(relative)) is None:
                continue
            if entry.is_symlink():
                notes.append(f"{relative}: a symbolic link, not copied")
                continue
            if not entry.is_file(follow_symlinks=False):
                continue
            count += 1
            _budget_check(count, total)
            total += _copy_file(Path(entry.path), folder, relative, MAX_TOTAL_BYTES - total, notes)
            _budget_check(count, total)
        pending.extend(reversed(subfolders))


def _copy_file(path, folder, relative, room, notes):
    """Copy one regular file with no other name to folder/relative, never through a link,
    reading at most room + 1 bytes; returns the bytes copied. Checked on the file opened:
    what is copied is what was checked."""
    fd = os.open(path, os.O_RDONLY | NOFOLLOW | NONBLOCK | BINARY)
    with open(fd, "rb") as data:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):   # replaced since it was listed
            return 0
        if info.st_nlink > 1:
            notes.append(f"{relative}: a hard link (one of {info.st_nlink} names of a file), not copied")
            return 0
        target = folder / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        written = 0
        with open(target, "wb") as out:
            while written <= room and (chunk := data.read(min(1 << 20, room + 1 - written))):
                out.write(chunk)
                written += len(chunk)
    return written


def _declared_directory(handle):
    """(entries, central directory bytes) as the zip's end-of-central-directory record (ZIP64's
    if there is one) declares them, found as zipfile finds it; None when there is none (zipfile
    then says why it is not a zip)."""
    handle.seek(0, os.SEEK_END)
    size = handle.tell()
    if size < 22:
        return None
    handle.seek(size - 22)
    at = size - 22
    record = handle.read(22)
    if not (record[:4] == b"PK\x05\x06" and record[-2:] == b"\0\0"):   # a zip with a comment
        start = max(0, size - (1 << 16) - 22)
        handle.seek(start)
        tail = handle.read()
        found = tail.rfind(b"PK\x05\x06")
        if found < 0 or len(tail) - found < 22:
            return None
        at, record = start + found, tail[found:found + 22]
    _, _, _, on_disk, entries, directory, _, _ = struct.unpack("<4s4H2LH", record)
    entries = max(on_disk, entries)
    if at >= 20 + 56:
        handle.seek(at - 20)
        locator = handle.read(20)
        handle.seek(at - 20 - 56)
        zip64 = handle.read(56)
        if locator[:4] == b"PK\x06\x07" and zip64[:4] == b"PK\x06\x06":
            _, _, _, _, _, _, on_disk64, entries64, directory64, _ = struct.unpack("<4sQ2H2L4Q", zip64)
            entries, directory = max(on_disk64, entries64), directory64
    return entries, directory


def _extract_zip(source, folder, notes):
    try:
        fd = os.open(source, os.O_RDONLY | NOFOLLOW | BINARY)
    except OSError:
        if os.path.islink(source):
            raise SubmissionError(f"{source.name} is a symbolic link: links are not followed") from None
        raise
    with open(fd, "rb") as handle:
        links = os.fstat(fd).st_nlink
        if links > 1:
            raise SubmissionError(f"{source.name} is a hard link (one of {links} names of a file): not staged")
        declared = _declared_directory(handle)
        if declared is not None and declared[0] > MAX_ZIP_ENTRIES:
            raise SubmissionError(f"the zip holds more than {MAX_ZIP_ENTRIES} entries ({declared[0]})")
        if declared is not None and declared[1] > MAX_CENTRAL_DIRECTORY_BYTES:
            raise SubmissionError(f"the zip's list of entries is larger than "
                                  f"{MAX_CENTRAL_DIRECTORY_BYTES // 1000} kB ({declared[1]} bytes)")
        handle.seek(0)
        with zipfile.ZipFile(handle) as archive:
            _extract_entries(archive, folder, notes)


def _extract_entries(archive, folder, notes):
    count = total = 0
    if len(archive.infolist()) > MAX_ZIP_ENTRIES:
        raise SubmissionError(f"the zip holds more than {MAX_ZIP_ENTRIES} entries")
    # A name given twice: the last entry is extracted (as unzip does), while a zip viewer or
    # a tool that renames the second may show the TA the first: the report names each.
    names = [entry.filename for entry in archive.infolist() if not entry.is_dir()]
    for name in sorted({n for n in names if names.count(n) > 1}):
        notes.append(f"{name}: {names.count(name)} entries of that name in the zip, the last one "
                     "extracted (a zip viewer may show another)")
    for entry in archive.infolist():
        if entry.is_dir():
            continue
        relative = _safe_relative(entry.filename)
        if relative is None:
            if not any(p in SKIPPED_DIRS for p in PurePosixPath(entry.filename).parts):
                notes.append(f"{entry.filename}: a path outside the submission, not extracted")
            continue
        if stat.S_ISLNK(entry.external_attr >> 16):
            notes.append(f"{relative}: a symbolic link, not extracted")
            continue
        if len(relative.parts) > MAX_DEPTH:
            notes.append(f"{relative}: more than {MAX_DEPTH} folders deep, not extracted")
            continue
        count, total = count + 1, total + entry.file_size
        _budget_check(count, total)
        target = folder / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        with archive.open(entry) as data, open(target, "wb") as out:
            written = 0
            while chunk := data.read(1 << 20):
                written += len(chunk)
                if written > entry.file_size:  # a lying header: stop before it fills the disk
                    raise SubmissionError(f"{relative}: larger than its zip entry claims")
                out.write(chunk)


def _flatten_single_folder(folder):
    """A zip of a folder (alice/ik.py) is graded like the folder's contents (ik.py)."""
    entries = list(folder.iterdir())
    if (len(entries) == 1 and entries[0].is_dir() and entries[0].name != "__pycache__"
            and not any(folder.glob("*.py"))):
        inner = folder.parent / "flattening"   # out of the way first: alice/alice/ is legal
        entries[0].rename(inner)
        for child in inner.iterdir():
            child.rename(folder / child.name)
        inner.rmdir()


def _set_aside_code_without_source(folder, notes):
    """Remove compiled code and .pth files from the copy; note them, and .py files not graded."""
    graded, emptied = set(module_files(folder).values()), set()
    for path in sorted(folder.rglob("*")):
        if not path.is_file():
            continue
        relative = path.relative_to(folder)
        shown = os.fsencode(relative).decode("utf-8", errors="replace")
        if "__pycache__" in relative.parts or path.suffix.lower() in NEVER_KEPT:
            path.unlink()
            emptied.update(p for p in path.parents if folder in p.parents)
            notes.append(f"ignored {shown}: {RULE}")
        elif path.suffix == ".py" and str(path) not in graded:
            notes.append(f"ignored {shown}: " + (RULE if len(relative.parts) > 1 else
                                                 f"{path.stem!r} is not a name Python can import"))
    for emptied_folder in sorted(emptied, key=lambda p: len(p.parts), reverse=True):
        if not any(emptied_folder.iterdir()):   # a package folder that held only bytecode
            emptied_folder.rmdir()


NBGRADER_FILES = {"timestamp.txt"}   # nbgrader's own, beside every submitted notebook


def _rebuild_from_notebook(folder, module, notes):
    """Replace the staged copy of a notebook submission by the MODULE.py its checks grade;
    returns whether it was one."""
    from autograder.platforms.notebook import NotebookUnreadable, notebook_file_module
    notebook = folder / f"{module}.ipynb"
    if not notebook.is_file():
        return False
    if (folder / f"{module}.py").is_file():
        notes.append(f"{notebook.name}: not graded ({module}.py is)")
        return False
    try:
        text, cell_notes = notebook_file_module(notebook.read_bytes())
    except NotebookUnreadable as exc:
        raise SubmissionError(f"{notebook.name} {exc}") from None
    others = sorted(str(p.relative_to(folder)) for p in folder.rglob("*")
                    if p.is_file() and p != notebook and p.name not in NBGRADER_FILES)
    for child in list(folder.iterdir()):
        if child.is_dir():
            shutil.rmtree(child)
        else:
            child.unlink()
    (folder / f"{module}.py").write_text(text, encoding="utf-8")
    notes.append(f"{module}.py rebuilt from {notebook.name}: its code cells, as its check cells grade "
                 "them (the read-only set-up and check cells left out)")
    if others:   # the checks grade the notebook alone: nothing beside it is importable there
        notes.append(f"not graded beside a notebook: {', '.join(others[:5])}"
                     + (f" and {len(others) - 5} more" if len(others) > 5 else ""))
    notes.extend(cell_notes)
    return True


def missing_module_reason(folder, module):
    """None when MODULE.py is there, else the one-line reason (with near misses named)."""
    if (folder / f"{module}.py").is_file():
        return None
    present = sorted(p.name for p in folder.rglob("*") if p.is_file())
    for suffix in (".py", ".ipynb"):
        near = [p for p in present if p.lower().startswith(module.lower()) and p.endswith(suffix)]
        if near:
            return (f"no {module}.py in the submission (found {', '.join(near[:3])}: "
                    f"rename it to {module}{suffix})")
    if not present:
        return f"the submission is empty: expected {module}.py"
    notebooks = [p for p in present if p.endswith(".ipynb")]
    if notebooks:
        return (f"no {module}.py in the submission (it holds {', '.join(notebooks[:3])}): name the "
                f"notebook {module}.ipynb, which robograde reads, or export it as a script, "
                f"`jupyter nbconvert --to script {notebooks[0]}`, and name that {module}.py")
    return f"no {module}.py in the submission (it holds {', '.join(present[:5])})"
