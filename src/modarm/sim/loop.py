"""Running the core on a plant and a controller: build the tables, feed the reference, report.

:func:`run_loop` integrates one closed loop: it builds the plant
(:mod:`modarm.sim.plant_eval`), the controller's handle (its tables, in the driver module
generated for its kernels, :mod:`modarm.sim.compiled`; an ``evaluate``-only controller
through :mod:`modarm.sim.callback`), the state layout (:class:`~modarm.sim.layout.StateLayout`)
and the buffers, checks the kernel against ``evaluate`` (:mod:`modarm.sim.contract`),
samples the reference for each chunk of :data:`CHUNK` steps (vectorised, rows t_k,
t_k + h/2, t_k + h), and calls the driver :func:`modarm.sim.driver.run_chunk`: compiled
(``Backend.FAST``, the default) or plain Python (``Backend.REFERENCE``). A model (of the
plant or of the controller) the compiled plant does not cover runs on the plain path
with a printed note. A non-zero status becomes
:class:`~modarm.errors.SimulationDivergedError` carrying the run so far (``err.partial``).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numba.core.errors import NumbaError

from modarm.actuation.hooks import Actuation, actuation_arrays, lag_initial
from modarm.control.kernel import DecentralizedLaw, KernelController
from modarm.control.trajectories import ReferenceTable, given_table, listed_table
from modarm.errors import (
    ControllerKernelError,
    DimensionError,
    SimulationDivergedError,
    SimulationError,
)
from modarm.plant.aba import UnsupportedJointError
from modarm.plant.joint_limits import joint_limits
from modarm.results.result import CHECK_TIMES, error_window
from modarm.sim import core as C
from modarm.sim import divergence as D
from modarm.sim.callback import PythonCallback, callback_cost
from modarm.sim.compiled import driver_module, is_cached
from modarm.sim.config import Backend, ControlMode, Integrator, SimulationConfig
from modarm.sim.contract import check_contract
from modarm.sim.events import Switch
from modarm.sim.integrators import INTEGRATOR_RK4, INTEGRATOR_STIFF
from modarm.sim.layout import StateLayout
from modarm.sim.output import LoopOutput
from modarm.sim.plant_eval import PinocchioPlant, compiled_plant, compiled_tables
from modarm.sim.recording import LoopOptions, Metrics, Record
from modarm.sim.stiff import buffer_rows

CHUNK = 4096
"""Steps per reference chunk."""

COMPILE_NOTE = (
    "modarm: compiling the simulation core with numba (once, about 30-60 s; cached afterwards)"
)

RefSampler = Callable[[np.ndarray], np.ndarray]
"""Vectorised reference: times (G,) [s] -> (G, 3n) rows [y_r, yd_r, ydd_r]."""

RefSource = RefSampler | ReferenceTable
"""A reference for :func:`run_prepared`: a closed form (evaluated inside the driver) or a
sampler called per chunk in Python."""


def reference_sampler(trajectory: object) -> RefSource:
    """The closed form of ``trajectory`` (:meth:`~modarm.control.trajectories.Trajectory.table`,
    evaluated inside the driver) or, for a trajectory without one, (G,) -> (G, 3n) rows
    of ``trajectory.sample``."""
    table = getattr(trajectory, "table", None)
    rt = table() if table is not None else None
    if rt is not None:
        return rt

    def sample(t: np.ndarray) -> np.ndarray:
        y, yd, ydd = trajectory.sample(t)
        return np.concatenate((y, yd, ydd), axis=1)

    return sample


def step_grid(first: int, m: int, h: float) -> np.ndarray:
    """Times of steps first .. first + m - 1: rows 3k: k h, 3k + 1: k h + h/2, 3k + 2:
    (k + 1) h (= row 3k + 3). Row 3 m is (first + m) h; the time is k h, never accumulated
    (the grid of :func:`modarm.sim.driver.fill_reference`)."""
    k = np.arange(first, first + m, dtype=float)
    t = k * h
    g = np.empty(3 * m + 1)
    g[0 : 3 * m : 3] = t
    g[1 : 3 * m : 3] = t + 0.5 * h
    g[2 : 3 * m : 3] = (k + 1.0) * h
    g[3 * m] = (first + m) * h
    return g


def run_controller(controller: object) -> KernelController:
    """The controller the core runs: a compiled controller as it is, an ``evaluate``-only
    one wrapped for the Python-callback path (:class:`~modarm.sim.callback.PythonCallback`).

    Raises:
        SimulationError: an object that is no controller (no ``evaluate``/``state_size``).
    """
    if isinstance(controller, KernelController):
        return controller
    for attr in ("evaluate", "state_size", "initial_state", "reference"):
        if not hasattr(controller, attr):
            raise SimulationError(
                f"'{type(controller).__name__}' is not a controller: it has no '{attr}' "
                "(see modarm.control.base.Controller)"
            )
    return PythonCallback(controller)


def state_layout(controller: KernelController, lag: int = 0) -> StateLayout:
    """The :class:`~modarm.sim.layout.StateLayout` of ``controller``, ``lag`` actuator states."""
    joint = int(controller.joint_state_size) if isinstance(controller, DecentralizedLaw) else 0
    return StateLayout.of(controller.n, controller.state_size, joint, lag)


def work_buffers(
    x0: np.ndarray,
    layout: StateLayout,
    act: Actuation | None = None,
    *,
    lists: bool = False,
) -> C.Work:
    """:class:`~modarm.sim.core.Work` with x = x0 (lists for the plain path), the state
    layout and the actuator layer's arrays ``act`` (None: the identity layer)."""
    n = layout.n
    act = act if act is not None else actuation_arrays(None, n)
    ns = layout.size
    if x0.size != ns:
        raise DimensionError("closed-loop state x0", (ns,), x0.shape)
    sizes = (n, n, 2 * n)
    rows = buffer_rows(n)  # the stiff integrator's buffers
    if lists:
        return C.Work(
            [float(v) for v in x0],
            [0.0] * ns,
            [[0.0] * ns for _ in range(4)],
            *([0.0] * s for s in sizes),
            [[0.0] * (2 * n) for _ in range(rows)],
            act,
            layout,
        )
    return C.Work(
        np.array(x0, dtype=float),
        np.zeros(ns),
        np.zeros((4, ns)),
        *(np.zeros(s) for s in sizes),
        np.zeros((rows, 2 * n)),
        act,
        layout,
    )


