"""The module library as data that travels with a sweep task to any Dask worker.

A worker on another machine may have modarm installed but not the client's module
library (or a different one). The client packs the library folder it validated
the assemblies against (every file, sub-folders, meshes and licences included) into
a :class:`LibraryBundle`; the worker writes it once per content digest into its
temporary folder and loads it from there, so no path of the client's machine is
ever used on a worker.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from modarm.errors import SweepConfigError

_LOADED: dict[str, object] = {}
"""digest -> ModuleLibrary, per worker process."""


@dataclass(frozen=True)
class LibraryBundle:
    """Every file of a module library folder, with a digest of the whole.

    Attributes:
        files: (relative POSIX path, content) pairs, sorted by path.
        digest: sha256 over paths and contents (names the unpacked folder).
    """

    files: tuple[tuple[str, bytes], ...]
    digest: str = field(init=False)

    def __post_init__(self) -> None:
        h = hashlib.sha256()
        for rel, data in self.files:
            h.update(rel.encode() + b"\0" + len(data).to_bytes(8, "little") + data)
        object.__setattr__(self, "digest", h.hexdigest())

    @classmethod
    def from_directory(cls, directory: str | Path) -> LibraryBundle:
        """Pack every regular file below ``directory``.

        Raises:
            SweepConfigError: the folder does not exist or holds no module.
        """
        root = Path(directory)
        if not root.is_dir():
            raise SweepConfigError("module library folder not found", source=str(root))
        files = tuple(
            (p.relative_to(root).as_posix(), p.read_bytes())
            for p in sorted(root.rglob("*"))
            if p.is_file() and "__pycache__" not in p.parts
        )
        if not any(rel.endswith(".urdf") for rel, _ in files):
            raise SweepConfigError("module library folder holds no .urdf module", source=str(root))
        return cls(files)

    @property
    def size(self) -> int:
        """Bytes of file content."""
        return sum(len(d) for _, d in self.files)

    def unpack(self, base: str | Path | None = None) -> Path:
        """The bundle as a folder ``<base>/modarm-library-<digest>`` (written once, atomically).

        Args:
            base: parent folder (default: the system's temporary folder).
        """
        base = Path(base) if base is not None else Path(tempfile.gettempdir())
        target = base / f"modarm-library-{self.digest[:16]}"
        if target.is_dir():
            return target
        staging = Path(tempfile.mkdtemp(prefix=".modarm-library-", dir=base))
        try:
            for rel, data in self.files:
                out = staging / rel
                if ".." in Path(rel).parts or Path(rel).is_absolute():
                    raise SweepConfigError(f"library file '{rel}' leaves the library")
                out.parent.mkdir(parents=True, exist_ok=True)
                out.write_bytes(data)
            os.rename(staging, target)
        except OSError:
            if not target.is_dir():  # another process did not win the race either
                raise
        finally:
            shutil.rmtree(staging, ignore_errors=True)
        return target

    def library(self):
        """The :class:`modarm.modules.library.ModuleLibrary` of the bundle (cached per process)."""
        lib = _LOADED.get(self.digest)
        if lib is None:
            from modarm.modules.library import ModuleLibrary

            lib = ModuleLibrary.load(self.unpack())
            _LOADED[self.digest] = lib
        return lib
