"""The cells of a suite: assemblies x tasks x profiles x controllers, one run each.

A :class:`Cell` is one ``modarm simulate`` run: a robot (by its name in the suite) and the
complete :class:`~modarm.sim.composition.RunOptions` of the run, composed by
:func:`~modarm.sim.composition.compose_run` exactly as the command line composes it
(:meth:`Cell.command` is that command line).

Identity. A cell's *key* is the SHA-256 of the robot's identity (its URDF and joint
names, :func:`~modarm.benchmark.assemblies.robot_identity`) and of the canonical JSON of
everything else that changes its numbers (:func:`run_identity`: controller and
parameters, profile, task, duration, settling time, step options, seed, backend, and
:data:`METRICS_VERSION`); the suite's name and the report's labels are not part of it,
so the same run in two suites is one row of a store, and a resumed suite runs only the
cells its store lacks. Cells that differ only in what the step planner does not read
share a *plan key* (:attr:`Cell.plan_key`) and are planned once.
"""

from __future__ import annotations

import dataclasses
import enum
import fnmatch
import hashlib
import json
from dataclasses import dataclass, field

from modarm.actuation.profile import ActuatorProfile, get_profile
from modarm.benchmark.assemblies import SuiteAssembly
from modarm.benchmark.controllers import SuiteController
from modarm.benchmark.suite import ProfileEntry, Suite, TaskEntry
from modarm.control.trajectories import ReferenceKind
from modarm.errors import ModarmError, SuiteError
from modarm.sim.composition import RunOptions

METRICS_VERSION = 2
"""Version of what a cell measures (:mod:`modarm.benchmark.metrics`); part of every key, so
a store never mixes cells measured by two definitions."""

NOT_IDENTITY = frozenset({"budget", "progress", "record_rate"})
"""RunOptions fields that do not change a run's numbers (the wall-time warning, the progress
bar, the record's rate: metrics are computed at every step)."""


@dataclass(frozen=True)
class SuiteProfile:
    """One actuator profile of the suite: its name and the profile."""

    name: str
    entry: ProfileEntry
    profile: object


@dataclass(frozen=True)
class SuiteTask:
    """One task of the suite: its name, entry and RunOptions fields."""

    name: str
    entry: TaskEntry
    options: tuple[tuple[str, object], ...]

    def applies_to(self, assembly: str) -> bool:
        pats = self.entry.assemblies
        return not pats or any(fnmatch.fnmatchcase(assembly, p) for p in pats)


@dataclass(frozen=True)
class Cell:
    """One run of a suite.

    Attributes:
        assembly, controller, profile, task: the names of its four coordinates.
        options: the run's complete options (``modarm simulate``'s).
        key: the run's identity (module docstring). plan_key: what its step plan depends on.
        identity: the canonical JSON the key hashes (besides the robot).
        measures: the suite's extra measures (:mod:`modarm.benchmark.measures`).
    """

    assembly: str
    controller: str
    profile: str
    task: str
    options: RunOptions = field(repr=False)
    key: str = field(default="", compare=False)
    plan_key: str = field(default="", compare=False, repr=False)
    identity: str = field(default="", compare=False, repr=False)
    event_specs: tuple[str, ...] = field(default=(), compare=False, repr=False)
    measures: tuple[str, ...] = field(default=(), compare=False, repr=False)

    @property
    def label(self) -> str:
        return f"{self.assembly} / {self.task} / {self.profile} / {self.controller}"

    def command(self, target: str) -> list[str]:
        """The ``modarm simulate`` arguments of this cell on robot argument ``target``
        (:func:`simulate_arguments`)."""
        return simulate_arguments(target, self.options, self.event_specs)


def _plain(value: object) -> object:
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, float | int | str | bool) or value is None:
        return value
    to_dict = getattr(value, "to_dict", None)
    if to_dict is not None:
        return _plain_dict(to_dict())
    raise TypeError(f"{type(value).__name__} has no canonical form")


def _plain_dict(d: dict) -> dict:
    return {str(k): _plain(v) for k, v in d.items()}


REFERENCE_FIELDS = frozenset({"reference_file", "task", "interpolation"})
"""RunOptions fields of a reference file or task: in the key only when one is given (the
keys of runs on a named reference stay as they were before these fields existed)."""


def run_identity(options: RunOptions) -> dict:
    """The fields of ``options`` that change a run's numbers, as plain JSON values."""
    out = {}
    own_reference = options.reference_file is not None or options.task is not None
    for f in dataclasses.fields(options):
        if f.name in NOT_IDENTITY or (f.name in REFERENCE_FIELDS and not own_reference):
            continue
        out[f.name] = _plain(getattr(options, f.name))
    out["metrics_version"] = METRICS_VERSION
    return out


