"""``modarm reproduce``: the paper's section IV for both configurations.

For paper_a and paper_b (q(0) = [2, 2], qd(0) = 0, the paper's references and
parameters) it runs the unmodified fuzzy controller and the four baselines (PD and
computed torque with K = [4, 10] and with the fair gains), and writes to ``--out``:

* ``<config>/<controller>.npz`` + ``.json`` (the runs),
* ``<config>/fig_tracking.png`` (the paper's Fig. 3 / Fig. 4 style: desired dotted,
  actual solid, one panel per joint), ``fig_error.png``, ``fig_torque.png``,
  ``fig_learned.png`` (f_hat, g_hat against the true f_i, g_i),
* ``<config>/hinf.json`` (eq. 44 along the fuzzy run),
* ``<config>/replay.html`` (self-contained Meshcat replay of the fuzzy run, plays offline),
* ``table.md`` and ``table.json``: per configuration and controller, max |e| and RMS e
  over [5, 20] s per joint, |e| at t = 1, 2, 5, 10, 20 s, peak torque.

Steps and backends: the fuzzy controller runs at ``--step`` (default
:data:`~modarm.sim.config.DEFAULT_STEP`, 5e-5 s) on ``--backend`` (default FAST, the
numba loop that reproduces the reference to 1e-9 rad; REFERENCE for the plain-Python
loop); the baselines, which the fast path does not cover and which have no switching
term, run on the REFERENCE loop at ``--baseline-step`` (default 1e-4 s).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from modarm import plots
from modarm.control import DecentralizedController
from modarm.decomposition import Decomposition
from modarm.hinf import hinf_check
from modarm.results import CHECK_TIMES
from modarm.sim import BASELINE_STEP, DEFAULT_STEP, Backend, SimulationConfig
from modarm.sim.experiments import (
    COMPARISON,
    ControllerKind,
    build_controller,
    paper_case,
    run_case,
)

NAME = "reproduce"
HELP = "reproduce the paper's section IV (both configurations, fuzzy + baselines)"
CONFIGS = ("paper_a", "paper_b")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="reproduce", help="output directory")
    parser.add_argument("--duration", type=float, default=20.0, help="[s]")
    parser.add_argument(
        "--step", type=float, default=DEFAULT_STEP, help="RK4 step of the fuzzy runs [s]"
    )
    parser.add_argument(
        "--baseline-step", type=float, default=BASELINE_STEP, help="RK4 step of the baselines [s]"
    )
    parser.add_argument(
        "--backend",
        choices=[b.value for b in Backend],
        default="fast",
        help="integrator of the fuzzy runs (baselines: always reference)",
    )
    parser.add_argument("--configs", nargs="+", choices=CONFIGS, default=list(CONFIGS))
    parser.add_argument("--fuzzy-only", action="store_true", help="skip the baselines")
    parser.add_argument(
        "--jobs",
        type=int,
        default=2,
        help="runs in parallel worker processes (1 = in this process)",
    )


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.4g}"


def table_markdown(rows: list[dict]) -> str:
    """The section IV table as Markdown (one row per configuration, controller, joint)."""
    times = [f"{t:g}" for t in CHECK_TIMES]
    head = (
        ["config", "controller", "joint", "max abs e [5,20] [rad]", "RMS e [5,20] [rad]"]
        + [f"abs e({t} s)" for t in times]
        + ["peak tau [N.m]", "status"]
    )
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        m = r["metrics"]
        for j in range(len(m["peak_tau"])):
            at = [m["abs_e_at"].get(t) for t in times]
            cells = [
                r["config"],
                r["controller"],
                str(j + 1),
                _fmt(m["max_abs_e"][j] if m["max_abs_e"] else None),
                _fmt(m["rms_e"][j] if m["rms_e"] else None),
                *[_fmt(a[j] if a else None) for a in at],
                _fmt(m["peak_tau"][j]),
                r["status"],
            ]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def run_one(
    name: str, index: int, out: str, cfg: SimulationConfig, cfg_base: SimulationConfig
) -> tuple[dict | None, bool, str]:
    """One (configuration, controller) run with its files; returns (row, failed, log)."""
    case = paper_case(name)
    choice = COMPARISON[index]
    d = Path(out) / name
    ctrl = build_controller(choice, case)
    run_cfg = cfg if choice.kind is ControllerKind.FUZZY else cfg_base
    start = time.perf_counter()
    res, error = run_case(case, choice, run_cfg, controller=ctrl)
    status = "ok" if error is None else f"diverged: {error}"
    failed = error is not None and choice.kind is ControllerKind.FUZZY
    log = [f"{name} {choice.label}: {status} ({time.perf_counter() - start:.1f} s wall)"]
    if res is None:
        return None, failed, "\n".join(log)
    res.save(d / choice.label)
    row = {"config": name, "controller": choice.label, "status": status, "metrics": res.metrics()}
    title = f"{name}: {choice.label}"
    if choice.kind is ControllerKind.FUZZY and isinstance(ctrl, DecentralizedController):
        dec = Decomposition.from_plant(case.robot.plant)
        plots.plot_tracking(
            res, d / "fig_tracking.png", f"Tracking performance of configuration {name[-1]}"
        )
        plots.plot_error(res, d / "fig_error.png", f"{title}: tracking error")
        plots.plot_torque(res, d / "fig_torque.png", f"{title}: torque")
        plots.plot_learned(
            res, ctrl, dec, d / "fig_learned.png", f"{title}: fuzzy systems vs true f_i, g_i"
        )
        from modarm.viewer.html import export_html

        export_html(case.robot, res, d / "replay.html")
        rep = hinf_check(res, case.robot.plant, ctrl, dec, stride=10).to_dict()
        (d / "hinf.json").write_text(json.dumps(rep, indent=2))
        row["hinf"] = rep
        log.append(
            f"  eq. (44): lhs {rep['lhs_T']:.6g} <= rhs {rep['rhs_T']:.6g}, "
            f"margin {rep['margin_T']:.4g}, holds = {rep['holds']}"
        )
    else:
        plots.plot_tracking(res, d / f"fig_tracking_{choice.label}.png", title)
    return row, failed, "\n".join(log)


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = SimulationConfig(duration=args.duration, step=args.step, backend=Backend(args.backend))
    cfg_base = SimulationConfig(duration=args.duration, step=args.baseline_step)
    n_choices = 1 if args.fuzzy_only else len(COMPARISON)
    tasks = [(name, k) for name in args.configs for k in range(n_choices)]
    results: dict[tuple[str, int], tuple] = {}
    if args.jobs > 1:
        # independent runs in worker processes (standard library pool, results in order)
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            futs = {pool.submit(run_one, n, k, str(out), cfg, cfg_base): (n, k) for n, k in tasks}
            for fut in as_completed(futs):
                results[futs[fut]] = fut.result()
                print(results[futs[fut]][2], flush=True)
    else:
        for n, k in tasks:
            results[(n, k)] = run_one(n, k, str(out), cfg, cfg_base)
            print(results[(n, k)][2], flush=True)
    rows = [results[t][0] for t in tasks if results[t][0] is not None]
    failures = sum(1 for t in tasks if results[t][1])
    md = table_markdown(rows)
    (out / "table.md").write_text(md)
    (out / "table.json").write_text(json.dumps(rows, indent=2))
    print(md)
    print(f"wrote {out}/")
    return 1 if failures else 0
