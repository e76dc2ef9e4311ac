"""``modarm export FILE --to csv|parquet|mat``: a run or a sweep's table in other formats.

``FILE`` is a run (``run.npz``, with its ``run.json``) or a sweep's results database
(``.sqlite`` / ``.db``). The files and their columns are described in
:mod:`modarm.results.export`; every file is written atomically.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from modarm.errors import OptionError

NAME = "export"
HELP = "write a run (.npz) or a sweep's results (.sqlite) as CSV, Parquet or MATLAB .mat"

DATABASE_SUFFIXES = (".sqlite", ".sqlite3", ".db")
RESULT_SUFFIXES = (".npz", ".json")
EXAMPLES = (
    "modarm export run.npz --to csv",
    "modarm export results/sweep.sqlite --to parquet -o sweep_runs",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from modarm.results.export import ExportFormat

    parser.add_argument("file", help="a run (run.npz) or a sweep's results database (.sqlite)")
    parser.add_argument(
        "--to",
        required=True,
        choices=[f.value for f in ExportFormat],
        help="output format (required)",
    )
    parser.add_argument(
        "-o",
        "--out",
        default=None,
        metavar="STEM",
        help="output stem (default: the input's, its suffix replaced)",
    )


def run(args: argparse.Namespace) -> int:
    from modarm.results.export import ExportFormat, export_result, export_table, output_stem

    fmt = ExportFormat(args.to)
    src = Path(args.file)
    stem = output_stem(src, args.out)
    if src.suffix in DATABASE_SUFFIXES:
        from modarm.benchmark.store import read_runs

        written = export_table(read_runs(src), fmt, stem)
    elif src.suffix in RESULT_SUFFIXES:
        from modarm.results.result import SimulationResult

        written = export_result(SimulationResult.load(src), fmt, stem)
    else:
        raise OptionError(
            "FILE",
            str(src),
            f"give a run ({', '.join(RESULT_SUFFIXES)}) or a sweep's results database "
            f"({', '.join(DATABASE_SUFFIXES)})",
        )
    for path in written:
        print(f"wrote {path}")
    return 0
