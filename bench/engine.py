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
"""

from __future__ import annotations

import tempfile
import textwrap
import time
from pathlib import Path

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
        with ResultStore(folder / "bench.sqlite") as store:
            w0 = time.perf_counter()
            out = run_suite(prep, store, client)
            wall = time.perf_counter() - w0
            rows = list(store.rows(c.key for c in prep.cells))
    timings = [(r.metrics or {}).get("timings", {}) for r in rows]
    core = sum(t.get("run", 0.0) for t in timings)
    cpu = sum(t.get("cpu", 0.0) for t in timings)
    cell_rest = sum(t.get("compose", 0.0) + t.get("measure", 0.0) for t in timings)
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
    return out
