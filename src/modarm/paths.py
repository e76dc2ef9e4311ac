"""Where modarm finds its data: the module library and the shipped assemblies.

``MODARM_MODULES`` and ``MODARM_ASSEMBLIES`` environment variables override the
defaults, which are the ``modules/`` and ``assemblies/`` folders of the source
tree this package was installed from (``pip install -e .``).
"""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
MODULES_DIR = Path(os.environ.get("MODARM_MODULES", REPO_ROOT / "modules"))
ASSEMBLIES_DIR = Path(os.environ.get("MODARM_ASSEMBLIES", REPO_ROOT / "assemblies"))


def example_robot_data_dir() -> Path:
    """The ``robots/`` folder shipped by the ``example-robot-data`` wheel."""
    import sys

    candidates = [
        Path(p) / "cmeel.prefix" / "share" / "example-robot-data" / "robots" for p in sys.path if p
    ]
    candidates.append(Path(sys.prefix) / "share" / "example-robot-data" / "robots")
    for c in candidates:
        if c.is_dir():
            return c
    from modarm.errors import ModarmError

    raise ModarmError(
        "example-robot-data robot files not found; install it with 'pip install example-robot-data'"
    )
