"""The engine's guarantees on a real LocalCluster (2 worker processes) and real cells.

* a cell whose run raises is recorded ``failed`` with its error text and the suite goes on
  (a re-run skips it; ``retry_failed`` runs only it again);
* a cell that kills its worker every time is recorded ``failed`` with the ``KilledWorker``
  error once the scheduler gives up on it, and the engine returns (the cluster replaces the
  dead workers and the next suite runs);
* the local cluster's workers (and their replacements) run without Dask's statistical
  profiler;
* a scheduler given by its address (``--scheduler``) is the one used; an address where no
  scheduler listens, or where something else answers, is a
  :class:`~modarm.errors.SchedulerUnreachableError` naming the address, within the connect
  timeout, before the results database is made.

The failing cells are a controller of the user's own (``FILE.py:Class``, the Python-callback
path, so a fresh worker compiles nothing): a PD that raises, or exits its process, from its
401st evaluation on. Planning and checking a cell evaluate a new instance a few dozen times
(the step planner's Jacobians at 6 states, the contract check at 3), so only the run itself
gets there (400 steps of RK4, 4 evaluations each).
"""

from __future__ import annotations

import socket
import textwrap
import threading

import pytest
from net_util import free_port

from modarm.benchmark.engine import connect, engine_session, run_suite
from modarm.benchmark.prepare import prepare_suite
from modarm.benchmark.store import ResultStore, RunStatus
from modarm.benchmark.suite import load_suite
from modarm.errors import SchedulerUnreachableError

LAWS = '''\
import os

import numpy as np

from modarm.control.base import Controller


class NumpyPD(Controller):
    """u = -254 e - 135 ed on every joint."""

    name = "numpy_pd"
    calls = 0

    @property
    def state_size(self):
        return 0

    def evaluate(self, t, q, qd, z):
        y, yd, _ = self.reference.evaluate(t)
        return -254.0 * (q - y) - 135.0 * (qd - yd), np.zeros(0)


class Raising(NumpyPD):
    name = "raising"

    def evaluate(self, t, q, qd, z):
        self.calls += 1
        if self.calls > 400:
            raise ValueError("policy exploded")
        return super().evaluate(t, q, qd, z)


class Exiting(NumpyPD):
    name = "exiting"

    def evaluate(self, t, q, qd, z):
        self.calls += 1
        if self.calls > 400:
            os._exit(3)
        return super().evaluate(t, q, qd, z)
'''


def _suite(tmp_path, controllers: str, assemblies: str = "[paper_a, paper_b]"):
    (tmp_path / "laws.py").write_text(LAWS)
    path = tmp_path / "suite.yaml"
    path.write_text(
        textwrap.dedent(
            f"""\
            suite: engine
            duration: 0.4
            assemblies: {assemblies}
            controllers: {controllers}
            options: {{step: 1.0e-3, integrator: rk4}}
            """
        )
    )
    return prepare_suite(load_suite(path))


@pytest.fixture(scope="module")
def client():
    with connect(None, workers=2) as c:
        yield c


def test_a_cell_that_fails_is_recorded_failed_and_the_suite_goes_on(tmp_path, client):
    prep = _suite(
        tmp_path,
        "[{name: numpy_pd, controller: laws.py:NumpyPD}, {name: bad, controller: laws.py:Raising}]",
    )
    assert len(prep.cells) == 4
    with ResultStore(tmp_path / "s.sqlite") as store:
        out = run_suite(prep, store, client)
        assert (out.total, out.skipped, out.recorded, out.done, out.failed) == (4, 0, 4, 2, 2)
        rows = {r.key: r for r in store.rows()}
        for cell in prep.cells:
            row = rows[cell.key]
            if cell.controller == "bad":
                assert row.status is RunStatus.FAILED and row.metrics is None
                assert row.error.startswith("ControllerCallbackError")
                assert "policy exploded" in row.error
                assert row.max_error is None and row.suite == "engine"
            else:
                assert row.status is RunStatus.DONE and row.error is None
                assert 0.0 < row.rms_error <= row.max_error
                assert not row.diverged
        # a re-run skips done and failed cells; retry_failed submits only the failed ones
        again = run_suite(prep, store, client)
        assert (again.skipped, again.recorded) == (4, 0)
        retry = run_suite(prep, store, client, retry_failed=True)
        assert (retry.skipped, retry.recorded, retry.done, retry.failed) == (2, 2, 0, 2)
        assert store.count() == 4


def test_a_cell_that_kills_its_worker_every_time_is_recorded_as_killed(tmp_path):
    import dask

    crash = _suite(tmp_path, "[{name: crash, controller: laws.py:Exiting}]", "[paper_a]")
    good = "{name: numpy_pd, controller: laws.py:NumpyPD}"
    both = _suite(tmp_path, f"[{good}, {{name: crash, controller: laws.py:Exiting}}]", "[paper_a]")
    # the scheduler gives up on a task after it has killed allowed-failures + 1 workers
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        connect(None, workers=2) as client,
        ResultStore(tmp_path / "k.sqlite") as store,
    ):
        # alone, so no other cell shares a dying worker (Dask counts those as suspicious too)
        out = run_suite(crash, store, client)
        assert (out.recorded, out.done, out.failed) == (1, 0, 1)
        (row,) = store.rows()
        assert row.status is RunStatus.FAILED and row.error.startswith("KilledWorker")
        assert row.key == crash.cells[0].key
        # the cluster has replaced the dead workers and the next suite runs
        out = run_suite(both, store, client)
        assert (out.total, out.skipped, out.recorded, out.done) == (2, 1, 1, 1)
        # the replacements run without Dask's statistical profiler too (the nanny's config)
        assert set(client.run(_profiling).values()) == {False}


def _profiling(dask_worker) -> bool:
    """Whether this worker samples its threads (Dask's statistical profiler)."""
    import dask

    return bool(dask.config.get("distributed.worker.profile.enabled")) or bool(
        dask_worker.profile_recent.get("count")
    )


def test_a_scheduler_given_by_its_address_is_used(tmp_path, client):
    prep = _suite(tmp_path, "[{name: numpy_pd, controller: laws.py:NumpyPD}]")
    address = client.scheduler.address
    with engine_session(tmp_path / "r.sqlite", address, timeout=5.0) as session:
        assert session.client.scheduler.address == address
        out, rows = session.run(prep)
    assert (out.recorded, out.done) == (2, 2)
    assert sorted(rows) == sorted(c.key for c in prep.cells)
    with ResultStore(tmp_path / "r.sqlite") as store:
        assert store.count(RunStatus.DONE) == 2


def test_an_address_where_no_scheduler_listens_is_named(tmp_path):
    address = f"tcp://127.0.0.1:{free_port(23456)}"  # nobody listens there
    db = tmp_path / "never.sqlite"
    with (
        pytest.raises(SchedulerUnreachableError, match=f"'{address}' is unreachable within 1 s"),
        engine_session(db, address, timeout=1.0),
    ):
        pass
    assert not db.exists()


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
            pytest.raises(SchedulerUnreachableError, match=f"'{address}' is unreachable"),
            connect(address, timeout=1.0),
        ):
            pass
    finally:
        server.close()