def _count(n_steps: int, every: int) -> int:
    return n_steps // every + 1 + (1 if n_steps % every else 0)


def _window_steps(window: tuple[float, float], h: float, n_steps: int) -> tuple[int, int]:
    """First and last step k with window[0] <= k h <= window[1] (1e-12 s slack)."""
    k = np.arange(n_steps + 1) * h
    inside = np.flatnonzero((k >= window[0] - 1e-12) & (k <= window[1] + 1e-12))
    if inside.size == 0:
        return 1, 0
    return int(inside[0]), int(inside[-1])


@dataclass(frozen=True, eq=False)
class Prepared:
    """Everything the driver needs for one run (inspectable before it runs).

    Attributes:
        controller: the controller the core runs (:func:`run_controller`).
        module: its generated driver module (:func:`~modarm.sim.compiled.driver_module`).
        ct: its handle: ``module.Handle(tables)`` (compiled or plain tables).
        layout: the state layout (also ``work.layout``).
    """

    plant: object
    controller: KernelController
    module: object
    ct: object
    layout: StateLayout
    work: C.Work
    opt: LoopOptions
    rec: Record
    met: Metrics
    window: tuple[float, float]
    compiled: bool


def prepare(
    plant: object,
    controller: object,
    x0: np.ndarray,
    config: SimulationConfig,
    actuation: object | None = None,
    *,
    own_model: bool = False,
) -> Prepared:
    """Build the plant, tables, buffers and options of one run.

    ``actuation``: the packed actuator / sensor layer
    (:class:`~modarm.actuation.layout.ActuatorPack`, None: ideal). ``own_model``: the
    plain path gets a copy of the Pinocchio model (run events change its tables,
    :mod:`modarm.sim.events`; the compiled plant's tables are always its own).

    The compiled path when ``config.backend`` is FAST and the compiled plant covers the
    model; otherwise the plain path (with a note on stderr when FAST was asked).
    """
    n = plant.n
    law = run_controller(controller)
    x0 = np.asarray(x0, dtype=float).reshape(-1)
    ns = 2 * n + law.state_size
    if x0.shape != (ns,):
        raise DimensionError("x0 = [q0, qd0, z0]", (ns,), x0.shape)
    lag = lag_initial(actuation)  # continuous lag states
    x0 = np.concatenate((x0, lag))
    layout = state_layout(law, lag.size)
    module = driver_module(type(law))
    pl, tables, compiled = _run_plant(plant, law, config, own_model)
    handle = module.Handle(tables)
    if compiled:
        announce_compile(module, law)
    check_contract(law, module, handle, layout, compiled=compiled)
    if isinstance(law, PythonCallback):
        announce_callback(law, config)
    opt, window = _loop_options(config)
    rec = _record(opt, n, law.state_size)
    met = _metrics(plant, opt, lists=not compiled)
    work = work_buffers(x0, layout, actuation_arrays(actuation, n), lists=not compiled)
    return Prepared(pl, law, module, handle, layout, work, opt, rec, met, window, compiled)


