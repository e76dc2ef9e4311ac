"""The robustness study: the same controllers under real drives and sensors.

``modarm study robustness`` (:mod:`modarm.commands.study`) calls :func:`run_study`
and :func:`write_study`. Cells:

1. **Profiles**: every assembly x controller under each named profile
   (:class:`~modarm.actuation.profile.ProfileName`).
2. **Control period**: T_s from 10 kHz down to 250 Hz, per controller until it fails,
   with a zero-order hold only and then with a one-period computation delay (exact
   sensors, no limits: the sampling alone).
3. **Noise**: noise on q of growing standard deviation at 10 kHz, qd by differencing the
   noisy positions, per controller until it fails (:data:`SWEEP_PARTS`).

Controllers (:data:`CONTROLLERS`): the paper's controller with the paper's parameters,
the same with its named robust modification
(:meth:`~modarm.control.params.RobustModification.recommended`), PD with the fair
gains, and computed torque (fair gains) on a model whose every link mass (and
rotational inertia) is 20 % too large, so it is not trivially exact.

A cell *fails* when the run diverges or its max |e| after settling exceeds
:data:`FAIL_ERROR`.
"""

from __future__ import annotations

import enum
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from modarm.actuation.joints import joint_actuators
from modarm.actuation.profile import ActuatorProfile, ProfileName, get_profile
from modarm.studies.metrics import robustness_metrics

FAIL_ERROR = 0.1
"""A run whose max |e| after settling exceeds this [rad] has failed."""

PERIODS = (1e-4, 2e-4, 2.5e-4, 5e-4, 1e-3, 2e-3, 4e-3)
"""Control periods of the sweep [s]: 10, 5, 4, 2, 1, 0.5, 0.25 kHz."""

NOISES = (1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2)
"""Standard deviations of the noise on q in the sweep [rad]."""


class StudyController(enum.Enum):
    """The controllers of the study (see the module docstring)."""

    FUZZY = "fuzzy"
    FUZZY_ROBUST = "fuzzy_robust"
    PD_FAIR = "pd_fair"
    CT_MASS_ERROR = "ct_fair_mass+20%"


CONTROLLERS = tuple(StudyController)
"""The built-in controllers of the study, in table order."""


@dataclass(frozen=True)
class UserController:
    """A controller by name in the study: an installed plugin, ``FILE.py:Class``,
    ``module:Class`` or a built-in (:mod:`modarm.control.registry`), with keyword
    parameters of its constructor ((name, value) pairs). ``value`` is its label in the
    tables (the name, and the parameters when given)."""

    spec: str
    params: tuple = ()

    @property
    def value(self) -> str:
        from modarm.sim.experiments import ControllerChoice

        return ControllerChoice(self.spec, None, tuple(self.params)).label


def study_controllers(size: StudySize) -> tuple:
    """The study's controllers: :data:`CONTROLLERS`, then ``size.controllers``."""
    return (*CONTROLLERS, *size.controllers)


MASS_ERROR = 1.2
"""Computed torque's model: every link mass and rotational inertia x 1.2."""


@dataclass(frozen=True)
class StudySize:
    """How big the study is.

    Args:
        duration: simulated time per run [s]. settle: error figures use t >= settle [s].
        assemblies: assembly names (files under ``assemblies/``, or found by pattern).
        sweep_assemblies: the assemblies of the period and noise sweeps.
        profiles: the profiles of part 1.
        modules: module folders searched first when an assembly is built (``--modules``,
            :mod:`modarm.modules.search_path`).
        controllers: more controllers, each a :class:`UserController` (``--controller``).

    The step and the integrator of every run are planned per assembly, controller and
    control period (:func:`modarm.sim.step_plan.plan_actuated`), not fixed: the paper's
    5e-5 s is beyond RK4's stability bound on light links (the HEBI kit's X5 wrist).
    """

    duration: float = 5.0
    settle: float = 3.0
    assemblies: tuple[str, ...] = ()
    sweep_assemblies: tuple[str, ...] = ("paper_a",)
    profiles: tuple[ProfileName, ...] = tuple(ProfileName)
    periods: tuple[float, ...] = PERIODS
    noises: tuple[float, ...] = NOISES
    seed: int = 0
    modules: tuple[str, ...] = ()
    controllers: tuple = ()


