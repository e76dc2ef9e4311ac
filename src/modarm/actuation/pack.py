"""Packing a profile and the joints' drive data into the layer's named arrays."""

from __future__ import annotations

import math

import numpy as np

from modarm.actuation.joints import JointActuators
from modarm.actuation.laws import quantise
from modarm.actuation.layout import (
    C_ACTIVE,
    C_CLAG,
    C_DELAY,
    C_DIFFERENCE,
    C_NOISE,
    C_SAMPLED,
    C_SUB,
    NC,
    NP,
    NS,
    P_FILTER,
    P_LAG,
    P_LIMIT,
    P_PERIOD,
    P_QSTEP,
    P_RATE,
    P_VMAX,
    S_Q,
    S_Q_PREV,
    S_QD,
    ActuatorPack,
)
from modarm.actuation.noise import noise_table
from modarm.actuation.profile import ActuatorProfile, VelocityEstimate


def pack(
    profile: ActuatorProfile,
    joints: JointActuators,
    step: float,
    n_steps: int,
    q0: object,
    qd0: object,
    seed: int = 0,
) -> ActuatorPack:
    """Pack ``profile`` for ``joints`` at integrator step h = ``step`` over ``n_steps`` steps.

    The sensed state starts at the true q0 (quantised) and qd0; the torque at 0.

    Raises:
        ActuationConfigError: the control period is not a multiple of the step, or the
            per-joint noise levels are not one per joint.
    """
    n = joints.n
    sub = profile.substeps(step)
    ts = profile.control_period if profile.control_period is not None else step
    P = np.zeros((NP, n))
    inf = math.inf
    if profile.effort_limit is not None:
        P[P_LIMIT] = profile.effort_limit * profile.effort_scale
    elif profile.effort_limits:
        P[P_LIMIT] = joints.effort_limit * profile.effort_scale
    else:
        P[P_LIMIT] = inf
    P[P_VMAX] = joints.velocity_limit if profile.speed_torque else inf
    P[P_LAG] = 1.0 - math.exp(-step / profile.torque_lag) if profile.torque_lag > 0.0 else 1.0
    if profile.encoder_counts > 0:
        ratio = joints.gear_ratio if profile.encoder_on_motor else np.ones(n)
        P[P_QSTEP] = 2.0 * math.pi / (profile.encoder_counts * ratio)
    P[P_FILTER] = 1.0 - math.exp(-ts / profile.velocity_filter) if profile.velocity_filter else 1.0
    P[P_PERIOD] = ts
    P[P_RATE] = 1.0 / profile.torque_lag if profile.continuous_lag else 0.0
    C = np.zeros(NC, dtype=np.int64)
    C[C_ACTIVE] = 0 if profile.is_ideal else 1
    C[C_SAMPLED] = 1 if profile.control_period is not None else 0
    C[C_SUB] = sub
    C[C_DELAY] = 1 if profile.computation_delay else 0
    C[C_DIFFERENCE] = 1 if profile.velocity is VelocityEstimate.DIFFERENCE else 0
    sigma = profile.noise_levels(joints.names)
    C[C_NOISE] = 1 if profile.has_noise else 0
    C[C_CLAG] = 1 if profile.continuous_lag else 0
    count = n_steps // sub + 1
    noise = noise_table(seed, count, np.array(sigma)) if profile.has_noise else np.zeros((1, n))
    S0 = np.zeros((NS, n))
    q0 = np.asarray(q0, dtype=float).reshape(-1)
    for i in range(n):
        S0[S_Q, i] = quantise(float(q0[i]), P[P_QSTEP, i])
    S0[S_Q_PREV] = S0[S_Q]
    S0[S_QD] = np.asarray(qd0, dtype=float).reshape(-1)
    return ActuatorPack(P, C, S0, noise, profile, joints)
