"""The Dask sweep engine on a real LocalCluster (2 worker processes) with real runs.

The work function is :func:`modarm.sweep.work.reference_work`: the sweep's closed-loop PD run
(the fair gains, RK4 at 1e-4 s) on the plain-Python path of the simulation core, so a fresh
worker process needs no numba compile.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time

import pytest

from modarm.benchmark.engine import connect
from modarm.errors import SchedulerUnreachableError
from modarm.sweep.engine import execute_run, run_sweep
from modarm.sweep.generator import generate_assemblies
from modarm.sweep.inventory import load_inventory
from modarm.sweep.runs import ControllerKind, RunParams, RunStatus, RunTask
from modarm.sweep.store import ResultStore
from modarm.sweep.work import reference_work

# 6,000 steps: slow enough (about 0.3 s per run) for a kill to land mid-run
SLOW = RunParams(controller=ControllerKind.PD, duration=0.6, dt=1e-4, settle_time=0.3)
QUICK = RunParams(controller=ControllerKind.PD, duration=0.3, dt=1e-4, settle_time=0.1)


@pytest.fixture(scope="module")
def assemblies(inventory_path="inventories/default.yaml"):
    from modarm.util.paths import REPO_ROOT

    inv = load_inventory(REPO_ROOT / inventory_path)
    return generate_assemblies(inv, 20, seed=7)


def _tasks(assemblies, params):
    return [RunTask(a.name, a.dof, a.spec_yaml, params) for a in assemblies]


@pytest.fixture(scope="module")
def client():
    with connect(None, workers=2) as c:
        yield c


async def _die_if_busy(path: str, dask_worker=None) -> None:
    """On a worker: if a run is executing, note its key and this pid, then SIGKILL this process.

    ``client.run`` runs this coroutine in the worker's event loop; it never awaits, so
    the loop is blocked from the snapshot to the kill and the run cannot report its
    result in between.
    """
    keys = [str(ts.key) for ts in dask_worker.state.executing]
    if keys:
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            json.dump({"pid": os.getpid(), "keys": keys}, f)
        os.replace(tmp, path)
        os.kill(os.getpid(), signal.SIGKILL)


def _kill_a_busy_worker(client, path) -> dict:
    """SIGKILL one worker process while it is executing a run; returns {pid, keys}."""
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline:
        for addr in sorted(client.scheduler_info()["workers"]):
            client.run(_die_if_busy, str(path), workers=[addr], wait=False)
            until = time.monotonic() + 0.5
            while time.monotonic() < until:
                if path.exists():
                    return json.loads(path.read_text())
                time.sleep(0.01)
    raise AssertionError("no worker was ever busy")


@pytest.mark.slow  # about 40 s on 2 cores; the default suite keeps the kill-every-time case
def test_worker_killed_mid_sweep_records_every_run_exactly_once(tmp_path, assemblies):
    tasks = _tasks(assemblies, SLOW)
    assert len({t.key for t in tasks}) == 20
    db = tmp_path / "sweep.sqlite"
    killed: dict[str, object] = {}

    with connect(None, workers=2) as client, ResultStore(db) as store:

        def kill_one_worker(task, result, recorded):
            if recorded == 4 and not killed:
                killed.update(_kill_a_busy_worker(client, tmp_path / "killed.json"))
                killed["rows_before"] = store.count()

        assert len(client.scheduler_info()["workers"]) == 2
        outcome = run_sweep(tasks, reference_work, store, client, on_record=kill_one_worker)
        assert killed, "the worker kill never happened"
        assert killed["keys"], "the killed worker was not running a run"
        assert killed["rows_before"] == 4
        assert killed["pid"] not in client.run(os.getpid).values()  # the process is gone
        assert outcome.total == 20 and outcome.skipped == 0
        assert outcome.recorded == 20 and outcome.done == 20 and outcome.failed == 0

        rows = store.rows()
        assert sorted(r.key for r in rows) == sorted(t.key for t in tasks)
        assert all(r.status is RunStatus.DONE for r in rows)
        # the run that was in flight on the killed worker was redone by another process
        inflight = [k.removeprefix("modarm-run-") for k in killed["keys"]]
        by_key = {r.key: r for r in rows}
        for key in inflight:
            assert not by_key[key].worker.endswith(f":{killed['pid']}")

        again = run_sweep(tasks, reference_work, store, client)
        assert (again.total, again.skipped, again.recorded) == (20, 20, 0)
        assert store.count() == 20

    # the database opens with plain sqlite3, in another process
    script = (
        "import sqlite3, sys; c = sqlite3.connect(sys.argv[1]);"
        "print(c.execute('select count(*), count(distinct key) from runs').fetchone());"
        "print(c.execute('pragma journal_mode').fetchone()[0]);"
        "print(c.execute('pragma integrity_check').fetchone()[0]);"
        "print(c.execute(\"select count(*) from runs where status = 'done'\").fetchone()[0])"
    )
    out = subprocess.run(
        [sys.executable, "-c", script, str(db)], capture_output=True, text=True, check=True
    ).stdout.split()
    assert out == ["(20,", "20)", "wal", "ok", "20"]
    if shutil.which("sqlite3"):
        cli = subprocess.run(
            ["sqlite3", str(db), "select count(*) from runs;"],
            capture_output=True,
            text=True,
            check=True,
        )
        assert cli.stdout.strip() == "20"


def test_failing_runs_are_recorded_and_do_not_stop_the_sweep(tmp_path, assemblies, client):
    good = _tasks(assemblies[:6], QUICK)
    # two real specs with a connector the module does not have: build_robot raises on the worker
    bad = [
        RunTask(
            f"{a.name}_bad",
            a.dof,
            a.spec_yaml.replace("connector: input", "connector: nope", 1),
            QUICK,
        )
        for a in assemblies[6:8]
    ]
    assert all("nope" in t.spec_yaml for t in bad)
    with ResultStore(tmp_path / "s.sqlite") as store:
        out = run_sweep(good + bad, reference_work, store, client)
        assert (out.recorded, out.done, out.failed) == (8, 6, 2)
        rows = {r.key: r for r in store.rows()}
        for t in bad:
            assert rows[t.key].status is RunStatus.FAILED
            assert "ConnectorNotFoundError" in rows[t.key].error
            assert "nope" in rows[t.key].error
            assert rows[t.key].max_error is None
        for t in good:
            assert rows[t.key].status is RunStatus.DONE and rows[t.key].error is None
            assert 0.0 <= rows[t.key].rms_error <= rows[t.key].max_error
        # a re-run skips both done and failed runs; retry_failed resubmits only the failed ones
        assert run_sweep(good + bad, reference_work, store, client).skipped == 8
        retry = run_sweep(good + bad, reference_work, store, client, retry_failed=True)
        assert (retry.skipped, retry.recorded, retry.failed) == (6, 2, 2)
        assert store.count() == 8


def crash_or_run(task):
    """Kill the worker process outright for runs named '*_crash', else the run."""
    if task.assembly.endswith("_crash"):
        os._exit(3)
    return reference_work(task)


def test_a_run_that_kills_its_worker_every_time_is_recorded_as_killed(tmp_path, assemblies):
    import cloudpickle
    import dask

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import tests/
    good = _tasks(assemblies[:3], QUICK)
    crash = RunTask(
        f"{assemblies[3].name}_crash", assemblies[3].dof, assemblies[3].spec_yaml, QUICK
    )
    # the scheduler gives up on a run after it has killed allowed-failures + 1 workers
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        connect(None, workers=2) as client,
        ResultStore(tmp_path / "k.sqlite") as store,
    ):
        # alone, so no other run shares a dying worker (Dask counts those as suspicious too)
        out = run_sweep([crash], crash_or_run, store, client)
        assert (out.recorded, out.done, out.failed) == (1, 0, 1)
        row = {r.key: r for r in store.rows()}[crash.key]
        assert row.status is RunStatus.FAILED and row.error.startswith("KilledWorker")
        # the cluster has replaced the dead workers and the sweep goes on
        out = run_sweep([*good, crash], crash_or_run, store, client)
        assert (out.skipped, out.recorded, out.done) == (1, 3, 3)


def test_execute_run_turns_an_exception_into_a_failed_result(assemblies):
    task = _tasks(assemblies[:1], QUICK)[0]
    broken = RunTask(task.assembly, task.dof, "chain: [", QUICK)
    res = execute_run(reference_work, broken)
    assert res.status is RunStatus.FAILED and res.metrics is None
    assert res.error.startswith("AssemblyFormatError")
    ok = execute_run(reference_work, task)
    assert ok.status is RunStatus.DONE and ok.error is None and ok.wall_time > 0
    assert ok.worker.endswith(f":{os.getpid()}")


def _free_port() -> int:
    """A free port below the ephemeral range (so a connect cannot hit its own source port)."""
    for port in range(23456, 23556):
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise RuntimeError("no free port in 23456..23555")


def test_unreachable_scheduler_raises_quickly(tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"  # nobody listens there
    with pytest.raises(SchedulerUnreachableError, match="127.0.0.1"), connect(address, timeout=1.0):
        pass


def test_a_server_that_is_not_a_scheduler_is_unreachable():
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()

    def answer_http():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            with conn:
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 4)

    thread = threading.Thread(target=answer_http, daemon=True)
    thread.start()
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    try:
        with (
            pytest.raises(SchedulerUnreachableError, match="unreachable"),
            connect(address, timeout=1.0),
        ):
            pass
    finally:
        server.close()


def test_existing_scheduler_address_is_used(tmp_path, assemblies, client):
    address = client.scheduler.address
    tasks = _tasks(assemblies[:3], QUICK)
    with connect(address, timeout=5.0) as remote, ResultStore(tmp_path / "r.sqlite") as store:
        out = run_sweep(tasks, reference_work, store, remote)
    assert out.done == 3
    con = sqlite3.connect(tmp_path / "r.sqlite")
    assert con.execute("select count(*) from runs where status='done'").fetchone()[0] == 3
    con.close()
