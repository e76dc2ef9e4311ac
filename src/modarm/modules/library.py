"""The module library: every module file of a folder and its module-set sub-folders.

The file format is :mod:`modarm.modules.parse`'s; a module is a
:class:`~modarm.modules.module.ModuleDef`, its connectors
:class:`~modarm.modules.connector.Connector` (mating rules there).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from modarm.errors import (
    DuplicateModuleError,
    ModuleFormatError,
    UnknownModuleError,
)
from modarm.modules.connector import Connector
from modarm.modules.module import ModuleDef
from modarm.modules.parse import parse_module
from modarm.util import paths


def module_files(directory: Path) -> list[Path]:
    """The module files of a library: ``directory/**/*.urdf``, sorted, skipping folders
    whose name starts with ``.`` or ``_``. Each sub-folder is a module set."""
    files = []
    for f in sorted(directory.rglob("*.urdf")):
        rel = f.relative_to(directory).parts[:-1]
        if not any(part.startswith((".", "_")) for part in rel):
            files.append(f)
    return files


@dataclass(frozen=True)
class ModuleLibrary:
    """All modules of a library folder and its module-set sub-folders, by name."""

    directory: Path
    modules: Mapping[str, ModuleDef]

    @classmethod
    def load(cls, directory: str | Path | None = None) -> ModuleLibrary:
        """Parse every module file under ``directory``.

        Default :data:`modarm.util.paths.MODULES_DIR`.

        Raises:
            DuplicateModuleError: two files define one module name.
        """
        directory = Path(directory) if directory is not None else paths.MODULES_DIR
        if not directory.is_dir():
            raise ModuleFormatError("module library folder not found", source=str(directory))
        mods: dict[str, ModuleDef] = {}
        for f in module_files(directory):
            m = parse_module(f)
            if m.name in mods:
                raise DuplicateModuleError(m.name, str(mods[m.name].source), str(f))
            mods[m.name] = m
        return cls(directory=directory, modules=MappingProxyType(mods))

    def __getitem__(self, name: str) -> ModuleDef:
        return self.get(name)

    def get(
        self, name: str, *, source: str | None = None, instance: str | None = None
    ) -> ModuleDef:
        """The module ``name``, or :class:`UnknownModuleError` naming the instance and file."""
        if name not in self.modules:
            raise UnknownModuleError(str(name), self.modules, source=source, instance=instance)
        return self.modules[name]

    def input_connectors(self, name: str) -> list[Connector]:
        """Connectors of module ``name`` that can face a parent."""
        return self[name].inputs()

    def output_connectors(self, name: str) -> list[Connector]:
        """Connectors of module ``name`` that can carry a child."""
        return self[name].outputs()
