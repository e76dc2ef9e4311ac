"""The robustness study: the same controllers under real drives and sensors.

``modarm study robustness`` (:mod:`modarm.commands.study`) calls :func:`run_study` and
:func:`~modarm.studies.robustness_report.write_study`. The study is two suites of the
benchmark engine (:mod:`modarm.benchmark`), built in code from a :class:`StudySize`
(:func:`profiles_suite`, :func:`sweeps_suite`), run on Dask into one results store
(resumable: a cell already stored is not run again) and measured by the engine's full-rate
metrics (:mod:`modarm.benchmark.metrics`). Parts:

1. **Profiles**: every assembly x controller under each named profile
   (:class:`~modarm.actuation.profile.ProfileName`).
2. **Control period**: T_s from 10 kHz down to 250 Hz, per controller until it fails,
   with a zero-order hold only and then with a one-period computation delay (exact
   sensors, no limits: the sampling alone).
3. **Noise**: noise on q of growing standard deviation at 10 kHz, qd by differencing the
   noisy positions, per controller until it fails (:data:`SWEEP_PARTS`).

The sweeps run in rounds: round i runs the i-th value of every (assembly, controller,
part) that has not failed yet, so a sweep stops at its first failure.

Controllers (:data:`CONTROLLERS`): the paper's controller with the paper's parameters,
the same with its named robust modification
(:meth:`~modarm.control.params.RobustModification.recommended`), PD with the fair
gains, and computed torque (fair gains) on a model whose every link mass (and
rotational inertia) is 20 % too large, so it is not trivially exact.

A cell *fails* when the run diverges, its run raised, or its max |e| after settling
exceeds :data:`FAIL_ERROR`.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from modarm.actuation.profile import ProfileName, VelocityEstimate
from modarm.benchmark.suite import (
    AssemblyEntry,
    ControllerEntry,
    ProfileEntry,
    Suite,
    SuiteOptions,
    TaskEntry,
)

FAIL_ERROR = 0.1
"""A run whose max |e| after settling exceeds this [rad] has failed."""

PERIODS = (1e-4, 2e-4, 2.5e-4, 5e-4, 1e-3, 2e-3, 4e-3)
"""Control periods of the sweep [s]: 10, 5, 4, 2, 1, 0.5, 0.25 kHz."""

NOISES = (1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2)
"""Standard deviations of the noise on q in the sweep [rad]."""

NOISE_PERIOD = 1e-4
"""Control period of the noise sweep [s] (10 kHz: sampling alone does not break anyone)."""

NOISE_VELOCITY_FILTER = 5e-4
"""Time constant of the differenced velocity's filter in the noise sweep [s]."""

SWEEP_PARTS = {
    "period": "control period, zero-order hold only (exact sensors, no limits)",
    "period_delay": "control period, hold and one-period computation delay",
    "noise": "noise on q at 10 kHz, qd by differencing (0.5 ms filter), no delay",
}
"""The sweeps, by part name."""

PROFILES_PART = "profiles"
"""The part of the named profiles."""


class StudyController(enum.Enum):
    """The controllers of the study (see the module docstring)."""

    FUZZY = "fuzzy"
    FUZZY_ROBUST = "fuzzy_robust"
    PD_FAIR = "pd_fair"
    CT_MASS_ERROR = "ct_fair_mass+20%"


CONTROLLERS = tuple(StudyController)
"""The built-in controllers of the study, in table order."""

MASS_ERROR = 1.2
"""Computed torque's model: every link mass and rotational inertia x 1.2."""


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


@dataclass(frozen=True)
class StudySize:
    """How big the study is.

    Args:
        duration: simulated time per run [s]. settle: error figures use t >= settle [s].
        assemblies: assembly names (files under ``assemblies/``, or found by pattern).
        sweep_assemblies: the assemblies of the period and noise sweeps.
        profiles: the profiles of part 1.
        periods: the control periods of the period sweeps [s].
        noises: the standard deviations of the noise sweep [rad].
        seed: the sensor noise seed.
        modules: module folders searched first when an assembly is built (``--modules``,
            :mod:`modarm.modules.search_path`).
        controllers: more controllers, each a :class:`UserController` (``--controller``).

    The step and the integrator of every run are planned per run by the engine (the step
    planner of :func:`modarm.sim.step_plan.plan_actuated`), not fixed: the paper's 5e-5 s
    is beyond RK4's stability bound on light links (the HEBI kit's X5 wrist).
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

    def to_dict(self) -> dict:
        """JSON-ready: tuples as lists, profiles by name, controllers as spec, params,
        label."""
        out = {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}
        out["profiles"] = [p.value for p in self.profiles]
        out["controllers"] = [
            {"spec": c.spec, "params": [list(kv) for kv in c.params], "label": c.value}
            for c in self.controllers
        ]
        return out


def study_controllers(size: StudySize) -> tuple:
    """The study's controllers: :data:`CONTROLLERS`, then ``size.controllers``."""
    return (*CONTROLLERS, *size.controllers)


