"""The SQLite results store (the one schema) and the summary of a store by controller and DOF
(``modarm sweep --report``)."""

from __future__ import annotations

import json
import math
import re
import sqlite3
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from modarm.benchmark import store as schema
from modarm.benchmark.dof_report import (
    controller_name,
    dof_error_histogram,
    dof_summary,
    dof_table,
)
from modarm.benchmark.store import ResultStore, RunStatus, StoredRun, rows_without_suite
from modarm.benchmark.table import markdown_table
from modarm.errors import StoreError, SweepConfigError
from modarm.util.clock import utc_now

SPEC = "name: a\nchain: []\n"  # spec text is opaque to the store


def row(
    key,
    *,
    controller="fuzzy",
    dof=2,
    status=RunStatus.DONE,
    max_error=0.01,
    diverged=False,
    wall=1.0,
    profile="ideal",
):
    """A stored run of the sweep's suite (a failed one has no metrics and an error)."""
    done = status is RunStatus.DONE
    return StoredRun(
        key=key,
        assembly=f"a_{key}",
        dof=dof,
        controller=controller,
        spec_yaml=SPEC,
        params_json='{"duration": 1.0}',
        status=status,
        metrics={"max_abs_e": max_error, "diverged": diverged} if done else None,
        error=None if done else "ValueError: boom",
        wall_time=wall,
        worker="h:1",
        started_at=utc_now(),
        finished_at=utc_now(),
        max_error=max_error if done else None,
        rms_error=max_error / 2 if done else None,
        peak_torque=5.0 if done else None,
        diverged=diverged if done else None,
        suite="sweep",
        task="on_reference",
        profile=profile,
        step=5e-5 if done else None,
        integrator="rk4" if done else None,
    )


def test_done_rows_are_written_once_and_failed_rows_are_replaced(tmp_path):
    with ResultStore(tmp_path / "r.sqlite") as store:
        assert store.write(row("a", wall=1.0))
        assert not store.write(row("a", wall=2.0))  # a done row is never overwritten
        assert not store.write(row("a", status=RunStatus.FAILED))
        assert store.write(row("b", dof=3, status=RunStatus.FAILED))
        assert store.statuses() == {"a": RunStatus.DONE, "b": RunStatus.FAILED}
        assert store.write(row("b", dof=3))  # a retry after a failure replaces the row
        assert store.count() == 2 and store.count(RunStatus.DONE) == 2
        rows = {r.key: r for r in store.rows()}
        assert rows["a"].wall_time == 1.0 and rows["b"].error is None
        assert rows["b"].metrics == {"max_abs_e": 0.01, "diverged": False}
    con = sqlite3.connect(tmp_path / "r.sqlite")
    got = con.execute("select dof, controller, metrics_json from runs where key = 'b'").fetchone()
    assert got[:2] == (3, "fuzzy") and json.loads(got[2])["max_abs_e"] == 0.01
    with pytest.raises(sqlite3.IntegrityError):  # status is an enum in the schema too
        con.execute("update runs set status = 'running' where key = 'a'")
    con.close()


def test_store_is_wal_and_readable_from_another_process(tmp_path):
    db = tmp_path / "r.sqlite"
    with ResultStore(db) as store:
        store.write(row("a"))
        out = subprocess.run(
            [
                sys.executable,
                "-c",
                "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]);"
                "print(c.execute('pragma journal_mode').fetchone()[0],"
                " c.execute('select status from runs').fetchone()[0])",
                str(db),
            ],
            capture_output=True,
            text=True,
            check=True,
        )
    assert out.stdout.split() == ["wal", "done"]


def test_a_file_that_is_not_sqlite_is_refused(tmp_path):
    bad = tmp_path / "notes.sqlite"
    bad.write_bytes(b"this is not a database" * 100)
    with pytest.raises(StoreError, match="not a usable SQLite") as err:
        ResultStore(bad)
    assert err.value.path == str(bad) and err.value.allowed == schema.DATABASE
    assert str(err.value).endswith("; " + schema.DATABASE)  # the columns, listed
    assert ", ".join(schema.TABLE_COLUMNS) in schema.DATABASE
    with pytest.raises(StoreError, match="directory") as err:
        ResultStore(tmp_path)
    assert err.value.path == str(tmp_path)
    with pytest.raises(StoreError, match=re.escape(f"no results database '{tmp_path / 'none'}'")):
        schema.read_runs(tmp_path / "none")
    with pytest.raises(StoreError, match="is not a results database") as err:
        schema.read_runs(bad)
    assert err.value.path == str(bad)
    assert rows_without_suite(bad) == 0 and rows_without_suite(tmp_path / "none") == 0


