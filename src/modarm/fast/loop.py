"""The fast closed loop of one run: classic fixed-step RK4, torque recomputed at every stage.

The RK4 step (CONTINUOUS mode, the reference loop's exact arithmetic)::

    k1 = F(t_k, x_k),  k2 = F(t_k + h/2, x_k + h/2 k1),  k3 = F(t_k + h/2, x_k + h/2 k2),
    k4 = F(t_k + h, x_k + h k3),  x_{k+1} = x_k + h/6 (k1 + 2 k2 + 2 k3 + k4),  t_k = k h

with x = [q, qd, z] and F = [qd, ABA(q, qd, tau + friction(qd)), z'(x, t)]. The
reference is sampled (vectorised) at t_k, t_k + h/2, t_k + h for a chunk of steps
before the chunk runs. Two ways to run a chunk (:class:`PlantKind`):

* COMPILED: one numba call runs the whole chunk, plant included
  (:func:`modarm.fast.compiled.run_chunk`); SAMPLED mode runs this way too;
* PINOCCHIO: per RK4 step the Python loop makes 8 calls, 4 numba kernels (stage
  state, the whole decentralized controller of every joint, the RK4 combination,
  recording and the divergence checks, :mod:`modarm.fast.kernels`) and 4
  ``pinocchio.aba`` calls, with no numpy temporary inside a step.

:func:`fast_loop` has the contract of :mod:`modarm.sim.backend` (the same arguments,
recording and divergence rules as :func:`modarm.sim.reference.run_reference_loop`).
"""

from __future__ import annotations

import enum
import sys
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from modarm.errors import DimensionError, SimulationDivergedError
from modarm.fast import kernels as K
from modarm.fast.compiled import ST_TAU
from modarm.fast.layout import Packed, pack_controller
from modarm.sim.config import ControlMode, SimulationConfig
from modarm.sim.output import LoopOutput

CHUNK = 4096
"""RK4 steps per reference chunk."""


class PlantKind(enum.Enum):
    """How the fast loop evaluates the plant (eq. 1).

    * ``COMPILED``: the numba ABA of :mod:`modarm.fast.aba`, whole chunks of steps in one
      compiled call (1-DOF revolute / prismatic joints; equal to ``pinocchio.aba`` to
      rounding).
    * ``PINOCCHIO``: ``pinocchio.aba`` from Python at every RK4 stage, between numba
      kernels for the controller (any Pinocchio model with nq == nv).
    * ``AUTO``: COMPILED when the model allows it, else PINOCCHIO.
    """

    AUTO = "auto"
    COMPILED = "compiled"
    PINOCCHIO = "pinocchio"


RefSampler = Callable[[np.ndarray], np.ndarray]
"""Vectorised reference: times (G,) [s] -> (G, 3n) rows [y_r, yd_r, ydd_r]."""


def entry_point(dispatcher, *args):
    """The compiled entry of ``dispatcher`` for exactly these argument types.

    Calling it skips numba's per-call type dispatch (about 0.25 us of the 0.55 us a
    call with 8 arguments costs). It does no type check, so the loop only ever passes
    arrays of the types used when binding. Falls back to the dispatcher itself if the
    numba internals differ.
    """
    dispatcher(*args)
    try:
        import numba

        sig = tuple(numba.typeof(a) for a in args)
        return dispatcher.overloads[sig].entry_point
    except (AttributeError, KeyError, TypeError):  # pragma: no cover - numba internals
        return dispatcher


def reference_sampler(trajectory: object) -> RefSampler:
    """Vectorised sampler (G,) -> (G, 3n) of ``trajectory`` (its ``sample``; quintic inline).

    :class:`~modarm.trajectories.QuinticPointToPoint` samples point by point in Python,
    so it is evaluated here with the same formulas on arrays.
    """
    from modarm.trajectories import QuinticPointToPoint

    if isinstance(trajectory, QuinticPointToPoint):
        return _quintic_sampler(trajectory)

    def sample(t: np.ndarray) -> np.ndarray:
        y, yd, ydd = trajectory.sample(t)
        return np.concatenate((y, yd, ydd), axis=1)

    return sample


def _quintic_sampler(tr) -> RefSampler:
    q0, d, big_t = tr.q_start, tr.q_end - tr.q_start, float(tr.duration)

    def sample(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float).reshape(-1, 1)
        u = np.minimum(np.maximum(t / big_t, 0.0), 1.0)
        pos = 10 * u**3 - 15 * u**4 + 6 * u**5
        vel = (30 * u**2 - 60 * u**3 + 30 * u**4) / big_t
        acc = (60 * u - 180 * u**2 + 120 * u**3) / big_t**2
        outside = (t <= 0.0) | (t >= big_t)
        vel = np.where(outside, 0.0, vel)
        acc = np.where(outside, 0.0, acc)
        return np.concatenate((q0 + d * pos, d * vel, d * acc), axis=1)

    return sample


