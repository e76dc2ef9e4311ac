"""The benchmark engine's overhead (issue 22): a 100-cell suite on 2 local workers.

``python -m bench --only engine``. The suite: 5 shipped assemblies x 5 controllers (the
paper's law with and without the robust modification, PD, PID, computed torque) x 2
profiles (ideal, module) x 2 tasks (the default reference, a quintic move), 5 s each
(``--quick``: 1 s, 2 assemblies: 40 cells), run by :func:`modarm.benchmark.engine.run_suite`
into a fresh SQLite store on a LocalCluster of 2 worker processes (one thread each).
Every driver is compiled before the clock starts (one throw-away cell per controller).

Measured in the same run, from the store's per-cell timings:

* ``core_s``: the sum over cells of the core's own run time (``composed.run()`` on the
  worker, wall); ``core_cpu_s``: the same cells' CPU time on the workers;
* ``wall_s``: the engine's wall time for the suite (check, plan on the workers, transfer,
  run, store), and ``overhead = (workers x wall_s - core_s) / core_s``: everything the
  engine adds per cell (planning, composing, transfer, storing, and idle workers at the
  tail) against the core's own time. Target <= 10 %;
* where it goes, in worker-seconds against ``core_s`` (the four sum to the overhead): the
  plan phase (registering the context and the plan tasks with their checks of every
  cell, ``workers x`` its wall), each cell's own compose and measure on the worker, the
  rest of the run phase (transfer, scheduling, storing, idle workers at the tail), and
  the engine's wall outside its phases (finding the pending cells), ``workers x`` it.

On a machine shared with others the workers are slowed alike in both numbers (they are
measured on the same workers in the same run); the load average is printed beside it.
Others' processes still move the wall figure (a phase's wall stretches with the load), so
the same run also counts CPU time, which the load barely moves: each worker process's CPU
time (``time.process_time`` on the worker: every thread) at the start, when the run phase
starts and at the end, against ``core_cpu_s`` (each run task's process CPU: the core, its
compose and measure), and the client's (scheduler, submission, the store's one writer; it
shares the 2 cores):

* ``overhead_cpu = (workers' CPU - core_cpu_s) / core_cpu_s``: the workers' CPU outside the
  run tasks, split into the plan phase and the run phase's rest (Dask on the workers
  between tasks: receiving them, sending results); the cells' compose and measure are
  inside ``core_cpu_s`` (their wall is ``cell_compose_measure`` above; ``compose`` alone is
  about 0 for a cell whose checked composition its worker kept, :mod:`modarm.benchmark.work`);
* ``client_cpu_share``: the client process's CPU against ``core_cpu_s``.
"""

from __future__ import annotations

import tempfile
import textwrap
import time
from pathlib import Path


def _worker_cpu(client) -> float:
    """Sum over the worker processes of their CPU time [s]."""
    return sum(client.run(time.process_time).values())


SUITE = """\
suite: bench-engine
duration: {duration}
assemblies: {assemblies}
controllers:
  - fuzzy
  - {{name: fuzzy_robust, controller: fuzzy, params: {{robust: true}}}}
  - pd
  - pid
  - ct
profiles: [ideal, module]
tasks: [default, {{name: p2p, reference: quintic}}]
"""


def _prepare(folder: Path, duration: float, assemblies: list[str]):
    from modarm.benchmark.prepare import prepare_suite
    from modarm.benchmark.suite import load_suite

    path = folder / f"suite_{duration:g}.yaml"
    text = SUITE.format(duration=duration, assemblies="[" + ", ".join(assemblies) + "]")
    path.write_text(textwrap.dedent(text))
    return prepare_suite(load_suite(path))


