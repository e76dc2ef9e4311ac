"""Batched runs: B closed loops of paper_a in lockstep, different initial states and gains.

Per RK4 stage one numba kernel over all runs and joints, then one
``pinocchio.abaInParallel`` on a persistent ModelPool; the floor is the
``abaInParallel`` calls alone for the same number of steps.
"""

from __future__ import annotations

import numpy as np

from bench.floor import batch_floor
from bench.setups import Case
from bench.timing import interleaved
from modarm.control.params import ControllerParams
from modarm.fast import BatchLoop, batch_fpar, pack_controller
from modarm.fast.loop import PlantKind, reference_sampler


def batch_inputs(case: Case, batch: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Per-run x0 (q0 perturbed) and fpar rows (K_i varied), fixed seed."""
    rng = np.random.default_rng(seed)
    plant = case.robot.plant
    pk = pack_controller(case.controller, plant)
    x0 = np.tile(case.x0, (batch, 1))
    x0[:, : case.n] += rng.normal(0.0, 0.2, (batch, case.n))
    k1 = rng.uniform(3.0, 5.0, batch)
    k2 = rng.uniform(8.0, 12.0, batch)
    prm = [ControllerParams(k=(float(a), float(b))) for a, b in zip(k1, k2, strict=True)]
    return x0, batch_fpar(prm, plant.damping, plant.coulomb, pk)


def bench_batched(
    case: Case,
    batches: tuple[int, ...],
    step: float,
    run_steps: int,
    threads: tuple[int, ...],
    repeat: int,
) -> list[dict]:
    """Cost per run-step for each B, thread count and plant evaluation, with the floor.

    The floor is the ``abaInParallel`` calls alone (4 per step) for the same B and steps.
    ``plant = pinocchio``: abaInParallel per stage + one numba kernel over all runs and
    joints; ``plant = compiled``: the compiled ABA, each run's chunk on one thread.
    """
    plant = case.robot.plant
    pk = pack_controller(case.controller, plant)
    ref = reference_sampler(case.controller.reference)
    rows = []
    for kind in (PlantKind.PINOCCHIO, PlantKind.COMPILED):
        for nt in threads:
            for b in batches:
                if nt > 1 and b < 100:
                    continue  # a parallel region costs more than a few runs' work
                n_steps = max(50, run_steps // b)
                loop = BatchLoop(plant.model, pk, b, num_threads=nt, plant=kind)
                x0, fp = batch_inputs(case, b)
                loop.run(x0, ref, step, 20, fpar=fp)  # compile / warm up (threads too)

                def run(loop=loop, x0=x0, fp=fp, n_steps=n_steps):
                    return loop.run(x0, ref, step, n_steps, fpar=fp, save_every=n_steps)

                fns = {"floor": batch_floor(loop, n_steps), "batch": run}
                tm, last = interleaved(fns, repeat)
                rs = b * n_steps
                rows.append(
                    {
                        "plant": kind.value,
                        "B": b,
                        "threads": nt,
                        "steps": n_steps,
                        "us_per_run_step": 1e6 * tm["batch"].wall / rs,
                        "floor_us_per_run_step": 1e6 * tm["floor"].wall / rs,
                        "ratio_to_floor": tm["batch"].wall / tm["floor"].wall,
                        "cpu_us_per_run_step": 1e6 * tm["batch"].cpu / rs,
                        "finite": bool(np.all(np.isfinite(last["batch"].x))),
                    }
                )
    return rows
