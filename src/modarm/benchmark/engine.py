"""The benchmark engine: a prepared suite's cells on Dask, each result stored as it lands.

:func:`run_suite` takes a :class:`~modarm.benchmark.prepare.PreparedSuite`, a
:class:`~modarm.benchmark.store.ResultStore` and a Dask client (:func:`connect`: a
LocalCluster of worker processes by default, or a scheduler's address), and

1. finds the cells the store lacks (a resumed suite runs only those; ``retry_failed``
   also those that failed);
2. registers the suite's context with the scheduler once (the module libraries and
   assembly sources: every worker receives it once, :mod:`modarm.benchmark.context`;
   a task carries only its cell);
3. plans each distinct run of those cells once on the workers, each plan task composing
   every cell of its plan with it and checking its events
   (:func:`~modarm.benchmark.work.plan_task`), so that a combination that cannot run is a
   :class:`~modarm.errors.SuiteError` naming the cell *before any run is submitted*;
4. submits the runs in the order of the report's tables (:func:`table_order`) and writes
   each result as its future completes (``as_completed``): the store has one writer and a
   result is on disk as soon as it exists.

Guarantees (as the sweep's): a cell whose work raises is recorded ``failed`` with its
error text and the suite goes on; a killed worker loses only its cell in flight, which the
scheduler gives to another worker (after ``distributed.scheduler.allowed-failures`` kills
it is recorded ``failed`` with the ``KilledWorker`` error); nothing is recorded twice (the
key is the primary key and a ``done`` row is never overwritten); an unreachable scheduler
raises :class:`~modarm.errors.SchedulerUnreachableError` within the connect timeout
(:func:`modarm.benchmark.cluster.connect`, the one Dask connection, re-exported here).
"""

from __future__ import annotations

import asyncio
import contextlib
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from modarm.benchmark.cells import Cell
from modarm.benchmark.cluster import DEFAULT_CONNECT_TIMEOUT
from modarm.benchmark.cluster import connect as connect  # the one Dask connection, re-exported
from modarm.benchmark.context import ContextPlugin
from modarm.benchmark.prepare import PreparedSuite
from modarm.benchmark.store import ResultStore, RunStatus, StoredRun
from modarm.benchmark.work import TaskOutcome, plan_task, run_task
from modarm.errors import SuiteError
from modarm.util.clock import utc_now

OnRecord = Callable[[Cell, TaskOutcome, int], None]


@dataclass(frozen=True)
class SuiteOutcome:
    """Counts and timings of one engine call.

    Attributes:
        total: distinct cells of the suite. skipped: already in the store (not submitted).
        planned: distinct runs planned. recorded: rows written by this call; ``done``,
            ``failed``: of those, how many per status.
        timings: [s] of the engine's phases: ``register`` (context to the scheduler),
            ``plan`` (the plan tasks with their checks, wall), ``run`` (submit to the last
            result), ``store`` (writing rows).
        context_bytes: size of the context each worker received once.
    """

    total: int
    skipped: int
    planned: int
    recorded: int
    done: int
    failed: int
    timings: dict = field(default_factory=dict)
    context_bytes: int = 0


def _future_error(future) -> str:
    try:
        err = future.exception()
    except (Exception, asyncio.CancelledError) as exc:  # a cancelled future raises here
        err = exc
    return f"{type(err).__name__}: {err}"


def _gather(client, submitted: dict) -> Iterator[tuple[object, TaskOutcome]]:
    """(item, outcome) as each future completes (a lost future becomes a failed outcome)."""
    from distributed import as_completed

    for future in as_completed(list(submitted)):
        item = submitted[future]
        if future.status == "finished":
            outcome = future.result()
        else:  # never returned: KilledWorker, cancelled, unpicklable result ...
            outcome = TaskOutcome(
                getattr(item, "key", ""), False, None, _future_error(future), "KilledWorker"
            )
        future.release()
        yield item, outcome