def bench_engine(quick: bool) -> dict:
    """Run the suite; returns the figures of the module docstring."""
    from bench.timing import load_average
    from modarm.benchmark.engine import connect, run_suite
    from modarm.benchmark.store import ResultStore

    names = ["paper_a", "paper_b"] if quick else [
        "paper_a", "paper_b", "arm3_spatial", "arm4", "geo_4dof"
    ]  # fmt: skip
    duration = 1.0 if quick else 5.0
    workers = 2
    with tempfile.TemporaryDirectory() as tmp, connect(None, workers=workers) as client:
        folder = Path(tmp)
        warm = _prepare(folder, 0.01, names[:1])  # compiles every controller's driver
        with ResultStore(folder / "warm.sqlite") as store:
            run_suite(warm, store, client)
        prep = _prepare(folder, duration, names)
        load0 = load_average()
        cpu_at: dict[str, float] = {}

        def phase(text: str) -> None:
            if text.startswith("running"):
                cpu_at["run"] = _worker_cpu(client)

        with ResultStore(folder / "bench.sqlite") as store:
            cpu_at["start"] = _worker_cpu(client)
            c0, w0 = time.process_time(), time.perf_counter()
            out = run_suite(prep, store, client, on_phase=phase)
            wall, client_cpu = time.perf_counter() - w0, time.process_time() - c0
            cpu_at["end"] = _worker_cpu(client)
            rows = list(store.rows(c.key for c in prep.cells))
    timings = [(r.metrics or {}).get("timings", {}) for r in rows]
    core = sum(t.get("run", 0.0) for t in timings)
    cpu = sum(t.get("cpu", 0.0) for t in timings)
    compose = sum(t.get("compose", 0.0) for t in timings)
    cell_rest = compose + sum(t.get("measure", 0.0) for t in timings)
    plan_cpu = cpu_at.get("run", cpu_at["start"]) - cpu_at["start"]
    run_cpu = cpu_at["end"] - cpu_at.get("run", cpu_at["start"])
    phases = dict(out.timings)
    # where the workers' time went (worker-seconds, see the module docstring)
    plan_s = phases.get("plan", 0.0) + phases.get("register", 0.0)
    run_s = phases.get("run", 0.0)
    plan_ws = workers * plan_s
    run_rest = workers * run_s - core - cell_rest
    outside = workers * (wall - plan_s - run_s)
    return {
        "cells": out.total,
        "done": out.done,
        "failed": out.failed,
        "duration_s": duration,
        "workers": workers,
        "wall_s": wall,
        "core_s": core,
        "core_cpu_s": cpu,
        "overhead": (workers * wall - core) / core if core > 0 else float("nan"),
        "load_average": load0,
        "cell_compose_s": compose,
        "overhead_cpu": (cpu_at["end"] - cpu_at["start"] - cpu) / cpu if cpu > 0 else float("nan"),
        "breakdown_worker_cpu_s": {"plan_phase": plan_cpu, "run_phase_rest": run_cpu - cpu},
        "client_cpu_s": client_cpu,
        "client_cpu_share": client_cpu / cpu if cpu > 0 else float("nan"),
        "phases_s": phases,
        "breakdown_worker_s": {
            "plan_phase": plan_ws,
            "cell_compose_measure": cell_rest,
            "run_phase_rest": run_rest,
            "outside_phases": outside,
        },
    }


def lines(r: dict) -> list[str]:
    out = [
        f"engine      {r['cells']} cells of {r['duration_s']:g} s on {r['workers']} workers "
        f"({r['done']} done, {r['failed']} failed): {r['wall_s']:.1f} s wall, core "
        f"{r['core_s']:.1f} s ({r['core_cpu_s']:.1f} s CPU) on the workers: overhead "
        f"{100 * r['overhead']:.1f} % (target <= 10 %; load {r['load_average']})"
    ]
    b, core = r.get("breakdown_worker_s"), r["core_s"]
    if b and core > 0:
        out.append(
            "            of the core's time: "
            + ", ".join(f"{k.replace('_', ' ')} {100 * v / core:.1f} %" for k, v in b.items())
        )
    c, ccpu = r.get("breakdown_worker_cpu_s"), r["core_cpu_s"]
    if c and ccpu > 0:
        out.append(
            f"            in CPU time: the workers' outside the run tasks "
            f"{100 * r['overhead_cpu']:.1f} % of the tasks' {ccpu:.1f} s ("
            + ", ".join(f"{k.replace('_', ' ')} {100 * v / ccpu:.1f} %" for k, v in c.items())
            + f"); the client process {100 * r['client_cpu_share']:.1f} %; the cells' "
            f"compose {r['cell_compose_s']:.2f} s wall"
        )
    return out