def default_assemblies() -> tuple[str, ...]:
    """paper_a, paper_b, one HEBI kit and one IMPROV assembly when they are there.

    A missing HEBI kit is stood in for by the shipped ``arm4``, a missing IMPROV
    assembly by ``arm6_anthropomorphic``.
    """
    from modarm.sim.experiments import PAPER_CONFIGS
    from modarm.util.paths import ASSEMBLIES_DIR

    root = Path(ASSEMBLIES_DIR)
    names = list(PAPER_CONFIGS)
    for patterns, stand_in in (
        (("hebi*.yaml", "**/hebi*.yaml"), "arm4"),
        (("improv*.yaml", "**/improv*.yaml"), "arm6_anthropomorphic"),
    ):
        found = sorted(p for pat in patterns for p in root.glob(pat))
        names.append(str(found[0].relative_to(root).with_suffix("")) if found else stand_in)
    return tuple(dict.fromkeys(names))


# --- the study as suites of the benchmark engine ----------------------------------------------


def controller_entry(kind: StudyController | UserController, key: str) -> ControllerEntry:
    """The suite entry of the study's controller ``kind``, named ``kind.value``: the fuzzy
    controller with the paper's parameters, with its robust modification, PD with the fair
    gains, computed torque with the fair gains on a model whose masses are
    :data:`MASS_ERROR` times too large (``mass_scale``), or a user's controller by name (a
    built-in baseline by name keeps ``modarm simulate``'s paper gains; a relative
    ``FILE.py`` is taken from the current folder).

    Raises:
        ActuationConfigError: a kind that is neither (nothing falls back to another law).
    """
    if kind is StudyController.FUZZY:
        return ControllerEntry(kind.value, "fuzzy", key)
    if kind is StudyController.FUZZY_ROBUST:
        return ControllerEntry(kind.value, "fuzzy", key, params=(("robust", True),))
    if kind is StudyController.PD_FAIR:
        return ControllerEntry(kind.value, "pd", key, gains="fair")
    if kind is StudyController.CT_MASS_ERROR:
        return ControllerEntry(
            kind.value, "ct", key, gains="fair", params=(("mass_scale", MASS_ERROR),)
        )
    if isinstance(kind, UserController):
        from modarm.control import ControllerKind

        spec = kind.spec
        path, sep, attr = spec.rpartition(":")
        if sep and path.endswith(".py"):
            spec = f"{Path(path).resolve()}:{attr}"
        baseline = spec in {k.value for k in ControllerKind} - {ControllerKind.FUZZY.value}
        gains = "paper" if baseline else None
        return ControllerEntry(kind.value, spec, key, gains=gains, params=tuple(kind.params))
    from modarm.actuation.errors import ActuationConfigError

    raise ActuationConfigError(
        "controller", kind, ", ".join(k.value for k in StudyController) + " or a UserController"
    )


def sweep_profile_entry(part: str, value: float, key: str) -> ProfileEntry:
    """The profile of a sweep cell (:data:`SWEEP_PARTS`), named ``PART=VALUE``: the ideal
    profile with the control period ``value`` (and the delay), or at :data:`NOISE_PERIOD`
    with noise of standard deviation ``value`` on q and differenced velocities."""
    name = f"{part}={value!r}"
    if part == "period":
        return ProfileEntry(name, "ideal", key, (("control_period", value),))
    if part == "period_delay":
        over = (("control_period", value), ("computation_delay", True))
        return ProfileEntry(name, "ideal", key, over)
    over = (
        ("control_period", NOISE_PERIOD),
        ("q_noise", value),
        ("velocity", VelocityEstimate.DIFFERENCE),
        ("velocity_filter", NOISE_VELOCITY_FILTER),
    )
    return ProfileEntry(name, "ideal", key, over)


