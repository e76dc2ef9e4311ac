"""``modarm modules``: list the module library."""

from __future__ import annotations

import argparse

NAME = "modules"
HELP = "list the module library with each module's connectors, mass and DOF"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--modules", help="module library folder (default: the shipped one)")


def run(args: argparse.Namespace) -> int:
    from modarm.modules.library import ModuleLibrary

    lib = ModuleLibrary.load(args.modules)
    print(f"module library: {lib.directory}")
    for mod in lib.modules.values():
        print(
            f"{mod.name:<14s} {mod.kind.value:<8s} DOF {mod.dof}  mass {mod.mass:7.3f} kg  "
            f"{mod.description}"
        )
        for conn in mod.connectors.values():
            print(f"    {conn.describe()}")
    return 0
