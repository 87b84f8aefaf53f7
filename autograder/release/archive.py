"""Zips that platforms ship: reproducible (fixed timestamps, sorted names), with file modes,
written atomically (a temporary file renamed into place)."""
import os
import stat
import zipfile
from pathlib import Path

TIMESTAMP = (2024, 1, 1, 0, 0, 0)


def write_zip(out, entries):
    """entries: {name: (bytes or str, mode)}. Returns the path written."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    try:
        with zipfile.ZipFile(tmp, "w") as archive:
            for name, (data, mode) in sorted(entries.items()):
                info = zipfile.ZipInfo(name, date_time=TIMESTAMP)
                info.external_attr = (stat.S_IFREG | mode) << 16
                info.compress_type = zipfile.ZIP_DEFLATED
                archive.writestr(info, data)
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    return out
