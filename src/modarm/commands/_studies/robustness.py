"""``modarm study robustness``: the controllers under real drives and sensors.

Runs :func:`modarm.studies.robustness.run_study` (profiles, then the control period and
noise sweeps until each controller fails: suites of the benchmark engine, on Dask, stored
in ``DIR/robustness.sqlite`` so that the same command again resumes) and writes
``DIR/robustness.md`` (tables), ``DIR/robustness.json`` (every cell) and
``DIR/robustness_{period,period_delay,noise,torque}.png``
(:func:`modarm.studies.robustness_report.write_study`).
The default size runs in minutes on 2 cores (5 s runs, errors after 3 s: the fair
gains' slow closed-loop pole is about 1.9 1/s); ``--full`` is the 20 s study on
every assembly.
"""

from __future__ import annotations

import argparse
import sys

from modarm.actuation.errors import ActuationConfigError
from modarm.actuation.profile import ProfileName, profile_names
from modarm.commands._options import (
    add_controller_options,
    add_engine_options,
    add_modules_option,
)
from modarm.studies.robustness import NOISES, PERIODS, StudySize, run_study
from modarm.studies.robustness_report import write_study

NAME = "robustness"
HELP = "the controllers under the actuator/sensor profiles, control-period and noise sweeps"
EXAMPLES = (
    "modarm study robustness --out robustness",
    "modarm study robustness --out rob --assemblies paper_a --profiles ideal hebi --full",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder (required)")
    parser.add_argument(
        "--duration",
        type=float,
        default=None,
        metavar="T",
        help="run time [s] (default: 5, with --full 20)",
    )
    parser.add_argument(
        "--settle",
        type=float,
        default=None,
        metavar="T",
        help="errors measured after this time [s] (default: 3, with --full 5)",
    )
    parser.add_argument(
        "--assemblies",
        nargs="+",
        default=None,
        metavar="ASSEMBLY",
        help="assemblies: shipped names or assembly files (default: paper_a, paper_b, "
        "a HEBI kit and an IMPROV assembly when present, else arm4)",
    )
    add_modules_option(parser)
    parser.add_argument(
        "--sweep-assemblies",
        nargs="+",
        default=None,
        metavar="ASSEMBLY",
        help="assemblies of the period and noise sweeps (default: paper_a; with --full every "
        "assembly)",
    )
    parser.add_argument(
        "--profiles",
        nargs="+",
        default=None,
        metavar="PROFILE",
        help=f"actuator/sensor profiles to run: {', '.join(profile_names())} (default: all)",
    )
    parser.add_argument(
        "--periods",
        type=float,
        nargs="+",
        default=list(PERIODS),
        metavar="T_S",
        help="control periods of the period sweep [s]",
    )
    parser.add_argument(
        "--noises",
        type=float,
        nargs="+",
        default=list(NOISES),
        metavar="STD",
        help="position-noise standard deviations of the noise sweep [rad]",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    parser.add_argument(
        "--full", action="store_true", help="20 s runs, settling 5 s, sweeps on every assembly"
    )
    add_controller_options(parser, "study")
    parser.add_argument(
        "--db", metavar="FILE", help="SQLite results store (default: DIR/robustness.sqlite)"
    )
    add_engine_options(parser)


def size_from_args(args: argparse.Namespace) -> StudySize:
    """The :class:`StudySize` of the command line.

    Raises:
        ActuationConfigError: a duration, settling time, period or noise out of range.
    """
    duration = args.duration if args.duration is not None else (20.0 if args.full else 5.0)
    settle = args.settle if args.settle is not None else (5.0 if args.full else 3.0)
    if not duration > 0.0:
        raise ActuationConfigError("--duration", duration, "a duration > 0 [s]")
    if not 0.0 <= settle < duration:
        raise ActuationConfigError("--settle", settle, f"0 <= settle < duration = {duration:g} s")
    if any(not p > 0.0 for p in args.periods):
        raise ActuationConfigError("--periods", args.periods, "periods > 0 [s]")
    if any(not s > 0.0 for s in args.noises):
        raise ActuationConfigError("--noises", args.noises, "standard deviations > 0 [rad]")
    profiles = tuple(ProfileName)
    if args.profiles:
        from modarm.actuation.profile import get_profile

        profiles = tuple(get_profile(p).name for p in args.profiles)
    from modarm.control import registry
    from modarm.studies.robustness import UserController

    own = tuple(registry.parse_params(args.param).items())
    for name in args.controller:
        registry.resolve(name)  # a named error before anything runs
    size = StudySize(
        controllers=tuple(UserController(name, own) for name in args.controller),
        duration=duration,
        settle=settle,
        profiles=profiles,
        periods=tuple(args.periods),
        noises=tuple(args.noises),
        seed=args.seed,
        modules=tuple(args.modules),
    )
    assemblies = tuple(args.assemblies) if args.assemblies else ()
    sweep = tuple(args.sweep_assemblies) if args.sweep_assemblies else None
    if sweep is None and args.full:
        sweep = assemblies or None
    kw: dict = {"assemblies": assemblies}
    if sweep is not None:
        kw["sweep_assemblies"] = sweep
    from dataclasses import replace

    size = replace(size, **kw)
    if args.full and not sweep:
        from modarm.studies.robustness import default_assemblies

        size = replace(size, sweep_assemblies=default_assemblies())
    return size


def run(args: argparse.Namespace) -> int:
    size = size_from_args(args)

    def report(cell) -> None:
        m = cell.metrics
        e = m.get("max_abs_e")
        state = (
            f"diverged at {cell.diverged_at:.3g} s"
            if cell.diverged
            else (f"max|e| {e:.3g} rad" if e is not None else "-")
        )
        if cell.status not in ("done", "missing"):
            state = cell.status
        what = cell.profile
        if cell.part.startswith("period"):
            delay = " +delay" if cell.part == "period_delay" else ""
            what = f"T_s = {cell.control_period:g} s{delay}"
        elif cell.part == "noise":
            what = f"noise {cell.q_noise:g} rad"
        print(
            f"{cell.assembly:>10} {cell.controller:>18} {what:>20}: {state} ({cell.wall_s:.1f} s)",
            file=sys.stderr,
            flush=True,
        )

    from pathlib import Path

    db = Path(args.db) if args.db else Path(args.out) / "robustness.sqlite"
    result = run_study(
        size,
        db,
        report,
        scheduler=args.scheduler,
        workers=args.workers,
        timeout=args.connect_timeout,
        retry_failed=args.retry_failed,
    )
    for path in write_study(result, args.out):
        print(f"wrote {path}")
    return 0