def test_a_stored_row_checks_its_outcome():
    done = row("k" * 64)
    with pytest.raises(StoreError, match="run kkkkkkkkkkkk: a DONE result needs metrics") as err:
        replace(done, metrics=None)
    assert err.value.path is None and err.value.allowed == schema.OUTCOMES
    with pytest.raises(StoreError, match="a FAILED result needs an error text"):
        replace(done, status=RunStatus.FAILED, metrics=None, error="")


def _former_database(path):
    """An empty database of schema 1 (the 18 columns of :data:`~modarm.benchmark.store.
    SCHEMA`, as the sweep's former engine made it); returns an open connection."""
    con = sqlite3.connect(path)
    con.executescript(schema.SCHEMA)
    con.execute("INSERT INTO meta (name, value) VALUES ('schema_version', '1')")
    return con


def _former_row(con, key, controller, dof=2, status="done", max_error=0.01, diverged=0):
    """A row as the sweep's former engine wrote it (raw SQL, schema 1, its stored names)."""
    done = status == "done"
    con.execute(
        "INSERT INTO runs (key, assembly, dof, controller, spec_yaml, params_json, status, "
        "max_error, rms_error, peak_torque, diverged, error, wall_time, started_at, "
        "finished_at, recorded_at) VALUES (?, ?, ?, ?, ?, '{}', ?, ?, ?, ?, ?, ?, 1.0, "
        "'t', 't', 't')",
        (
            key,
            f"a_{key}",
            dof,
            controller,
            SPEC,
            status,
            max_error if done else None,
            max_error / 2 if done else None,
            5.0 if done else None,
            diverged if done else None,
            None if done else "ValueError: boom",
        ),
    )


def test_a_former_database_opens_and_is_counted(tmp_path):
    """A schema-1 database (the former sweep engine's: 18 columns) opens in the store, gets
    the six columns of schema 2 (empty for its rows) and keeps its rows; a suite's rows go
    beside them; :func:`rows_without_suite` counts the former ones."""
    db = tmp_path / "old.sqlite"
    con = _former_database(db)
    assert [r[1] for r in con.execute("PRAGMA table_info(runs)")] == list(schema.TABLE_COLUMNS)
    _former_row(con, "p", "paper")
    _former_row(con, "c", "computed_torque", status="failed")
    con.commit()
    con.close()
    assert rows_without_suite(db) == 2
    with ResultStore(db) as store:
        assert store.statuses() == {"p": RunStatus.DONE, "c": RunStatus.FAILED}
        assert not store.write(row("p"))  # done: never overwritten
        assert store.write(row("c", controller="ct"))  # failed: replaced
        assert store.write(row("n", status=RunStatus.FAILED))
        rows = {r.key: r for r in store.rows()}
        assert (rows["p"].controller, rows["p"].suite, rows["p"].metrics) == ("paper", None, None)
        assert (rows["c"].suite, rows["c"].step) == ("sweep", 5e-5)
        assert list(store.to_dataframe().columns) == list(schema.COLUMNS)
    assert rows_without_suite(db) == 1  # "p"; "c" is the suite's now
    con = sqlite3.connect(db)
    version = con.execute("select value from meta where name = 'schema_version'").fetchone()
    con.execute("update meta set value = '7' where name = 'schema_version'")  # a later modarm's
    con.commit()
    con.close()
    assert version == (schema.SCHEMA_VERSION,) == ("2",)
    with ResultStore(db) as store:
        assert store.count() == 3
    con = sqlite3.connect(db)
    assert con.execute("select value from meta where name = 'schema_version'").fetchone() == ("7",)
    con.close()  # never lowered


def test_a_runs_table_of_another_shape_is_named(tmp_path):
    db = tmp_path / "other.sqlite"
    con = sqlite3.connect(db)
    con.execute("create table runs (key text primary key, assembly text, note text)")
    con.commit()
    con.close()
    with pytest.raises(StoreError, match=r"lacks the column\(s\) dof, controller, ") as err:
        ResultStore(db)
    assert err.value.path == str(db)


