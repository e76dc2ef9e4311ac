"""``modarm sweep --scheduler ADDRESS`` on a separately started ``dask scheduler`` and two
``dask worker`` processes.

Scheduler and workers are real subprocesses on loopback, the workers in another working
directory with ``MODARM_MODULES`` pointing at a folder that does not exist: they can only
build the assemblies from the module library the suite's context carries to each worker
once. One worker is SIGKILLed mid-sweep: every cell is still recorded exactly once, and
the command run again on the same cluster finds every cell already in the database.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from modarm.benchmark.engine import engine_session
from modarm.benchmark.prepare import prepare_suite
from modarm.benchmark.store import RunStatus
from modarm.cli import main
from modarm.commands import sweep as sweep_command

SRC = str(Path(__file__).resolve().parents[1] / "src")
DASK = str(Path(sys.executable).with_name("dask"))  # the `dask` command of this environment


def _env(tmp: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("MODARM_")}
    if "MODARM_CACHE_DIR" in os.environ:  # the compiled drivers, not the module library
        env["MODARM_CACHE_DIR"] = os.environ["MODARM_CACHE_DIR"]
    env["PYTHONPATH"] = SRC  # this checkout's modarm (as an installed package would be)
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


ARGV = (
    "--inventory", "default", "--count", "6", "--seed", "7", "--baselines",
    "--duration", "0.6", "--settle", "0.3", "--connect-timeout", "30",
)  # fmt: skip


@pytest.mark.slow
def test_sweep_on_separate_processes_survives_a_worker_kill(tmp_path, cluster, capsys):
    address, procs = cluster
    parser = argparse.ArgumentParser()
    sweep_command.add_arguments(parser)
    args = parser.parse_args([*ARGV, "--scheduler", address])
    prep = prepare_suite(sweep_command.sweep_suite(args)[0])
    n = len(prep.cells)
    assert n == 18
    db = tmp_path / "sweep.sqlite"
    killed: list[int] = []
    with engine_session(db, address, timeout=30) as session:
        client = session.client
        client.wait_for_workers(2, timeout=120)
        assert set(client.run(os.getcwd).values()) == {str(tmp_path / "workers")}

        def kill_one_worker(cell, outcome, recorded):
            if recorded < 3 or killed:
                return
            busy = [w for w, tasks in client.processing().items() if tasks]
            for pid in client.run(os.getpid, workers=busy[:1]).values():
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)

        outcome, rows = session.run(prep, on_record=kill_one_worker)
    assert killed, "no worker was busy when the third cell landed"
    assert (outcome.total, outcome.recorded, outcome.done, outcome.failed) == (n, n, n, 0)
    assert sorted(rows) == sorted(c.key for c in prep.cells)
    assert all(r.status is RunStatus.DONE for r in rows.values())
    assert sum(p.poll() is not None for p in procs[1:]) == 1  # exactly one worker died
    capsys.readouterr()
    assert main(["sweep", *ARGV, "--scheduler", address, "--db", str(db)]) == 0
    assert f"{n} runs: {n} already in {db}, 0 recorded" in capsys.readouterr().out
