"""The benchmark engine: a suite of controllers x assemblies x profiles x tasks.

``modarm benchmark SUITE.yaml`` on the command line; from Python::

    from modarm.benchmark import run_benchmark

    result = run_benchmark("my-suite.yaml", db="results/my.sqlite", out="results/my")
    for cell in result.cells:  # one dict per cell, in report order
        print(cell["assembly"], cell["controller"], cell["status"], cell["max_abs_e"])

The suite format is :mod:`modarm.benchmark.suite`; a controller of your own is named as
``FILE.py:Class`` (relative to the suite) or an installed entry point, with its
constructor's parameters (:mod:`modarm.benchmark.controllers`). The pieces, for finer
control: :func:`~modarm.benchmark.suite.load_suite`,
:func:`~modarm.benchmark.prepare.prepare_suite` (resolve and expand, nothing runs),
:func:`~modarm.benchmark.engine.connect` (a LocalCluster or a scheduler address),
:func:`~modarm.benchmark.engine.run_suite` (plan, check, run, store),
:func:`~modarm.benchmark.engine.engine_session` (one cluster and store for several suites),
:class:`~modarm.benchmark.store.ResultStore` and
:func:`~modarm.benchmark.report.write_report`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class BenchmarkResult:
    """What :func:`run_benchmark` did.

    Attributes:
        suite: the suite's name. db: the store. report: the files written (none when
            ``out`` was None).
        cells: one dict per cell (report order): ``assembly``, ``controller``,
            ``profile``, ``task``, ``key``, ``status`` (done, failed, ...), ``error``,
            ``step`` [s], ``integrator``, the scalars of
            :data:`~modarm.benchmark.metrics.SCALARS` and ``metrics`` (everything the run
            measured, per joint lists included).
        recorded: cells run by this call (the others were in the store already).
    """

    suite: str
    db: Path
    report: tuple[Path, ...]
    cells: tuple[dict, ...]
    recorded: int


def run_benchmark(
    suite: str | Path,
    *,
    db: str | Path | None = None,
    out: str | Path | None = None,
    scheduler: str | None = None,
    workers: int = 2,
    retry_failed: bool = False,
) -> BenchmarkResult:
    """Run the suite file ``suite`` (resuming from ``db``) and return its cells.

    Args:
        db: the SQLite store (default ``results/<suite>.sqlite``); cells already in it are
            not run again.
        out: the report folder (Markdown, figures, Parquet); None: no report.
        scheduler: a Dask scheduler address (default: a LocalCluster of ``workers``).

    Raises:
        SuiteError: a bad suite (every problem named, before anything runs).
    """
    from modarm.benchmark.engine import engine_session
    from modarm.benchmark.metrics import SCALARS
    from modarm.benchmark.prepare import prepare_suite
    from modarm.benchmark.report import write_report
    from modarm.benchmark.suite import load_suite

    prepared = prepare_suite(load_suite(suite))
    name = prepared.suite.name
    db_path = Path(db) if db is not None else Path("results") / f"{name}.sqlite"
    with engine_session(db_path, scheduler, workers=workers) as session:
        outcome, rows = session.run(prepared, retry_failed=retry_failed)
    cells = []
    for c in prepared.cells:
        r = rows.get(c.key)
        m = (r.metrics if r is not None else None) or {}
        cells.append(
            {
                "assembly": c.assembly,
                "controller": c.controller,
                "profile": c.profile,
                "task": c.task,
                "key": c.key,
                "status": r.status.value if r is not None else "missing",
                "error": r.error if r is not None else None,
                "step": m.get("step"),
                "integrator": m.get("integrator"),
                **{k: m.get(k) for k in SCALARS},
                "metrics": m,
            }
        )
    report = tuple(write_report(prepared, list(rows.values()), Path(out))) if out else ()
    return BenchmarkResult(name, db_path, report, tuple(cells), outcome.recorded)
