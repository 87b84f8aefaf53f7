import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
# Tests never depend on the machine's course.secret: hidden seeds come from this one.
os.environ["ROBOGRADE_SECRET"] = "robograde-test-secret"


@pytest.fixture
def write_submission(tmp_path):
    """write_submission({"ik.py": text}, name="alice") -> folder holding those files."""
    def make(files, name="student"):
        folder = tmp_path / name
        folder.mkdir(parents=True, exist_ok=True)
        for filename, text in files.items():
            path = folder / filename
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(text if isinstance(text, bytes) else text.encode())
        return folder
    return make