def plan_cells(client, prepared: PreparedSuite, cells: list[Cell]) -> dict[str, object]:
    """The step plan of every distinct run of ``cells`` (plan key -> StepPlan), made on the
    workers, each task also checking every cell of its plan with it
    (:func:`~modarm.benchmark.work.plan_task`).

    Raises:
        SuiteError: the cells that cannot run, each named with its error.
    """
    groups: dict[str, list[Cell]] = {}
    for c in cells:
        groups.setdefault(c.plan_key, []).append(c)
    by_key = {c.key: c for c in cells}
    digest = prepared.context.digest
    # largest robots first (a plan's cost grows with the joint count): the last tasks
    # to finish are short ones, so no worker idles long at the phase's end
    dof = {a.name: a.dof for a in prepared.assemblies.assemblies}
    ordered = sorted(groups.items(), key=lambda kv: -dof[kv[1][0].assembly])
    submitted = {
        client.submit(
            plan_task, digest, group[0], tuple(group[1:]), key=f"modarm-plan-{k}", pure=False
        ): group[0]
        for k, group in ordered
    }
    plans, problems = {}, []
    for cell, out in _gather(client, submitted):
        if out.ok:
            plans[cell.plan_key] = out.value.plan
            problems += [_cell_error(prepared, by_key[k], text) for k, text in out.value.problems]
        else:
            problems.append(_cell_error(prepared, cell, out.error or ""))
    if problems:
        raise SuiteError.collect(problems, source=prepared.suite.source)
    return plans


def _cell_error(prepared: PreparedSuite, cell: Cell, text: str) -> SuiteError:
    first = text.strip().splitlines()[0] if text.strip() else "failed"
    return SuiteError(f"cell {cell.label}: {first}", source=prepared.suite.source)


def stored_run(prepared: PreparedSuite, cell: Cell, out: TaskOutcome) -> StoredRun:
    """The store's row of one cell's outcome."""
    from modarm.benchmark.assemblies import SourceKind
    from modarm.benchmark.cells import digest

    a = prepared.assembly(cell.assembly)
    src = a.source
    spec = src.text if src.kind is SourceKind.SPEC else f"{src.kind.value}:{src.name}"
    m = out.value if out.ok else None
    wall = sum(v for k, v in out.timings.items() if k != "cpu")
    return StoredRun(
        key=cell.key,
        assembly=cell.assembly,
        dof=a.dof,
        controller=cell.controller,
        spec_yaml=spec,
        params_json=cell.identity,
        status=RunStatus.DONE if out.ok else RunStatus.FAILED,
        metrics=None if m is None else {**m, "timings": out.timings},
        error=None if out.ok else (out.error or out.error_type or "failed"),
        wall_time=wall,
        worker=out.worker or None,
        started_at=out.started_at or utc_now(),
        finished_at=out.finished_at or utc_now(),
        max_error=None if m is None else m.get("max_abs_e"),
        rms_error=None if m is None else m.get("rms_e"),
        peak_torque=None if m is None else m.get("peak_tau_cmd"),
        diverged=None if m is None else bool(m.get("diverged")),
        suite=prepared.suite.name,
        task=cell.task,
        profile=cell.profile,
        step=None if m is None else m.get("step"),
        integrator=None if m is None else m.get("integrator"),
        assembly_sha256=digest(a.identity),
    )


def pending_cells(prepared: PreparedSuite, store: ResultStore, retry_failed: bool) -> list[Cell]:
    """The cells the store lacks (each key once), in suite order."""
    unique = {c.key: c for c in prepared.cells}
    statuses = store.statuses(unique)
    return [
        c
        for k, c in unique.items()
        if k not in statuses or (retry_failed and statuses[k] is RunStatus.FAILED)
    ]


def table_order(prepared: PreparedSuite, cells: list[Cell]) -> list[Cell]:
    """``cells`` in the order of the report's tables (task, then profile; within one, as in
    the suite), the order the engine submits them: a suite stopped part way has whole
    tables rather than every table part-filled."""
    tasks = {t.name: i for i, t in enumerate(prepared.tasks)}
    profiles = {p.name: i for i, p in enumerate(prepared.profiles)}
    return sorted(cells, key=lambda c: (tasks[c.task], profiles[c.profile]))


