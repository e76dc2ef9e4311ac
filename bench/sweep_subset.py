"""Run a subset of the README sweep, one run after another in this process.

``python bench/sweep_subset.py COUNT DURATION`` with the modarm to measure on PYTHONPATH
(this tree, or the pre-refactor commit extracted by bench/run.py). Assemblies: inventory
default, seed 1 (as the README); controllers paper (fuzzy), PD, computed torque; RK4 at
1e-4 s and the settle time half the duration. On this tree the runs are the cells of
``modarm sweep``'s suite (:func:`modarm.commands.sweep.sweep_suite`) through the engine's
worker tasks (plan, then run; no cluster); on a tree from before the benchmark engine, the
sweep's former work function. Prints one JSON line: wall time [s] of the runs (after one
warm-up run of each controller, not timed), runs, diverged.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path


def _suite_runs(inventory: Path, count: int, duration: float):
    """(warm-up, runs) on this tree: callables returning whether the run diverged."""
    import argparse
    import dataclasses

    from modarm.benchmark.context import install
    from modarm.benchmark.prepare import prepare_suite
    from modarm.benchmark.work import plan_task, run_task
    from modarm.commands import sweep

    parser = argparse.ArgumentParser()
    sweep.add_arguments(parser)

    def prepared(n: int, dur: float):
        args = parser.parse_args(
            ["--inventory", str(inventory), "--count", str(n), "--seed", "1", "--baselines",
             "--duration", f"{dur!r}", "--settle", f"{0.5 * dur!r}", "--dt", "1e-4"]
        )  # fmt: skip
        suite, _ = sweep.sweep_suite(args)
        return prepare_suite(suite)

    def runs(p):
        install(p.context)
        digest = p.context.digest

        def one(cell):
            plan = plan_task(digest, cell).value.plan
            return run_task(digest, cell, plan).value["diverged"]

        return [lambda c=c: one(c) for c in p.cells]

    warm = prepared(1, 0.01)
    warm = prepare_suite(dataclasses.replace(warm.suite, settle=0.0))
    return runs(warm), runs(prepared(count, duration))


def _former_runs(inventory: Path, count: int, duration: float):
    """(warm-up, runs) on a tree from before the benchmark engine (``modarm.sweep.work``)."""
    from modarm.sweep.runs import ControllerKind, RunParams, RunTask
    from modarm.sweep.work import control_work

    from modarm.sweep.generator import generate_assemblies
    from modarm.sweep.inventory import load_inventory

    assemblies = generate_assemblies(load_inventory(inventory), count, 1)
    kinds = (ControllerKind.PAPER, ControllerKind.PD, ControllerKind.COMPUTED_TORQUE)
    params = [RunParams(controller=k, duration=duration, settle_time=0.5 * duration) for k in kinds]
    tasks = [RunTask(a.name, a.dof, a.spec_yaml, p) for p in params for a in assemblies]
    a = assemblies[0]
    warm = [
        RunTask(a.name, a.dof, a.spec_yaml, RunParams(p.controller, 0.01, 1e-4, 0.0))
        for p in params
    ]
    return (
        [lambda t=t: control_work(t).diverged for t in warm],
        [lambda t=t: control_work(t).diverged for t in tasks],
    )


def main() -> int:
    import modarm

    count, duration = int(sys.argv[1]), float(sys.argv[2])
    src = Path(modarm.__file__).resolve().parent.parent.parent
    inventory = src / "inventories" / "default.yaml"
    try:
        import modarm.commands.sweep as sweep

        on_suite = hasattr(sweep, "sweep_suite")
    except ImportError:
        on_suite = False
    warm, runs = (_suite_runs if on_suite else _former_runs)(inventory, count, duration)
    for run in warm:  # compile / warm up, not timed
        run()
    t0 = time.perf_counter()
    diverged = sum(bool(run()) for run in runs)
    wall = time.perf_counter() - t0
    print(json.dumps({"wall_s": wall, "runs": len(runs), "diverged": int(diverged)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
