"""Scenario seeds. Public ones are the same for everybody; hidden ones mix in the course secret.

hidden seed = first 8 bytes of SHA-256(secret | lab | scenario | submission name): one
submission always gets the same hidden cases, two students get different ones, and without
the secret (which no student install holds) nobody can compute them in advance.
"""
import hashlib
import os
import secrets

from . import PROJECT_ROOT

SECRET_ENV = "ROBOGRADE_SECRET"
SECRET_FILE = PROJECT_ROOT / "course.secret"


class MissingSecret(RuntimeError):
    pass


def _digest(*parts):
    text = "\x1f".join(str(p) for p in parts).encode()
    return int.from_bytes(hashlib.sha256(text).digest()[:8], "big") >> 1  # 63 bits


def public_seed(lab, scenario):
    return _digest("public", lab, scenario)


def hidden_seed(secret, lab, scenario, submission_name):
    return _digest("hidden", secret, lab, scenario, submission_name)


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
    if not SECRET_FILE.exists():
        SECRET_FILE.write_text(secrets.token_hex(32) + "\n")
        SECRET_FILE.chmod(0o600)
    return SECRET_FILE
