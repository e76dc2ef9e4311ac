"""The naive reference: the closed loop written the obvious way.

scipy's RK45 (Dormand-Prince, MATLAB's ode45) on the closed-loop right-hand side
F(t, x) of :func:`modarm.sim.reference.closed_loop_rhs`, with ode45's default
tolerances (rtol = 1e-3, atol = 1e-6). The sgn(s_i) switching term and the stiff
u_ia = -s_i / r_i make its step-size control work hard, so the run is capped in
wall time; the bench reports how far it got, with how many steps and right-hand
side evaluations, its projected time for the whole horizon, and its accuracy
against a fine-step solution (fixed-step RK4 at h / 4) next to ours.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import RK45

from bench.setups import Case
from bench.timing import timed
from modarm.fast import fast_loop
from modarm.sim import SimulationConfig
from modarm.sim.reference import closed_loop_rhs


def run_naive(
    case: Case, duration: float, budget_s: float, rtol: float = 1e-3, atol: float = 1e-6
) -> dict:
    """RK45 from x0 until ``duration`` or ``budget_s`` seconds of wall time."""
    rhs, _ = closed_loop_rhs(case.robot.plant, case.controller)
    n = case.n
    nfev = 0

    def fun(t: float, x: np.ndarray) -> np.ndarray:
        nonlocal nfev
        nfev += 1
        return rhs(t, x)[0]

    solver = RK45(fun, 0.0, case.x0.copy(), duration, rtol=rtol, atol=atol)
    ts, qs = [0.0], [case.x0[:n].copy()]
    start = time.perf_counter()
    status = "running"
    while solver.status == "running":
        msg = solver.step()
        if solver.status == "failed":
            status = f"failed: {msg}"
            break
        ts.append(solver.t)
        qs.append(solver.y[:n].copy())
        if time.perf_counter() - start > budget_s:
            status = f"stopped by the {budget_s:g} s wall-time cap"
            break
    wall = time.perf_counter() - start
    if solver.status == "finished":
        status = "finished"
    t = np.array(ts)
    steps = len(ts) - 1
    return {
        "method": f"scipy RK45 (ode45), rtol={rtol:g}, atol={atol:g}",
        "status": status,
        "t_reached_s": float(t[-1]),
        "wall_s": wall,
        "steps": steps,
        "nfev": nfev,
        "mean_step_s": float(t[-1] / max(steps, 1)),
        "min_step_s": float(np.diff(t).min()) if steps else None,
        "projected_wall_s": wall * duration / t[-1] if t[-1] > 0 else float("inf"),
        "_t": t,
        "_q": np.array(qs),
    }


def fine_solution(case: Case, duration: float, step: float):
    """Fixed-step RK4 at ``step`` (the accuracy reference), recorded every 4 steps."""
    cfg = SimulationConfig(
        duration=duration, step=step, record_every=4, state_record_every=10**9, progress=False
    )
    return timed(lambda: fast_loop(case.robot.plant, case.controller, case.x0, cfg))


def deviation(t: np.ndarray, q: np.ndarray, fine) -> float:
    """max_t,i |q_i(t) - q_fine_i(t)| [rad] (fine interpolated linearly at t)."""
    t_max = fine.t[-1]
    sel = t <= t_max
    ref = np.stack([np.interp(t[sel], fine.t, fine.q[:, i]) for i in range(q.shape[1])], 1)
    return float(np.abs(q[sel] - ref).max())


def bench_naive(
    case: Case, duration: float, step: float, budget_s: float, fast_wall: float, fast_out
) -> dict:
    """Naive RK45 vs the fast loop: speed-up and accuracy against RK4 at step / 4."""
    naive = run_naive(case, duration, budget_s)
    w_fine, _, fine = fine_solution(case, duration, step / 4)
    t_reach = naive["t_reached_s"]
    sel = fast_out.t <= t_reach
    ours_same = deviation(fast_out.t[sel], fast_out.q[sel], fine)
    ours_full = deviation(fast_out.t, fast_out.q, fine)
    naive_err = deviation(naive.pop("_t"), naive.pop("_q"), fine)
    t0 = min(5.0, duration / 4)
    ref = case.controller.reference

    def max_e(out):
        sel = out.t >= t0
        return np.abs(out.q[sel] - ref.sample(out.t[sel])[0]).max(axis=0).tolist()

    return {
        "max_abs_e_window_s": [t0, duration],
        "max_abs_e_ours": max_e(fast_out),
        "max_abs_e_fine": max_e(fine),
        **naive,
        "fine_reference": f"fixed-step RK4 at h = {step / 4:g} s (fast loop), {w_fine:.2f} s wall",
        "naive_max_dev_rad": naive_err,
        "ours_max_dev_rad_same_horizon": ours_same,
        "ours_max_dev_rad_full": ours_full,
        "speed_up_projected": naive["projected_wall_s"] / fast_wall,
        "speed_up_same_horizon": naive["wall_s"] / (fast_wall * t_reach / duration)
        if t_reach > 0
        else None,
    }