def default_assemblies() -> tuple[str, ...]:
    """paper_a, paper_b, one HEBI kit and one IMPROV assembly when they are there.

    A missing HEBI kit is stood in for by the shipped ``arm4``, a missing IMPROV
    assembly by ``arm6_anthropomorphic``.
    """
    from modarm.util.paths import ASSEMBLIES_DIR

    root = Path(ASSEMBLIES_DIR)
    from modarm.sim.experiments import PAPER_CONFIGS

    names = list(PAPER_CONFIGS)
    for patterns, stand_in in (
        (("hebi*.yaml", "**/hebi*.yaml"), "arm4"),
        (("improv*.yaml", "**/improv*.yaml"), "arm6_anthropomorphic"),
    ):
        found = sorted(p for pat in patterns for p in root.glob(pat))
        names.append(str(found[0].relative_to(root).with_suffix("")) if found else stand_in)
    return tuple(dict.fromkeys(names))


@dataclass
class Cell:
    """One run of the study: what ran and its figures (JSON-ready)."""

    part: str
    assembly: str
    controller: str
    profile: str
    control_period: float | None
    q_noise: float
    step: float
    integrator: str
    diverged: bool
    diverged_at: float | None
    failed: bool
    metrics: dict = field(default_factory=dict)
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def _case(name: str, modules: tuple[str, ...] = ()):
    """The default case of an assembly: a shipped name (``paper_a``, ``hebi/x`` under
    ``assemblies/``) or an assembly file, built with the ``modules`` folders first."""
    from modarm.assembly.robot import load_robot
    from modarm.sim.experiments import PAPER_CONFIGS, default_case, paper_case
    from modarm.util.paths import ASSEMBLIES_DIR

    if name in PAPER_CONFIGS:
        return paper_case(name)
    shipped = Path(ASSEMBLIES_DIR) / f"{name}.yaml"
    path = shipped if shipped.is_file() or not Path(name).is_file() else Path(name)
    return default_case(load_robot(path, modules=modules), name=name)


def controller_options(kind: StudyController | UserController) -> dict:
    """The :class:`~modarm.sim.composition.RunOptions` fields of the study's controller
    ``kind``: each one a controller of :func:`~modarm.sim.experiments.make_controller`
    with the paper's parameters (the same on every assembly): the fuzzy controller, with
    its robust modification, PD with the fair gains, computed torque with the fair gains on
    a model whose masses are :data:`MASS_ERROR` times too large (``mass_scale``), or a
    user's controller by name.

    Raises:
        ActuationConfigError: a kind that is neither (nothing falls back to another law).
    """
    from modarm.control import ControllerKind, GainSet
    from modarm.sim.experiments import controller_kind

    if kind is StudyController.FUZZY:
        return {}
    if kind is StudyController.FUZZY_ROBUST:
        return {"robust": True}
    if kind is StudyController.PD_FAIR:
        return {"controller": ControllerKind.PD, "gains": GainSet.FAIR}
    if kind is StudyController.CT_MASS_ERROR:
        own = (("mass_scale", MASS_ERROR), ("label", kind.value))
        return {"controller": ControllerKind.CT, "gains": GainSet.FAIR, "controller_params": own}
    if isinstance(kind, UserController):
        return {"controller": controller_kind(kind.spec), "controller_params": tuple(kind.params)}
    from modarm.actuation.errors import ActuationConfigError

    raise ActuationConfigError(
        "controller", kind, ", ".join(k.value for k in StudyController) + " or a UserController"
    )


