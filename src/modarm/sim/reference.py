"""The reference integrator: fixed-step classic RK4 on the closed loop, plain Python.

Closed-loop state x = [q, qd, z] (shape (2n + m,)) with

    dq/dt  = qd
    dqd/dt = ABA(q, qd, tau + friction(qd)),   friction(qd) = -(b qd + c sgn(qd))
    dz/dt  = zdot,   (tau, zdot) = controller.evaluate(t, q, qd, z)

CONTINUOUS mode, one step from (t_k, x_k)::

    k1 = F(t_k, x_k)
    k2 = F(t_k + h/2, x_k + h/2 k1)
    k3 = F(t_k + h/2, x_k + h/2 k2)
    k4 = F(t_k + h, x_k + h k3)
    x_{k+1} = x_k + h/6 (k1 + 2 k2 + 2 k3 + k4),   t_{k+1} = (k + 1) h

(the time is k h, never accumulated). SAMPLED mode: at each sample t_j the
controller is evaluated once at (t_j, x_j); tau is held for ``substeps`` RK4 steps
of the plant state [q, qd] only, and z_{j+1} = z_j + T_s zdot_j.

Divergence: after every step a non-finite state raises
:class:`~modarm.errors.SimulationDivergedError`; every ``check_every`` steps (and at
the end) |q_i - y_ir| > max_error or |qd_i| > max_velocity raises it too, naming
the first offending joint and the time. The exception carries the run so far as
``err.partial`` (a :class:`~modarm.sim.output.LoopOutput`).
"""

from __future__ import annotations

import sys

import numpy as np
import pinocchio as pin

from modarm.control.base import Controller
from modarm.errors import SimulationDivergedError
from modarm.plant import Plant
from modarm.sim.config import ControlMode, SimulationConfig
from modarm.sim.output import LoopOutput


