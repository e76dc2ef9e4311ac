"""One sweep run: what to run (:class:`RunTask`) and what came out (:class:`RunResult`).

A run is one closed-loop simulation of one controller on one assembly. Its
identity, the *run key*, is the SHA-256 of the assembly spec YAML and of the
canonical JSON of the run parameters, so the same assembly with the same
parameters is the same run in every sweep, on every machine.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

from modarm.control.kind import ControllerKind
from modarm.errors import SweepConfigError
from modarm.sweep.bundle import LibraryBundle
from modarm.sweep.store import RunStatus, check_outcome

SWEEP_NAMES: dict[ControllerKind, str] = {
    ControllerKind.FUZZY: "paper",
    ControllerKind.PD: "pd",
    ControllerKind.PID: "pid",
    ControllerKind.CT: "computed_torque",
}
"""The name a sweep stores for each controller: in the run parameters' canonical JSON (so in
the run key), in the store's ``controller`` column and in the report. These are the values
of the sweep's former own enum; keeping them keeps the key of every run, so a database
written before the one :class:`~modarm.control.ControllerKind` opens and resumes."""


PLUGIN_PREFIX = "plugin:"
"""A controller named by :mod:`modarm.control.registry` (an installed plugin, ``FILE.py:Class``,
``module:Class``) is stored as this prefix and its name, so that no stored name of the built-ins
changes and a stored name is never ambiguous."""


def controller_name(kind: ControllerKind | str) -> str:
    """The stored name of ``kind`` (:data:`SWEEP_NAMES`; a plugin: ``plugin:<its name>``)."""
    if isinstance(kind, str):
        return PLUGIN_PREFIX + kind
    return SWEEP_NAMES[kind]


def public_name(stored: str) -> str:
    """The one name of a stored controller name (``paper`` -> ``fuzzy``, ``computed_torque``
    -> ``ct``): what the sweep's report and progress lines print, the names of
    ``modarm simulate --controller``; a name it does not know is returned as it is."""
    for kind, name in SWEEP_NAMES.items():
        if name == stored:
            return kind.value
    return stored.removeprefix(PLUGIN_PREFIX)


def controller_from_name(name: str) -> ControllerKind | str:
    """The kind stored as ``name`` (a plugin: its name); SweepConfigError listing the stored
    names otherwise."""
    if name.startswith(PLUGIN_PREFIX) and len(name) > len(PLUGIN_PREFIX):
        return name[len(PLUGIN_PREFIX) :]
    for kind, stored in SWEEP_NAMES.items():
        if stored == name:
            return kind
    raise SweepConfigError(
        f"unknown controller '{name}' in the run parameters; valid: "
        + ", ".join(SWEEP_NAMES.values())
        + f", {PLUGIN_PREFIX}NAME"
    )


@dataclass(frozen=True)
class RunParams:
    """Parameters of one closed-loop run (everything but the assembly).

    Attributes:
        controller: which controller runs the assembly: a built-in kind, or the name of
            any other controller (:mod:`modarm.control.registry`).
        controller_params: keyword parameters of that controller, sorted (name, value)
            pairs (only in the key when given: the keys of older runs are unchanged).
        duration: simulated time [s].
        dt: integration / control step [s]; None: automatic, the step and integrator
            chosen per run by :func:`modarm.sim.step_plan.plan_run`. A numeric dt runs RK4
            at that step.
        settle_time: errors are measured on ``t >= settle_time`` [s].
        amplitude: largest reference amplitude A_j [rad] of
            :func:`modarm.control.trajectories.default_reference`.
        margin: fraction of each joint range the reference keeps free at each end [0, 0.5).
        diverge_threshold: a run whose error exceeds this is "diverged" [rad].
    """

    controller: ControllerKind | str = ControllerKind.FUZZY
    duration: float = 10.0
    dt: float | None = 1e-4
    settle_time: float = 3.0
    amplitude: float = 0.3
    margin: float = 0.1
    diverge_threshold: float = 3.0
    controller_params: tuple = ()

    def __post_init__(self) -> None:
        named = isinstance(self.controller, str) and self.controller.strip() != ""
        builtin = {k.value for k in ControllerKind} | set(SWEEP_NAMES.values())
        if named and self.controller in builtin:
            raise SweepConfigError(
                f"controller '{self.controller}' is a built-in: give it as a ControllerKind "
                "(" + ", ".join(f"ControllerKind.{k.name}" for k in ControllerKind) + ")"
            )
        if not (isinstance(self.controller, ControllerKind) or named):
            raise SweepConfigError(
                f"controller must be a ControllerKind or a controller name, got "
                f"{self.controller!r}; valid: "
                + ", ".join(f"ControllerKind.{k.name}" for k in ControllerKind)
            )
        pairs = tuple(sorted((str(k), _frozen(v)) for k, v in dict(self.controller_params).items()))
        object.__setattr__(self, "controller_params", pairs)
        for name in ("duration", "dt", "amplitude", "diverge_threshold"):
            value = getattr(self, name)
            if name == "dt" and value is None:
                continue  # automatic step
            if not (math.isfinite(value) and value > 0):
                raise SweepConfigError(
                    f"run parameter '{name}' must be finite and > 0, got {value}"
                )
        if self.dt is not None and self.dt >= self.duration:
            raise SweepConfigError(
                f"dt = {self.dt} s must be smaller than duration = {self.duration} s"
            )
        if not (0.0 <= self.settle_time < self.duration):
            raise SweepConfigError(
                f"settle_time = {self.settle_time} s must be in [0, duration = {self.duration}) s"
            )
        if not (0.0 <= self.margin < 0.5):
            raise SweepConfigError(f"margin must be in [0, 0.5), got {self.margin}")

    def to_json(self) -> str:
        """Canonical JSON (sorted keys, the controller as its stored name
        :data:`SWEEP_NAMES`): part of the run key."""
        data = asdict(self)
        data["controller"] = controller_name(self.controller)
        params = data.pop("controller_params")
        if params:
            data["controller_params"] = {k: v for k, v in params}
        return json.dumps(data, sort_keys=True, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str) -> RunParams:
        data = json.loads(text)
        data["controller"] = controller_from_name(data["controller"])
        data["controller_params"] = tuple(data.get("controller_params", {}).items())
        return cls(**data)


def _frozen(value: object) -> object:
    """A parameter value as a hashable, JSON-able one (lists -> tuples)."""
    if isinstance(value, list | tuple):
        return tuple(_frozen(v) for v in value)
    return value


def run_key(spec_yaml: str, params: RunParams) -> str:
    """SHA-256 (hex) of the assembly spec YAML and the canonical parameter JSON."""
    digest = hashlib.sha256()
    digest.update(spec_yaml.encode())
    digest.update(b"\0")
    digest.update(params.to_json().encode())
    return digest.hexdigest()


@dataclass(frozen=True)
class RunTask:
    """One unit of work: an assembly (as spec YAML) and the run parameters.

    The spec travels as text so a task pickles small and the worker rebuilds the
    robot through the normal interface checks.

    Attributes:
        assembly: assembly name.
        dof: number of actuated joints of the assembly.
        spec_yaml: the assembly spec, as :func:`modarm.assembly.spec.dump_assembly` writes it.
        params: run parameters.
        library: the module library the worker builds the assembly from (None: the
            worker's own default library); not part of the key.
        key: run key, :func:`run_key` of ``spec_yaml`` and ``params`` (computed).
    """

    assembly: str
    dof: int
    spec_yaml: str
    params: RunParams
    library: LibraryBundle | None = field(default=None, repr=False, compare=False)
    key: str = field(init=False)

    def __post_init__(self) -> None:
        if self.dof < 1:
            raise SweepConfigError(f"assembly '{self.assembly}': dof must be >= 1, got {self.dof}")
        object.__setattr__(self, "key", run_key(self.spec_yaml, self.params))


@dataclass(frozen=True)
class RunMetrics:
    """What a finished run measured (errors on ``t >= settle_time``).

    Attributes:
        max_error: max over joints and time of |q - q_ref| [rad].
        rms_error: RMS over joints and time of q - q_ref [rad].
        peak_torque: max over joints and time of |u| [N.m].
        diverged: the loop went non-finite or the error exceeded the threshold.
        steps: control steps actually simulated.
        sim_time: simulated time reached [s].
        backend: integrator that ran it ("reference", "fast" or "" when not the simulator).
        step: integration step h the run used [s] (NaN when not recorded).
        integrator: "rk4" or "stiff" (:class:`modarm.sim.config.Integrator`), "" when not
            the simulator; with ``dt`` = None both come from the step plan.
    """

    max_error: float
    rms_error: float
    peak_torque: float
    diverged: bool
    steps: int
    sim_time: float
    backend: str = ""
    step: float = math.nan
    integrator: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class RunResult:
    """The outcome of one run, as the store records it.

    Attributes:
        key: run key of the task.
        status: DONE (metrics set) or FAILED (error set).
        metrics: measured metrics, for DONE runs.
        error: exception type, message and traceback tail, for FAILED runs.
        wall_time: wall-clock time of the run on its worker [s].
        started_at, finished_at: ISO 8601 UTC timestamps.
        worker: where it ran ("host:pid"), if known.
    """

    key: str
    status: RunStatus
    metrics: RunMetrics | None
    error: str | None
    wall_time: float
    started_at: str
    finished_at: str
    worker: str | None = None

    def __post_init__(self) -> None:
        check_outcome(self.key, self.status, self.metrics, self.error)
