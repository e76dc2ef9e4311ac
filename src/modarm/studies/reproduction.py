"""Section IV reproduced honestly: the error figures as a band, not as step artefacts.

The sgn term's chattering makes max |e| over [5, 20] s move with the RK4 step (paper_b
joint 2: 2.6e-3, 1.0e-3, 5.6e-4 rad at h = 1e-4, 5e-5, 2.5e-5 s), and the paper's
Fig. 2 (membership functions) is not available. So the fuzzy controller's figure is
given as a band: min and max over h, h/2, h/4 (:data:`STEP_DIVISORS`) times the
membership variants of :data:`MEMBERSHIP_VARIANTS` (Gaussian and triangular sets, widths
0.5, 1 and 2 x the centre spacing, the paper's PAIRED rules), printed with 2
significant digits. The paper prints no numbers: what is reproduced is the qualitative
claim (tracking after a few seconds, both configurations, one parameter set).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from modarm.control import ControllerParams, FuzzyConfig
from modarm.fuzzy import MembershipKind
from modarm.results.result import CHECK_TIMES, WINDOW
from modarm.sim import Backend, SimulationConfig
from modarm.sim.experiments import (
    COMPARISON,
    ControllerKind,
    build_controller,
    paper_case,
    run_case,
)

STEP_DIVISORS = (1, 2, 4)
"""The band's steps: h, h/2, h/4."""

MEMBERSHIP_VARIANTS: tuple[tuple[MembershipKind, float], ...] = tuple(
    (kind, width) for kind in MembershipKind for width in (0.5, 1.0, 2.0)
)
"""(set shape, width factor) of the band; (GAUSSIAN, 1.0) is the default controller."""

PAPER_VARIANT = (MembershipKind.GAUSSIAN, 1.0)

_paper_case = cache(paper_case)  # one robot build per worker process for all band runs


@dataclass(frozen=True)
class BandRun:
    """One run of the band: step h / divisor, membership variant, max |e_i| over [5, T]."""

    config: str
    divisor: int
    step: float
    kind: MembershipKind
    width: float
    max_abs_e: tuple[float, ...] | None
    status: str

    def to_dict(self) -> dict:
        return {
            "config": self.config,
            "step": self.step,
            "divisor": self.divisor,
            "membership": self.kind.value,
            "width_factor": self.width,
            "max_abs_e": None if self.max_abs_e is None else list(self.max_abs_e),
            "status": self.status,
        }


def auto_step(configs, duration: float, announce=print) -> float:
    """The automatic RK4 step of the fuzzy runs: the smallest
    :func:`~modarm.sim.step_plan.plan_run` step over the paper configurations ``configs``
    (each plan announced through ``announce``, prefixed with its configuration)."""
    from modarm.sim.config import Integrator
    from modarm.sim.step_plan import plan_run

    steps = []
    for name in configs:
        case = _paper_case(name)
        ctrl = build_controller(COMPARISON[0], case)
        plan = plan_run(
            case.robot.plant,
            ctrl,
            duration,
            integrator=Integrator.RK4,
            announce=lambda m, name=name: announce(f"{name}: {m}"),
        )
        steps.append(plan.step)
    return min(steps)


def run_comparison(config: str, index: int, cfg: SimulationConfig, cfg_base: SimulationConfig):
    """Controller ``COMPARISON[index]`` on the paper configuration ``config``: the fuzzy
    controller with ``cfg``, the baselines with ``cfg_base``.

    Returns:
        (case, choice, controller, result, error): ``result`` the run (a partial one when it
        diverged, None if nothing was recorded), ``error`` the divergence text or None.
    """
    case = paper_case(config)
    choice = COMPARISON[index]
    ctrl = build_controller(choice, case)
    run_cfg = cfg if choice.kind is ControllerKind.FUZZY else cfg_base
    res, error = run_case(case, choice, run_cfg, controller=ctrl)
    return case, choice, ctrl, res, error


def variant_params(kind: MembershipKind, width: float) -> ControllerParams:
    """The paper's parameters with membership shape ``kind`` and width factor ``width``."""
    return ControllerParams(fuzzy=FuzzyConfig(kind=kind, width_factor=width))


