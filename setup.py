"""Build hook: the wheel carries the module library, the assemblies, the inventories and the
benchmark suites.

The repository keeps ``modules/``, ``assemblies/``, ``inventories/`` and ``benchmarks/`` at
its root;
``build_py`` copies them, with every sub-folder and file (meshes, licences), into
``modarm/data/`` of the build, where :mod:`modarm.util.paths` finds them with
``importlib.resources``. An editable install reads them from the source tree instead.
Everything else is in pyproject.toml.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

DATA_FOLDERS = ("modules", "assemblies", "inventories", "benchmarks")


class BuildPyWithData(build_py):
    """``build_py`` that also copies :data:`DATA_FOLDERS` into ``modarm/data/``."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        root = Path(__file__).resolve().parent
        for name in DATA_FOLDERS:
            src = root / name
            if not src.is_dir():
                raise FileNotFoundError(f"{src}: package data folder missing")
            dst = Path(self.build_lib) / "modarm" / "data" / name
            shutil.rmtree(dst, ignore_errors=True)
            shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))


setup(cmdclass={"build_py": BuildPyWithData})