def run_suite(
    prepared: PreparedSuite,
    store: ResultStore,
    client,
    *,
    retry_failed: bool = False,
    on_record: OnRecord | None = None,
    on_phase: Callable[[str], None] | None = None,
) -> SuiteOutcome:
    """Run the cells of ``prepared`` that ``store`` lacks (see the module docstring).

    Args:
        on_record: called after each row is written with (cell, outcome, rows so far).
        on_phase: called with a one-line description as each phase starts.

    Raises:
        SuiteError: a cell cannot be composed or its events cannot run (nothing has run).
    """
    say = on_phase or (lambda text: None)
    unique = {c.key for c in prepared.cells}
    todo = pending_cells(prepared, store, retry_failed)
    timings: dict = {}
    if not todo:
        return SuiteOutcome(len(unique), len(unique), 0, 0, 0, 0, timings, 0)
    w = time.perf_counter()
    plugin = ContextPlugin(prepared.context)
    client.register_plugin(plugin, name=plugin.name)
    timings["register"] = time.perf_counter() - w
    n_plans = len({c.plan_key for c in todo})
    say(f"planning {n_plans} distinct run(s) of {len(todo)} cell(s) on the workers")
    w = time.perf_counter()
    plans = plan_cells(client, prepared, todo)
    timings["plan"] = time.perf_counter() - w
    say(f"running {len(todo)} cell(s)")
    digest = prepared.context.digest
    w = time.perf_counter()
    submitted = {
        client.submit(
            run_task, digest, c, plans[c.plan_key], key=f"modarm-cell-{c.key}", pure=False
        ): c
        for c in table_order(prepared, todo)
    }
    recorded = done = failed = 0
    store_s = 0.0
    for cell, out in _gather(client, submitted):
        if not out.ok and not out.key:
            out = TaskOutcome(cell.key, False, None, out.error, out.error_type)
        s = time.perf_counter()
        written = store.write(stored_run(prepared, cell, out))
        store_s += time.perf_counter() - s
        if written:
            recorded += 1
            done += out.ok
            failed += not out.ok
            if on_record is not None:
                on_record(cell, out, recorded)
    timings["run"] = time.perf_counter() - w
    timings["store"] = store_s
    return SuiteOutcome(
        len(unique),
        len(unique) - len(todo),
        n_plans,
        recorded,
        done,
        failed,
        timings,
        prepared.context.size,
    )


@dataclass(frozen=True)
class EngineSession:
    """One Dask client and one open results store, for one or more suites
    (:func:`engine_session`)."""

    client: object
    store: ResultStore

    def run(
        self,
        prepared: PreparedSuite,
        *,
        retry_failed: bool = False,
        on_record: OnRecord | None = None,
        on_phase: Callable[[str], None] | None = None,
    ) -> tuple[SuiteOutcome, dict]:
        """:func:`run_suite` of ``prepared`` on this client and store, then the stored rows
        of its cells (cell key -> :class:`~modarm.benchmark.store.RunRow`)."""
        outcome = run_suite(
            prepared,
            self.store,
            self.client,
            retry_failed=retry_failed,
            on_record=on_record,
            on_phase=on_phase,
        )
        rows = {r.key: r for r in self.store.rows(c.key for c in prepared.cells)}
        return outcome, rows


@contextlib.contextmanager
def engine_session(
    db: str | Path,
    scheduler: str | None = None,
    *,
    workers: int = 2,
    timeout: float = DEFAULT_CONNECT_TIMEOUT,
) -> Iterator[EngineSession]:
    """Connect to the cluster (:func:`connect`) and open the store ``db``: the session runs
    suites and reads their rows (:meth:`EngineSession.run`); both are closed on exit.

    Raises:
        SchedulerUnreachableError: ``scheduler`` does not answer within ``timeout`` [s].
    """
    with (
        connect(scheduler, workers=workers, timeout=timeout) as client,
        ResultStore(Path(db)) as store,
    ):
        yield EngineSession(client, store)