def step_grid(first: int, m: int, h: float) -> np.ndarray:
    """Times of steps first .. first + m - 1: rows 3k: k h, 3k + 1: k h + h/2, 3k + 2: k h + h.

    Row 3 m is (first + m) h. Computed exactly like the reference loop
    (t = k h, then t + 0.5 h and t + h).
    """
    k = np.arange(first, first + m, dtype=float)
    t = k * h
    g = np.empty(3 * m + 1)
    g[0 : 3 * m : 3] = t
    g[1 : 3 * m : 3] = t + 0.5 * h
    g[2 : 3 * m : 3] = t + h
    g[3 * m] = (first + m) * h
    return g


def _record_count(n_steps: int, every: int) -> int:
    return n_steps // every + 1 + (1 if n_steps % every else 0)


def run_packed(
    model: pin.Model,
    packed: Packed,
    x0: np.ndarray,
    reference: RefSampler,
    config: SimulationConfig,
    joint_names: list[str] | None = None,
    plant: PlantKind = PlantKind.AUTO,
) -> LoopOutput:
    """Integrate the closed loop; the core of :func:`fast_loop` on packed arrays.

    Args:
        model: Pinocchio model of the plant (nq == nv == n).
        packed: controller arrays (:func:`modarm.fast.layout.pack_params`).
        x0: initial closed-loop state [q0, qd0, z0], shape (2n + nz,).
        reference: vectorised reference sampler (see :data:`RefSampler`).
        config: step, duration, recording, divergence bounds (CONTINUOUS or SAMPLED mode).
        plant: how the plant is evaluated (see :class:`PlantKind`).

    Raises:
        SimulationDivergedError: same rules as the reference loop; ``err.partial``
            holds the run so far.
    """
    n, ns, nz = packed.n, packed.ns, packed.nz
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (ns,):
        raise DimensionError("x0 = [q0, qd0, z0]", (ns,), x0.shape)
    names = joint_names or [f"joint {j}" for j in range(n)]
    fpar, ipar = np.ascontiguousarray(packed.fpar.reshape(1, -1)), packed.ipar  # F (1, NF)
    h = float(config.step)
    n_steps = config.n_steps
    rec_every, z_every = int(config.record_every), int(config.state_record_every)
    check = int(config.check_every)
    lim = np.array([config.max_error, config.max_velocity, check, rec_every, z_every], float)
    n_rec, n_zrec = _record_count(n_steps, rec_every), _record_count(n_steps, z_every)
    rec = np.zeros((n_rec, 3 * n))
    zrec = np.zeros((n_zrec, nz))
    W = np.zeros((9, max(ns, packed.scratch)))
    W[0, :ns] = x0
    sampled = config.mode is ControlMode.SAMPLED
    if sampled:
        chunk_fn, final_fn = _sampled_chunks(
            model, W, fpar, ipar, h, config.substeps, rec, zrec, lim, plant
        )
    else:
        chunk_fn = _compiled_chunks(model, W, fpar, ipar, h, rec, zrec, lim, plant)
        if chunk_fn is None:
            chunk_fn = _pinocchio_chunks(model, W, fpar, ipar, h, rec, zrec, lim)
    bar = _progress(config)
    done = 0
    status = 0
    k_fail = 0
    try:
        while done < n_steps:
            m = min(CHUNK, n_steps - done)
            ref = np.ascontiguousarray(reference(step_grid(done, m, h)), dtype=float)
            if ref.shape != (3 * m + 1, 3 * n):
                raise DimensionError("reference(t)", (3 * m + 1, 3 * n), ref.shape)
            if done == 0 and not sampled:
                K.start(W, fpar, ipar, ref)
                rec[0, : 2 * n] = x0[: 2 * n]
                rec[0, 2 * n :] = W[7, :n]
                zrec[0] = x0[2 * n :]
            steps, status = chunk_fn(m, done, ref)
            if status:
                k_fail = done + steps
                break
            done += m
            if sampled and done == n_steps:
                # k = N: the sample (if due), then the last record, as the reference loop
                status = final_fn(n_steps, ref, 3 * m)
                if status:
                    k_fail = n_steps
                    break
            if bar is not None:
                bar.update(m)
    finally:
        if bar is not None:
            bar.close()
    if status:
        _raise(status, k_fail, h, n, W, names, rec, zrec, rec_every, z_every)
    if sampled:
        rec[-1, : 2 * n] = W[0, : 2 * n]
        rec[-1, 2 * n :] = W[7, :n]
        zrec[-1] = W[0, 2 * n : ns]
        if n_steps % check:
            _final_check(
                W, n, reference, n_steps * h, config, names, rec, zrec, rec_every, z_every, n_steps
            )
        return _output(rec, zrec, rec_every, z_every, n_steps, h, n, n_rec, n_zrec)
    # the last record (k = n_steps) when it does not fall on the recording grid
    if n_steps % rec_every:
        rec[-1, : 2 * n] = W[0, : 2 * n]
        rec[-1, 2 * n :] = W[7, :n]
    if n_steps % z_every:
        zrec[-1] = W[0, 2 * n : ns]
    if n_steps % check:
        _final_check(
            W, n, reference, n_steps * h, config, names, rec, zrec, rec_every, z_every, n_steps
        )
    return _output(rec, zrec, rec_every, z_every, n_steps, h, n, n_rec, n_zrec)


