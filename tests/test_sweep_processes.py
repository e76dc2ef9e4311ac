"""The sweep on a separately started ``dask scheduler`` and two ``dask worker`` processes.

Scheduler and workers are real subprocesses on loopback, the workers in another
working directory with ``MODARM_MODULES`` pointing at a folder that does not exist:
they can only build the assemblies from the module library that travels with each
task. One worker is SIGKILLed mid-sweep (the helper of the LocalCluster test): every
run is still recorded exactly once.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_sweep_engine import SLOW, _kill_a_busy_worker, _tasks

from modarm.benchmark.engine import connect
from modarm.sweep.bundle import LibraryBundle
from modarm.sweep.engine import run_sweep
from modarm.sweep.generator import generate_assemblies
from modarm.sweep.inventory import load_inventory
from modarm.sweep.runs import RunStatus, RunTask
from modarm.sweep.store import ResultStore
from modarm.sweep.work import reference_work
from modarm.util.paths import INVENTORIES_DIR, MODULES_DIR

SRC = str(Path(__file__).resolve().parents[1] / "src")
DASK = str(Path(sys.executable).with_name("dask"))  # the `dask` command of this environment


def _env(tmp: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("MODARM_")}
    # this checkout's modarm (as an installed package would be) and, for the kill helper
    # that client.run ships by reference, this tests folder
    env["PYTHONPATH"] = os.pathsep.join([SRC, str(Path(__file__).resolve().parent)])
    env["MODARM_MODULES"] = str(tmp / "no-library-here")
    env["DASK_DISTRIBUTED__WORKER__DAEMON"] = "False"
    return env


def _wait_for(path: Path, procs, timeout: float = 120.0) -> dict:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for p in procs:
            if p.poll() is not None:
                raise AssertionError(f"{p.args} exited with {p.returncode}")
        if path.is_file() and path.stat().st_size > 0:
            try:
                return json.loads(path.read_text())
            except ValueError:
                pass
        time.sleep(0.2)
    raise AssertionError(f"{path} never appeared")


@pytest.fixture
def cluster(tmp_path):
    """(scheduler address, worker processes): ``dask scheduler`` + 2 ``dask worker``."""
    elsewhere = tmp_path / "workers"
    elsewhere.mkdir()
    env = _env(tmp_path)
    sched_file = tmp_path / "scheduler.json"
    procs = []
    log = open(tmp_path / "dask.log", "w")  # noqa: SIM115 - closed below
    try:
        procs.append(
            subprocess.Popen(
                [DASK, "scheduler", "--host", "127.0.0.1",
                 "--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)],
                cwd=elsewhere, env=env, stdout=log, stderr=subprocess.STDOUT,
            )
        )  # fmt: skip
        address = _wait_for(sched_file, procs)["address"]
        for i in range(2):
            procs.append(
                subprocess.Popen(
                    [DASK, "worker", address, "--host", "127.0.0.1",
                     "--nthreads", "1", "--no-nanny", "--no-dashboard", "--name", f"w{i}",
                     "--local-directory", str(elsewhere / f"w{i}")],
                    cwd=elsewhere, env=env, stdout=log, stderr=subprocess.STDOUT,
                )
            )  # fmt: skip
        yield address, procs
    finally:
        for p in reversed(procs):  # nothing to save: the processes and their folders go
            if p.poll() is None:
                p.kill()
            p.wait()
        log.close()


def _connected(client, n: int, timeout: float = 120.0) -> None:
    client.wait_for_workers(n, timeout=timeout)


@pytest.mark.slow
def test_sweep_on_separate_processes_survives_a_worker_kill(tmp_path, cluster):
    address, procs = cluster
    bundle = LibraryBundle.from_directory(MODULES_DIR)
    inv = load_inventory(INVENTORIES_DIR / "default.yaml")
    plain = _tasks(generate_assemblies(inv, 12, seed=7), SLOW)
    tasks = [RunTask(t.assembly, t.dof, t.spec_yaml, t.params, bundle) for t in plain]
    db = tmp_path / "sweep.sqlite"
    killed: dict[str, object] = {}
    with connect(address, timeout=30) as client, ResultStore(db) as store:
        _connected(client, 2)
        cwd = client.run(os.getcwd)
        assert set(cwd.values()) == {str(tmp_path / "workers")}

        # without the bundle a worker has no library: the run fails, naming the folder
        with ResultStore(tmp_path / "probe.sqlite") as probe_store:
            assert run_sweep(plain[:1], reference_work, probe_store, client).failed == 1

        def kill_one_worker(task, result, recorded):
            if recorded == 3 and not killed:
                killed.update(_kill_a_busy_worker(client, tmp_path / "killed.json"))

        outcome = run_sweep(tasks, reference_work, store, client, on_record=kill_one_worker)
        assert killed and killed["keys"], "no worker was killed mid-run"
        assert (outcome.total, outcome.recorded, outcome.done, outcome.failed) == (12, 12, 12, 0)
        rows = store.rows()
        assert sorted(r.key for r in rows) == sorted(t.key for t in tasks)
        assert all(r.status is RunStatus.DONE for r in rows)
        inflight = {k.removeprefix("modarm-run-") for k in killed["keys"]}
        for r in rows:
            if r.key in inflight:
                assert not r.worker.endswith(f":{killed['pid']}")
        assert sum(p.poll() is not None for p in procs[1:]) == 1  # exactly one worker died
        again = run_sweep(tasks, reference_work, store, client)
        assert (again.skipped, again.recorded) == (12, 0) and store.count() == 12
    with ResultStore(tmp_path / "probe.sqlite") as probe_store:
        (row,) = probe_store.rows()
    assert "no-library-here" in row.error
