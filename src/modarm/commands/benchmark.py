"""``modarm benchmark SUITE.yaml``: controllers x assemblies x profiles x tasks, on Dask.

Example (the shipped suite; the table in README.md is its report)::

    modarm benchmark benchmarks/decentralized-v1.yaml --db results/decentralized-v1.sqlite \\
        --out results/decentralized-v1

The suite is checked completely before anything runs (every name resolved, every cell
composed with its step plan, :mod:`modarm.benchmark`); the results go to a SQLite store
as they land (a killed run resumes where it stopped: run the same command again), and
the report (Markdown table, figures, Parquet) is written at the end, or alone with
``--report``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from modarm.commands._options import add_engine_options

NAME = "benchmark"
HELP = "run a benchmark suite (assemblies x controllers x profiles x tasks) on Dask"
EXAMPLES = (
    "modarm benchmark benchmarks/decentralized-v1.yaml --check",
    "modarm benchmark benchmarks/decentralized-v1.yaml --workers 2",
    "modarm benchmark benchmarks/decentralized-v1.yaml --report",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("suite", help="suite file (.yaml); see modarm.benchmark.suite")
    parser.add_argument("--db", help="SQLite results store (default results/<suite>.sqlite)")
    parser.add_argument("--out", help="report folder (default results/<suite>)")
    add_engine_options(parser)
    parser.add_argument(
        "--check",
        action="store_true",
        help="resolve every name and list the cells, run nothing (no cluster is started)",
    )
    parser.add_argument(
        "--report", action="store_true", help="write the report from the store only, run nothing"
    )


def run(args: argparse.Namespace) -> int:
    from modarm.benchmark.prepare import prepare_suite
    from modarm.benchmark.suite import load_suite

    return run_prepared(prepare_suite(load_suite(args.suite)), args)


def run_prepared(prepared, args: argparse.Namespace) -> int:
    """The command on a prepared suite (``args``: this command's options but ``suite``);
    ``modarm study deploy`` runs its suite through it."""
    from modarm.benchmark.engine import engine_session
    from modarm.benchmark.report import write_report
    from modarm.benchmark.store import ResultStore

    suite = prepared.suite
    db = Path(args.db) if args.db else Path("results") / f"{suite.name}.sqlite"
    out = Path(args.out) if args.out else Path("results") / suite.name
    n = len({c.key for c in prepared.cells})
    print(
        f"suite '{suite.name}': {n} cells ({len(prepared.assemblies.assemblies)} assemblies, "
        f"{len(prepared.controllers)} controllers, {len(prepared.profiles)} profiles, "
        f"{len(prepared.tasks)} tasks)"
    )
    if args.check:
        for c in prepared.cells:
            print(f"  {c.label}  {c.key[:12]}")
        return 0
    if not args.report:
        with engine_session(
            db, args.scheduler, workers=args.workers, timeout=args.connect_timeout
        ) as session:

            def progress(cell, outcome, recorded):
                m = outcome.value or {}
                state = (
                    "failed" if not outcome.ok else ("diverged" if m.get("diverged") else "done")
                )
                print(f"[{recorded}/{n}] {cell.label}: {state}", file=sys.stderr, flush=True)

            result, _ = session.run(
                prepared,
                retry_failed=args.retry_failed,
                on_record=progress,
                on_phase=lambda text: print(text, file=sys.stderr, flush=True),
            )
        print(
            f"{result.total} cells: {result.skipped} already in {db}, {result.recorded} recorded "
            f"({result.done} done, {result.failed} failed)"
        )
        if result.timings:
            print(
                "engine phases [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in result.timings.items())
            )
    elif not db.is_file():
        from modarm.errors import SuiteError

        raise SuiteError("no results store; run the suite first", source=str(db))
    with ResultStore(db) as store:
        rows = store.rows(c.key for c in prepared.cells)
    for path in write_report(prepared, rows, out):
        print(f"wrote {path}")
    return 0