def run_options(
    kind: StudyController | UserController,
    profile: ActuatorProfile,
    duration: float,
    seed: int = 0,
):
    """The :class:`~modarm.sim.composition.RunOptions` of one run of the study: ``kind``
    (:func:`controller_options`) under ``profile`` for ``duration`` [s], compiled, every
    step recorded, the step planned from the stability estimate and the profile's period."""
    from modarm.sim.composition import RunOptions

    return RunOptions(
        **controller_options(kind),
        duration=duration,
        record_rate=None,
        seed=seed,
        profile=profile,
        progress=False,
    )


def build(kind: StudyController | UserController, case):
    """The controller ``kind`` for ``case`` (:func:`controller_options`).

    Raises:
        ActuationConfigError: a kind that is neither (nothing falls back to another law).
    """
    from modarm.sim.composition import RunOptions
    from modarm.sim.experiments import build_controller

    options = RunOptions(**controller_options(kind))
    return build_controller(options.choice, case, options.params())


def run_metrics(case, res, settle: float) -> dict:
    """The figures of a run ``res`` of ``case`` after ``settle`` [s]
    (:func:`~modarm.studies.metrics.robustness_metrics`; empty for fewer than 2 samples)."""
    if res is None or res.t.size <= 1:
        return {}
    limit = joint_actuators(case.robot.plant).effort_limit
    return robustness_metrics(res.t, res.q - res.y, res.tau_cmd, res.tau, res.qd, limit, settle)


def run_cell(
    part: str,
    case,
    kind: StudyController | UserController,
    profile: ActuatorProfile,
    size: StudySize,
    *,
    keep: bool = False,
    plans: dict | None = None,
) -> tuple[Cell, object | None]:
    """Run one cell (:func:`~modarm.sim.composition.compose_run` of :func:`run_options`);
    returns it and (when ``keep``) the result for figures.

    ``plans``: a cache of step plans by (assembly, controller, control period) (the plan
    depends on nothing else of the profile).
    """
    from modarm.sim.composition import compose_run
    from modarm.sim.step_plan import profile_period

    key = (case.name, kind, profile_period(profile))
    plans = {} if plans is None else plans
    options = run_options(kind, profile, size.duration, size.seed)
    composed = compose_run(case.robot, options, case=case, plan=plans.get(key))
    plans[key] = plan = composed.plan
    start = time.perf_counter()
    res, err = composed.run()
    wall = time.perf_counter() - start
    metrics = run_metrics(case, res, size.settle)
    diverged = err is not None
    t_div = float(res.t[-1]) if (diverged and res is not None and res.t.size) else None
    big = metrics.get("max_abs_e")
    failed = diverged or big is None or big > FAIL_ERROR
    cell = Cell(
        part,
        case.name,
        kind.value,
        profile.name.value,
        profile.control_period,
        profile.q_noise,
        plan.step,
        plan.integrator.value,
        diverged,
        t_div,
        failed,
        metrics,
        wall,
    )
    return cell, (res if keep else None)


@dataclass
class StudyResult:
    """All cells, the size they were run at, and the runs kept for the figures."""

    size: StudySize
    cells: list[Cell]
    kept: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        sz = {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.size.__dict__.items()}
        sz["profiles"] = [p.value for p in self.size.profiles]
        sz["controllers"] = [
            {"spec": c.spec, "params": [list(kv) for kv in c.params], "label": c.value}
            for c in self.size.controllers
        ]
        return {
            "size": sz,
            "fail_error": FAIL_ERROR,
            "cells": [c.to_dict() for c in self.cells],
        }


NOISE_PERIOD = 1e-4
"""Control period of the noise sweep [s] (10 kHz: sampling alone does not break anyone)."""

SWEEP_PARTS = {
    "period": "control period, zero-order hold only (exact sensors, no limits)",
    "period_delay": "control period, hold and one-period computation delay",
    "noise": "noise on q at 10 kHz, qd by differencing (0.5 ms filter), no delay",
}