def _run_plant(
    plant: object, law: KernelController, config: SimulationConfig, own_model: bool
) -> tuple[object, object, bool]:
    """(the plant the core runs, the law's tables, compiled?): the compiled plant and
    tables when ``config.backend`` is FAST and the compiled plant covers the model (else a
    note on stderr), otherwise the plain Pinocchio plant (on a copy of the model when
    ``own_model``) and plain tables."""
    if config.backend is Backend.FAST:
        try:
            cp = compiled_plant(plant.model, plant.damping, plant.coulomb)
            return cp, compiled_tables(law.tables()), True
        except UnsupportedJointError as err:
            print(f"modarm: note: running on the plain-Python path: {err}", file=sys.stderr)
    model = plant.model.copy() if own_model else plant.model
    return PinocchioPlant(model, plant.damping, plant.coulomb), law.plain_tables(), False


def _loop_options(config: SimulationConfig) -> tuple[LoopOptions, tuple[float, float]]:
    """The driver's :class:`LoopOptions` of ``config`` and its error window (t0, t1) [s]."""
    h = float(config.step)
    n_steps = config.n_steps
    window = config.error_window or error_window(config.duration)
    lo, hi = _window_steps(window, h, n_steps)
    opt = LoopOptions(
        h,
        n_steps,
        1 if config.mode is ControlMode.SAMPLED else 0,
        int(config.substeps),
        int(config.check_every),
        float(config.max_error),
        float(config.max_velocity),
        config.record_steps,
        config.state_record_steps,
        INTEGRATOR_STIFF if config.integrator is Integrator.STIFF else INTEGRATOR_RK4,
        lo,
        hi,
    )
    return opt, window


def _record(opt: LoopOptions, n: int, m: int) -> Record:
    """Zeroed record buffers: (rows, n) each at ``opt.record_every``, z (rows, m) at
    ``opt.z_every``."""
    n_rec = _count(opt.n_steps, opt.record_every)
    return Record(
        np.zeros((n_rec, n)),
        np.zeros((n_rec, n)),
        np.zeros((n_rec, n)),
        np.zeros((_count(opt.n_steps, opt.z_every), m)),
        np.zeros((n_rec, n)),
        np.zeros((n_rec, n)),
        np.zeros((n_rec, n)),
    )


