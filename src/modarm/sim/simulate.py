"""``simulate``: one closed loop -> a :class:`~modarm.results.result.SimulationResult`."""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from modarm.actuation.profile import ActuatorProfile
from modarm.control.base import Controller
from modarm.errors import DimensionError, SimulationDivergedError
from modarm.plant.plant import Plant
from modarm.results.result import SimulationResult, package_versions
from modarm.sim.actuation_setup import actuation_setup
from modarm.sim.callback import PythonCallback
from modarm.sim.config import SimulationConfig
from modarm.sim.events import schedule
from modarm.sim.loop import run_controller, run_loop
from modarm.sim.output import LoopOutput


def _result(out: LoopOutput, controller: Controller, record: dict) -> SimulationResult:
    y, yd, ydd = controller.reference.sample(out.t)
    record["metrics"] = out.metrics
    arrays = (out.t, out.q, out.qd, out.tau, out.t_z, out.z, y, yd, ydd)
    return SimulationResult(*arrays, record, out.tau_cmd, out.q_sensed, out.qd_sensed)


def _path(controller) -> str:
    """How the core runs a controller: its ``kernel``, or its evaluate on the
    ``python_callback`` path."""
    return "python_callback" if isinstance(controller, PythonCallback) else "kernel"


def _initial_state(
    plant: Plant, controller: Controller, q0: object, qd0: object | None, z0: object | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q0, qd0, z0) as float vectors: q0 and qd0 (n,) (qd0 default 0), z0 the controller's
    state size (default ``controller.initial_state()``).

    Raises:
        DimensionError: the controller's joints or a vector's size do not match.
    """
    n = plant.n
    if controller.n != n:
        raise DimensionError("controller joints", (n,), (controller.n,))
    q0 = np.asarray(q0, dtype=float).reshape(-1)
    qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, dtype=float).reshape(-1)
    z0 = controller.initial_state() if z0 is None else np.asarray(z0, dtype=float).reshape(-1)
    for name, v, size in (("q0", q0, n), ("qd0", qd0, n), ("z0", z0, controller.state_size)):
        if v.shape != (size,):
            raise DimensionError(name, (size,), v.shape)
    return q0, qd0, z0


def _record(
    plant: Plant,
    controller: Controller,
    compiled_form: object,
    cfg: SimulationConfig,
    q0: np.ndarray,
    qd0: np.ndarray,
    robot: object | None,
) -> dict:
    """The run's record before it runs: plant, joints, controller (and the path the core
    runs it on), settings, initial state, seed, package versions, the assembly if any."""
    record = {
        "plant": plant.name,
        "joint_names": plant.joint_names,
        "controller": {**controller.to_dict(), "path": _path(compiled_form)},
        "simulation": cfg.to_dict(),
        "q0": q0.tolist(),
        "qd0": qd0.tolist(),
        "seed": cfg.seed,
        "versions": package_versions(),
    }
    if robot is not None:
        src = getattr(robot, "source", None)
        record["assembly"] = {
            "name": getattr(robot, "name", None),
            "file": str(src) if src is not None else None,
            "sha256": getattr(robot, "source_sha256", None),
        }
    return record


def simulate(
    plant: Plant,
    controller: Controller,
    q0: object,
    qd0: object | None = None,
    config: SimulationConfig | None = None,
    *,
    z0: object | None = None,
    robot: object | None = None,
    extra: dict | None = None,
    actuation: ActuatorProfile | None = None,
    events: Sequence[object] = (),
    allow_overload: bool = False,
) -> SimulationResult:
    """Simulate ``controller`` on ``plant`` from q(0) = q0, qd(0) = qd0, z(0) = z0.

    Args:
        plant: the plant of eq. (1) (with the assembly's joint friction).
        controller: any :class:`~modarm.control.base.Controller`.
        q0: initial positions, shape (n,) [rad]. qd0: initial velocities (default 0).
        config: integrator settings (default: 20 s, RK4 at h = DEFAULT_STEP = 5e-5 s,
            compiled, q, qd, tau kept at 1 kHz and z at 100 Hz).
        z0: initial controller state (default ``controller.initial_state()``).
        robot: optional :class:`modarm.assembly.robot.Robot`, for the record (name, file, sha256).
        extra: more JSON-serialisable entries for the record.
        actuation: the actuator / sensor profile (:mod:`modarm.actuation`; None: ideal).
            A profile with a control period runs SAMPLED at that period; the record then
            holds ``actuation`` (the profile and the joints' drive data).
        events: run events (:mod:`modarm.tasks.events`: a payload, a wrench pulse, a
            friction change), the plant's tables switched at each event's step (a pulse:
            at both edges), the controller not told; recorded in ``record["events"]``
            (:mod:`modarm.sim.events`). A frame left unnamed is ``robot.tool_frame``.
        allow_overload: run a payload above the arm's rating (with a warning) instead of
            refusing it.

    Returns:
        The run, with ``record`` holding the assembly (name, file, sha256), the
        controller and all its parameters, the settings, package versions, seed,
        wall time and the metrics.

    Raises:
        SimulationDivergedError: the loop diverged (``err.partial`` holds the run
            so far as a SimulationResult).
        SimulationError: bad settings or a controller the core does not run.
    """
    cfg = config if config is not None else SimulationConfig()
    compiled_form = run_controller(controller)  # SimulationError if it is no controller
    q0, qd0, z0 = _initial_state(plant, controller, q0, qd0, z0)
    x0 = np.concatenate((q0, qd0, z0))
    cfg, act, act_record = actuation_setup(actuation, plant, cfg, q0, qd0)
    switches = schedule(
        events,
        plant,
        cfg.step,
        cfg.n_steps,
        tool_frame=getattr(robot, "tool_frame", None),
        allow_overload=allow_overload,
    )
    # the controller is not told: its tables and any model in them are its own
    record = _record(plant, controller, compiled_form, cfg, q0, qd0, robot)
    if act_record is not None:
        record["actuation"] = act_record
    if switches:
        record["events"] = [s.record for s in switches if s.record is not None]
    if extra:
        record.update(extra)
    start = time.perf_counter()
    try:
        out = run_loop(plant, controller, x0, cfg, act, switches)
    except SimulationDivergedError as err:
        part = getattr(err, "partial", None)
        if isinstance(part, LoopOutput) and part.t.size:
            record["diverged"] = {"time": err.time, "joint": err.joint, "quantity": err.quantity}
            err.partial = _result(part, controller, record)
        raise
    record["wall_time_s"] = time.perf_counter() - start
    return _result(out, controller, record)
