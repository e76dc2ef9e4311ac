"""The SQLite results store, run keys, and the summary report."""

from __future__ import annotations

import hashlib
import json
import math
import sqlite3
import subprocess
import sys

import numpy as np
import pytest

from modarm.errors import SweepConfigError
from modarm.sweep.report import format_table, plot_error_histogram, summary_rows
from modarm.sweep.runs import (
    ControllerKind,
    RunMetrics,
    RunParams,
    RunResult,
    RunStatus,
    RunTask,
    run_key,
)
from modarm.sweep.store import ResultStore
from modarm.util.clock import utc_now

SPEC = "name: a\nchain: []\n"  # spec text is opaque to the store


def _task(name="a", dof=2):
    return RunTask(name, dof, SPEC.replace("a", name), RunParams())


def _done(task, max_error=0.01, diverged=False, wall=1.0):
    m = RunMetrics(
        max_error=max_error,
        rms_error=max_error / 2,
        peak_torque=5.0,
        diverged=diverged,
        steps=10,
        sim_time=1.0,
    )
    return RunResult(task.key, RunStatus.DONE, m, None, wall, utc_now(), utc_now(), "h:1")


def _failed(task, error="ValueError: boom"):
    return RunResult(task.key, RunStatus.FAILED, None, error, 0.5, utc_now(), utc_now(), "h:2")


def test_run_key_is_the_sha256_of_spec_and_canonical_params():
    p = RunParams(controller=ControllerKind.PD, duration=2.0, settle_time=1.0)
    expected = hashlib.sha256(SPEC.encode() + b"\0" + p.to_json().encode()).hexdigest()
    assert run_key(SPEC, p) == expected == RunTask("a", 1, SPEC, p).key
    assert json.loads(p.to_json())["controller"] == "pd"
    assert RunParams.from_json(p.to_json()) == p
    assert (
        run_key(SPEC, RunParams(controller=ControllerKind.PD, duration=2.5, settle_time=1.0))
        != expected
    )
    assert run_key(SPEC + " ", p) != expected


# The canonical parameter JSON as the sweep wrote it before the two ControllerKind enums were
# merged (the sweep's own enum had the values "paper", "pd", "computed_torque"), transcribed.
OLD_JSON = {
    ControllerKind.FUZZY: '{"amplitude":0.3,"controller":"paper","diverge_threshold":3.0,'
    '"dt":0.0001,"duration":10.0,"margin":0.1,"settle_time":3.0}',
    ControllerKind.PD: '{"amplitude":0.3,"controller":"pd","diverge_threshold":3.0,'
    '"dt":0.0001,"duration":10.0,"margin":0.1,"settle_time":3.0}',
    ControllerKind.CT: '{"amplitude":0.3,"controller":"computed_torque","diverge_threshold":3.0,'
    '"dt":0.0001,"duration":10.0,"margin":0.1,"settle_time":3.0}',
}


@pytest.mark.parametrize("kind", list(OLD_JSON), ids=lambda k: k.name)
def test_run_keys_and_stored_names_are_those_of_databases_written_before(kind, tmp_path):
    p = RunParams(controller=kind)
    assert p.to_json() == OLD_JSON[kind]
    assert RunParams.from_json(OLD_JSON[kind]) == p
    old_key = hashlib.sha256(SPEC.encode() + b"\0" + OLD_JSON[kind].encode()).hexdigest()
    task = RunTask("a", 2, SPEC, p)
    assert task.key == old_key
    # a database with a row written in the old format (raw SQL, the old stored name) opens,
    # finds the run as done (a resumed sweep skips it) and reports it under its old name
    db = tmp_path / "old.sqlite"
    with ResultStore(db):
        pass
    con = sqlite3.connect(db)
    stored = json.loads(OLD_JSON[kind])["controller"]
    con.execute(
        "INSERT INTO runs (key, assembly, dof, controller, spec_yaml, params_json, status, "
        "max_error, rms_error, peak_torque, diverged, wall_time, started_at, finished_at, "
        "recorded_at) VALUES (?, 'a', 2, ?, ?, ?, 'done', 0.01, 0.005, 5.0, 0, 1.0, 't', 't', 't')",
        (old_key, stored, SPEC, OLD_JSON[kind]),
    )
    con.commit()
    con.close()
    with ResultStore(db) as store:
        assert store.statuses([task.key]) == {task.key: RunStatus.DONE}
        assert not store.record(task, _done(task))  # done: never written again
        (row,) = store.rows()
        assert row.controller == stored


def test_an_unknown_stored_controller_name_is_a_named_error():
    bad = OLD_JSON[ControllerKind.PD].replace('"pd"', '"fuzzy"')
    with pytest.raises(SweepConfigError, match="'fuzzy'.*valid: paper, pd, pid, computed_torque"):
        RunParams.from_json(bad)