def _metrics(plant: object, opt: LoopOptions, *, lists: bool) -> Metrics:
    """Zeroed metric accumulators, the steps of :data:`CHECK_TIMES` (-1 beyond the run) and
    the effort limits [N.m]; Python lists for the plain path (``lists``)."""
    n, h, n_steps = plant.n, opt.h, opt.n_steps
    checks = [int(round(tc / h)) if tc <= n_steps * h + 1e-12 else -1 for tc in CHECK_TIMES]
    met = Metrics(
        np.zeros(n),
        np.zeros(n),
        np.zeros(1),
        np.zeros(n),
        np.array(checks, dtype=np.int64),
        np.full(len(checks) * n, np.nan),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
        joint_limits(plant, report=False).effort.astype(float),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
    )
    if not lists:
        return met
    return Metrics(
        *([float(v) for v in a] for a in met[:4]),
        checks,
        list(met.abs_e_at),
        *([float(v) for v in a] for a in met[6:]),
    )


def announce_compile(module, controller) -> None:
    """Print :data:`COMPILE_NOTE` on stderr if ``module``'s driver is not compiled yet."""
    if not is_cached(module):
        print(f"{COMPILE_NOTE} for controller '{controller.name}'", file=sys.stderr, flush=True)


def announce_callback(controller: PythonCallback, config: SimulationConfig) -> None:
    """Say on stderr that ``controller`` runs on the Python-callback path, and its cost."""
    per_call = callback_cost(controller.controller)
    if config.mode is ControlMode.SAMPLED:
        calls = 1.0 / max(int(config.substeps), 1)
        how = f"once per control period ({calls:.3g} per step)"
    else:
        calls = 2.0 if config.integrator is Integrator.STIFF else 4.0
        how = f"{calls:g} times per {'ROS2' if calls == 2.0 else 'RK4'} step"
    cost = calls * (per_call + CALLBACK_CROSSING_S)
    print(
        f"modarm: controller '{controller.name}' ({type(controller.controller).__name__}) "
        f"declares no kernel: it runs on the Python-callback path, evaluate() {how}, about "
        f"{cost * 1e6:.3g} us per step ({config.n_steps} steps: ~{cost * config.n_steps:.3g} s "
        "CPU); a kernel (modarm.control.DecentralizedLaw / CentralizedLaw) compiles it",
        file=sys.stderr,
        flush=True,
    )


CALLBACK_CROSSING_S = 1e-6
"""The compiled -> Python -> compiled crossing of one callback [s] (``python -m bench``)."""


def _closed_form(reference: ReferenceTable, n: int, lists: bool) -> ReferenceTable:
    if len(reference.start) != n:
        raise DimensionError("reference", (n,), (len(reference.start),))
    return listed_table(reference) if lists else reference