def sweep_values(size: StudySize, part: str) -> tuple[float, ...]:
    """The values of sweep ``part``: the periods or the noises (each once, in order)."""
    return tuple(dict.fromkeys(size.noises if part == "noise" else size.periods))


def _suite(size: StudySize, name: str, assemblies, profiles: tuple[ProfileEntry, ...]) -> Suite:
    ctrls = tuple(
        controller_entry(k, f"controllers[{i}]") for i, k in enumerate(study_controllers(size))
    )
    return Suite(
        name=name,
        assemblies=tuple(AssemblyEntry(a, f"assemblies[{i}]") for i, a in enumerate(assemblies)),
        controllers=ctrls,
        profiles=profiles,
        tasks=(TaskEntry("default", "tasks[0]"),),
        duration=size.duration,
        settle=size.settle,
        description="the robustness study (modarm study robustness)",
        modules=tuple(str(Path(m).resolve()) for m in size.modules),
        options=SuiteOptions(seed=size.seed),
    )


def profiles_suite(size: StudySize) -> Suite:
    """Part 1 as a suite: ``size.assemblies`` x the controllers x ``size.profiles`` on the
    default task (the paper's reference on the paper assemblies)."""
    profiles = tuple(
        ProfileEntry(p.value, p.value, f"profiles[{i}]") for i, p in enumerate(size.profiles)
    )
    return _suite(size, "robustness-profiles", size.assemblies, profiles)


def sweeps_suite(size: StudySize) -> Suite:
    """The sweeps as one suite: ``size.sweep_assemblies`` x the controllers x every sweep
    profile (:func:`sweep_profile_entry`); :func:`run_study` runs it in rounds."""
    entries = [
        (part, v) for part in SWEEP_PARTS for v in sweep_values(size, part)
    ]  # part by part, values in order
    profiles = tuple(
        sweep_profile_entry(part, v, f"profiles[{i}]") for i, (part, v) in enumerate(entries)
    )
    return _suite(size, "robustness-sweeps", size.sweep_assemblies, profiles)


def sweep_part(profile_name: str) -> tuple[str, float]:
    """(part, value) of a sweep profile's name (``period_delay=0.0001``)."""
    part, _, value = profile_name.partition("=")
    return part, float(value)


@dataclass(frozen=True)
class StudyCell:
    """One cell of the study: its part, the engine's cell and its stored row.

    Attributes:
        part: ``profiles`` or a sweep (:data:`SWEEP_PARTS`).
        cell: the :class:`~modarm.benchmark.cells.Cell` (its options are the run's).
        row: the store's :class:`~modarm.benchmark.store.RunRow` (None: not run).
    """

    part: str
    cell: object
    row: object = None

    @property
    def assembly(self) -> str:
        return self.cell.assembly

    @property
    def controller(self) -> str:
        return self.cell.controller

    @property
    def profile(self) -> str:
        """The base profile's name (``ideal`` for every sweep cell)."""
        return self.cell.options.profile.name.value

    @property
    def control_period(self) -> float | None:
        """[s] (None: continuous)."""
        return self.cell.options.profile.control_period

    @property
    def q_noise(self) -> float:
        """[rad]"""
        return self.cell.options.profile.q_noise

    @property
    def status(self) -> str:
        return "missing" if self.row is None else self.row.status.value

    @property
    def metrics(self) -> dict:
        """The engine's metrics (:func:`~modarm.benchmark.metrics.cell_metrics`; empty when
        the run raised or did not run)."""
        return {} if self.row is None else (self.row.metrics or {})

    @property
    def step(self) -> float | None:
        """[s]"""
        return self.metrics.get("step")

    @property
    def integrator(self) -> str | None:
        return self.metrics.get("integrator")

    @property
    def diverged(self) -> bool:
        return bool(self.metrics.get("diverged"))

    @property
    def diverged_at(self) -> float | None:
        """[s]"""
        return self.metrics.get("diverged_at") if self.diverged else None

    @property
    def wall_s(self) -> float:
        """The run's wall time [s]."""
        return 0.0 if self.row is None else float(self.row.wall_time or 0.0)

    @property
    def failed(self) -> bool:
        """Diverged, raised, not run, or max |e| after settling > FAIL_ERROR."""
        big = self.metrics.get("max_abs_e")
        return self.status != "done" or self.diverged or big is None or big > FAIL_ERROR

    def to_dict(self) -> dict:
        return {
            "part": self.part,
            "assembly": self.assembly,
            "controller": self.controller,
            "profile": self.profile,
            "control_period": self.control_period,
            "q_noise": self.q_noise,
            "step": self.step,
            "integrator": self.integrator,
            "status": self.status,
            "error": None if self.row is None else self.row.error,
            "diverged": self.diverged,
            "diverged_at": self.diverged_at,
            "failed": self.failed,
            "key": self.cell.key,
            "metrics": self.metrics,
            "wall_s": self.wall_s,
        }


