"""The results store: one SQLite row per run, written as each run finishes (the one schema).

The database is a plain SQLite file (stdlib :mod:`sqlite3`, WAL journal), so it opens with
the ``sqlite3`` command-line shell or any SQLite client. The primary key is a cell's
:attr:`~modarm.benchmark.cells.Cell.key`; a ``done`` row is never overwritten, a
``failed`` row is replaced when the run is retried and succeeds (``INSERT ... ON
CONFLICT(key) DO UPDATE ... WHERE status = 'failed'``), so a run is recorded at most once
whatever the engine resubmits. Each row is committed as its run finishes, by the one writer
(the client), so a killed client or worker loses at most the runs in flight.

Table ``runs`` (:data:`COLUMNS`): key, assembly, dof, controller, spec_yaml (the assembly:
its spec YAML, or ``urdf:NAME`` / ``example:NAME``), params_json (the run's canonical
parameters), status ('done' | 'failed'), max_error [rad], rms_error [rad], peak_torque
[N.m], diverged (0/1), metrics_json (every metric, :mod:`modarm.benchmark.metrics`),
error, wall_time [s], worker, started_at, finished_at, recorded_at (ISO 8601 UTC), then
suite, task, profile, step [s], integrator and assembly_sha256 (schema 2,
:data:`ADDED_COLUMNS`). A database of schema 1 (the sweep's former engine wrote them:
the first 18 columns) opens as it is: the six columns are added, empty for its rows.

A file that is not a results database, and a run whose status and outcome disagree, are
refused with :class:`~modarm.errors.StoreError` (the file or the run named, then what is
allowed: :data:`DATABASE`, :data:`OUTCOMES`).
"""

from __future__ import annotations

import dataclasses
import enum
import json
import sqlite3
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from modarm.errors import StoreError
from modarm.util.clock import utc_now


class RunStatus(enum.Enum):
    """How a run ended (the ``status`` column): ``DONE`` produced metrics (possibly a
    diverged run), ``FAILED`` raised."""

    DONE = "done"
    FAILED = "failed"


OUTCOMES = "a done run has its metrics, a failed run its error text"
"""What :func:`check_outcome` allows (the end of its :class:`~modarm.errors.StoreError`)."""


def check_outcome(key: str, status: RunStatus, metrics: object, error: str | None) -> None:
    """A DONE run has metrics, a FAILED one an error text.

    Raises:
        StoreError: they do not agree, naming the run by its key.
    """
    if status is RunStatus.DONE and metrics is None:
        raise StoreError(f"run {key[:12]}: a DONE result needs metrics", allowed=OUTCOMES)
    if status is RunStatus.FAILED and not error:
        raise StoreError(f"run {key[:12]}: a FAILED result needs an error text", allowed=OUTCOMES)


SCHEMA_VERSION = "2"
"""The version :func:`open_database` writes into ``meta.schema_version`` (1: without
:data:`ADDED_COLUMNS`)."""

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    key          TEXT PRIMARY KEY,
    assembly     TEXT NOT NULL,
    dof          INTEGER NOT NULL,
    controller   TEXT NOT NULL,
    spec_yaml    TEXT NOT NULL,
    params_json  TEXT NOT NULL,
    status       TEXT NOT NULL CHECK (status IN ('done', 'failed')),
    max_error    REAL,
    rms_error    REAL,
    peak_torque  REAL,
    diverged     INTEGER,
    metrics_json TEXT,
    error        TEXT,
    wall_time    REAL NOT NULL,
    worker       TEXT,
    started_at   TEXT NOT NULL,
    finished_at  TEXT NOT NULL,
    recorded_at  TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS runs_dof ON runs (dof, controller);
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
"""
"""The ``runs`` and ``meta`` tables (``CREATE ... IF NOT EXISTS``) as schema 1 made them; a
database gets :data:`ADDED_COLUMNS` when it is opened (:func:`open_database`)."""

TABLE_COLUMNS = (
    "key",
    "assembly",
    "dof",
    "controller",
    "spec_yaml",
    "params_json",
    "status",
    "max_error",
    "rms_error",
    "peak_torque",
    "diverged",
    "metrics_json",
    "error",
    "wall_time",
    "worker",
    "started_at",
    "finished_at",
    "recorded_at",
)
"""The columns of :data:`SCHEMA`'s ``runs`` table, in order: every results database has them."""


ADDED_COLUMNS = (
    ("suite", "TEXT"),
    ("task", "TEXT"),
    ("profile", "TEXT"),
    ("step", "REAL"),
    ("integrator", "TEXT"),
    ("assembly_sha256", "TEXT"),
)
"""The columns (name, SQL type) schema 2 added after :data:`TABLE_COLUMNS`, added to an older
database when it is opened (empty for its rows)."""

