"""The module search path: the folders a module library is read from, in order.

Every command that reads an assembly (``assemble``, ``verify``, ``simulate``, ``view``,
``sweep``, ``studio``, the studies) builds its library from, in this order:

1. each ``--modules DIR`` of the command line, in the order given;
2. the assembly's (or inventory's) ``library:`` key: one folder or a list of folders,
   each relative to that file, where the word ``shipped`` stands for the shipped
   library (``library: [../mylab, shipped]``); without a ``library:`` key, the
   *default path*: each folder of the ``MODARM_MODULES`` environment variable (a path
   list like ``PATH``: ``DIR1:DIR2``, ``;`` on Windows), then the shipped library.

A folder's sub-folders are module sets and are read too (:func:`module_files`). Module
names must be unique across the whole path: two files defining one name are a
:class:`~modarm.errors.DuplicateModuleError` naming both files and both folders. A file
reached twice (the same folder given twice, or a folder inside another folder of the
path) is read once. A folder that does not exist, or holds no module file, is a
:class:`~modarm.errors.LibraryFolderError` naming it and where it came from.
"""

from __future__ import annotations

import enum
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from modarm.errors import LibraryFolderError

SHIPPED = "shipped"
"""The word that stands for the shipped library in a ``library:`` list."""

ENV = "MODARM_MODULES"
"""The environment variable holding the user's default folders (a path list)."""


class Origin(enum.Enum):
    """Where a folder of the search path came from."""

    OPTION = "--modules"
    FILE = "library:"
    ENV = ENV
    SHIPPED = "the shipped library"
    ARGUMENT = "the Python argument"


@dataclass(frozen=True)
class LibraryFolder:
    """One folder of the search path.

    Attributes:
        path: the folder (as given, made absolute against the file it was read from).
        origin: where it came from.
        detail: the file whose ``library:`` key named it (origin FILE), else ``""``.
    """

    path: Path
    origin: Origin
    detail: str = ""

    @property
    def where(self) -> str:
        """Where it came from, as errors print it (``--modules``, ``library: of FILE``, ...)."""
        if self.origin is Origin.FILE and self.detail:
            return f"library: of {self.detail}"
        return self.origin.value

    @property
    def label(self) -> str:
        """``"<folder> (<origin>)"``, as errors print it."""
        return f"{self.path} ({self.where})"


@dataclass(frozen=True)
class SearchPath:
    """The folders of a module library, in search order (see the module docstring)."""

    folders: tuple[LibraryFolder, ...]

    @property
    def paths(self) -> tuple[Path, ...]:
        """The folders' paths, in order."""
        return tuple(f.path for f in self.folders)

    def labels(self) -> list[str]:
        """Each folder with its origin, in order."""
        return [f.label for f in self.folders]

    def prepend(self, folders: Iterable[LibraryFolder]) -> SearchPath:
        """This path with ``folders`` searched first."""
        return SearchPath((*folders, *self.folders))


def shipped_folder() -> LibraryFolder:
    """The shipped library (:data:`modarm.util.paths.MODULES_DIR`)."""
    from modarm.util import paths

    return LibraryFolder(Path(paths.MODULES_DIR), Origin.SHIPPED)


def env_folders(environ: Mapping[str, str] | None = None) -> tuple[LibraryFolder, ...]:
    """The folders of ``MODARM_MODULES`` (empty entries are ignored, like ``PATH``'s)."""
    text = (os.environ if environ is None else environ).get(ENV, "")
    return tuple(
        LibraryFolder(Path(p).expanduser(), Origin.ENV) for p in text.split(os.pathsep) if p
    )


def default_path(environ: Mapping[str, str] | None = None) -> SearchPath:
    """``MODARM_MODULES``'s folders, then the shipped library."""
    return SearchPath((*env_folders(environ), shipped_folder()))


def file_folders(entries: Sequence[str], source: str | Path | None) -> tuple[LibraryFolder, ...]:
    """A file's ``library:`` entries as folders: relative ones against the file's folder,
    ``shipped`` as the shipped library."""
    out = []
    for entry in entries:
        if entry == SHIPPED:
            out.append(shipped_folder())
            continue
        p = Path(entry).expanduser()
        if not p.is_absolute() and source is not None:
            p = Path(source).parent / p
        out.append(LibraryFolder(p, Origin.FILE, str(source) if source is not None else ""))
    return tuple(out)


