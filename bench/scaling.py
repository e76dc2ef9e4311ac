"""Cost per RK4 step against DOF: chains of 2..12 joint + link modules."""

from __future__ import annotations

import numpy as np

from bench.floor import aba_floor
from bench.setups import chain
from bench.single import warm_up
from bench.timing import interleaved
from modarm.errors import SimulationDivergedError
from modarm.fast import fast_loop
from modarm.sim import SimulationConfig


def bench_scaling(dofs: tuple[int, ...], duration: float, step: float, repeat: int) -> dict:
    """us per step (fast loop and plant floor) for each DOF, and a linear fit."""
    rows = []
    for n in dofs:
        case = chain(n)
        plant = case.robot.plant
        cfg = SimulationConfig(duration=duration, step=step, progress=False)
        warm_up(case, step)
        fns = {
            "floor": aba_floor(plant.model, cfg.n_steps),
            "fast": lambda case=case, cfg=cfg: fast_loop(
                case.robot.plant, case.controller, case.x0, cfg
            ),
        }
        note = ""
        try:
            tm, _ = interleaved(fns, repeat)
        except SimulationDivergedError as err:
            note = f"diverged: {err}"
            tm, _ = interleaved({"floor": fns["floor"]}, repeat)
        row = {"dof": n, "floor_us_per_step": 1e6 * tm["floor"].wall / cfg.n_steps}
        if "fast" in tm:
            row["us_per_step"] = 1e6 * tm["fast"].wall / cfg.n_steps
            row["ratio_to_floor"] = tm["fast"].wall / tm["floor"].wall
        if note:
            row["note"] = note
        rows.append(row)
    ok = [r for r in rows if "us_per_step" in r]
    fit = {}
    if len(ok) >= 3:
        x = np.array([r["dof"] for r in ok], float)
        y = np.array([r["us_per_step"] for r in ok])
        slope, icpt = np.polyfit(x, y, 1)
        pred = slope * x + icpt
        r2 = 1.0 - float(((y - pred) ** 2).sum() / ((y - y.mean()) ** 2).sum())
        quad = np.polyfit(x, y, 2)
        fit = {
            "slope_us_per_dof": float(slope),
            "intercept_us": float(icpt),
            "r2_linear": r2,
            "quadratic_coef_us_per_dof2": float(quad[0]),
        }
    return {"rows": rows, "fit": fit, "duration_s": duration, "step_s": step}