COLUMNS = (*TABLE_COLUMNS, *(c for c, _ in ADDED_COLUMNS))
"""Every column the store writes, in order."""

DATABASE = (
    "a results database is a SQLite file (the --db of modarm benchmark or modarm sweep) whose "
    f"'runs' table has the columns {', '.join(TABLE_COLUMNS)}"
)
"""What a results database is (the end of the :class:`~modarm.errors.StoreError` of a file)."""


def _upsert_sql(columns: Iterable[str]) -> str:
    """The statement that writes one row of ``columns`` (``?`` placeholders in their order):
    a new key is inserted, a ``failed`` row replaced, a ``done`` row left as it is."""
    cols = tuple(columns)
    return (
        f"INSERT INTO runs ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))}) "
        "ON CONFLICT(key) DO UPDATE SET "
        + ", ".join(f"{c} = excluded.{c}" for c in cols if c != "key")
        + " WHERE runs.status = 'failed'"
    )


_UPSERT = _upsert_sql(COLUMNS)


def open_database(path: Path) -> sqlite3.Connection:
    """Open (or create) the results database at ``path``: :data:`SCHEMA`, then the
    :data:`ADDED_COLUMNS` a database lacks; ``meta.schema_version`` is raised to
    :data:`SCHEMA_VERSION`, never lowered. Schemas only ever add columns, so a database written
    with a higher version (more columns) opens too, as the table it is.

    Raises:
        StoreError: ``path`` is a folder; not a SQLite database; or its ``runs``
            table lacks columns of :data:`TABLE_COLUMNS` (named).
    """
    if path.is_dir():
        raise StoreError(
            f"results database '{path}' is a directory, not a file", path=path, allowed=DATABASE
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        conn = sqlite3.connect(path, timeout=30.0)
    except sqlite3.DatabaseError as err:
        raise _not_usable(path, err) from err
    try:
        conn.execute("PRAGMA journal_mode=WAL")
        conn.execute("PRAGMA synchronous=NORMAL")
        have = [r[1] for r in conn.execute("PRAGMA table_info(runs)")]
        missing = [c for c in TABLE_COLUMNS if c not in have]
        if have and missing:
            raise StoreError(
                f"'{path}' has a 'runs' table that is not a results table: it lacks the "
                f"column(s) {', '.join(missing)}",
                path=path,
                allowed=DATABASE,
            )
        conn.executescript(SCHEMA)
        have = have or list(TABLE_COLUMNS)
        row = conn.execute("SELECT value FROM meta WHERE name = 'schema_version'").fetchone()
        for name, kind in ADDED_COLUMNS:
            if name not in have:
                conn.execute(f"ALTER TABLE runs ADD COLUMN {name} {kind}")
        if row is None or _version(row[0]) < _version(SCHEMA_VERSION):
            conn.execute(
                "INSERT INTO meta (name, value) VALUES ('schema_version', ?) "
                "ON CONFLICT(name) DO UPDATE SET value = excluded.value",
                (SCHEMA_VERSION,),
            )
        conn.commit()
    except sqlite3.DatabaseError as err:
        conn.close()
        raise _not_usable(path, err) from err
    except StoreError:
        conn.close()
        raise
    return conn


def _not_usable(path: Path, err: sqlite3.DatabaseError) -> StoreError:
    return StoreError(
        f"'{path}' is not a usable SQLite results database: {err}", path=path, allowed=DATABASE
    )


def _version(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        return 1 << 30  # not a number this modarm wrote: never lowered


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
        from modarm.util.jsontext import json_default

        row = {c: getattr(self, c, None) for c in COLUMNS}
        row["status"] = self.status.value
        row["diverged"] = None if self.diverged is None else int(self.diverged)
        row["metrics_json"] = (
            None
            if self.metrics is None
            else json.dumps(self.metrics, sort_keys=True, default=json_default)
        )
        row["recorded_at"] = utc_now()
        return tuple(row[c] for c in COLUMNS)


@dataclass(frozen=True)
class RunRow:
    """One row of the ``runs`` table as read back: its scalars (None for a failed run), the
    suite's coordinates and the metrics dict (None for a failed run and for a row of
    schema 1, which the sweep's former engine wrote)."""

    key: str
    assembly: str
    dof: int
    controller: str
    status: RunStatus
    max_error: float | None
    rms_error: float | None
    peak_torque: float | None
    diverged: bool | None
    error: str | None
    wall_time: float
    worker: str | None
    suite: str | None = None
    task: str | None = None
    profile: str | None = None
    step: float | None = None
    integrator: str | None = None
    metrics: dict | None = None


def _column(field: str) -> str:
    """The column of a row field (``metrics`` is stored as ``metrics_json``)."""
    return "metrics_json" if field == "metrics" else field


def _field_value(field: str, value: object) -> object:
    if value is None:
        return None
    if field == "status":
        return RunStatus(value)
    if field == "diverged":
        return bool(value)
    if field == "metrics":
        return json.loads(value)
    return value


class ResultStore:
    """The results database (single writer: the client that runs the suites):
    :meth:`write` a cell's :class:`StoredRun`, read :class:`RunRow` rows.

    Args:
        path: SQLite file; parent folders are created.

    Raises:
        StoreError: see :func:`open_database`.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._conn = open_database(self.path)

    # --- context manager ----------------------------------------------------------------------

    def close(self) -> None:
        self._conn.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- writing ------------------------------------------------------------------------------

    def write(self, run: StoredRun) -> bool:
        """Write one run and commit; True if a row was written (a ``done`` row already
        there is left as it is, a ``failed`` one replaced)."""
        with self._conn:
            cur = self._conn.execute(_UPSERT, run.values())
        return cur.rowcount == 1

    # --- reading ------------------------------------------------------------------------------

    def statuses(self, keys: Iterable[str] | None = None) -> dict[str, RunStatus]:
        """Status of every recorded run (or of those of ``keys`` that are recorded)."""
        rows = self._conn.execute("SELECT key, status FROM runs").fetchall()
        found = {k: RunStatus(s) for k, s in rows}
        if keys is None:
            return found
        return {k: found[k] for k in keys if k in found}

    def count(self, status: RunStatus | None = None) -> int:
        """Number of rows (of one status, if given)."""
        if status is None:
            return self._conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        return self._conn.execute(
            "SELECT COUNT(*) FROM runs WHERE status = ?", (status.value,)
        ).fetchone()[0]

    def to_dataframe(self):
        """The whole ``runs`` table as a ``pandas.DataFrame`` (:func:`runs_frame`)."""
        return runs_frame(self._conn)

    def rows(self, keys: Iterable[str] | None = None) -> list:
        """Every row (or those of ``keys``) as :class:`RunRow`, ordered by dof, controller
        and assembly name."""
        names = [f.name for f in dataclasses.fields(RunRow)]
        cur = self._conn.execute(
            f"SELECT {', '.join(_column(n) for n in names)} FROM runs "
            "ORDER BY dof, controller, assembly, key"
        )
        wanted = None if keys is None else set(keys)
        return [
            RunRow(**{n: _field_value(n, v) for n, v in zip(names, r, strict=True)})
            for r in cur.fetchall()
            if wanted is None or r[0] in wanted
        ]


def runs_frame(conn: sqlite3.Connection):
    """The ``runs`` table of an open results database as a ``pandas.DataFrame``: every
    column it has (:data:`COLUMNS`, then any others), ordered by dof, controller,
    assembly and key."""
    import pandas as pd

    have = [r[1] for r in conn.execute("PRAGMA table_info(runs)")]
    cols = [*(c for c in COLUMNS if c in have), *(c for c in have if c not in COLUMNS)]
    query = f"SELECT {', '.join(cols)} FROM runs ORDER BY dof, controller, assembly, key"
    return pd.read_sql_query(query, conn)


def read_runs(path: str | Path):
    """The ``runs`` table of the results database at ``path``, opened read-only (nothing
    is created or changed), as a ``pandas.DataFrame``.

    Raises:
        StoreError: no such file, or not a results database.
    """
    p = Path(path)
    if not p.is_file():
        raise StoreError(f"no results database '{p}'", path=p, allowed=DATABASE)
    try:
        conn = sqlite3.connect(f"{p.resolve().as_uri()}?mode=ro", uri=True, timeout=30.0)
    except sqlite3.DatabaseError as err:
        raise StoreError(f"'{p}' cannot be opened: {err}", path=p, allowed=DATABASE) from err
    try:
        return runs_frame(conn)
    except (sqlite3.DatabaseError, ValueError) as err:  # pandas wraps sqlite errors
        raise StoreError(
            f"'{p}' is not a results database: {err}", path=p, allowed=DATABASE
        ) from err
    finally:
        conn.close()


def rows_without_suite(path: str | Path) -> int:
    """Rows of the results database at ``path`` that no suite wrote (their ``suite``
    column empty, or a database without that column: rows of the sweep's former engine,
    whose keys are no cell's), opened read-only; 0 when there is no file or it is not a
    results database (the store names that when it opens it)."""
    p = Path(path)
    if not p.is_file():
        return 0
    try:
        conn = sqlite3.connect(f"{p.resolve().as_uri()}?mode=ro", uri=True, timeout=30.0)
        try:
            have = [r[1] for r in conn.execute("PRAGMA table_info(runs)")]
            where = " WHERE suite IS NULL" if "suite" in have else ""
            return int(conn.execute(f"SELECT COUNT(*) FROM runs{where}").fetchone()[0])
        finally:
            conn.close()
    except sqlite3.DatabaseError:
        return 0