# The former sweep report's table (modarm.sweep.report.format_table of summary_rows, as it
# was before it became dof_table), for the rows of _summary_rows, transcribed.
FORMER_TABLE = {
    0.05: "| controller | DOF | runs | failed | diverged | converged (max err <= 0.05 rad) "
    "| median max err [rad] | p95 max err [rad] |\n"
    "|---|---:|---:|---:|---:|---:|---:|---:|\n"
    "| ct | 3 | 2 | 0 | 0 | 1.00 | 2.8e-07 | 3.07e-07 |\n"
    "| fuzzy | 2 | 7 | 1 | 1 | 0.57 | 0.03 | 0.088 |\n"
    "| fuzzy | 3 | 1 | 0 | 0 | 0.00 | 0.2 | 0.2 |\n"
    "| laws.py:Mine | 4 | 1 | 1 | 0 | 0.00 | nan | nan |\n"
    "| pd | 7 | 1 | 0 | 0 | 1.00 | 0 | 0 |",
    0.5: "| controller | DOF | runs | failed | diverged | converged (max err <= 0.5 rad) "
    "| median max err [rad] | p95 max err [rad] |\n"
    "|---|---:|---:|---:|---:|---:|---:|---:|\n"
    "| ct | 3 | 2 | 0 | 0 | 1.00 | 2.8e-07 | 3.07e-07 |\n"
    "| fuzzy | 2 | 7 | 1 | 1 | 0.71 | 0.03 | 0.088 |\n"
    "| fuzzy | 3 | 1 | 0 | 0 | 1.00 | 0.2 | 0.2 |\n"
    "| laws.py:Mine | 4 | 1 | 1 | 0 | 0.00 | nan | nan |\n"
    "| pd | 7 | 1 | 0 | 0 | 1.00 | 0 | 0 |",
}
ERRORS = [0.01, 0.02, 0.03, 0.04, 0.1]


def _summary_rows(tmp_path):
    """Rows of both engines: the former's names (paper, computed_torque, plugin:NAME) and
    the suite's (fuzzy, ct, pd)."""
    db = tmp_path / "r.sqlite"
    con = _former_database(db)
    for i, e in enumerate(ERRORS):
        _former_row(con, f"p{i}", "paper", max_error=e)
    _former_row(con, "p5", "paper", max_error=2.5, diverged=1)
    _former_row(con, "p6", "paper", status="failed")
    _former_row(con, "c0", "computed_torque", dof=3, max_error=2.5e-7)
    _former_row(con, "x0", "plugin:laws.py:Mine", dof=4, status="failed")
    con.commit()
    con.close()
    with ResultStore(db) as store:
        store.write(row("p7", dof=3, max_error=0.2))
        store.write(row("c1", controller="ct", dof=3, max_error=3.1e-7))
        store.write(row("z0", controller="pd", dof=7, max_error=0.0))
        return store.rows()


def test_the_summary_by_controller_and_dof(tmp_path):
    rows = _summary_rows(tmp_path)
    s = {(x.controller, x.dof): x for x in dof_summary(rows, 0.05)}
    assert list(s) == [("ct", 3), ("fuzzy", 2), ("fuzzy", 3), ("laws.py:Mine", 4), ("pd", 7)]
    f2 = s["fuzzy", 2]
    assert (f2.runs, f2.failed, f2.diverged) == (7, 1, 1)
    assert f2.converged == pytest.approx(4 / 7)  # 0.01 .. 0.04 of 7 runs
    assert f2.median == pytest.approx(0.03)
    # linear interpolation: position 0.95 (5 - 1) = 3.8 between 0.04 and 0.1
    assert f2.p95 == pytest.approx(0.04 + 0.8 * 0.06) == pytest.approx(np.percentile(ERRORS, 95))
    assert s["ct", 3].median == pytest.approx(2.8e-7)  # a former and a suite row, one name
    assert math.isnan(s["laws.py:Mine", 4].median) and s["laws.py:Mine", 4].converged == 0.0
    assert s["pd", 7].converged == 1.0  # an error of 0 is within any tolerance
    with pytest.raises(SweepConfigError, match="tolerance must be finite and > 0"):
        dof_summary(rows, 0.0)
    assert [controller_name(n) for n in ("paper", "pd", "pid", "computed_torque", "plugin:x")] == [
        "fuzzy",
        "pd",
        "pid",
        "ct",
        "x",
    ]
    png = dof_error_histogram(rows, tmp_path / "h.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("tolerance", sorted(FORMER_TABLE))
def test_the_summary_table_is_the_former_reports_byte_for_byte(tmp_path, tolerance):
    rows = _summary_rows(tmp_path)
    text = markdown_table(dof_table(dof_summary(rows, tolerance), tolerance))
    assert text == FORMER_TABLE[tolerance] + "\n"
