"""``modarm reproduce``: the paper's section IV for both configurations.

For paper_a and paper_b (q(0) = [2, 2], qd(0) = 0, the paper's references and
parameters) it runs the unmodified fuzzy controller and the four baselines (PD and
computed torque with K = [4, 10] and with the fair gains), and writes to ``--out``:

* ``<config>/<controller>.npz`` + ``.json`` (the runs; the fuzzy run records every step),
* ``<config>/fig_tracking.png`` (the paper's Fig. 3 / Fig. 4 style: desired dotted,
  actual solid, one panel per joint), ``fig_error.png`` (|e| on a log axis),
  ``fig_torque.png`` (whole run and [5, 20] s), ``fig_learned.png`` (f_hat, g_hat against
  the true f_i, g_i, with the caption of :data:`modarm.results.plots.LEARNED_CAPTION`),
* ``<config>/hinf.json``: eq. (44) term by term on [0, T], [5, T], [10, T] for the AVERAGE
  and FROZEN splits, eq. (43), Assumption 3 and the L2 gain (:func:`modarm.hinf.hinf_check`),
* ``<config>/replay.html`` (self-contained Meshcat replay of the fuzzy run, plays offline),
* ``table.md`` and ``table.json``: per configuration and controller, max |e| and RMS e
  over [5, 20] s per joint, |e| at t = 1, 2, 5, 10, 20 s, peak torque, 2 significant
  digits; the fuzzy rows with the band over h, h/2, h/4 and the membership variants
  (:mod:`modarm.studies.reproduction`; ``--no-band`` skips those runs).

Steps and backends: the fuzzy controller runs at ``--step`` (default
:data:`~modarm.sim.config.DEFAULT_STEP`, 5e-5 s) on ``--backend`` (default FAST);
the baselines, which have no switching term, run on the compiled loop at
``--baseline-step`` (default 1e-4 s).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from modarm.commands._options import add_configs_option, add_duration_and_step
from modarm.control import ControllerParams, DecentralizedController
from modarm.decomposition import Decomposition, LocalSplit
from modarm.hinf import hinf_check
from modarm.hinf.run import check_config
from modarm.results import plots
from modarm.sim import BASELINE_STEP, Backend, SimulationConfig
from modarm.sim.experiments import (
    COMPARISON,
    ControllerKind,
    paper_case,
)
from modarm.studies.reproduction import (
    auto_step,
    band_tasks,
    paper_band_run,
    run_band,
    run_comparison,
    table_markdown,
)
from modarm.util.atomic import write_atomic
from modarm.util.parallel import call_task, map_tasks

NAME = "reproduce"
HELP = "reproduce the paper's section IV (both configurations, fuzzy + baselines)"
EXAMPLES = (
    "modarm reproduce --out results/paper",
    "modarm reproduce --out quick --configs paper_b --duration 5 --no-band",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="reproduce", metavar="DIR", help="output folder")
    add_duration_and_step(
        parser,
        "RK4 step of the fuzzy runs [s], or auto (the default): the paper's 5e-5 s where the "
        "stability estimate allows it (modarm.sim.step_plan)",
    )
    parser.add_argument(
        "--baseline-step",
        type=float,
        default=BASELINE_STEP,
        metavar="H",
        help="RK4 step of the PD and computed-torque baselines [s]",
    )
    parser.add_argument(
        "--backend",
        choices=[b.value for b in Backend],
        default="fast",
        help="loop of the fuzzy runs: fast (compiled) or reference (plain Python, ~100x "
        "slower); the baselines run the compiled loop",
    )
    add_configs_option(parser)
    parser.add_argument("--fuzzy-only", action="store_true", help="skip the baselines")
    parser.add_argument(
        "--no-band",
        action="store_true",
        help="skip the band runs (h/2, h/4, membership variants) of the fuzzy rows",
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=2,
        help="runs in parallel worker processes (1 = in this process)",
    )


def _fuzzy_outputs(name: str, res, ctrl, d: Path, row: dict, log: list[str]) -> None:
    case = paper_case(name)
    title = lambda what: plots.figure_title(name, "fuzzy", what)  # noqa: E731
    average = Decomposition.from_plant(case.robot.plant, LocalSplit.AVERAGE)
    frozen = Decomposition.from_plant(case.robot.plant, LocalSplit.FROZEN)
    plots.plot_tracking(res, d / "fig_tracking.png", title("tracking (desired dotted)"))
    plots.plot_error(res, d / "fig_error.png", title("tracking error |e| (log scale)"))
    plots.plot_torque(res, d / "fig_torque.png", title("joint torque"))
    plots.plot_learned(
        res, ctrl, average, d / "fig_learned.png", title("fuzzy estimates and true f, g")
    )
    from modarm.viewer.html import export_html

    export_html(case.robot, res, d / "replay.html")
    rep = hinf_check(res, ctrl, [average, frozen]).to_dict()
    write_atomic(d / "hinf.json", json.dumps(rep, indent=2))
    row["hinf"] = rep
    for split, sp in rep["splits"].items():
        w0 = sp["windows"][0]
        log.append(
            f"  eq. (44) [{w0['t0']:g}, T], {split}: 2V(T) {w0['2V(T)']:.4g} + int e'Qe "
            f"{w0['int_eQe']:.4g} <= 2V(0) {w0['2V(t0)']:.4g} + rho^2 int |w|^2 "
            f"{w0['rho2_int_w2']:.4g}: holds = {w0['holds']}"
        )


def run_one(
    name: str, index: int, out: str, cfg: SimulationConfig, cfg_base: SimulationConfig
) -> tuple[dict | None, bool, str]:
    """One (configuration, controller) run with its files; returns (row, failed, log)."""
    d = Path(out) / name
    start = time.perf_counter()
    _, choice, ctrl, res, error = run_comparison(name, index, cfg, cfg_base)
    status = "ok" if error is None else f"diverged: {error}"
    failed = error is not None and choice.kind is ControllerKind.FUZZY
    log = [f"{name} {choice.label}: {status} ({time.perf_counter() - start:.1f} s wall)"]
    if res is None:
        return None, failed, "\n".join(log)
    res.save(d / choice.label)
    row = {"config": name, "controller": choice.label, "status": status, "metrics": res.metrics()}
    if choice.kind is ControllerKind.FUZZY and isinstance(ctrl, DecentralizedController):
        _fuzzy_outputs(name, res, ctrl, d, row, log)
    else:
        plots.plot_tracking(
            res,
            d / f"fig_tracking_{choice.label}.png",
            plots.figure_title(name, choice.label, "tracking (desired dotted)"),
        )
    return row, failed, "\n".join(log)


def _band_one(name, div, kind, width, duration, step, backend):
    run = run_band(name, div, kind, width, duration, step, backend)
    return run, f"{name} band h/{div} {kind.value} x{width:g}: {run.status}"


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    backend = Backend(args.backend)
    if args.step is None:  # the largest step every configuration allows (5e-5 s)
        args.step = auto_step(args.configs, args.duration)
    cfg = check_config(ControllerParams(), args.duration, backend, args.step)
    cfg_base = SimulationConfig(duration=args.duration, step=args.baseline_step)
    n_choices = 1 if args.fuzzy_only else len(COMPARISON)
    main_tasks = [
        (name, k, str(out), cfg, cfg_base) for name in args.configs for k in range(n_choices)
    ]
    band = (
        []
        if args.no_band
        else [
            (name, div, kind, width, args.duration, args.step, backend)
            for name in args.configs
            for div, kind, width in band_tasks(name)
        ]
    )
    tasks = [(run_one, t) for t in main_tasks] + [(_band_one, t) for t in band]
    # cost in units of one run at h (about 2 s of CPU): a band run at h / div costs div; the
    # fuzzy main run with its every-step record, H-infinity check and figures about 12; a
    # baseline (at 1e-4 s, one figure) about 1
    cost = [12.0 if t[1] == 0 else 1.0 for t in main_tasks] + [float(t[1]) for t in band]
    results = map_tasks(
        call_task, tasks, args.jobs, on_done=lambda r: print(r[-1], flush=True), cost=cost
    )
    main = results[: len(main_tasks)]
    rows = [r[0] for r in main if r[0] is not None]
    failures = sum(1 for r in main if r[1])
    bands: dict[str, list] = {name: [] for name in args.configs} if band else {}
    if band:
        for r in rows:
            if r["controller"] == "fuzzy":
                bands[r["config"]].append(
                    paper_band_run(r["config"], args.step, r["metrics"]["max_abs_e"], r["status"])
                )
        for run_, _ in results[len(main_tasks) :]:
            bands[run_.config].append(run_)
    md = table_markdown(rows, bands)
    write_atomic(out / "table.md", md)
    table = {"rows": rows, "bands": {c: [b.to_dict() for b in v] for c, v in bands.items()}}
    write_atomic(out / "table.json", json.dumps(table, indent=2))
    print(md)
    print(f"wrote {out}/")
    return 1 if failures else 0