def closed_loop_rhs(plant: Plant, controller: Controller):
    """F(t, x) -> (dx/dt, tau): the closed-loop right-hand side (see module docstring)."""
    model, data = plant.model, plant.model.createData()
    n = plant.n
    damping = np.array(model.damping, dtype=float)
    coulomb = np.array(model.friction, dtype=float)
    has_friction = bool(np.any(damping) or np.any(coulomb))
    evaluate = controller.evaluate

    def rhs(t: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = x[:n]
        qd = x[n : 2 * n]
        tau, zdot = evaluate(t, q, qd, x[2 * n :])
        applied = tau - (damping * qd + coulomb * np.sign(qd)) if has_friction else tau
        qdd = pin.aba(model, data, q, qd, applied)
        return np.concatenate((qd, qdd, zdot)), tau

    def plant_rhs(x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        q = x[:n]
        qd = x[n:]
        applied = tau - (damping * qd + coulomb * np.sign(qd)) if has_friction else tau
        return np.concatenate((qd, pin.aba(model, data, q, qd, applied)))

    return rhs, plant_rhs


def _progress(config: SimulationConfig):
    show = config.progress if config.progress is not None else sys.stderr.isatty()
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(total=config.n_steps, unit="step", delay=1.0, leave=False, desc="simulate")


def _diverged(msg, t, joint_names, j, quantity, partial):
    err = SimulationDivergedError(msg, time=t, joint=joint_names[j], quantity=quantity)
    err.partial = partial
    return err


def run_reference_loop(
    plant: Plant, controller: Controller, x0: np.ndarray, config: SimulationConfig
) -> LoopOutput:
    """Integrate the closed loop from x0 = [q0, qd0, z0]; see the module docstring."""
    n, m = plant.n, controller.state_size
    names = plant.joint_names
    h = config.step
    n_steps = config.n_steps
    rec, zrec = config.record_every, config.state_record_every
    n_rec = n_steps // rec + 1 + (1 if n_steps % rec else 0)
    n_zrec = n_steps // zrec + 1 + (1 if n_steps % zrec else 0)
    t_out = np.empty(n_rec)
    q_out = np.empty((n_rec, n))
    qd_out = np.empty((n_rec, n))
    tau_out = np.empty((n_rec, n))
    tz_out = np.empty(n_zrec)
    z_out = np.empty((n_zrec, m))
    rhs, plant_rhs = closed_loop_rhs(plant, controller)
    reference = controller.reference
    x = np.array(x0, dtype=float)
    sub = config.substeps
    sampled = config.mode is ControlMode.SAMPLED
    ts = sub * h
    i_rec = i_zrec = 0
    tau_hold = None
    zdot_hold = None
    bar = _progress(config)

    def partial() -> LoopOutput:
        return LoopOutput(
            t_out[:i_rec].copy(),
            q_out[:i_rec].copy(),
            qd_out[:i_rec].copy(),
            tau_out[:i_rec].copy(),
            tz_out[:i_zrec].copy(),
            z_out[:i_zrec].copy(),
            k,
        )

    def check_bounds(t: float) -> None:
        y = reference.evaluate(t)[0]
        err = np.abs(x[:n] - y)
        if np.any(err > config.max_error):
            j = int(np.argmax(err > config.max_error))
            raise _diverged(
                f"|q - y_r| = {err[j]:.3g} rad > {config.max_error:g} rad",
                t,
                names,
                j,
                "q",
                partial(),
            )
        vel = np.abs(x[n : 2 * n])
        if np.any(vel > config.max_velocity):
            j = int(np.argmax(vel > config.max_velocity))
            raise _diverged(
                f"|qd| = {vel[j]:.3g} rad/s > {config.max_velocity:g} rad/s",
                t,
                names,
                j,
                "qd",
                partial(),
            )

    k = 0
    try:
        while True:
            t = k * h
            # controller evaluation at (t_k, x_k): k1 / the sample
            if sampled:
                if k % sub == 0:
                    tau_hold, zdot_hold = controller.evaluate(t, x[:n], x[n : 2 * n], x[2 * n :])
                    if not (np.all(np.isfinite(tau_hold)) and np.all(np.isfinite(zdot_hold))):
                        j = int(np.argmax(~np.isfinite(tau_hold)))
                        raise _diverged(
                            "non-finite torque or adaptive rate", t, names, j, "tau", partial()
                        )
                tau_k = tau_hold
            else:
                k1, tau_k = rhs(t, x)
            if k % rec == 0 or k == n_steps:
                t_out[i_rec] = t
                q_out[i_rec] = x[:n]
                qd_out[i_rec] = x[n : 2 * n]
                tau_out[i_rec] = tau_k
                i_rec += 1
            if k % zrec == 0 or k == n_steps:
                tz_out[i_zrec] = t
                z_out[i_zrec] = x[2 * n :]
                i_zrec += 1
            if k == n_steps:
                check_bounds(t)
                break
            if sampled:
                xp = x[: 2 * n]
                a1 = plant_rhs(xp, tau_k)
                a2 = plant_rhs(xp + 0.5 * h * a1, tau_k)
                a3 = plant_rhs(xp + 0.5 * h * a2, tau_k)
                a4 = plant_rhs(xp + h * a3, tau_k)
                xp = xp + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
                if (k + 1) % sub == 0:
                    x = np.concatenate((xp, x[2 * n :] + ts * zdot_hold))
                else:
                    x = np.concatenate((xp, x[2 * n :]))
            else:
                k2 = rhs(t + 0.5 * h, x + 0.5 * h * k1)[0]
                k3 = rhs(t + 0.5 * h, x + 0.5 * h * k2)[0]
                k4 = rhs(t + h, x + h * k3)[0]
                x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            k += 1
            if not np.isfinite(x.sum()):
                bad = ~np.isfinite(x[: 2 * n])
                j = int(np.argmax(bad[:n] | bad[n:])) if bad.any() else 0
                raise _diverged(
                    "non-finite state", k * h, names, j, "q/qd" if bad.any() else "z", partial()
                )
            if k % config.check_every == 0:
                check_bounds(k * h)
            if bar is not None and k % 1000 == 0:
                bar.update(1000)
    finally:
        if bar is not None:
            bar.close()
    return LoopOutput(
        t_out[:i_rec],
        q_out[:i_rec],
        qd_out[:i_rec],
        tau_out[:i_rec],
        tz_out[:i_zrec],
        z_out[:i_zrec],
        n_steps,
    )
