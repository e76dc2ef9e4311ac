"""``modarm modules [FILE] [--modules DIR ...]``: list a module library, folder by folder."""

from __future__ import annotations

import argparse

from modarm.commands._options import add_modules_option

NAME = "modules"
HELP = "list the module library (every folder of its search path) with connectors, mass, DOF"
EXAMPLES = (
    "modarm modules",
    "modarm modules assemblies/paper_a.yaml",
    "modarm modules --modules my_modules",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "file",
        nargs="?",
        help="an assembly or inventory file: list its library (its library: key); "
        "default: MODARM_MODULES and the shipped library",
    )
    add_modules_option(parser)


def run(args: argparse.Namespace) -> int:
    from modarm.modules.library import ModuleLibrary
    from modarm.modules.search_path import search_path

    if args.file is None:
        path = search_path(modules=args.modules)
    else:
        path = _file_path(args.file, args.modules)
    lib = ModuleLibrary.load(path)
    print(f"module library: {len(lib.modules)} modules; search path, in order:")
    for folder in path.folders:
        print(f"  {folder.label}")
    for folder in path.folders:
        mods = [m for n, m in lib.modules.items() if lib.folder_of[n] == folder]
        print(f"{folder.path} ({folder.where}): {len(mods)} modules")
        for mod in mods:
            print(
                f"  {mod.name:<14s} {mod.kind.value:<8s} DOF {mod.dof}  mass {mod.mass:7.3f} kg  "
                f"{mod.description}"
            )
            for conn in mod.connectors.values():
                print(f"      {conn.describe()}")
    return 0


def _file_path(file: str, modules: list[str]):
    """The search path of an assembly file (or shipped name) or of an inventory file."""
    from pathlib import Path

    import yaml

    from modarm.assembly.spec import load_assembly
    from modarm.assembly.targets import TargetKind, resolve
    from modarm.errors import OptionError

    path = Path(file)
    if path.is_file() and path.suffix in (".yaml", ".yml"):
        try:
            data = yaml.safe_load(path.read_text())
        except yaml.YAMLError:
            data = None  # load_assembly names the error
        if isinstance(data, dict) and "modules" in data and "chain" not in data:
            from modarm.sweep.inventory import load_inventory

            return load_inventory(path).library_path(modules)
    t = resolve(file)
    if t.kind is not TargetKind.ASSEMBLY:
        raise OptionError("FILE", file, "allowed: an assembly or inventory file (.yaml)")
    return load_assembly(t.path).library_path(modules)