def sweep_profile(part: str, value: float) -> ActuatorProfile:
    """The profile of a sweep cell (:data:`SWEEP_PARTS`): what varies is ``value``."""
    from modarm.actuation.profile import VelocityEstimate

    if part == "period":
        return get_profile(ProfileName.IDEAL, control_period=value)
    if part == "period_delay":
        return get_profile(ProfileName.IDEAL, control_period=value, computation_delay=True)
    return get_profile(
        ProfileName.IDEAL,
        control_period=NOISE_PERIOD,
        q_noise=value,
        velocity=VelocityEstimate.DIFFERENCE,
        velocity_filter=5e-4,
    )


def run_study(size: StudySize, report: Callable[[Cell], None] | None = None) -> StudyResult:
    """Run the three parts of the study (see the module docstring)."""
    names = size.assemblies or default_assemblies()
    if not size.assemblies:
        size = replace(size, assemblies=names)
    cells: list[Cell] = []
    kept: dict = {}
    plans: dict = {}

    def add(cell: Cell, res) -> None:
        cells.append(cell)
        if report is not None:
            report(cell)

    cases = {name: _case(name, size.modules) for name in names}
    for name, case in cases.items():
        for kind in study_controllers(size):
            for prof in size.profiles:
                keep = name == "paper_a" and prof in (ProfileName.IDEAL, ProfileName.HEBI)
                cell, res = run_cell(
                    "profiles", case, kind, get_profile(prof), size, keep=keep, plans=plans
                )
                if keep and res is not None:
                    kept[(kind.value, prof.value)] = res
                add(cell, res)
    for name in size.sweep_assemblies:
        case = cases.get(name) or _case(name, size.modules)
        for kind in study_controllers(size):
            for part, values in (
                ("period", size.periods),
                ("period_delay", size.periods),
                ("noise", size.noises),
            ):
                for v in values:
                    cell, _ = run_cell(part, case, kind, sweep_profile(part, v), size, plans=plans)
                    add(cell, None)
                    if cell.failed:
                        break
    return StudyResult(size, cells, kept)


# --- outputs ----------------------------------------------------------------------------------


def _fmt(x, digits: int = 3) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        if x == 0.0:
            return "0"
        return f"{x:.{digits}g}"
    return str(x)