def _compiled_chunks(model, W, fpar, ipar, h, rec, zrec, lim, plant):
    """A chunk runner on the compiled ABA, or None when PINOCCHIO is asked or needed."""
    if plant is PlantKind.PINOCCHIO:
        return None
    from modarm.fast.aba import UnsupportedJointError, compile_model
    from modarm.fast.compiled import run_chunk

    try:
        cm = compile_model(model)
    except UnsupportedJointError:
        if plant is PlantKind.COMPILED:
            raise
        return None
    wk, acc = cm.work(), np.zeros(12)
    tail = (rec, zrec, lim, cm.parent, cm.kind, cm.fm, cm.gravity, wk, acc)
    r_tmp = np.zeros((4, 3 * int(ipar[K.I_N])))
    fn = entry_point(run_chunk, 0, 0, h, W.copy(), fpar, ipar, r_tmp, *tail)

    def chunks(m: int, done: int, ref: np.ndarray) -> tuple[int, int]:
        return fn(m, done, h, W, fpar, ipar, ref, *tail)

    return chunks


def _sampled_chunks(model, W, fpar, ipar, h, sub, rec, zrec, lim, plant):
    """Chunk runner and final sample for SAMPLED mode (compiled plant only)."""
    from modarm.fast.aba import UnsupportedJointError, compile_model
    from modarm.fast.compiled import run_sampled_chunk, sample_controller

    if plant is PlantKind.PINOCCHIO:
        raise NotImplementedError("the fast path runs SAMPLED mode on the compiled plant only")
    try:
        cm = compile_model(model)
    except UnsupportedJointError as err:
        raise NotImplementedError(f"SAMPLED mode needs the compiled plant: {err}") from err
    wk, acc = cm.work(), np.zeros(12)
    tail = (rec, zrec, lim, cm.parent, cm.kind, cm.fm, cm.gravity, wk, acc)
    r_tmp = np.zeros((4, 3 * int(ipar[K.I_N])))
    fn = entry_point(run_sampled_chunk, 0, 0, h, sub, W.copy(), fpar, ipar, r_tmp, *tail)

    def chunks(m: int, done: int, ref: np.ndarray) -> tuple[int, int]:
        return fn(m, done, h, sub, W, fpar, ipar, ref, *tail)

    def final(n_steps: int, ref: np.ndarray, row: int) -> int:
        if n_steps % sub:
            return 0
        return int(sample_controller(row, W, fpar, ipar, ref))

    return chunks, final


def _pinocchio_chunks(model, W, fpar, ipar, h, rec, zrec, lim):
    """A chunk runner calling pinocchio.aba from Python at every stage (8 calls per step)."""
    n = int(ipar[K.I_N])
    yq, yv, tau = W[1, :n], W[1, n : 2 * n], W[6, :n]
    data = model.createData()
    aba = pin.aba
    # compile / bind on scratch copies with the exact argument types of the loop
    a0 = aba(model, data, np.zeros(n), np.zeros(n), np.zeros(n))
    w_tmp, r_tmp = W.copy(), np.zeros((4, 3 * n))
    K.start(w_tmp, fpar, ipar, r_tmp)
    stage = entry_point(K.stage, 0, 0, h, a0, w_tmp, fpar, ipar, r_tmp)
    finish = entry_point(
        K.finish, 0, 1, h, a0, w_tmp, fpar, ipar, r_tmp, rec.copy(), zrec.copy(), lim
    )

    def chunks(m: int, done: int, ref: np.ndarray) -> tuple[int, int]:
        for kk in range(m):
            a = aba(model, data, yq, yv, tau)
            stage(0, kk, h, a, W, fpar, ipar, ref)
            a = aba(model, data, yq, yv, tau)
            stage(1, kk, h, a, W, fpar, ipar, ref)
            a = aba(model, data, yq, yv, tau)
            stage(2, kk, h, a, W, fpar, ipar, ref)
            a = aba(model, data, yq, yv, tau)
            status = finish(kk, done + kk + 1, h, a, W, fpar, ipar, ref, rec, zrec, lim)
            if status:
                return kk + 1, status
        return m, 0

    return chunks