def canonical(data: dict) -> str:
    """Sorted keys, no spaces: the text a key hashes."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)


def digest(*parts: str) -> str:
    """SHA-256 (hex) of the parts, NUL-separated."""
    h = hashlib.sha256()
    for i, p in enumerate(parts):
        if i:
            h.update(b"\0")
        h.update(p.encode())
    return h.hexdigest()


PLAN_FIELDS = (
    "controller",
    "gains",
    "duration",
    "step",
    "integrator",
    "trajectory",
    "q0",
    "mode",
    "control_period",
    "robust",
    "k",
    "rho",
)
"""RunOptions fields the step plan reads (with the profile's control period and lag): the
controller and its reference, the duration and the step options."""


def plan_identity(options: RunOptions) -> dict:
    """What the step plan of a run depends on (:data:`PLAN_FIELDS`, the profile's period)."""
    ident = run_identity(options)
    out = {k: ident[k] for k in PLAN_FIELDS if k in ident}
    for k in ("controller_params",):  # the plugin contract's parameters, when present
        if k in ident:
            out[k] = ident[k]
    prof = options.profile
    if prof is not None and not prof.is_ideal and prof.control_period is not None:
        out["profile_period"] = prof.control_period
    if prof is not None and prof.continuous_lag:
        out["profile_lag"] = True
    return out


def resolve_profiles(suite: Suite) -> tuple[SuiteProfile, ...]:
    """Every profile of ``suite`` (the named profile with its overrides).

    Raises:
        SuiteError: an unknown profile or field, or a value out of range.
    """
    problems, out = [], []
    for e in suite.profiles:
        try:
            out.append(SuiteProfile(e.name, e, get_profile(e.profile, **dict(e.overrides))))
        except ModarmError as err:
            problems.append(suite.error(e.key, str(err)))
    if problems:
        raise SuiteError.collect(problems, source=suite.source)
    return tuple(out)


def resolve_tasks(suite: Suite) -> tuple[SuiteTask, ...]:
    """Every task of ``suite``, its reference name and events parsed.

    Raises:
        SuiteError: an unknown reference, a malformed event, a reference file not found.
    """
    from modarm.tasks.events import parse_event

    problems, out = [], []
    names = [k.value for k in ReferenceKind]
    for e in suite.tasks:
        fields: dict = {}
        try:
            if e.reference is not None:
                if e.reference not in names:
                    raise suite.error(
                        f"{e.key}.reference" if e.name != e.reference else e.key,
                        f"unknown reference '{e.reference}'",
                        allowed=", ".join(["default", *names]),
                    )
                fields["trajectory"] = ReferenceKind(e.reference)
            if e.trajectory is not None or e.task is not None:
                what = "trajectory" if e.trajectory is not None else "task"
                raise suite.error(
                    f"{e.key}.{what}",
                    f"'{what}:' references are not runnable by the benchmark yet (they need "
                    "modarm simulate's reference-file and task-space cases in the run "
                    "composition)",
                    allowed="reference: default, paper_a, paper_b, quintic",
                )
            if e.q0 is not None:
                fields["q0"] = e.q0 if isinstance(e.q0, str) else tuple(e.q0)
            events = []
            for i, text in enumerate(e.events):
                try:
                    events.append(parse_event(text))
                except ModarmError as err:
                    raise suite.error(f"{e.key}.events[{i}]", str(err)) from None
            if events:
                fields["events"] = tuple(events)
            if e.allow_overload:
                fields["allow_overload"] = True
            out.append(SuiteTask(e.name, e, tuple(fields.items())))
        except SuiteError as err:
            problems.append(err)
    if problems:
        raise SuiteError.collect(problems, source=suite.source)
    return tuple(out)


def base_options(suite: Suite) -> dict:
    """The RunOptions fields every cell of ``suite`` shares."""
    from modarm.sim.config import Backend, Integrator

    opt = suite.options
    integrator = suite.member(Integrator, opt.integrator, "options.integrator", "integrator")
    backend = suite.member(Backend, opt.backend, "options.backend", "backend")
    return {
        "duration": suite.duration,
        "step": opt.step,
        "integrator": integrator,
        "seed": opt.seed,
        "backend": backend,
        "record_rate": opt.record_rate,
        "progress": False,
        "settle": suite.settle,
        "max_error": opt.max_error,
    }


def make_cell(
    assembly: SuiteAssembly,
    controller: SuiteController,
    profile: SuiteProfile,
    task: SuiteTask,
    base: dict,
    measures: tuple[str, ...] = (),
) -> Cell:
    """The cell of one combination, with its key and plan key (``measures``: the suite's,
    part of the key when there are any)."""
    fields = {**base, **dict(task.options), **dict(controller.options), "profile": profile.profile}
    options = RunOptions(**fields)
    extra = {"measures": list(measures)} if measures else {}
    ident = canonical(run_identity(options) | extra)
    robot = digest(assembly.identity)
    return Cell(
        assembly.name,
        controller.name,
        profile.name,
        task.name,
        options,
        key=digest(assembly.identity, ident, *([controller.source] if controller.source else [])),
        plan_key=digest(robot, canonical(plan_identity(options))),
        identity=ident,
        event_specs=task.entry.events,
        measures=tuple(measures),
    )


def expand_cells(
    suite: Suite,
    assemblies: tuple[SuiteAssembly, ...],
    controllers: tuple[SuiteController, ...],
    profiles: tuple[SuiteProfile, ...],
    tasks: tuple[SuiteTask, ...],
) -> list[Cell]:
    """Every cell, in report order: assembly, task, profile, controller (a controller only
    under the profiles its entry's ``profiles`` patterns name, all when it names none).

    Raises:
        SuiteError: a task whose ``assemblies`` patterns match no assembly, a controller
            whose ``profiles`` patterns match no profile.
    """
    base = base_options(suite)
    for t in tasks:
        if not any(t.applies_to(a.name) for a in assemblies):
            raise suite.error(
                f"{t.entry.key}.assemblies",
                f"task '{t.name}' applies to no assembly of the suite",
                allowed=", ".join(a.name for a in assemblies),
            )
    for c in controllers:
        if not any(runs_under(c, p) for p in profiles):
            raise suite.error(
                f"{c.entry.key}.profiles",
                f"controller '{c.name}' runs under no profile of the suite",
                allowed=", ".join(p.name for p in profiles),
            )
    return [
        make_cell(a, c, p, t, base, suite.measures)
        for a in assemblies
        for t in tasks
        if t.applies_to(a.name)
        for p in profiles
        for c in controllers
        if runs_under(c, p)
    ]


def runs_under(controller: SuiteController, profile: SuiteProfile) -> bool:
    """Whether ``controller`` runs under ``profile`` (its entry's ``profiles`` patterns)."""
    pats = controller.entry.profiles
    return not pats or any(fnmatch.fnmatchcase(profile.name, p) for p in pats)


def simulate_arguments(target: str, options: RunOptions, events: tuple[str, ...] = ()) -> list[str]:
    """The ``modarm simulate`` command-line arguments that compose ``options`` on ``target``
    (the robot argument; ``events``: the ``--event`` specs ``options.events`` were parsed
    from): the benchmark's cells are these runs (tests check it bit for bit).

    Raises:
        SuiteError: an option the command line cannot express.
    """
    o = options
    args = [target, "--duration", repr(o.duration)]
    args += _controller_arguments(o)
    if o.step is not None:
        args += ["--step", repr(o.step)]
    args += ["--integrator", o.integrator.value, "--backend", o.backend.value]
    if o.trajectory is not None:
        args += ["--trajectory", o.trajectory.value]
    if isinstance(o.q0, str):  # reference: at rest on the reference's start
        args += ["--q0", o.q0]
    elif o.q0 is not None:
        args += ["--q0", *[repr(v) for v in o.q0]]
    if o.robust:
        args.append("--robust")
    if o.k is not None:
        args += ["--k", *[repr(v) for v in o.k]]
    if o.rho is not None:
        args += ["--rho", repr(o.rho)]
    args += ["--seed", str(o.seed)]
    if len(events) != len(o.events):
        raise SuiteError("the cell's events were not given as --event specs")
    for text in events:
        args += ["--event", text]
    if o.allow_overload:
        args.append("--allow-overload")
    if o.settle is not None or o.max_error is not None:
        raise SuiteError(
            "a cell with its own settling time or divergence bound is not a modarm simulate run"
        )
    if o.profile is not None:
        args += _profile_arguments(o.profile)
    return args


def _controller_arguments(o: RunOptions) -> list[str]:
    """--controller, --gains (a built-in baseline's) and a --param for each parameter."""
    from modarm.control import ControllerKind

    args = [
        "--controller",
        o.controller.value if isinstance(o.controller, enum.Enum) else str(o.controller),
    ]
    if isinstance(o.controller, ControllerKind) and o.controller is not ControllerKind.FUZZY:
        args += ["--gains", o.gains.value]
    for name, value in o.controller_params:
        if isinstance(value, tuple):
            text = ",".join(repr(v) for v in value)
        else:
            text = value if isinstance(value, str) else repr(value)
        args += ["--param", f"{name}={text}"]
    return args


def _profile_arguments(profile: ActuatorProfile) -> list[str]:
    """--profile NAME and a flag for every field that differs from the named profile's."""
    from modarm.actuation.options import _FIELDS as PROFILE_FLAGS  # the one flag table
    from modarm.actuation.profile import get_profile as named

    base = named(profile.name)
    args = ["--profile", profile.name.value]
    for fname, flag, *_ in PROFILE_FLAGS:
        v = getattr(profile, fname)
        if v != getattr(base, fname):
            if isinstance(v, bool):
                text = "on" if v else "off"
            elif isinstance(v, enum.Enum):
                text = v.value
            elif isinstance(v, tuple):
                text = ",".join(repr(x) for x in v)
            elif v is None:
                text = "none"
            else:
                text = repr(v)
            args += [flag, text]
    return args