def option_folders(dirs: Iterable[str | Path]) -> tuple[LibraryFolder, ...]:
    """``--modules`` folders."""
    return tuple(LibraryFolder(Path(d).expanduser(), Origin.OPTION) for d in dirs)


def search_path(
    *,
    modules: Iterable[str | Path] = (),
    library: Sequence[str] | None = None,
    source: str | Path | None = None,
) -> SearchPath:
    """The search path of a command (module docstring).

    Args:
        modules: the ``--modules`` folders.
        library: the file's ``library:`` entries, or None (no key: the default path).
        source: the file the entries are relative to.
    """
    rest = default_path() if library is None else SearchPath(file_folders(library, source))
    return rest.prepend(option_folders(modules))


def as_search_path(where: SearchPath | str | Path | Sequence[str | Path] | None) -> SearchPath:
    """A :class:`SearchPath` from a Python argument: None (the default path), one folder, a
    sequence of folders, or a :class:`SearchPath`."""
    if where is None:
        return default_path()
    if isinstance(where, SearchPath):
        return where
    if isinstance(where, str | Path):
        where = [where]
    return SearchPath(tuple(LibraryFolder(Path(p), Origin.ARGUMENT) for p in where))


def library_entries(value: object, error: Callable[[str], Exception]) -> tuple[str, ...] | None:
    """The ``library:`` key of an assembly or inventory file: None (no key, or ``null``), one
    folder (text) or a list of folders; ``shipped`` stands for the shipped library.

    Raises:
        ``error(message)``: the value is not a folder or a non-empty list of folders.
    """
    if value is None:
        return None
    items = [value] if isinstance(value, str) else value
    if (
        not isinstance(items, list)
        or not items
        or not all(isinstance(v, str) and v.strip() for v in items)
    ):
        raise error(
            f"library must be a folder path (text) or a list of them, got {value!r}; e.g. "
            f"'library: [../mylab, {SHIPPED}]' ('{SHIPPED}' is the shipped library)"
        )
    return tuple(v.strip() for v in items)


def _skipped(name: str) -> bool:
    return name.startswith((".", "_"))


def module_files(folder: LibraryFolder | Path) -> list[Path]:
    """The module files of one folder: ``*.urdf`` in it and, recursively, in its sub-folders
    (module sets), skipping folders whose name starts with ``.`` or ``_``, sorted by path.
    Symbolic links to folders are followed (each real folder once).

    Raises:
        LibraryFolderError: the folder does not exist, is not a folder, or holds no module
            file (the message names its symbolic links, if that is all it holds).
    """
    if not isinstance(folder, LibraryFolder):
        folder = LibraryFolder(Path(folder), Origin.ARGUMENT)
    lf = folder
    root, origin = lf.path, lf.where
    if not root.exists():
        raise LibraryFolderError(
            str(root),
            "not found; check the path (a relative path in a library: key is relative to "
            "the file that holds it)",
            origin=origin,
        )
    if not root.is_dir():
        raise LibraryFolderError(
            str(root), "is a file, not a folder of module files", origin=origin
        )
    files: list[Path] = []
    seen: set[Path] = set()
    for here, dirs, names in os.walk(root, followlinks=True):
        real = Path(here).resolve()
        if real in seen:  # a link back up the tree, or two links to one folder
            dirs[:] = []
            continue
        seen.add(real)
        dirs[:] = sorted(d for d in dirs if not _skipped(d))
        files += [Path(here) / n for n in names if n.endswith(".urdf")]
    files = sorted(f for f in files if f.is_file())
    if not files:
        links = sorted(p for p in root.iterdir() if p.is_symlink())
        if links and len(links) == len(list(root.iterdir())):
            shown = ", ".join(f"{p.name} -> {os.readlink(p)}" for p in links)
            what = (
                f"holds only symbolic links ({shown}) and none leads to a module file "
                "(broken links, or links to empty folders); give each module folder itself "
                "with --modules DIR (repeatable) or in the library: list"
            )
        else:
            what = (
                "holds no module file (*.urdf, in it or in a sub-folder not starting with "
                "'.' or '_'); check the path, or write a module there (see "
                "docs/guide/modules.md, 'Your own modules beside the shipped ones')"
            )
        raise LibraryFolderError(str(root), what, origin=origin)
    return files
