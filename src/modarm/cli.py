"""The ``modarm`` command line.

Each sub-command lives in its own module under :mod:`modarm.commands` and
exposes ``NAME`` (the sub-command), ``HELP`` (one line), ``add_arguments(parser)``
and ``run(args) -> int`` (the exit code). Sub-commands are discovered, so adding
one is adding a file.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from modarm import __version__, commands
from modarm.errors import ModarmError


def _command_modules() -> list:
    mods = []
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        mods.append(importlib.import_module(f"modarm.commands.{info.name}"))
    return mods


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every discovered sub-command."""
    parser = argparse.ArgumentParser(prog="modarm", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"modarm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the process exit code (2 on a ModarmError)."""
    args = build_parser().parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except ModarmError as err:
        print(f"modarm {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
