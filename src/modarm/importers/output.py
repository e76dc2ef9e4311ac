"""Writing an imported module library: all of it or nothing.

:func:`write_import` builds the whole output folder in a temporary folder beside
it, checks it the way modarm will use it (every module file parsed by
:class:`~modarm.modules.library.ModuleLibrary`, every assembly built by
:func:`~modarm.assembly.robot.build_robot`), and only then renames it into place. Any
error leaves the target as it was.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path, PurePosixPath

from modarm.assembly.spec import AssemblySpec, dump_assembly
from modarm.errors import ImportOutputError
from modarm.importers.module_writer import ModuleSpec, module_urdf


@dataclass(frozen=True)
class ImportResult:
    """What an import wrote.

    Attributes:
        directory: the output folder.
        modules: module files written, relative to ``directory``.
        assemblies: assembly files written, relative to ``directory``.
        assets: other files written (meshes, licence), relative to ``directory``.
    """

    directory: Path
    modules: tuple[str, ...]
    assemblies: tuple[str, ...]
    assets: tuple[str, ...]

    def lines(self) -> list[str]:
        """A short human-readable report."""
        out = [f"wrote {len(self.modules)} module(s) into {self.directory}"]
        out += [f"  assembly {a}" for a in self.assemblies]
        if self.assets:
            out.append(f"  {len(self.assets)} other file(s): {', '.join(self.assets[:6])}")
        return out


def _safe_relative(rel: str) -> PurePosixPath:
    p = PurePosixPath(rel)
    if p.is_absolute() or ".." in p.parts or not p.parts:
        raise ImportOutputError(f"output path '{rel}' must be relative and stay in the folder")
    return p


def write_import(
    out_dir: str | Path,
    modules: Sequence[ModuleSpec],
    *,
    assets: Mapping[str, Path] | None = None,
    texts: Mapping[str, str] | None = None,
    assemblies: Sequence[AssemblySpec] = (),
    force: bool = False,
) -> ImportResult:
    """Write ``modules`` (``<name>.urdf``), copied ``assets``, ``texts`` and ``assemblies``
    (``<name>.yaml``, with ``library: .``) into ``out_dir`` atomically.

    Args:
        out_dir: target folder; it must not exist or be empty unless ``force``.
        modules: the module files to write.
        assets: path in the folder -> existing file to copy (meshes).
        texts: path in the folder -> text (licence, attribution).
        assemblies: assemblies of these modules.
        force: replace an existing non-empty ``out_dir``.

    Raises:
        ImportOutputError: ``out_dir`` is not empty (without ``force``) or cannot be written.
        ModarmError: a written module or assembly does not load (nothing is written then).
    """
    out_dir = Path(out_dir)
    tmp = _staging_folder(out_dir, force)
    try:
        written_modules = []
        for spec in modules:
            rel = f"{spec.name}.urdf"
            (tmp / rel).write_text(module_urdf(spec))
            written_modules.append(rel)
        written_assets = _write_assets(tmp, assets or {}, texts or {})
        written_assemblies = _write_assemblies(tmp, assemblies)
        _replace_folder(out_dir, tmp)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ImportResult(
        directory=out_dir,
        modules=tuple(written_modules),
        assemblies=tuple(written_assemblies),
        assets=tuple(written_assets),
    )


def _staging_folder(out_dir: Path, force: bool) -> Path:
    """A new empty folder beside ``out_dir`` to write into before it replaces ``out_dir``.

    Raises:
        ImportOutputError: ``out_dir`` is a file, or a non-empty folder without ``force``;
            its parent does not exist or cannot be written.
    """
    if out_dir.exists() and not out_dir.is_dir():
        raise ImportOutputError("exists and is not a folder", source=str(out_dir))
    if out_dir.is_dir() and any(out_dir.iterdir()) and not force:
        raise ImportOutputError(
            "folder exists and is not empty; choose another folder or pass --force to replace it",
            source=str(out_dir),
        )
    parent = out_dir.resolve().parent
    if not parent.is_dir():
        raise ImportOutputError(f"parent folder '{parent}' does not exist", source=str(out_dir))
    try:
        return Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".tmp", dir=parent))
    except OSError as err:
        raise ImportOutputError(f"cannot write: {err.strerror}", source=str(out_dir)) from err


def _write_assets(tmp: Path, assets: Mapping[str, Path], texts: Mapping[str, str]) -> list[str]:
    """Copy ``assets`` and write ``texts`` at their relative paths in ``tmp``; their paths."""
    written = []
    for rel, src in assets.items():
        target = tmp / _safe_relative(rel)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, target)
        written.append(rel)
    for rel, text in texts.items():
        target = tmp / _safe_relative(rel)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text)
        written.append(rel)
    return written


def _write_assemblies(tmp: Path, assemblies: Sequence[AssemblySpec]) -> list[str]:
    """Write each assembly as ``<name>.yaml`` (``library: .``) in ``tmp`` and build it on
    the modules written there; their file names.

    Raises:
        ModarmError: a module or an assembly does not load.
    """
    from modarm.assembly.robot import build_robot
    from modarm.modules.library import ModuleLibrary

    library = ModuleLibrary.load(tmp)
    written = []
    for spec in assemblies:
        rel = f"{spec.name}.yaml"
        path = tmp / rel
        spec = replace(spec, library=".", source=str(path))
        path.write_text(dump_assembly(spec))
        build_robot(spec, library, source=path)
        written.append(rel)
    return written


def _replace_folder(out_dir: Path, tmp: Path) -> None:
    """Move ``tmp`` to ``out_dir``, the old ``out_dir`` (if any) moved aside first, then
    removed."""
    old = None
    if out_dir.exists():
        old = out_dir.resolve().parent / f".{out_dir.name}.old.{tmp.name}"
        out_dir.rename(old)
    tmp.rename(out_dir)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
