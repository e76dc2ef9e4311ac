"""Writing files atomically: a temporary file in the target folder, then a rename.

A failure at any point leaves the target untouched (and no temporary file behind).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from modarm.errors import ModarmError


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temp file + ``os.replace``).

    Raises:
        ModarmError: the folder does not exist or is not writable.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise ModarmError(f"folder '{folder}' does not exist", source=str(path))
    raw = data.encode() if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def export_urdf(robot, path: str | Path) -> Path:
    """Write the robot's composed URDF to ``path`` atomically."""
    return write_atomic(path, robot.urdf)