def run_prepared(
    p: Prepared,
    reference: RefSource,
    joint_names: list[str],
    *,
    progress: Callable[[int], None] | None = None,
    switches: Sequence[Switch] = (),
) -> LoopOutput:
    """Run a :class:`Prepared` loop to the end; see the module docstring.

    ``reference``: a closed form (:class:`~modarm.control.trajectories.ReferenceTable`, evaluated
    by the driver into one preallocated chunk buffer) or a sampler called per chunk.
    ``switches``: run events (:func:`modarm.sim.events.schedule`, in step order): a chunk
    ends at each switch's step k_e and the switch changes ``p.plant`` before step k_e.
    """
    opt = p.opt
    n = p.plant.n
    h, n_steps = opt.h, opt.n_steps
    if p.compiled:
        run = p.module.run_chunk
    else:
        from modarm.sim.driver import run_chunk as run
    lists = not p.compiled
    closed = isinstance(reference, ReferenceTable)
    rt = _closed_form(reference, n, lists) if closed else given_table(n, lists=lists)
    buf = None
    if closed:
        rows = 3 * min(CHUNK, n_steps) + 1
        buf = [[0.0] * (3 * n) for _ in range(rows)] if lists else np.zeros((rows, 3 * n))
    done = 0
    status = 0
    steps = 0
    pending = list(switches)
    with np.errstate(all="ignore"):
        while done < n_steps:
            while pending and pending[0].step <= done:
                pending.pop(0).apply(p.plant)
            m = min(CHUNK, n_steps - done, *(s.step - done for s in pending[:1]))
            if closed:
                ref = buf
            else:
                ref = np.ascontiguousarray(reference(step_grid(done, m, h)), dtype=float)
                if ref.shape != (3 * m + 1, 3 * n):
                    raise DimensionError("reference(t)", (3 * m + 1, 3 * n), ref.shape)
                if lists:
                    ref = ref.tolist()
            try:
                steps, status = run(p.plant, p.ct, p.work, ref, rt, done, m, opt, p.rec, p.met)
            except NumbaError as err:
                raise ControllerKernelError(
                    f"the compiler rejected its kernels in the driver: {str(err).splitlines()[0]}",
                    controller=type(p.controller).__name__,
                ) from err
            if isinstance(p.controller, PythonCallback):
                p.controller.raise_error()
            if status:
                break
            done += m
            if progress is not None:
                progress(m)
    if status:
        raise _diverged(p, int(status), done + int(steps), joint_names)
    return _output(p, n_steps, n_steps)


def _times(count: int, every: int, n_steps: int, h: float) -> np.ndarray:
    return np.minimum(np.arange(count) * every, n_steps) * h


def _output(p: Prepared, steps: int, last: int) -> LoopOutput:
    """LoopOutput of the steps 0 .. ``last`` that were observed (``last`` = N: the whole run)."""
    opt = p.opt
    re, ze = opt.record_every, opt.z_every
    if last >= opt.n_steps:
        n_rec, n_z = p.rec.q.shape[0], p.rec.z.shape[0]
    else:
        n_rec, n_z = last // re + 1, last // ze + 1
    return LoopOutput(
        _times(n_rec, re, opt.n_steps, opt.h),
        p.rec.q[:n_rec].copy(),
        p.rec.qd[:n_rec].copy(),
        p.rec.tau[:n_rec].copy(),
        _times(n_z, ze, opt.n_steps, opt.h),
        p.rec.z[:n_z].copy(),
        steps,
        loop_metrics(p.met, p.window, p.plant.n, p.opt.h),
        p.rec.u[:n_rec].copy(),
        p.rec.q_sensed[:n_rec].copy(),
        p.rec.qd_sensed[:n_rec].copy(),
    )