def band_tasks(config: str) -> list[tuple[int, MembershipKind, float]]:
    """(divisor, kind, width) of every band run except the paper's (h, Gaussian, 1)."""
    return [
        (div, kind, width)
        for div in STEP_DIVISORS
        for kind, width in MEMBERSHIP_VARIANTS
        if (div, (kind, width)) != (1, PAPER_VARIANT)
    ]


def run_band(
    config: str,
    divisor: int,
    kind: MembershipKind,
    width: float,
    duration: float,
    step: float,
    backend: Backend = Backend.FAST,
) -> BandRun:
    """One band run of the fuzzy controller: step ``step / divisor``.

    Its figure, max |e_i| over the error window, is computed at every step inside the loop
    whatever the record rate (:func:`modarm.sim.loop.loop_metrics`; checked by
    tests/test_sim_paths.py::test_metrics_are_full_rate_and_window_adapts), so the run keeps
    the default record (1 kHz): no integral is taken over a band run's arrays.
    """
    case = _paper_case(config)
    h = step / divisor
    cfg = SimulationConfig(duration=duration, step=h, backend=backend)
    res, error = run_case(case, COMPARISON[0], cfg, variant_params(kind, width))
    m = None if res is None else res.metrics()["max_abs_e"]
    status = "ok" if error is None else f"diverged: {error}"
    return BandRun(config, divisor, h, kind, width, None if m is None else tuple(m), status)


def paper_band_run(config: str, step: float, max_abs_e, status: str) -> BandRun:
    """The band entry of the main run (h, Gaussian, width 1)."""
    kind, width = PAPER_VARIANT
    m = None if max_abs_e is None else tuple(max_abs_e)
    return BandRun(config, 1, step, kind, width, m, status)


def band_limits(runs: list[BandRun]) -> tuple[np.ndarray, np.ndarray] | None:
    """(min, max) of max |e_i| over the band's successful runs, per joint (None if none)."""
    vals = [r.max_abs_e for r in runs if r.max_abs_e is not None and r.status == "ok"]
    if not vals:
        return None
    arr = np.array(vals)
    return arr.min(axis=0), arr.max(axis=0)


def sig2(v) -> str:
    """2 significant digits ('-' for None)."""
    return "-" if v is None else f"{v:.2g}"


def table_markdown(rows: list[dict], bands: dict[str, list[BandRun]]) -> str:
    """The section IV table (one row per configuration, controller and joint), 2 significant
    digits; the fuzzy rows carry the band over h, h/2, h/4 and the membership variants. The
    error window is the runs' (the first row's metrics; [5, 20] s for 20 s runs)."""
    times = [f"{t:g}" for t in CHECK_TIMES]
    w0, w1 = rows[0]["metrics"].get("window", WINDOW) if rows else WINDOW
    win = f"[{w0:g},{w1:g}] s"
    head = [
        "config",
        "controller",
        "joint",
        f"max abs e {win} [rad]",
        "band: h, h/2, h/4 x membership [rad]",
        f"RMS e {win} [rad]",
        *[f"abs e({t} s) [rad]" for t in times],
        "peak tau [N.m]",
        "status",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        m = r["metrics"]
        lim = band_limits(bands.get(r["config"], [])) if r["controller"] == "fuzzy" else None
        for j in range(len(m["peak_tau"])):
            at = [m["abs_e_at"].get(t) for t in times]
            band = "-" if lim is None else f"{sig2(lim[0][j])} .. {sig2(lim[1][j])}"
            cells = [
                r["config"],
                r["controller"],
                str(j + 1),
                sig2(m["max_abs_e"][j] if m["max_abs_e"] else None),
                band,
                sig2(m["rms_e"][j] if m["rms_e"] else None),
                *[sig2(a[j] if a else None) for a in at],
                sig2(m["peak_tau"][j]),
                r["status"],
            ]
            lines.append("| " + " | ".join(cells) + " |")
    n_runs = {c: len(b) for c, b in bands.items()}
    if n_runs:
        lines.append("")
        lines.append(
            "Band: min .. max over "
            + ", ".join(f"{c}: {k} runs" for c, k in sorted(n_runs.items()))
            + " (steps h, h/2, h/4 x Gaussian and triangular sets of width 0.5, 1, 2 x the "
            "centre spacing). The paper prints no numbers to compare with."
        )
    return "\n".join(lines) + "\n"
