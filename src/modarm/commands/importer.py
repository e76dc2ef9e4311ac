"""``modarm import FORMAT ...``: turn another ecosystem's module data into a modarm library.

Each format is a front-end module listed in :data:`FRONTENDS`; it exposes
``FORMAT`` (the sub-command name), ``HELP`` (one line), ``add_arguments(parser)``
and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse

from modarm.commands._import import cobra, hrdf

NAME = "import"
HELP = "import a module set (CoBRA/Timor JSON, HEBI HRDF) as a modarm module library"

#: The format front-ends, one module each (add a line to add a format).
FRONTENDS = (cobra, hrdf)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="format", required=True, metavar="FORMAT")
    for mod in FRONTENDS:
        p = sub.add_parser(mod.FORMAT, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_import_run=mod.run)


def run(args: argparse.Namespace) -> int:
    return int(args._import_run(args) or 0)
