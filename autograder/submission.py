"""Load a submission: copy its files into a folder the grader owns, and fingerprint them.

The copy (mode 700, the grader's alone) is what each worker's private copy is made from, so
the student's original folder is never written, and no link is followed: symbolic links are
skipped and noted, never copied. Zips are extracted entry by entry with the same rules: no
absolute or `..` paths, no links, at most MAX_FILES files, MAX_TOTAL_BYTES and MAX_DEPTH
folders deep, and an entry that inflates past the size it declares stops the extraction.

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
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from .worker.jail import TempFolder
from .worker.sources import RULE, module_files

MAX_FILES = 200
MAX_ZIP_ENTRIES = 10 * MAX_FILES   # skipped entries too: the central directory itself is bounded
MAX_TOTAL_BYTES = 20 * 1024 * 1024
MAX_DEPTH = 16
# What a damaged or hostile zip raises besides BadZipFile: encrypted entries (RuntimeError),
# unknown compression (NotImplementedError), truncated or corrupt data (EOFError, zlib.error).
ZIP_ERRORS = (zipfile.BadZipFile, zipfile.LargeZipFile, RuntimeError, NotImplementedError,
              EOFError, zlib.error, ValueError)
SKIPPED_DIRS = {"feedback", ".git", ".ipynb_checkpoints", "__MACOSX"}
NEVER_KEPT = {".pyc", ".pyo", ".pyd", ".so", ".dylib", ".dll", ".pth"}   # code with no source to read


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
    """Copy a folder or a .zip into a fresh temporary folder; returns a StagedSubmission.
    module: the lab's module name, for reading a notebook submission (MODULE.ipynb)."""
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
    from .platforms.notebook import NotebookUnreadable, notebook_file_module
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
    return f"no {module}.py in the submission (it holds {', '.join(present[:5])})"