def _times(count: int, every: int, n_steps: int, h: float) -> np.ndarray:
    k = np.arange(count) * every
    k = np.minimum(k, n_steps)
    return k * h


def _output(rec, zrec, rec_every, z_every, n_steps, h, n, i_rec, i_zrec) -> LoopOutput:
    return LoopOutput(
        _times(i_rec, rec_every, n_steps, h),
        rec[:i_rec, :n].copy(),
        rec[:i_rec, n : 2 * n].copy(),
        rec[:i_rec, 2 * n :].copy(),
        _times(i_zrec, z_every, n_steps, h),
        zrec[:i_zrec].copy(),
        n_steps,
    )


def _partial(rec, zrec, rec_every, z_every, k, h, n) -> LoopOutput:
    """The run up to step k - 1 (step k is never recorded when it fails)."""
    out = _output(
        rec,
        zrec,
        rec_every,
        z_every,
        10**18,
        h,
        n,
        (k - 1) // rec_every + 1,
        (k - 1) // z_every + 1,
    )
    return LoopOutput(out.t, out.q, out.qd, out.tau, out.t_z, out.z, k)


def _raise(status, k, h, n, W, names, rec, zrec, rec_every, z_every) -> None:
    kind, idx = divmod(int(status), K.CODE)
    t = k * h
    if kind == K.ST_NONFINITE:
        x = W[0, : 2 * n]
        bad = ~np.isfinite(x)
        j = int(np.argmax(bad[:n] | bad[n:])) if bad.any() else 0
        msg, quantity = "non-finite state", "q/qd" if bad.any() else "z"
    elif kind == ST_TAU:
        j, quantity = idx, "tau"
        msg = "non-finite torque or adaptive rate"
    elif kind == K.ST_ERROR:
        j, quantity = idx, "q"
        msg = "|q - y_r| exceeds the bound"
    else:
        j, quantity = idx, "qd"
        msg = f"|qd| = {abs(W[0, n + j]):.3g} rad/s exceeds the bound"
    err = SimulationDivergedError(msg, time=t, joint=names[j], quantity=quantity)
    err.partial = _partial(rec, zrec, rec_every, z_every, k, h, n)
    raise err


def _final_check(W, n, reference, t, config, names, rec, zrec, rec_every, z_every, n_steps):
    y = reference(np.array([t]))[0, :n]
    err = np.abs(W[0, :n] - y)
    vel = np.abs(W[0, n : 2 * n])
    if np.any(err > config.max_error):
        j, q, msg = int(np.argmax(err > config.max_error)), "q", f"|q - y_r| = {err.max():.3g}"
    elif np.any(vel > config.max_velocity):
        j, q, msg = int(np.argmax(vel > config.max_velocity)), "qd", f"|qd| = {vel.max():.3g}"
    else:
        return
    e = SimulationDivergedError(msg, time=t, joint=names[j], quantity=q)
    e.partial = _output(
        rec, zrec, rec_every, z_every, n_steps, config.step, n, rec.shape[0], zrec.shape[0]
    )
    raise e


def _progress(config: SimulationConfig):
    show = config.progress if config.progress is not None else sys.stderr.isatty()
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(total=config.n_steps, unit="step", delay=1.0, leave=False, desc="simulate")


def fast_loop(
    plant: object,
    controller: object,
    x0: np.ndarray,
    config: SimulationConfig,
    *,
    plant_kind: PlantKind = PlantKind.AUTO,
) -> LoopOutput:
    """The FAST backend of :func:`modarm.sim.simulate` (contract: :mod:`modarm.sim.backend`).

    Raises:
        NotImplementedError: a controller other than the decentralized fuzzy controller,
            or SAMPLED mode on a model the compiled plant does not cover (simulate then
            names the REFERENCE backend).
    """
    packed = pack_controller(controller, plant)
    return run_packed(
        plant.model,
        packed,
        x0,
        reference_sampler(controller.reference),
        config,
        plant.joint_names,
        plant_kind,
    )
