"""Where modarm finds its data: the module library, the shipped assemblies, inventories and
benchmark suites.

An installed wheel carries them as package data in ``modarm/data/`` (found with
:mod:`importlib.resources`); a source checkout (``pip install -e .``) keeps them at
the repository root, ``modules/``, ``assemblies/``, ``inventories/`` and ``benchmarks/``. The
``MODARM_ASSEMBLIES`` and ``MODARM_INVENTORIES`` environment variables override the
last two; ``MODARM_MODULES`` is a path list of the user's module folders searched
*beside* the shipped library (:mod:`modarm.modules.search_path`).
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[3]
"""The source tree this package was imported from (meaningful for a checkout only)."""


def data_dir(name: str) -> Path:
    """``modarm/data/<name>`` of an installed wheel, else ``<repository>/<name>``."""
    packaged = resources.files("modarm") / "data" / name
    if packaged.is_dir():
        return Path(str(packaged))
    return REPO_ROOT / name


MODULES_DIR = data_dir("modules")
"""The shipped module library (the ``shipped`` entry of a search path)."""
ASSEMBLIES_DIR = Path(os.environ.get("MODARM_ASSEMBLIES") or data_dir("assemblies"))
INVENTORIES_DIR = Path(os.environ.get("MODARM_INVENTORIES") or data_dir("inventories"))
BENCHMARKS_DIR = data_dir("benchmarks")
"""The shipped benchmark suites (``modarm benchmark``, ``modarm study deploy``)."""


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
