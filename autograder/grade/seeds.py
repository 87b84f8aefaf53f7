"""Scenario seeds. Public ones are the same for everybody; hidden ones mix in the course secret.

    public seed = first 63 bits of SHA-256("public" | lab | scenario)
    hidden seed = first 63 bits of SHA-256("hidden" | secret | lab | scenario | code key)

The code key is a digest of the graded source files with comments and layout removed, and of
every other file of the submission byte for byte (code_key): the same code gets the same hidden
cases under any name, on every platform, and any change to the code, or to a file it can read
(a data file, a .py in a subfolder), meets new cases, so a submission cannot learn its hidden
cases from one run and answer them in the next. Without the secret (which no student install holds) nobody
can compute the cases in advance.
"""
import ast
import hashlib
import os
import secrets
from pathlib import Path

from autograder import PROJECT_ROOT
from autograder.worker.sources import module_files

SECRET_ENV = "ROBOGRADE_SECRET"
SECRET_FILE = PROJECT_ROOT / "course.secret"
# Fields that say how a name is used or how the source was spelt, not what the code does.
_SPELLING_FIELDS = {"ctx", "kind", "type_comment"}


class MissingSecret(RuntimeError):
    pass


def _digest(*parts):
    text = "\x1f".join(str(p) for p in parts).encode()
    return int.from_bytes(hashlib.sha256(text).digest()[:8], "big") >> 1  # 63 bits


def public_seed(lab, scenario):
    return _digest("public", lab, scenario)


def hidden_seed(secret, lab, scenario, code):
    """code: code_key() of the graded files."""
    return _digest("hidden", secret, lab, scenario, code)


def _canonical(node):
    """The syntax tree as text: node types, fields and constants, nothing of the layout.

    Empty and None fields are left out, so the fields newer Pythons add (type_params, ...)
    leave the text of older code unchanged: one key on every interpreter.
    >>> _canonical(ast.parse("x = 1  # one")) == _canonical(ast.parse("x=1"))
    True
    """
    if isinstance(node, ast.AST):
        parts = []
        for name in node._fields:
            value = getattr(node, name, None)
            if name in _SPELLING_FIELDS or value is None or value == []:
                continue
            parts.append(f"{name}={_canonical(value)}")
        return f"{type(node).__name__}({','.join(parts)})"
    if isinstance(node, list):
        return "[" + ",".join(_canonical(item) for item in node) + "]"
    return repr(node)


def source_key(text):
    """One file's code without comments, blank lines or layout; text that does not parse is
    taken as it is, less trailing spaces and blank lines."""
    try:
        return _canonical(ast.parse(text))
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return "\n".join(line.rstrip() for line in text.splitlines() if line.strip())


def code_key(files, others=None):
    """files: {file name: source text} of the graded files, others: {relative path (bytes):
    content (bytes)} of the submission's other files -> a hex digest. The modules count as code
    (source_key), the others exactly as they are; without others, the modules' key alone.

    >>> code_key({"ik.py": "x = 1\\n"}) == code_key({"ik.py": "# mine\\nx  =  1\\n"})
    True
    >>> code_key({"ik.py": "x = 1\\n"}) == code_key({"ik.py": "x = 1\\n"}, {b"table.json": b"{}"})
    False
    """
    digest = hashlib.sha256()
    for name in sorted(files):
        digest.update(name.encode("utf-8", "surrogateescape") + b"\0")
        digest.update(source_key(files[name]).encode("utf-8", "surrogateescape") + b"\0")
    for path in sorted(others or {}):
        digest.update(b"\x01" + path + b"\0" + hashlib.sha256(others[path]).digest())
    return digest.hexdigest()


def folder_code_key(folder):
    """code_key of a submission folder: the modules a worker grades (worker.sources), and every
    other regular file in it, at any depth (links are not followed), since the worker can read
    each of them: a lookup table of answers is code too, wherever it is kept."""
    folder = Path(folder)
    modules = module_files(folder)
    graded = {Path(path).name for path in modules.values()}
    others = {}
    for path in folder.rglob("*"):
        relative = path.relative_to(folder)
        if path.is_file() and not path.is_symlink() and not (len(relative.parts) == 1 and relative.name in graded):
            others[os.fsencode(relative)] = path.read_bytes()
    return code_key({f"{name}.py": Path(path).read_bytes().decode("utf-8", "surrogateescape")
                     for name, path in modules.items()}, others)


def course_secret():
    """The secret from $ROBOGRADE_SECRET or course.secret, or MissingSecret."""
    secret = os.environ.get(SECRET_ENV, "").strip()
    if not secret and SECRET_FILE.is_file():
        secret = SECRET_FILE.read_text().strip()
    if not secret:
        raise MissingSecret(
            f"no course secret: set {SECRET_ENV} or create {SECRET_FILE} (make install does)")
    return secret


def ensure_secret_file():
    """Create course.secret with 32 random bytes unless it exists; returns its path."""
    if not SECRET_FILE.exists():   # created 0600: never readable by others, even for a moment
        fd = os.open(SECRET_FILE, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w") as handle:
            handle.write(secrets.token_hex(32) + "\n")
    return SECRET_FILE
