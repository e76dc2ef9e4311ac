"""``modarm study attenuation``: the measured L2 gain from w to e against rho.

For each configuration and rho (r = 2 rho^2, everything else the paper's) a 20 s run of the
fuzzy controller (step scaled with r, :func:`modarm.hinf.run.check_config`), each a cell
of a benchmark suite run by the engine (:func:`modarm.studies.attenuation.run_study`; the
store ``DIR/attenuation.sqlite``, so the same command again resumes), then
:func:`modarm.studies.attenuation.write_study`: ``DIR/attenuation.json`` (one entry per
configuration and rho with the gain and both norms on [0, T], [5, T], [10, T]),
``DIR/attenuation.md`` (the table) and ``DIR/fig_attenuation.png``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from modarm.commands._options import add_configs_option, add_dask_options
from modarm.errors import ControllerConfigError, SimulationError
from modarm.sim import DEFAULT_STEP, Backend
from modarm.studies.attenuation import ATTENUATION_LEVELS, run_study, table_markdown, write_study

NAME = "attenuation"
HELP = "rho as attenuation level: measured L2 gain from w to e for rho in 0.02 .. 0.2"
EXAMPLES = (
    "modarm study attenuation --out attenuation",
    "modarm study attenuation --out att --configs paper_a --rho 0.05 0.1 --duration 10",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder (required)")
    parser.add_argument("--duration", type=float, default=20.0, metavar="T", help="run time [s]")
    parser.add_argument(
        "--rho",
        type=float,
        nargs="+",
        default=list(ATTENUATION_LEVELS),
        metavar="RHO",
        help="attenuation levels rho of eq. (30) (each run has r = 2 rho^2)",
    )
    add_configs_option(parser)
    parser.add_argument(
        "--step",
        type=float,
        default=DEFAULT_STEP,
        metavar="H",
        help="RK4 step for r >= 0.005 and record spacing [s] (smaller r: step scaled with r)",
    )
    parser.add_argument(
        "--backend",
        choices=[b.value for b in Backend],
        default="fast",
        help="fast: the compiled loop; reference: the same loop in plain Python (~100x slower)",
    )
    parser.add_argument(
        "--db", metavar="FILE", help="SQLite results store (default: DIR/attenuation.sqlite)"
    )
    add_dask_options(parser)
    parser.add_argument(
        "--jobs", type=int, dest="workers", metavar="N", help="the same as --workers"
    )


def run(args: argparse.Namespace) -> int:
    bad = [r for r in args.rho if not r > 0.0]
    if bad:
        raise ControllerConfigError(f"--rho: every attenuation level must be > 0, got {bad}")
    if not (args.duration > 0.0 and args.step > 0.0):
        raise SimulationError(
            f"--duration and --step must be > 0, got {args.duration}, {args.step}"
        )
    db = Path(args.db) if args.db else Path(args.out) / "attenuation.sqlite"
    points = run_study(
        tuple(args.configs),
        tuple(dict.fromkeys(float(r) for r in sorted(args.rho))),
        args.duration,
        db,
        backend=Backend(args.backend),
        base_step=args.step,
        scheduler=args.scheduler,
        workers=args.workers,
        timeout=args.connect_timeout,
        announce=lambda text: print(text, flush=True),
    )
    write_study(points, Path(args.out))
    print(table_markdown(points))
    print(f"wrote {args.out}/")
    return 0 if all(p.status == "ok" for p in points) else 1
