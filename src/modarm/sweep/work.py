"""Work functions of a sweep: one closed-loop run of one assembly -> :class:`RunMetrics`.

Every work function takes a :class:`RunTask`, rebuilds the robot from its spec
YAML through the normal interface checks (:func:`modarm.robot.build_robot`),
builds the joint-limit-respecting reference of :mod:`modarm.sweep.reference`
and simulates the closed loop from q(0) = q_ref(0), qd(0) = 0.

:func:`pd_work` is a self-contained independent-joint PD loop (semi-implicit
Euler on the Pinocchio forward dynamics, eq. (1), plus joint friction): cheap,
real, and independent of :mod:`modarm.control`; the engine tests use it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from modarm.errors import SweepConfigError
from modarm.plant import Plant
from modarm.sweep.reference import SineReference, limited_sine_reference
from modarm.sweep.runs import RunMetrics, RunParams, RunTask


@dataclass(frozen=True)
class PDGains:
    """Independent-joint PD gains u_i = kp e_i + kd ed_i, e = q_ref - q.

    Attributes:
        kp: proportional gain [N.m/rad].
        kd: derivative gain [N.m.s/rad].
    """

    kp: float = 400.0
    kd: float = 40.0

    def __post_init__(self) -> None:
        if not (self.kp > 0 and self.kd > 0 and math.isfinite(self.kp + self.kd)):
            raise SweepConfigError(
                f"PD gains must be finite and > 0, got kp={self.kp} kd={self.kd}"
            )


def robot_plant(task: RunTask) -> Plant:
    """The plant of the task's assembly, built through :func:`modarm.robot.build_robot`."""
    from modarm.assembly import parse_assembly
    from modarm.robot import build_robot

    robot = build_robot(parse_assembly(task.spec_yaml))
    return robot.plant


def task_reference(plant: Plant, params: RunParams) -> SineReference:
    """The limit-respecting reference for ``plant`` under ``params``."""
    return limited_sine_reference(
        plant.lower_limits,
        plant.upper_limits,
        amplitude=params.amplitude,
        limit_fraction=params.limit_fraction,
    )


def simulate_pd(
    plant: Plant, reference: SineReference, params: RunParams, gains: PDGains = PDGains()
) -> RunMetrics:
    """Closed-loop PD run on ``plant`` (semi-implicit Euler, step ``params.dt``).

    u = sat(kp (q_ref - q) + kd (qd_ref - qd)), saturated at the effort limits
    when they are finite and positive; qdd = ABA(q, qd, u + friction(qd)).
    """
    n = plant.n
    steps = int(round(params.duration / params.dt))
    limit = plant.effort_limits
    limit = np.where(np.isfinite(limit) & (limit > 0), limit, np.inf)
    q, _, _ = reference.sample(0.0)
    q = q.copy()
    qd = np.zeros(n)
    sq_sum = 0.0
    count = 0
    max_err = 0.0
    peak_u = 0.0
    diverged = False
    k = 0
    for k in range(steps):
        t = k * params.dt
        q_ref, qd_ref, _ = reference.sample(t)
        e = q_ref - q
        u = np.clip(gains.kp * e + gains.kd * (qd_ref - qd), -limit, limit)
        abs_e = float(np.max(np.abs(e)))
        if not np.isfinite(abs_e) or abs_e > params.diverge_threshold:
            diverged = True
            break
        if t >= params.settle_time:
            max_err = max(max_err, abs_e)
            sq_sum += float(e @ e)
            count += n
        peak_u = max(peak_u, float(np.max(np.abs(u))))
        qdd = plant.forward_dynamics(q, qd, u + plant.friction_torque(qd))
        qd = qd + params.dt * qdd
        q = q + params.dt * qd
    else:
        k = steps
    rms = math.sqrt(sq_sum / count) if count else math.nan
    return RunMetrics(
        max_error=max_err if count else math.nan,
        rms_error=rms,
        peak_torque=peak_u,
        diverged=diverged,
        steps=k,
        sim_time=k * params.dt,
    )


def pd_work(task: RunTask) -> RunMetrics:
    """Work function: the PD loop of :func:`simulate_pd` on the task's assembly."""
    plant = robot_plant(task)
    return simulate_pd(plant, task_reference(plant, task.params), task.params)
