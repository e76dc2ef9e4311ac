"""The results store of the benchmark: the sweep's store and schema plus six columns.

One schema: the ``runs`` table, its columns, the upsert that never overwrites a ``done``
row and the opening of a database are :mod:`modarm.sweep.store`'s (:data:`~modarm.sweep.
store.SCHEMA`, :data:`~modarm.sweep.store.COLUMNS`, :func:`~modarm.sweep.store.upsert_sql`,
:func:`~modarm.sweep.store.open_database`); this store is that one with
:data:`ADDED_COLUMNS`: suite, task, profile, step [s], integrator and assembly_sha256
(schema 2). The primary key is a cell's :attr:`~modarm.benchmark.cells.Cell.key`;
spec_yaml holds the assembly (its spec YAML, or ``urdf:NAME`` / ``example:NAME``),
params_json the run's canonical parameters, metrics_json every metric
(:mod:`modarm.benchmark.metrics`). Each row is committed as its run finishes, by the one
writer (the client), so a killed client or worker loses at most the runs in flight.

A database of schema 1 (the sweep's former engine wrote them) opens as it is: the six
columns are added, empty for its rows; a benchmark database opens in the schema's own
store too (:class:`modarm.sweep.store.ResultStore`, which reads the 18 columns).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from modarm.sweep import store as sweep_store
from modarm.sweep.store import RunStatus, check_outcome
from modarm.sweep.store import read_runs as read_runs  # the one reader, re-exported
from modarm.sweep.store import runs_frame as runs_frame
from modarm.util.clock import utc_now

SCHEMA_VERSION = "2"

ADDED_COLUMNS = (
    ("suite", "TEXT"),
    ("task", "TEXT"),
    ("profile", "TEXT"),
    ("step", "REAL"),
    ("integrator", "TEXT"),
    ("assembly_sha256", "TEXT"),
)
"""The benchmark's columns (name, SQL type) after the sweep's, added to a schema-1 database
when it is opened."""

COLUMNS = (*sweep_store.COLUMNS, *(c for c, _ in ADDED_COLUMNS))
"""Every column the benchmark writes, in order."""

_UPSERT = sweep_store.upsert_sql(COLUMNS)


@dataclass(frozen=True)
class StoredRun:
    """One row to write (see the module docstring for the columns and their units).

    ``metrics`` is the run's metrics dict (None for a failed run); ``max_error``,
    ``rms_error``, ``peak_torque`` and ``diverged`` are its scalars of those names.
    """

    key: str
    assembly: str
    dof: int
    controller: str
    spec_yaml: str
    params_json: str
    status: RunStatus
    metrics: dict | None
    error: str | None
    wall_time: float
    worker: str | None
    started_at: str
    finished_at: str
    max_error: float | None = None
    rms_error: float | None = None
    peak_torque: float | None = None
    diverged: bool | None = None
    suite: str | None = None
    task: str | None = None
    profile: str | None = None
    step: float | None = None
    integrator: str | None = None
    assembly_sha256: str | None = None

    def __post_init__(self) -> None:
        check_outcome(self.key, self.status, self.metrics, self.error)

    def values(self) -> tuple:
        """The row's values in :data:`COLUMNS` order."""
        row = {c: getattr(self, c, None) for c in COLUMNS}
        row["status"] = self.status.value
        row["diverged"] = None if self.diverged is None else int(self.diverged)
        row["metrics_json"] = (
            None
            if self.metrics is None
            else json.dumps(self.metrics, sort_keys=True, default=_json)
        )
        row["recorded_at"] = utc_now()
        return tuple(row[c] for c in COLUMNS)


def _json(o):
    from modarm.util.jsontext import json_default

    return json_default(o)


@dataclass(frozen=True)
class RunRow(sweep_store.RunRow):
    """One row of the ``runs`` table as read back, with the benchmark's columns and the
    metrics dict (None for failed runs and for rows a sweep wrote without them)."""

    suite: str | None = None
    task: str | None = None
    profile: str | None = None
    step: float | None = None
    integrator: str | None = None
    metrics: dict | None = None


class ResultStore(sweep_store.ResultStore):
    """The benchmark's results database: the schema's store (:class:`modarm.sweep.store.
    ResultStore`) with :data:`ADDED_COLUMNS`, :meth:`write` for a cell and :class:`RunRow`
    rows.

    Args:
        path: SQLite file; parent folders are created.

    Raises:
        SweepConfigError: ``path`` is a folder, or not a SQLite results database.
    """

    added_columns = ADDED_COLUMNS
    schema_version = SCHEMA_VERSION
    row_type = RunRow

    def __enter__(self) -> ResultStore:
        return self

    def write(self, run: StoredRun) -> bool:
        """Write one run and commit; True if a row was written (a ``done`` row already
        there is left as it is, a ``failed`` one replaced)."""
        return self._write(_UPSERT, run.values())
