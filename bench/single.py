"""Single runs: paper_a for 20 s against its plant floor, the plain-Python reference
backend, and the 7-DOF assembly."""

from __future__ import annotations

import numpy as np

from bench.floor import aba_floor
from bench.setups import Case
from bench.timing import interleaved, timed
from modarm.errors import SimulationDivergedError
from modarm.fast import fast_loop
from modarm.fast.loop import PlantKind
from modarm.sim import SimulationConfig
from modarm.sim.reference import run_reference_loop


def warm_up(case: Case, step: float) -> float:
    """Compile (or load from cache) the kernels; returns the wall time [s] it took."""
    cfg = SimulationConfig(duration=10 * step, step=step, progress=False)
    w, _, _ = timed(lambda: fast_loop(case.robot.plant, case.controller, case.x0, cfg))
    return w


def max_error(case: Case, out, t_from: float = 5.0) -> list[float]:
    """max |q_i - y_ir| over t >= t_from, per joint [rad]."""
    sel = out.t >= t_from
    y = case.controller.reference.sample(out.t[sel])[0]
    return np.abs(out.q[sel] - y).max(axis=0).tolist()


def bench_single(case: Case, duration: float, step: float, repeat: int) -> dict:
    """Fast loop (compiled plant, and pin.aba per stage) vs the plant floor, same steps.

    The floor is 4 pin.aba calls from Python per RK4 step; the default fast loop
    (compiled ABA) does not call pin.aba at all, so its ratio can be below 1.
    """
    plant = case.robot.plant
    cfg = SimulationConfig(duration=duration, step=step, progress=False)
    warm = warm_up(case, step)

    def run(kind):
        return lambda: fast_loop(plant, case.controller, case.x0, cfg, plant_kind=kind)

    fns = {
        "floor": aba_floor(plant.model, cfg.n_steps),
        "fast": run(PlantKind.COMPILED),
        "fast_pin": run(PlantKind.PINOCCHIO),
    }
    try:
        tm, last = interleaved(fns, repeat)
    except SimulationDivergedError as err:
        return {"case": case.name, "n": case.n, "diverged": str(err)}
    fl, fa, fp = tm["floor"], tm["fast"], tm["fast_pin"]
    out = last["fast"]
    dev = float(np.abs(out.q - last["fast_pin"].q).max())
    return {
        "case": case.name,
        "n": case.n,
        "duration_s": duration,
        "step_s": step,
        "steps": cfg.n_steps,
        "warm_up_s": warm,
        "floor": fl.to_dict(),
        "fast": fa.to_dict(),
        "fast_pin": fp.to_dict(),
        "real_time_factor": duration / fa.wall,
        "ratio_to_floor": fa.wall / fl.wall,
        "ratio_to_floor_cpu": fa.cpu / fl.cpu,
        "us_per_step": 1e6 * fa.wall / cfg.n_steps,
        "floor_us_per_step": 1e6 * fl.wall / cfg.n_steps,
        "pin_real_time_factor": duration / fp.wall,
        "pin_ratio_to_floor": fp.wall / fl.wall,
        "pin_ratio_to_floor_cpu": fp.cpu / fl.cpu,
        "pin_us_per_step": 1e6 * fp.wall / cfg.n_steps,
        "max_abs_dq_compiled_vs_pin_rad": dev,
        "max_abs_e_from_s": min(5.0, duration / 4),
        "max_abs_e_after_5s_rad": max_error(case, out, min(5.0, duration / 4)),
    }


def bench_reference_backend(case: Case, duration: float, step: float) -> dict:
    """The plain-Python reference loop over a short horizon, per step against the fast one."""
    plant = case.robot.plant
    cfg = SimulationConfig(duration=duration, step=step, progress=False)
    w_ref, _, ref = timed(lambda: run_reference_loop(plant, case.controller, case.x0, cfg))
    tm, last = interleaved({"fast": lambda: fast_loop(plant, case.controller, case.x0, cfg)}, 3)
    fast = last["fast"]
    dev = float(max(np.abs(ref.q - fast.q).max(), np.abs(ref.qd - fast.qd).max()))
    return {
        "case": case.name,
        "duration_s": duration,
        "steps": cfg.n_steps,
        "reference_us_per_step": 1e6 * w_ref / cfg.n_steps,
        "fast_us_per_step": 1e6 * tm["fast"].wall / cfg.n_steps,
        "speed_up": w_ref / tm["fast"].wall,
        "max_abs_deviation_q_qd": dev,
    }
