"""rho as an attenuation level: the measured L2 gain from w to e against rho.

For each paper configuration and rho in :data:`ATTENUATION_LEVELS` (r = 2 rho^2,
everything else the paper's) the fuzzy controller is run as a cell of a benchmark suite
(:func:`attenuation_suite`, one per rho: its step, as :func:`modarm.hinf.run.check_config`
sets it, is the suite's) on the engine (:mod:`modarm.benchmark`, one results store,
resumable), and the cell's ``l2_gain`` measure (:mod:`modarm.benchmark.measures`) is w
evaluated with theta* of eq. (16)-(18) on the AVERAGE split and the gain

    gamma[t0, T] = |e|_Q / |w| = sqrt(int_t0^T e^T Q e dt / int_t0^T |w|^2 dt)

for each window start t0 (:data:`modarm.hinf.WINDOW_STARTS`). Eq. (44) bounds gamma by
rho when V(t0) <= V(T) (zero initial conditions in the classical H-infinity statement);
the scaling exponent a of gamma ~ rho^a is the least-squares slope of log gamma against
log rho.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from modarm.control import ControllerParams
from modarm.decomposition import LocalSplit
from modarm.sim import DEFAULT_STEP, Backend

ATTENUATION_LEVELS = (0.02, 0.05, 0.1, 0.2)
"""rho values of the study (the paper's is 0.05)."""

GAIN_SPLIT = LocalSplit.AVERAGE
"""The decomposition whose w defines the gain."""


@dataclass(frozen=True)
class GainWindow:
    """L2 gain on [t0, T]: e_norm = |e|_Q, w_norm = |w|_L2, gain = e_norm / w_norm; with
    whether eq. (44) holds on the window and the fraction of it inside the residual set (43)."""

    t0: float
    t_end: float
    e_norm: float
    w_norm: float
    gain: float
    holds: bool
    inside_residual_set: float

    def to_dict(self) -> dict:
        return {
            "t0": self.t0,
            "T": self.t_end,
            "e_norm_Q": self.e_norm,
            "w_norm": self.w_norm,
            "gain": self.gain,
            "eq44_holds": self.holds,
            "inside_residual_set": self.inside_residual_set,
        }


@dataclass(frozen=True)
class AttenuationPoint:
    """One (configuration, rho) run of the study.

    Attributes:
        config: paper configuration. rho, r: attenuation level and r = 2 rho^2.
        step: RK4 step [s]. max_abs_e: max |e_i| over [5, T] s per joint [rad] (None if T < 5).
        windows: the gain on each window. status: "ok" or "diverged: ...".
    """

    config: str
    rho: float
    r: float
    step: float
    status: str
    windows: tuple[GainWindow, ...]
    max_abs_e: tuple[float, ...] | None

    def gain(self, t0: float) -> float | None:
        for w in self.windows:
            if abs(w.t0 - t0) < 1e-9:
                return w.gain
        return None

    def to_dict(self) -> dict:
        return {
            "config": self.config,
            "rho": self.rho,
            "r": self.r,
            "step": self.step,
            "status": self.status,
            "split": GAIN_SPLIT.value,
            "max_abs_e_5_T": None if self.max_abs_e is None else list(self.max_abs_e),
            "windows": [w.to_dict() for w in self.windows],
        }


def attenuation_suite(
    configs: tuple[str, ...],
    rho: float,
    duration: float,
    backend: Backend = Backend.FAST,
    base_step: float = DEFAULT_STEP,
):
    """The suite of one rho: ``configs`` (paper configurations) x the fuzzy controller with
    ``rho`` (``fuzzy[rho=RHO]``) on the ideal profile and the default task (the paper's
    reference), RK4 at the step of :func:`modarm.hinf.run.check_config` (``base_step`` / k,
    k = :func:`~modarm.hinf.run.steps_per_record`), recorded every ``base_step``, with
    the ``l2_gain`` measure."""
    from modarm.benchmark.suite import (
        AssemblyEntry,
        ControllerEntry,
        ProfileEntry,
        Suite,
        SuiteOptions,
        TaskEntry,
    )
    from modarm.hinf.run import steps_per_record

    k = steps_per_record(ControllerParams(rho=rho))
    return Suite(
        name="attenuation",
        assemblies=tuple(AssemblyEntry(c, f"assemblies[{i}]") for i, c in enumerate(configs)),
        controllers=(
            ControllerEntry(
                f"fuzzy[rho={rho:g}]", "fuzzy", "controllers[0]", params=(("rho", rho),)
            ),
        ),
        profiles=(ProfileEntry("ideal", "ideal", "profiles[0]"),),
        tasks=(TaskEntry("default", "tasks[0]"),),
        duration=duration,
        description="the attenuation study (modarm study attenuation)",
        options=SuiteOptions(
            step=base_step / k,
            integrator="rk4",
            backend=backend.value,
            record_rate=1.0 / base_step,
        ),
        measures=("l2_gain",),
    )


def point_of(config: str, rho: float, row) -> AttenuationPoint:
    """The :class:`AttenuationPoint` of a stored cell (``row``, a
    :class:`~modarm.benchmark.store.RunRow`; None: not run)."""
    r = ControllerParams(rho=rho).r
    m = (row.metrics if row is not None else None) or {}
    step = m.get("step") or float("nan")
    if row is None or row.status.value != "done":
        why = "not run" if row is None else f"failed: {(row.error or '').splitlines()[0]}"
        return AttenuationPoint(config, rho, r, step, why, (), None)
    if m.get("diverged"):
        return AttenuationPoint(config, rho, r, step, f"diverged: {m.get('divergence')}", (), None)
    windows = tuple(
        GainWindow(
            w["t0"],
            w["T"],
            w["e_norm_Q"],
            w["w_norm"],
            w["gain"],
            w["eq44_holds"],
            w["inside_residual_set"],
        )
        for w in m.get("l2_gain") or ()
    )
    e = m.get("max_abs_e_joint")
    return AttenuationPoint(config, rho, r, step, "ok", windows, None if e is None else tuple(e))


def run_study(
    configs: tuple[str, ...],
    rhos: tuple[float, ...],
    duration: float,
    db: str | Path,
    *,
    backend: Backend = Backend.FAST,
    base_step: float = DEFAULT_STEP,
    scheduler: str | None = None,
    workers: int = 2,
    timeout: float = 5.0,
    announce=None,
) -> list[AttenuationPoint]:
    """Every (configuration, rho) point, run by the engine into the store ``db`` (points
    already stored are read, not run again), in the order configuration, then rho, on
    ``scheduler`` (waiting ``timeout`` [s] for it) or a LocalCluster of ``workers``."""
    import dataclasses

    from modarm.benchmark.engine import engine_session
    from modarm.benchmark.prepare import prepare_suite

    prepared = {
        rho: prepare_suite(attenuation_suite(tuple(configs), rho, duration, backend, base_step))
        for rho in rhos
    }
    # one engine call for every rho: the suites differ only in their controller and step
    # (the same name, assemblies and context), so their cells run side by side
    first = next(iter(prepared.values()))
    union = dataclasses.replace(first, cells=tuple(c for p in prepared.values() for c in p.cells))
    with engine_session(db, scheduler, workers=workers, timeout=timeout) as session:
        _, rows = session.run(union)
    cells = {}
    for rho, prep in prepared.items():
        for c in prep.cells:
            p = cells[(c.assembly, rho)] = point_of(c.assembly, rho, rows.get(c.key))
            if announce is not None:
                announce(f"{c.assembly} rho = {rho:g}: {p.status} (h = {p.step:.3g} s)")
    return [cells[(c, rho)] for c in configs for rho in rhos]


def scaling_exponent(rhos: list[float], gains: list[float]) -> float | None:
    """Least-squares slope a of log gain = a log rho + b (None with fewer than 2 points)."""
    ok = [(r, g) for r, g in zip(rhos, gains, strict=True) if g is not None and g > 0.0]
    if len(ok) < 2:
        return None
    x, y = np.log([r for r, _ in ok]), np.log([g for _, g in ok])
    return float(np.polyfit(x, y, 1)[0])


def summary(points: list[AttenuationPoint]) -> dict:
    """attenuation.json: the points, and per configuration and window the scaling exponent
    and whether every measured gain is below its rho."""
    out: dict = {"points": [p.to_dict() for p in points], "configs": {}}
    for config in sorted({p.config for p in points}):
        pts = [p for p in points if p.config == config and p.status == "ok"]
        starts = sorted({w.t0 for p in pts for w in p.windows})
        out["configs"][config] = {
            f"{t0:g}": {
                "exponent": scaling_exponent([p.rho for p in pts], [p.gain(t0) for p in pts]),
                "gain_below_rho": all(p.gain(t0) is not None and p.gain(t0) < p.rho for p in pts),
            }
            for t0 in starts
        }
    return out


def _sig(v: float | None, digits: int = 2) -> str:
    return "-" if v is None else f"{v:.{digits}g}"


def table_markdown(points: list[AttenuationPoint]) -> str:
    """One row per configuration and rho: gain, |e|_Q and |w| on each window (the
    benchmark's Markdown table, :func:`modarm.benchmark.table.markdown_table`).

    Units: |e|_Q = sqrt(int e^T Q e dt) [rad s^0.5] (e_i = [e_i, ed_i], Q unitless as in the
    paper, so the rad/s part is counted as rad), |w| = sqrt(int |w|^2 dt) [rad s^-1.5] (w
    of eq. 5 in rad/s^2), so the gain is in s^2 and rho, which the paper compares it to,
    carries the same unit."""
    from modarm.benchmark.table import Table, markdown_table

    starts = sorted({w.t0 for p in points for w in p.windows})
    head = ["config", "rho", "r", "h [s]"]
    for t0 in starts:
        head += [
            f"gain [{t0:g}, T] [s^2]",
            f"gain / rho [{t0:g}, T] [s^2]",
            f"norm e_Q [{t0:g}, T] [rad s^0.5]",
            f"norm w [{t0:g}, T] [rad s^-1.5]",
        ]
    head += ["max abs e [5, T] [rad]", "status"]
    rows = []
    for p in points:
        cells = [p.config, f"{p.rho:g}", f"{p.r:g}", f"{p.step:.3g}"]
        for t0 in starts:
            w = next((w for w in p.windows if abs(w.t0 - t0) < 1e-9), None)
            cells += (
                ["-"] * 4
                if w is None
                else [_sig(w.gain), _sig(w.gain / p.rho), _sig(w.e_norm), _sig(w.w_norm)]
            )
        cells += [" / ".join(_sig(v) for v in p.max_abs_e) if p.max_abs_e else "-", p.status]
        rows.append(tuple(cells))
    return markdown_table(Table(tuple(head), tuple(rows), "l" + "r" * (len(head) - 2) + "l"))


def write_study(points: list[AttenuationPoint], out: str | Path) -> dict:
    """attenuation.json, attenuation.md and fig_attenuation.png in ``out``; returns the json."""
    from modarm.results import plots

    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    data = summary(points)
    from modarm.util.atomic import write_atomic

    write_atomic(d / "attenuation.json", json.dumps(data, indent=2))
    write_atomic(d / "attenuation.md", table_markdown(points))
    plots.plot_attenuation(data, d / "fig_attenuation.png")
    return data
