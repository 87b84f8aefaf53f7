"""Load a submission: copy its files into a folder the grader owns, and fingerprint them.

The copy is what the worker sees, so the student's original folder is never written, and
links are not followed out of it. Zips are extracted entry by entry with the same rules.
"""
import hashlib
import os
import shutil
import stat
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

MAX_FILES = 200
MAX_TOTAL_BYTES = 20 * 1024 * 1024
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
        digest.update(str(path.relative_to(folder)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def stage(source, name=None):
    """Copy a folder or a .zip into a fresh temporary folder; returns a StagedSubmission."""
    source = Path(source)
    tmp = tempfile.TemporaryDirectory(prefix="robograde-sub-")
    folder = Path(tmp.name) / "submission"
    folder.mkdir()
    os.chmod(tmp.name, 0o755)
    notes = []
    try:
        if source.is_file() and source.suffix == ".zip":
            _extract_zip(source, folder, notes)
        elif source.is_dir():
            _copy_folder(source, folder, notes)
        else:
            raise SubmissionError(f"{source} is neither a folder nor a .zip")
    except SubmissionError:
        tmp.cleanup()
        raise
    except (zipfile.BadZipFile, OSError) as exc:
        tmp.cleanup()
        raise SubmissionError(f"cannot read {source.name}: {exc}") from None
    _flatten_single_folder(folder)
    return StagedSubmission(name or source.stem, folder, _fingerprint(folder), notes, tmp)


def _budget_check(count, total):
    if count > MAX_FILES:
        raise SubmissionError(f"more than {MAX_FILES} files in the submission")
    if total > MAX_TOTAL_BYTES:
        raise SubmissionError(f"the submission is larger than {MAX_TOTAL_BYTES // 2**20} MiB")


def _copy_folder(source, folder, notes):
    count = total = 0
    for root, dirs, files in os.walk(source, followlinks=False):
        dirs[:] = sorted(d for d in dirs if d not in SKIPPED_DIRS and not d.startswith("."))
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
        inner = entries[0]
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