def profile_table(result: StudyResult) -> str:
    """Markdown table of part 1 (profiles)."""
    head = (
        "| assembly | controller | profile | max abs e [rad] | RMS e [rad] | saturated | "
        "TV tau [N.m/s] | energy [J] | diverged | step [s], integrator |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for c in result.cells:
        if c.part != "profiles":
            continue
        m = c.metrics
        div = f"at {c.diverged_at:.3g} s" if c.diverged else "no"
        rows.append(
            f"| {c.assembly} | {c.controller} | {c.profile} | {_fmt(m.get('max_abs_e'))} | "
            f"{_fmt(m.get('rms_e'))} | {_fmt(m.get('saturated'), 2)} | "
            f"{_fmt(m.get('tv_per_s'))} | {_fmt(m.get('energy'))} | {div} | "
            f"{c.step:.3g} {c.integrator} |"
        )
    return head + "\n".join(rows) + "\n"


def sweep_table(result: StudyResult, part: str) -> str:
    """Markdown table of a sweep: max |e| per value; 'div' / 'fail' where it failed."""
    cells = [c for c in result.cells if c.part == part]
    if not cells:
        return ""
    noise = part == "noise"
    key = "q_noise" if noise else "control_period"
    values = result.size.noises if noise else result.size.periods
    label = "noise std [rad]" if noise else "T_s [s]"
    head = f"| assembly | controller: max abs e [rad] at {label} = | "  # the cells' unit
    out = head + " | ".join(f"{v:g}" for v in values) + " |\n"
    out += "|---|---|" + "---|" * len(values) + "\n"
    groups: dict = {}
    for c in cells:
        groups.setdefault((c.assembly, c.controller), {})[getattr(c, key)] = c
    for (asm, ctrl), by in groups.items():
        row = []
        for v in values:
            c = by.get(v)
            if c is None:
                row.append("")
            elif c.diverged:
                row.append(f"div {c.diverged_at:.2g} s")
            elif c.failed:
                row.append(f"fail {_fmt(c.metrics.get('max_abs_e'), 2)}")
            else:
                row.append(_fmt(c.metrics.get("max_abs_e"), 2))
        out += f"| {asm} | {ctrl} | " + " | ".join(row) + " |\n"
    return out


def study_markdown(result: StudyResult) -> str:
    """The whole study as Markdown (profiles table, then one table per sweep)."""
    text = (
        "# Robustness study\n\n"
        f"Runs of {result.size.duration:g} s; error figures after {result.size.settle:g} s; "
        f"failure = divergence or max |e| > {FAIL_ERROR:g} rad. Sweeps stop at the first "
        "failure.\n\n## Profiles\n\n" + profile_table(result)
    )
    for part, what in SWEEP_PARTS.items():
        table = sweep_table(result, part)
        if table:
            text += f"\n## Sweep: {what}\n\n" + table
    return text


def write_study(result: StudyResult, out_dir: str | Path) -> list[Path]:
    """Write ``robustness.md`` (tables), ``robustness.json`` and the figures (PNG).

    Every file is written to a temporary name and renamed into place.
    """
    from modarm.util.atomic import write_atomic
    from modarm.util.jsontext import json_default

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    text = study_markdown(result)
    md, js = out / "robustness.md", out / "robustness.json"
    write_atomic(md, text)
    write_atomic(js, json.dumps(result.to_dict(), indent=1, default=json_default))
    return [md, js, *_figures(result, out)]


def _figures(result: StudyResult, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from modarm.util.atomic import write_figure

    paths = []
    for part, key, xlabel in (
        ("period", "control_period", "control period T_s [s], hold only"),
        ("period_delay", "control_period", "control period T_s [s], hold + one-period delay"),
        ("noise", "q_noise", "noise std on q [rad] (10 kHz, differenced qd)"),
    ):
        cells = [c for c in result.cells if c.part == part]
        if not cells:
            continue
        fig, ax = plt.subplots(figsize=(6, 4))
        for asm, ctrl in dict.fromkeys((c.assembly, c.controller) for c in cells):
            sel = [c for c in cells if c.assembly == asm and c.controller == ctrl]
            x = [getattr(c, key) for c in sel]
            y = [
                (c.metrics.get("max_abs_e") or math.nan) if not c.diverged else math.nan
                for c in sel
            ]
            (line,) = ax.plot(x, y, "o-", label=f"{asm} {ctrl}")
            for c in sel:
                if c.failed:
                    ax.axvline(getattr(c, key), color=line.get_color(), ls=":", lw=1)
        ax.axhline(FAIL_ERROR, color="k", lw=0.8, ls="--")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("max |e| after settling [rad] (dotted: fails)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        p = out / f"robustness_{part}.png"
        write_figure(p, fig)
        plt.close(fig)
        paths.append(p)
    if result.kept:
        fig, axes = plt.subplots(
            len(result.kept), 1, figsize=(7, 1.8 * len(result.kept)), sharex=True
        )
        axes = np.atleast_1d(axes)
        for ax, ((ctrl, prof), res) in zip(axes, sorted(result.kept.items()), strict=True):
            ax.plot(res.t, res.tau_cmd[:, -1], lw=0.6, label="tau_cmd (last joint)")
            ax.plot(res.t, res.tau[:, -1], lw=0.6, label="tau applied")
            ax.set_title(f"paper_a {ctrl} {prof}", fontsize=8)
            ax.set_ylabel("[N.m]")
        axes[0].legend(fontsize=7)
        axes[-1].set_xlabel("t [s]")
        fig.tight_layout()
        p = out / "robustness_torque.png"
        write_figure(p, fig)
        plt.close(fig)
        paths.append(p)
    return paths
