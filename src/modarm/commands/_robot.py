"""The robot argument of ``simulate``, ``verify`` and ``view``, and how its file is read.

One place for the options every robot-taking command shares: the positional ``file``
(:mod:`modarm.assembly.targets`), ``--modules DIR``
(:func:`modarm.commands._options.add_modules_option`: an assembly's module folders),
``--package-dir NAME=DIR`` (repeatable: where
``package://NAME/...`` and ``$(find NAME)`` point, searched before ``ROS_PACKAGE_PATH``)
and ``--xacro-arg NAME=VALUE`` (repeatable: a xacro file's ``<xacro:arg>``). Add further
robot-description options here, beside these.
"""

from __future__ import annotations

import argparse

from modarm.commands._options import add_modules_option
from modarm.description.source import DescriptionOptions

FILE_HELP = (
    "assembly file (.yaml), shipped assembly name (paper_b), fixed-base URDF (.urdf), xacro "
    "file (.xacro, .urdf.xacro) or an example-robot-data arm (example:ur5, example:panda)"
)


def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare ``file``, ``--modules``, ``--package-dir`` and ``--xacro-arg`` on ``parser``."""
    parser.add_argument("file", metavar="ROBOT", help=FILE_HELP)
    add_modules_option(parser)
    parser.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="NAME=DIR",
        help="folder of ROS package NAME for package://NAME/... meshes and $(find NAME) "
        "(repeatable; searched before ROS_PACKAGE_PATH, AMENT_PREFIX_PATH and the folders "
        "above the file)",
    )
    parser.add_argument(
        "--xacro-arg",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="argument of a xacro file, as xacro's NAME:=VALUE (repeatable)",
    )


def description_options(args: argparse.Namespace) -> DescriptionOptions:
    """The :class:`DescriptionOptions` of parsed ``args`` (raises OptionError if malformed)."""
    return DescriptionOptions.from_specs(args.package_dir, args.xacro_arg)


def load_robot_argument(args: argparse.Namespace):
    """The :class:`modarm.assembly.robot.Robot` of ``args.file`` (no mesh is read)."""
    from modarm.assembly.targets import load_target

    return load_target(args.file, modules=args.modules, options=description_options(args))
