"""Run the benchmark suite, print the table, write the JSON record.

Usage::

    python -m bench [--out results/bench.json] [--quick] [--naive-budget 40]
    python bench/run.py ...

Items (each measured in one run beside its reference; ratios printed):

1. plant floor: 4 pin.aba calls per RK4 step alone, for the run of item 2;
2. single run: paper_a, 20 s, RK4 at h = 1e-4 s (``modarm.sim.DEFAULT_STEP``):
   wall, real-time factor, ratio to the floor; the plain-Python reference backend
   over a short horizon for context;
3. naive reference: scipy RK45 (ode45) on the closed-loop RHS, capped in wall time,
   speed-up and accuracy against RK4 at h / 4 next to ours;
4. batched: B = 1, 10, 100, 1000 runs of paper_a in lockstep (abaInParallel);
5. scaling: cost per step of chains of 2..12 modules; and the 7-DOF assembly (5 s).
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

if __package__ in (None, ""):  # ``python bench/run.py``
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

from bench import batched, naive, scaling, setups, single  # noqa: E402
from bench.timing import load_average  # noqa: E402


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/bench.json", help="JSON output file")
    p.add_argument("--quick", action="store_true", help="shorter runs (a smoke test)")
    p.add_argument(
        "--naive-budget", type=float, default=30.0, help="wall-time cap of the naive RK45 run [s]"
    )
    p.add_argument("--repeat", type=int, default=3, help="repeats per figure (best is kept)")
    p.add_argument("--threads", default="1,2", help="thread counts for the batched item")
    return p


def _versions() -> dict:
    import numba
    import numpy
    import pinocchio
    import scipy

    return {
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "pinocchio": pinocchio.__version__,
    }


def run(args: argparse.Namespace) -> dict:
    from modarm.sim import DEFAULT_STEP

    h = DEFAULT_STEP
    q = args.quick
    rep = 1 if q else max(1, args.repeat)
    out: dict = {
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "load_average_start": load_average(),
        "versions": _versions(),
        "step_s": h,
    }
    case = setups.paper_a()
    duration = 2.0 if q else 20.0
    print(f"[1-2] single run paper_a, {duration:g} s at h = {h:g} s ...", flush=True)
    out["single"] = single.bench_single(case, duration, h, rep)
    print("[2b] reference backend (plain Python), 0.5 s ...", flush=True)
    out["reference_backend"] = single.bench_reference_backend(case, 0.1 if q else 0.5, h)
    print("[3] naive RK45 and the fine-step reference ...", flush=True)
    from modarm.fast import fast_loop
    from modarm.sim import SimulationConfig

    cfg = SimulationConfig(duration=duration, step=h, progress=False)
    fast_out = fast_loop(case.robot.plant, case.controller, case.x0, cfg)
    out["naive"] = naive.bench_naive(
        case,
        duration,
        h,
        5.0 if q else args.naive_budget,
        out["single"]["fast"]["wall_s"],
        fast_out,
    )
    print("[4] batched ...", flush=True)
    threads = tuple(int(t) for t in args.threads.split(","))
    out["batched"] = batched.bench_batched(
        case, (1, 10, 100, 1000), h, 10_000 if q else 100_000, threads, rep
    )
    print("[5] 7-DOF assembly and scaling 2..12 DOF ...", flush=True)
    out["arm7"] = single.bench_single(
        setups.shipped("arm7_redundant"), 1.0 if q else 5.0, h, 1 if q else 2
    )
    out["scaling"] = scaling.bench_scaling(tuple(range(2, 13)), 0.05 if q else 0.5, h, rep)
    out["load_average_end"] = load_average()
    return out


def _f(x: object, fmt: str = ".3g") -> str:
    return "-" if x is None else format(x, fmt)


def table(r: dict) -> str:
    """The human-readable table of a bench record."""
    lines = []
    s = r["single"]
    lines.append(
        f"load average at start / end: {r['load_average_start']} / {r.get('load_average_end')}"
    )
    lines.append("")
    lines.append("== single run: paper_a ==")
    lines.append(
        f"  {s['duration_s']:g} s simulated, h = {s['step_s']:g} s, {s['steps']} steps "
        f"(numba warm-up {s['warm_up_s']:.2f} s, not timed)"
    )
    lines.append(
        f"  plant floor (4 pin.aba/step)  {s['floor']['wall_s']:8.3f} s  "
        f"{s['floor_us_per_step']:6.2f} us/step"
    )
    lines.append(
        f"  fast loop, compiled plant     {s['fast']['wall_s']:8.3f} s  "
        f"{s['us_per_step']:6.2f} us/step"
    )
    lines.append(
        f"  fast loop, pin.aba per stage  {s['fast_pin']['wall_s']:8.3f} s  "
        f"{s['pin_us_per_step']:6.2f} us/step: real-time factor {s['pin_real_time_factor']:.1f}, "
        f"ratio to floor {s['pin_ratio_to_floor']:.2f} wall, {s['pin_ratio_to_floor_cpu']:.2f} CPU"
    )
    lines.append(f"  max |q_compiled - q_pin.aba| = {s['max_abs_dq_compiled_vs_pin_rad']:.1e} rad")
    lines.append(
        f"  real-time factor {s['real_time_factor']:.1f} (target >= 10); ratio to floor "
        f"{s['ratio_to_floor']:.2f} wall, {s['ratio_to_floor_cpu']:.2f} CPU "
        "(target <= 3)"
    )
    lines.append(
        f"  max |e_i| over [{s['max_abs_e_from_s']:g}, {s['duration_s']:g}] s: "
        f"{np.round(s['max_abs_e_after_5s_rad'], 5).tolist()} rad"
    )
    rb = r["reference_backend"]
    lines.append(
        f"  reference backend: {rb['reference_us_per_step']:.1f} us/step vs fast "
        f"{rb['fast_us_per_step']:.2f} us/step: speed-up {rb['speed_up']:.1f}x, "
        f"max |dq|,|dqd| {rb['max_abs_deviation_q_qd']:.1e}"
    )
    nv = r["naive"]
    lines.append("")
    lines.append("== naive reference: " + nv["method"] + " ==")
    lines.append(
        f"  {nv['status']}; reached t = {nv['t_reached_s']:.3g} s in {nv['wall_s']:.1f} s "
        f"wall, {nv['steps']} steps (mean {nv['mean_step_s']:.2e} s, min "
        f"{_f(nv['min_step_s'], '.2e')} s), {nv['nfev']} RHS evaluations"
    )
    lines.append(
        f"  projected for the whole run: {nv['projected_wall_s']:.0f} s; speed-up of the "
        f"fast loop {nv['speed_up_projected']:.0f}x"
    )
    lines.append(f"  accuracy vs {nv['fine_reference']}:")
    lines.append(
        f"    naive RK45 max |q - q_fine| = {nv['naive_max_dev_rad']:.2e} rad "
        f"(up to t = {nv['t_reached_s']:.3g} s)"
    )
    lines.append(
        f"    fast RK4   max |q - q_fine| = {nv['ours_max_dev_rad_same_horizon']:.2e} rad "
        f"(same horizon), {nv['ours_max_dev_rad_full']:.2e} rad (whole run)"
    )
    w0, w1 = nv["max_abs_e_window_s"]
    lines.append(
        f"  max |e_i| over [{w0:g}, {w1:g}] s: fast RK4 "
        f"{np.round(nv['max_abs_e_ours'], 5).tolist()} rad, fine RK4 "
        f"{np.round(nv['max_abs_e_fine'], 5).tolist()} rad"
    )
    lines.append("")
    lines.append("== batched: paper_a, B runs in lockstep (floor: abaInParallel alone) ==")
    lines.append("  (target <= 3 us per run-step at B = 1000, 2 DOF, controller included)")
    lines.append("  plant      threads      B   steps  us/run-step  floor us/run-step  ratio")
    for row in r["batched"]:
        lines.append(
            f"  {row['plant']:9s} {row['threads']:7d} {row['B']:6d} {row['steps']:7d} "
            f"{row['us_per_run_step']:12.3f} {row['floor_us_per_run_step']:18.3f} "
            f"{row['ratio_to_floor']:6.2f}"
        )
    a7 = r["arm7"]
    lines.append("")
    lines.append("== 7-DOF assembly: arm7_redundant ==")
    if "diverged" in a7:
        lines.append(f"  diverged: {a7['diverged']}")
    else:
        lines.append(
            f"  {a7['duration_s']:g} s simulated in {a7['fast']['wall_s']:.3f} s: "
            f"real-time factor {a7['real_time_factor']:.1f} (target >= 3); "
            f"{a7['us_per_step']:.2f} us/step, floor {a7['floor_us_per_step']:.2f} "
            f"us/step, ratio {a7['ratio_to_floor']:.2f} (compiled plant)"
        )
        lines.append(
            f"  pin.aba per stage: real-time factor {a7['pin_real_time_factor']:.1f}, "
            f"{a7['pin_us_per_step']:.2f} us/step, ratio {a7['pin_ratio_to_floor']:.2f}"
        )
        lines.append(
            f"  max |e_i| over [{a7['max_abs_e_from_s']:g}, {a7['duration_s']:g}] s: "
            f"{np.round(a7['max_abs_e_after_5s_rad'], 5).tolist()} rad"
        )
    sc = r["scaling"]
    lines.append("")
    lines.append("== scaling: chains of n joint + link modules ==")
    lines.append("  DOF  us/step  floor us/step  ratio")
    for row in sc["rows"]:
        lines.append(
            f"  {row['dof']:3d} {_f(row.get('us_per_step'), '8.2f')} "
            f"{row['floor_us_per_step']:14.2f} {_f(row.get('ratio_to_floor'), '6.2f')}"
            + (f"  {row['note']}" if "note" in row else "")
        )
    if sc["fit"]:
        f = sc["fit"]
        lines.append(
            f"  linear fit: {f['slope_us_per_dof']:.2f} us/DOF + {f['intercept_us']:.2f} "
            f"us, R^2 = {f['r2_linear']:.4f} (quadratic coefficient "
            f"{f['quadratic_coef_us_per_dof2']:.3f} us/DOF^2)"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    t0 = time.perf_counter()
    rec = run(args)
    rec["bench_wall_s"] = time.perf_counter() - t0
    text = table(rec)
    print()
    print(text)
    print(f"\nbench took {rec['bench_wall_s']:.0f} s")
    path = Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(rec, indent=2, default=float) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
