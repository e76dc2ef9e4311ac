"""Long-run drift of the paper's adaptive laws, with and without the robust modification.

    python bench/drift.py [--duration 100] [--steps 1e-4 5e-5] [--backend fast] [--out FILE]

For paper_a and paper_b (q(0) = [2, 2]) and each step, two 100 s runs: the paper's
laws exactly as written, and with :meth:`RobustModification.recommended`
(g_hat >= g_min projection + dead zone on the theta_p law). Reported per run: the
time the trajectory is left (first t > 5 s with max_i |e_i| > 0.5 rad, or the
divergence time), min g_hat and max theta_p along the run, max |e| over the last
10 s. Owned by the controller issue (issue 4); the rest of bench/ belongs to the
performance suite.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from modarm.control import ControllerParams, RobustModification
from modarm.errors import SimulationDivergedError
from modarm.sim import Backend, SimulationConfig, simulate
from modarm.sim.experiments import COMPARISON, build_controller, paper_case

LEAVE = 0.5
"""|e| [rad] that counts as having left the trajectory."""
SETTLE = 5.0
"""[s] before which large errors are the initial transient."""


def drift_run(
    name: str, step: float, robust: RobustModification, duration: float, backend: Backend
) -> dict:
    case = paper_case(name)
    params = ControllerParams(robust=robust)
    ctrl = build_controller(COMPARISON[0], case, params)
    cfg = SimulationConfig(duration=duration, step=step, backend=backend)
    start = time.perf_counter()
    diverged = None
    try:
        res = simulate(case.robot.plant, ctrl, case.q0, case.qd0, cfg)
    except SimulationDivergedError as err:
        res, diverged = err.partial, {"time": err.time, "joint": err.joint}
    wall = time.perf_counter() - start
    e = np.abs(res.e).max(axis=1)
    late = (res.t > SETTLE) & (e > LEAVE)
    left = float(res.t[np.argmax(late)]) if late.any() else (diverged["time"] if diverged else None)
    jc = ctrl.joints[0]
    # g_hat along the run, on the controller-state record (thinned to <= ~2000 points)
    kz = np.arange(0, res.t_z.size, max(1, res.t_z.size // 2000))
    idx = np.clip(np.searchsorted(res.t, res.t_z[kz]), 0, res.t.size - 1)
    _, g_hat = ctrl.fuzzy_estimates(res.q[idx], res.qd[idx], res.z[kz])
    theta_p = np.concatenate(
        [res.z[:, ctrl.joint_slice(i)][:, jc.slice_p] for i in range(ctrl.n)], axis=1
    )
    tail = res.t > res.t[-1] - 10.0
    return {
        "config": name,
        "step": step,
        "robust": robust.to_dict(),
        "simulated_s": float(res.t[-1]),
        "left_trajectory_at_s": left,
        "diverged": diverged,
        "min_g_hat": float(g_hat.min()),
        "max_theta_p": float(theta_p.max()),
        "max_abs_e_last_10s": float(e[tail].max()),
        "wall_s": wall,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--steps", type=float, nargs="+", default=[1e-4, 5e-5])
    ap.add_argument("--backend", choices=[b.value for b in Backend], default="fast")
    ap.add_argument("--out", default=None, help="JSON output file")
    args = ap.parse_args(argv)
    rows = []
    for name in ("paper_a", "paper_b"):
        for step in args.steps:
            for robust in (RobustModification(), RobustModification.recommended()):
                row = drift_run(name, step, robust, args.duration, Backend(args.backend))
                rows.append(row)
                tag = "robust" if robust.active else "paper "
                print(
                    f"{name} h={step:g} {tag}: left at {row['left_trajectory_at_s']} s, "
                    f"min g_hat {row['min_g_hat']:.3f}, max theta_p {row['max_theta_p']:.1f}, "
                    f"max|e| last 10 s {row['max_abs_e_last_10s']:.3g} rad "
                    f"({row['wall_s']:.1f} s wall)",
                    flush=True,
                )
    if args.out:
        with open(args.out, "w") as f:
            json.dump(rows, f, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