def test_a_controller_added_after_the_merge_stores_its_one_name():
    """PID (issue 20) came after the merge: it is stored as "pid", and reported so."""
    from modarm.sweep.runs import public_name

    p = RunParams(controller=ControllerKind.PID)
    assert json.loads(p.to_json())["controller"] == "pid"
    assert RunParams.from_json(p.to_json()) == p
    assert [public_name(n) for n in ("paper", "pd", "pid", "computed_torque", "x")] == [
        "fuzzy",
        "pd",
        "pid",
        "ct",
        "x",
    ]


def test_the_sweep_spellings_are_aliases_of_the_one_enum():
    from modarm.control import ControllerKind as Kind
    from modarm.sim.experiments import ControllerKind as ExperimentKind

    assert Kind is ControllerKind is ExperimentKind
    assert Kind.PAPER is Kind.FUZZY and Kind.COMPUTED_TORQUE is Kind.CT
    assert [k.value for k in Kind] == ["fuzzy", "pd", "pid", "ct"]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"duration": 0.0}, "duration"),
        ({"dt": math.nan}, "dt"),
        ({"duration": 1.0, "dt": 2.0}, "smaller than duration"),
        ({"duration": 1.0, "settle_time": 1.0}, "settle_time"),
        ({"margin": 0.5}, "margin"),
        ({"controller": "paper"}, "ControllerKind"),
    ],
)
def test_bad_run_parameters(kwargs, match):
    with pytest.raises(SweepConfigError, match=match):
        RunParams(**kwargs)


def test_done_rows_are_written_once_and_failed_rows_are_replaced(tmp_path):
    a, b = _task("a"), _task("b", dof=3)
    with ResultStore(tmp_path / "r.sqlite") as store:
        assert store.record(a, _done(a, wall=1.0))
        assert not store.record(a, _done(a, wall=2.0))  # a done row is never overwritten
        assert not store.record(a, _failed(a))
        assert store.record(b, _failed(b))
        assert store.statuses() == {a.key: RunStatus.DONE, b.key: RunStatus.FAILED}
        assert store.record(b, _done(b))  # retry after failure replaces the row
        assert store.count() == 2 and store.count(RunStatus.DONE) == 2
        rows = {r.key: r for r in store.rows()}
        assert rows[a.key].wall_time == 1.0 and rows[b.key].error is None
        with pytest.raises(SweepConfigError, match="does not belong"):
            store.record(a, _done(b))
    con = sqlite3.connect(tmp_path / "r.sqlite")
    row = con.execute(
        "select dof, controller, params_json, metrics_json from runs where key = ?", (b.key,)
    ).fetchone()
    assert row[0] == 3 and row[1] == "paper"
    assert RunParams.from_json(row[2]) == b.params
    assert json.loads(row[3])["max_error"] == 0.01
    with pytest.raises(sqlite3.IntegrityError):  # status is an enum in the schema too
        con.execute("update runs set status = 'running' where key = ?", (a.key,))
    con.close()


def test_store_is_wal_and_readable_from_another_process(tmp_path):
    db = tmp_path / "r.sqlite"
    with ResultStore(db) as store:
        t = _task()
        store.record(t, _done(t))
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
    with pytest.raises(SweepConfigError, match="not a usable SQLite"):
        ResultStore(bad)
    with pytest.raises(SweepConfigError, match="directory"):
        ResultStore(tmp_path)


