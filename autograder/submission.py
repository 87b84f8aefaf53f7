"""Load a submission: copy its files into a folder the grader owns, and fingerprint them.

The copy (mode 700, the grader's alone) is what each worker's private copy is made from, so
the student's original folder is never written, and no link is followed: symbolic links are
skipped and noted, never copied. Zips are extracted entry by entry with the same rules: no
absolute or `..` paths, no links, at most MAX_FILES files, MAX_TOTAL_BYTES and MAX_DEPTH
folders deep, and an entry that inflates past the size it declares stops the extraction.
"""
import hashlib
import os
import shutil
import stat
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from .worker.jail import TempFolder

MAX_FILES = 200
MAX_ZIP_ENTRIES = 10 * MAX_FILES   # skipped entries too: the central directory itself is bounded
MAX_TOTAL_BYTES = 20 * 1024 * 1024
MAX_DEPTH = 16
# What a damaged or hostile zip raises besides BadZipFile: encrypted entries (RuntimeError),
# unknown compression (NotImplementedError), truncated or corrupt data (EOFError, zlib.error).
ZIP_ERRORS = (zipfile.BadZipFile, zipfile.LargeZipFile, RuntimeError, NotImplementedError,
              EOFError, zlib.error, ValueError)
SKIPPED_DIRS = {"feedback", "__pycache__", ".git", ".ipynb_checkpoints", "__MACOSX"}


class SubmissionError(Exception):
    """The submission cannot be graded at all (one clear reason)."""


@dataclass
class StagedSubmission:
    name: str
    folder: Path                # the grader's copy
    sha256: str
    notes: list = field(default_factory=list)   # files skipped, and why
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


def stage(source, name=None):
    """Copy a folder or a .zip into a fresh temporary folder; returns a StagedSubmission."""
    source = Path(source)
    tmp = TempFolder("sub")             # mode 700: worker uids make their own copy
    folder = tmp.path / "submission"
    folder.mkdir()
    notes = []
    try:
        if source.is_file() and source.suffix == ".zip":
            _extract_zip(source, folder, notes)
        elif source.is_dir():
            _copy_folder(source, folder, notes)
        else:
            raise SubmissionError(f"{source} is neither a folder nor a .zip")
        _flatten_single_folder(folder)
        sha256 = _fingerprint(folder)
    except SubmissionError:
        tmp.cleanup()
        raise
    except (*ZIP_ERRORS, OSError, RecursionError) as exc:
        tmp.cleanup()
        raise SubmissionError(f"cannot read {source.name}: {exc}"[:300]) from None
    return StagedSubmission(name or source.stem, folder, sha256, notes, tmp)


def _budget_check(count, total):
    if count > MAX_FILES:
        raise SubmissionError(f"more than {MAX_FILES} files in the submission")
    if total > MAX_TOTAL_BYTES:
        raise SubmissionError(f"the submission is larger than {MAX_TOTAL_BYTES // 2**20} MiB")


def _copy_folder(source, folder, notes):
    count = total = 0
    for root, dirs, files in os.walk(source, followlinks=False):
        dirs[:] = sorted(d for d in dirs if d not in SKIPPED_DIRS and not d.startswith("."))
        for name in list(dirs):   # os.walk does not descend into linked folders: say so
            if os.path.islink(os.path.join(root, name)):
                notes.append(f"{Path(root, name).relative_to(source)}/: a symbolic link, not copied")
                dirs.remove(name)
        if len(Path(root).relative_to(source).parts) >= MAX_DEPTH:
            notes.append(f"{Path(root).relative_to(source)}: more than {MAX_DEPTH} folders deep, not copied")
            dirs[:] = []
            continue
        for filename in sorted(files):
            path = Path(root) / filename
            relative = _safe_relative(str(path.relative_to(source)))
            if relative is None:
                continue
            info = os.lstat(path)
            if stat.S_ISLNK(info.st_mode):
                notes.append(f"{relative}: a symbolic link, not copied")
                continue
            if not stat.S_ISREG(info.st_mode):
                continue
            count, total = count + 1, total + info.st_size
            _budget_check(count, total)
            target = folder / relative
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, target, follow_symlinks=False)


def _extract_zip(source, folder, notes):
    count = total = 0
    with zipfile.ZipFile(source) as archive:
        if len(archive.infolist()) > MAX_ZIP_ENTRIES:
            raise SubmissionError(f"the zip holds more than {MAX_ZIP_ENTRIES} entries")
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
    if len(entries) == 1 and entries[0].is_dir() and not any(folder.glob("*.py")):
        inner = folder.parent / "flattening"   # out of the way first: alice/alice/ is legal
        entries[0].rename(inner)
        for child in inner.iterdir():
            child.rename(folder / child.name)
        inner.rmdir()


def missing_module_reason(folder, module):
    """None when MODULE.py is there, else the one-line reason (with near misses named)."""
    if (folder / f"{module}.py").is_file():
        return None
    present = sorted(p.name for p in folder.rglob("*") if p.is_file())
    near = [p for p in present if p.lower().startswith(module.lower()) and p.endswith(".py")]
    if near:
        return f"no {module}.py in the submission (found {', '.join(near[:3])}: rename it to {module}.py)"
    if not present:
        return f"the submission is empty: expected {module}.py"
    return f"no {module}.py in the submission (it holds {', '.join(present[:5])})"