def loop_metrics(met: Metrics, window: tuple[float, float], n: int, h: float) -> dict:
    """The metrics dict of a run (the one place it is formed), from the full-rate sums of
    steps of h [s].

    Keys: ``window`` [s], per joint ``max_abs_e`` and ``rms_e`` over the window [rad]
    (None if the window holds no step), ``abs_e_at`` {t: |e(t)|} at the steps nearest the
    check times inside the run, ``peak_tau`` max |u| over the run [N.m] (the command),
    ``peak_tau_time`` when it was reached [s], ``peak_tau_settled`` max |u| over the error
    window [N.m] (after the initial transient), ``peak_tau_applied`` max |tau| the drives
    apply (:mod:`modarm.actuation`) [N.m], ``effort_limit`` the joints' limits [N.m] (None:
    none given), ``over_limit_time`` how long |u| exceeded it [s] (the command, whatever
    the profile: under ``ideal`` nothing saturates it), ``energy`` h sum |tau qd| [J],
    ``tv`` the total variation sum |u(k) - u(k-1)| over the steps [N.m] (chattering), and
    ``window_steps``.
    """
    count = float(met.count[0])
    out: dict = {"window": [float(window[0]), float(window[1])], "window_steps": int(count)}
    if count > 0:
        out["max_abs_e"] = [float(v) for v in met.max_abs_e]
        out["rms_e"] = [math.sqrt(float(v) / count) for v in met.sum_sq_e]
    else:
        out["max_abs_e"] = out["rms_e"] = None
    at = {}
    for c, tc in enumerate(CHECK_TIMES):
        vals = [float(met.abs_e_at[c * n + i]) for i in range(n)]
        if int(met.check_steps[c]) >= 0 and all(math.isfinite(v) for v in vals):
            at[f"{tc:g}"] = vals
    out["abs_e_at"] = at
    out["peak_tau"] = [float(v) for v in met.peak_u]
    out["peak_tau_applied"] = [float(v) for v in met.peak_tau]
    out["peak_tau_time"] = [float(v) * h for v in met.peak_u_step]
    out["peak_tau_settled"] = [float(v) for v in met.peak_u_window] if count > 0 else None
    out["effort_limit"] = [float(v) if math.isfinite(v) else None for v in met.effort]
    out["over_limit_time"] = [float(v) * h for v in met.over_steps]
    out["energy"] = [float(v) * h for v in met.power_sum]
    out["tv"] = [float(v) for v in met.tv]
    return out


def _diverged(p: Prepared, status: int, k: int, names: list[str]) -> SimulationDivergedError:
    kind, idx = divmod(status, D.CODE)
    n = p.plant.n
    t = k * p.opt.h
    x = np.asarray(p.work.x, dtype=float)
    if kind == D.ST_NONFINITE:
        j = idx if idx < 2 * n else 0
        j = j % n if j < 2 * n else 0
        msg, quantity = "non-finite state", "q/qd" if idx < 2 * n else "z"
    elif kind == D.ST_TAU:
        j, quantity = min(idx, n - 1), "tau"
        msg = "non-finite torque or adaptive rate"
    elif kind == D.ST_ERROR:
        j, quantity = idx, "q"
        msg = f"|q - y_r| exceeds {p.opt.max_error:g} rad"
    else:
        j, quantity = idx, "qd"
        msg = f"|qd| = {abs(x[n + idx]):.3g} rad/s > {p.opt.max_velocity:g} rad/s"
    err = SimulationDivergedError(msg, time=t, joint=names[j], quantity=quantity)
    # steps 0 .. k - 1 were observed (a failing step k, or a failing sample at step k)
    err.partial = _output(p, k, k - 1)
    err.status = status
    return err


def progress_bar(config: SimulationConfig):
    """A tqdm bar on stderr (None when ``config.progress`` is False, or None and stderr
    is not a terminal)."""
    show = config.progress if config.progress is not None else sys.stderr.isatty()
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(
        total=config.n_steps,
        unit="step",
        unit_scale=True,
        delay=0.5,
        leave=False,
        desc="simulate",
        file=sys.stderr,
    )


def run_loop(
    plant: object,
    controller: object,
    x0: np.ndarray,
    config: SimulationConfig,
    actuation: object | None = None,
    switches: Sequence[Switch] = (),
) -> LoopOutput:
    """Integrate the closed loop from x0 = [q0, qd0, z0] (see the module docstring) with
    the actuator / sensor layer ``actuation`` (as :func:`prepare`) and the run events
    ``switches`` (:func:`modarm.sim.events.schedule`).

    Raises:
        SimulationDivergedError: a check failed; ``err.partial`` holds the run so far.
    """
    p = prepare(plant, controller, x0, config, actuation, own_model=bool(switches))
    bar = progress_bar(config)
    try:
        return run_prepared(
            p,
            reference_sampler(controller.reference),
            plant.joint_names,
            progress=None if bar is None else bar.update,
            switches=switches,
        )
    finally:
        if bar is not None:
            bar.close()