@dataclass
class StudyResult:
    """All cells (profiles part, then the sweeps), the size they were run at, the
    prepared suites and the store they are in."""

    size: StudySize
    cells: list[StudyCell]
    db: Path
    suites: tuple = field(default=(), repr=False)

    def to_dict(self) -> dict:
        return {
            "size": self.size.to_dict(),
            "fail_error": FAIL_ERROR,
            "db": str(self.db),
            "cells": [c.to_dict() for c in self.cells],
        }


def _profile_cells(prepared, rows: dict, size: StudySize) -> list[StudyCell]:
    """Part 1's cells in table order: assembly, controller, profile."""
    by = {(c.assembly, c.controller, c.profile): c for c in prepared.cells}
    return [
        StudyCell(
            PROFILES_PART,
            by[(a.name, k.value, p.value)],
            rows.get(by[(a.name, k.value, p.value)].key),
        )
        for a in prepared.assemblies.assemblies
        for k in study_controllers(size)
        for p in size.profiles
    ]


def run_study(
    size: StudySize,
    db: str | Path,
    report: Callable[[StudyCell], None] | None = None,
    *,
    scheduler: str | None = None,
    workers: int = 2,
    timeout: float = 5.0,
    retry_failed: bool = False,
) -> StudyResult:
    """Run the three parts of the study (see the module docstring) into the store ``db``.

    Args:
        db: the SQLite results store (cells already in it are read, not run again).
        report: called with each cell as its part or round is stored.
        scheduler: a Dask scheduler address (default: a LocalCluster of ``workers``);
            ``timeout`` [s]: how long to wait for it.
        retry_failed: run again the cells stored as failed (raised).

    Raises:
        SuiteError: a cell that cannot run (named, before any run of its suite).
    """
    from modarm.benchmark.engine import engine_session
    from modarm.benchmark.prepare import prepare_suite

    if not size.assemblies:
        size = replace(size, assemblies=default_assemblies())
    say = report or (lambda cell: None)
    main = prepare_suite(profiles_suite(size))
    has_sweeps = size.sweep_assemblies and (size.periods or size.noises)
    sweeps = prepare_suite(sweeps_suite(size)) if has_sweeps else None
    db = Path(db)
    with engine_session(db, scheduler, workers=workers, timeout=timeout) as session:
        _, rows = session.run(main, retry_failed=retry_failed)
        cells = _profile_cells(main, rows, size)
        for c in cells:
            say(c)
        if sweeps is not None:
            cells += _run_sweeps(sweeps, session, say, retry_failed)
    return StudyResult(size, cells, db, (main, sweeps) if sweeps else (main,))


def _run_sweeps(prepared, session, say, retry_failed: bool) -> list[StudyCell]:
    """The sweep rounds (module docstring) on the engine ``session``, cells in table order:
    assembly, controller, part, value."""
    chains: dict = {}
    for c in prepared.cells:  # in suite order: profiles (parts, values) are in order
        chains.setdefault((c.assembly, c.controller, sweep_part(c.profile)[0]), []).append(c)
    done: dict = {k: [] for k in chains}
    alive = set(chains)
    for i in range(max((len(v) for v in chains.values()), default=0)):
        todo = {k: v[i] for k, v in chains.items() if k in alive and i < len(v)}
        if not todo:
            break
        round_ = replace(prepared, cells=tuple(todo.values()))
        _, rows = session.run(round_, retry_failed=retry_failed)
        for k, c in todo.items():
            sc = StudyCell(k[2], c, rows.get(c.key))
            done[k].append(sc)
            say(sc)
            if sc.failed:
                alive.discard(k)
    order = {a.name: i for i, a in enumerate(prepared.assemblies.assemblies)}
    ctrls = {c.name: i for i, c in enumerate(prepared.controllers)}
    parts = {p: i for i, p in enumerate(SWEEP_PARTS)}
    keys = sorted(done, key=lambda k: (order[k[0]], ctrls[k[1]], parts[k[2]]))
    return [sc for k in keys for sc in done[k]]
