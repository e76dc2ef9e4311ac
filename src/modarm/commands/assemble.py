"""``modarm assemble FILE -o robot.urdf``: compose an assembly and export its URDF."""

from __future__ import annotations

import argparse

from modarm.commands._options import add_modules_option

NAME = "assemble"
HELP = "compose an assembly file into one URDF (written atomically) and print a summary"
EXAMPLES = (
    "modarm assemble paper_b",
    "modarm assemble assemblies/arm6_anthropomorphic.yaml -o arm6.urdf",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="assembly YAML file or shipped assembly name (paper_b)")
    parser.add_argument(
        "-o",
        "--output",
        metavar="FILE.urdf",
        help="URDF file to write (default: none, the summary only)",
    )
    add_modules_option(parser)


def run(args: argparse.Namespace) -> int:
    from modarm.assembly.summary import summarize
    from modarm.assembly.targets import TargetKind, load_target, resolve
    from modarm.util.atomic import export_urdf

    if resolve(args.file).kind is not TargetKind.ASSEMBLY:
        from modarm.errors import OptionError

        raise OptionError("FILE", args.file, "allowed: an assembly file (.yaml) or a shipped name")
    robot = load_target(args.file, modules=args.modules)
    for line in summarize(robot).lines():
        print(line)
    if args.output:
        export_urdf(robot, args.output)
        print(f"wrote {args.output}")
    return 0
