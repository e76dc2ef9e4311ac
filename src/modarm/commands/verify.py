"""``modarm verify FILE``: numerical checks of the subsystem split (eq. 2-5) of a robot.

Prints the table of :func:`modarm.verify.verify_plant` (check, max error, tolerance,
pass), optionally writes it as JSON, and exits 1 if any check fails (2 on bad input).
"""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "verify"
HELP = "check the subsystem split of eq. (2)-(5) of an assembly (or URDF) numerically"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "file",
        help="assembly file (.yaml), fixed-base URDF (.urdf) or an "
        "example-robot-data arm (ur5, panda)",
    )
    parser.add_argument("--json", metavar="OUT", help="also write the table as JSON to OUT")
    parser.add_argument(
        "--against",
        action="append",
        default=[],
        choices=["mujoco"],
        help="also compare M and the bias forces with this engine",
    )
    parser.add_argument("--samples", type=int, default=64, help="random states (default 64)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the states (default 0)")
    parser.add_argument(
        "--split",
        choices=["average", "frozen"],
        default="average",
        help="local split of eq. (2): mean over the other joints (default) "
        "or other joints frozen at zero",
    )


def load_target(path: Path):
    """(plant, urdf text, name) of an assembly file, of a URDF file (Pinocchio only: the
    URDF's meshes are not needed; gravity -9.81 m/s^2 along z) or of an example-robot-data
    arm named in :data:`modarm.example_robots.CATALOGUE` ("ur5", "panda")."""
    if path.suffix.lower() != ".urdf":
        from modarm.example_robots import CATALOGUE, load_example_robot
        from modarm.robot import load_robot

        if not path.exists() and str(path) in CATALOGUE:
            robot = load_example_robot(str(path))
        else:
            robot = load_robot(path)
        return robot.plant, robot.urdf, robot.name
    from modarm.errors import VerificationError
    from modarm.plant import Plant

    if not path.is_file():
        raise VerificationError("cannot read: no such file", source=str(path))
    try:
        plant = Plant.from_urdf(path)
    except (ValueError, RuntimeError) as err:
        raise VerificationError(f"Pinocchio cannot load the URDF: {err}", source=str(path)) from err
    return plant, path.read_text(), path.stem


def run(args: argparse.Namespace) -> int:
    from modarm.decomposition import LocalSplit
    from modarm.verify import Backend, VerifyOptions, verify_plant

    plant, urdf, name = load_target(Path(args.file))
    options = VerifyOptions(
        samples=args.samples,
        seed=args.seed,
        split=LocalSplit(args.split),
        against=tuple(Backend(b) for b in dict.fromkeys(args.against)),
    )
    report = verify_plant(plant, options, urdf=urdf, name=name)
    print(report.table())
    if args.json:
        report.write_json(args.json)
    return 0 if report.passed else 1
