"""The studio's files: names with their format's extension, no silent overwrite, opening by
name, the list of assemblies on offer.

* Writing: the page gives one name; each format adds its extension (``arm3`` ->
  ``arm3.yaml`` / ``arm3.urdf`` / ``arm3.html``; a known extension of another format is
  replaced: ``arm3.yaml`` saved as URDF is ``arm3.urdf``). Targets lie in the output
  folder (:func:`~modarm.studio.security.resolve_inside`); an existing file is only
  replaced when the request says ``overwrite`` (:class:`~modarm.errors.FileExistsRefusedError`
  otherwise, answered 409 so the page can ask).
* Opening: a path inside the readable folders (the output folder, the shipped
  ``assemblies/``, the module folders), relative to any of them, ``.yaml`` optional, or a
  shipped assembly's name (``paper_b``, as ``modarm simulate`` takes it).
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from modarm.assembly.spec import AssemblySpec, dump_assembly, load_assembly
from modarm.assembly.targets import shipped_assemblies
from modarm.errors import FileExistsRefusedError, ModarmError, StudioRequestError
from modarm.studio.library_sets import (
    SEARCH_PATH,
    SHIPPED,
    ModuleSet,
    library_entries,
    load_set,
)
from modarm.studio.security import RequestRefused, resolve_inside
from modarm.util import paths
from modarm.util.atomic import write_atomic

#: Extensions the studio writes or reads (one is replaced by another format's).
KNOWN_EXTENSIONS = (".yaml", ".yml", ".urdf", ".html", ".npz", ".json")
ASSEMBLY_EXTENSIONS = (".yaml", ".yml")


def with_extension(name: str, ext: str) -> str:
    """``name`` with ``ext`` (a known extension of ``name`` replaced)."""
    stem, old = os.path.splitext(name)
    if old.lower() in KNOWN_EXTENSIONS:
        name = stem
    return name + ext


def _inside(path: Path, roots) -> bool:
    return any(path == r or path.is_relative_to(r) for r in roots)


class StudioFiles:
    """The output folder (written) and the readable folders of one studio.

    Args:
        out_dir: the only folder written (created if missing).
        read_dirs: folders assemblies may be opened from; the output folder and the shipped
            ``assemblies/`` are always readable.
    """

    def __init__(self, out_dir: Path, read_dirs=()) -> None:
        self.out_dir = Path(out_dir).resolve()
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise ModarmError(
                f"cannot create the output folder: {err}", source=str(out_dir)
            ) from err
        dirs = [self.out_dir, Path(paths.ASSEMBLIES_DIR).resolve()]
        dirs += [Path(d).resolve() for d in read_dirs]
        self.read_dirs = tuple(dict.fromkeys(dirs))

    # --- writing ---------------------------------------------------------------------------

    def target(self, name: str, ext: str, *, overwrite: bool = False) -> Path:
        """The output file ``name`` + ``ext`` (see the module docstring).

        Raises:
            RequestRefused: empty name, or outside the output folder (403).
            FileExistsRefusedError: it exists and ``overwrite`` is False.
        """
        name = str(name).strip()
        if not name or "\x00" in name:
            raise RequestRefused(400, "a file name is required")
        path = resolve_inside(
            with_extension(name, ext), [self.out_dir], default_folder=self.out_dir
        )
        if path.is_dir():
            raise StudioRequestError(f"'{path}' is a folder, not a file")
        if path.exists() and not overwrite:
            raise FileExistsRefusedError(
                f"'{path.name}' exists in {path.parent}: confirm to overwrite it", what=str(path)
            )
        return path

    def write_text(self, name: str, ext: str, text: str, *, overwrite: bool = False) -> Path:
        """Write ``text`` atomically as ``name`` + ``ext`` (:meth:`target`)."""
        return write_atomic(self.target(name, ext, overwrite=overwrite), text)

    def assembly_text(self, spec: AssemblySpec, module_set: ModuleSet, folder: Path) -> str:
        """The YAML of ``spec`` as a file in ``folder`` (naming its library folders unless
        the modules are the shipped ones alone)."""
        entries = library_entries(module_set, Path(folder).resolve())
        if entries is not None:
            spec = dataclasses.replace(spec, library=entries)
        return dump_assembly(spec)

    def write_assembly(
        self, spec: AssemblySpec, module_set: ModuleSet, name: str, *, overwrite: bool = False
    ) -> Path:
        """Write the assembly YAML as ``name`` (``.yaml`` added)."""
        path = self.target(name, ".yaml", overwrite=overwrite)
        return write_atomic(path, self.assembly_text(spec, module_set, path.parent))

    # --- reading ---------------------------------------------------------------------------

    def _first_readable(self, text: str, candidates: list[Path]) -> Path | None:
        """The first of ``candidates`` (readings of the request ``text``) that is an existing
        file inside the readable folders; None when the ones inside exist nowhere.

        Raises:
            RequestRefused: every candidate lies outside the readable folders (403).
        """
        inside = [c.resolve() for c in candidates if _inside(c.resolve(), self.read_dirs)]
        if not inside:
            roots = ", ".join(map(str, self.read_dirs))
            raise RequestRefused(403, f"path '{text}' is outside the allowed folders: {roots}")
        return next((path for path in inside if path.is_file()), None)

    def resolve_assembly(self, text: str) -> Path:
        """The assembly file ``text`` names (see the module docstring).

        Raises:
            RequestRefused: empty, or every reading of it lies outside the readable folders.
            StudioRequestError: no such assembly (lists the ones on offer).
        """
        text = str(text).strip()
        if not text or "\x00" in text:
            raise RequestRefused(400, "a file path or a shipped assembly name is required")
        spellings = [text]
        if Path(text).suffix.lower() not in ASSEMBLY_EXTENSIONS:
            spellings.append(text + ".yaml")
        candidates = []
        for spelling in spellings:
            p = Path(spelling)
            if p.is_absolute():
                candidates.append(p)
                continue
            candidates += [folder / p for folder in self.read_dirs]
            candidates.append(Path(paths.ASSEMBLIES_DIR).parent / p)  # "assemblies/x.yaml"
        shipped = shipped_assemblies()
        if text in shipped:
            candidates.append(shipped[text])
        path = self._first_readable(text, candidates)
        if path is not None:
            return path
        raise StudioRequestError(
            f"no assembly '{text}' in the readable folders",
            what=text,
            valid=[f["label"] for f in self.listing()],
        )

    def readable_file(self, text: str, suffixes: tuple[str, ...], kind: str) -> Path:
        """The ``kind`` file ``text`` names (ending in one of ``suffixes``): absolute, or
        relative to the first readable folder that holds it; never outside them.

        Raises:
            RequestRefused: empty, or outside the readable folders (403).
            StudioRequestError: a wrong suffix, or no such file (the folders searched).
        """
        text = str(text).strip()
        if not text or "\x00" in text:
            raise RequestRefused(400, f"a {kind} file path is required")
        if not text.lower().endswith(suffixes):
            raise StudioRequestError(
                f"a {kind} file ends in {' or '.join(suffixes)}: '{text}'", what=text
            )
        p = Path(text)
        candidates = [p] if p.is_absolute() else [folder / p for folder in self.read_dirs]
        path = self._first_readable(text, candidates)
        if path is not None:
            return path
        raise StudioRequestError(
            f"no {kind} file '{text}' in the readable folders "
            f"({', '.join(map(str, self.read_dirs))})",
            what=text,
        )

    def listing(self) -> list[dict]:
        """The assemblies on offer: the shipped ones by name, then each readable folder's
        ``*.yaml`` (the output folder's first)."""
        out, seen = [], set()
        for name, path in shipped_assemblies().items():
            out.append({"label": name, "path": str(path.resolve()), "where": "shipped"})
            seen.add(path.resolve())
        for folder in self.read_dirs:
            if not folder.is_dir():
                continue
            for path in sorted(folder.glob("*.y*ml")):
                if path.resolve() in seen or path.suffix.lower() not in ASSEMBLY_EXTENSIONS:
                    continue
                seen.add(path.resolve())
                where = "output" if folder == self.out_dir else str(folder)
                label = path.name if folder == self.out_dir else str(path)
                out.append({"label": label, "path": str(path.resolve()), "where": where})
        return out

    def load_assembly(
        self, path: Path, sets: dict[str, ModuleSet]
    ) -> tuple[AssemblySpec, ModuleSet]:
        """The assembly at ``path`` and the module set of its ``library:`` folders (loaded
        now, not added to ``sets``, when every folder is readable but not yet on offer);
        without the key, the command line's search path (or the shipped set)."""
        spec = load_assembly(path)
        if spec.library is None:
            return spec, sets[SEARCH_PATH if SEARCH_PATH in sets else SHIPPED]
        search = spec.library_path()
        folders = tuple(Path(p).resolve() for p in search.paths)
        for module_set in sets.values():
            if module_set.library is not None and (
                tuple(Path(r).resolve() for r in module_set.library.roots) == folders
            ):
                return spec, module_set
        for directory in folders:
            if not _inside(directory, self.read_dirs):
                raise StudioRequestError(
                    f"{path}: library folder '{directory}' is outside the allowed folders"
                )
        module_set = load_set(" + ".join(str(d) for d in folders), search)
        if module_set.library is None:
            raise ModarmError(module_set.error, source=str(path))
        return spec, module_set