def test_summary_statistics_by_dof_and_controller(tmp_path):
    errs = [0.01, 0.02, 0.03, 0.04, 0.1]
    tasks = [_task(f"d2_{i}") for i in range(7)] + [_task("d3", dof=3)]
    with ResultStore(tmp_path / "r.sqlite") as store:
        for t, e in zip(tasks, errs, strict=False):
            store.record(t, _done(t, max_error=e))
        store.record(tasks[5], _done(tasks[5], max_error=2.5, diverged=True))
        store.record(tasks[6], _failed(tasks[6]))
        store.record(tasks[7], _done(tasks[7], max_error=0.2))
        rows = store.rows()
    s2, s3 = summary_rows(rows, tolerance=0.05)
    # the report prints the one name (fuzzy) of the stored "paper"
    assert (s2.controller, s2.dof, s2.runs, s2.failed, s2.diverged) == ("fuzzy", 2, 7, 1, 1)
    assert s2.converged == pytest.approx(4 / 7)  # 0.01 .. 0.04 of 7 runs
    assert s2.median == pytest.approx(0.03)
    # linear interpolation: position 0.95 (5 - 1) = 3.8 between 0.04 and 0.1
    assert s2.p95 == pytest.approx(0.04 + 0.8 * 0.06) == pytest.approx(np.percentile(errs, 95))
    assert (s3.dof, s3.runs, s3.converged, s3.median) == (3, 1, 0.0, 0.2)
    table = format_table([s2, s3], tolerance=0.05)
    assert "| fuzzy | 2 | 7 | 1 | 1 | 0.57 | 0.03 | 0.088 |" in table
    assert "median max err [rad]" in table and "mrad" not in table
    png = plot_error_histogram(rows, tmp_path / "h.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _cell_row(key, status=RunStatus.DONE, profile="module"):
    from modarm.benchmark.store import StoredRun

    done = status is RunStatus.DONE
    return StoredRun(
        key=key,
        assembly="a",
        dof=2,
        controller="pd",
        spec_yaml=SPEC,
        params_json="{}",
        status=status,
        metrics={"max_abs_e": 0.5} if done else None,
        error=None if done else "ValueError: boom",
        wall_time=2.0,
        worker="h:3",
        started_at=utc_now(),
        finished_at=utc_now(),
        max_error=0.5 if done else None,
        suite="s",
        task="default",
        profile=profile,
        step=5e-5,
        integrator="rk4",
    )


def test_a_result_and_a_stored_row_check_their_outcome_alike():
    """A DONE run without metrics and a FAILED run without an error text are refused, with
    the same words, whether a sweep result or a benchmark row."""
    from dataclasses import replace

    from modarm.benchmark.store import StoredRun

    done, failed = _cell_row("k" * 64), _cell_row("k" * 64, RunStatus.FAILED)
    for make in (
        lambda st, m, e: RunResult("k" * 64, st, m, e, 1.0, utc_now(), utc_now()),
        lambda st, m, e: replace(done, status=st, metrics=m, error=e),
    ):
        with pytest.raises(SweepConfigError, match="run kkkkkkkkkkkk: a DONE result needs metrics"):
            make(RunStatus.DONE, None, None)
        with pytest.raises(SweepConfigError, match="a FAILED result needs an error text"):
            make(RunStatus.FAILED, None, "")
    assert isinstance(failed, StoredRun) and failed.error


def test_one_schema_a_sweep_database_and_a_benchmark_database_open_in_either_store(tmp_path):
    """The benchmark's table is the sweep's (same columns first, same upsert) plus its own
    columns, added when a sweep's database is opened; each store opens the other's."""
    from modarm.benchmark import store as bench
    from modarm.sweep import store as sweep

    assert bench.COLUMNS[: len(sweep.COLUMNS)] == sweep.COLUMNS
    db = tmp_path / "r.sqlite"
    a, b, c = _task("a"), _task("b"), _task("c")
    with ResultStore(db) as store:
        store.record(a, _done(a))
        store.record(b, _failed(b))
    with bench.ResultStore(db) as store:  # a sweep's database resumes in the benchmark
        assert store.statuses() == {a.key: RunStatus.DONE, b.key: RunStatus.FAILED}
        assert not store.write(_cell_row(a.key))  # done: never overwritten
        assert store.write(_cell_row(b.key))  # failed: replaced
        assert store.write(_cell_row("k", RunStatus.FAILED))
        rows = {r.key: r for r in store.rows()}
        assert rows[a.key].profile is None and rows[a.key].metrics["max_error"] == 0.01
        assert (rows[b.key].profile, rows[b.key].step, rows[b.key].metrics) == (
            "module",
            5e-5,
            {"max_abs_e": 0.5},
        )
        assert list(store.to_dataframe().columns) == list(bench.COLUMNS)
    with ResultStore(db) as store:  # and a benchmark's database in the sweep
        assert store.record(c, _done(c)) and not store.record(a, _done(a, wall=9.0))
        assert {r.key: r.status for r in store.rows()}[b.key] is RunStatus.DONE
        assert type(store.rows()[0]) is sweep.RunRow
        assert list(store.to_dataframe().columns) == list(bench.COLUMNS)
    con = sqlite3.connect(db)
    version = con.execute("select value from meta where name = 'schema_version'").fetchone()
    con.close()
    assert version == (bench.SCHEMA_VERSION,)  # never lowered by the sweep's store


def test_a_runs_table_of_another_shape_is_named(tmp_path):
    db = tmp_path / "other.sqlite"
    con = sqlite3.connect(db)
    con.execute("create table runs (key text primary key, assembly text, note text)")
    con.commit()
    con.close()
    with pytest.raises(SweepConfigError, match=r"lacks the column\(s\) dof, controller, "):
        ResultStore(db)
