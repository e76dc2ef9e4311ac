"""Named layouts of the layer's arrays, and their packing from a profile and joint data.

The per-joint laws of :mod:`modarm.actuation.laws` read and write three arrays whose
rows are named here (one column per joint), so a reader sees what each row is:

* ``P`` (float64, (NP, n)) parameters, rows ``P_*``;
* ``S`` (float64, (NS, n)) the layer's state, rows ``S_*``;
* ``C`` (int64, (NC,)) run-wide integer settings, entries ``C_*``.

With continuous control and a torque lag (``C[C_CLAG] = 1``) the lag's outputs are
states of the continuous system: the closed-loop state becomes x = [q, qd, z, tau_lag]
(n more entries, the last n of x; :func:`modarm.actuation.hooks.lag_initial`).

and ``noise`` (float64, (count, n)): the measurement noise of every control instant,
already scaled by each joint's standard deviation (one row per instant; a single
zero row when there is no noise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.actuation.joints import JointActuators
from modarm.actuation.profile import ActuatorProfile

# --- P rows: parameters ------------------------------------------------------------------------
P_LIMIT = 0  # tau_max [N.m], +inf = not limited
P_VMAX = 1  # qd_max of the speed-torque line [rad/s], +inf = off
P_LAG = 2  # alpha = 1 - exp(-h / T_tau) per integrator step (1 = no lag)
P_QSTEP = 3  # encoder step delta at the joint [rad] (0 = no quantisation)
P_FILTER = 4  # beta = 1 - exp(-T_s / T_f) per control period (1 = raw difference)
P_PERIOD = 5  # T_s [s] (the step h for continuous control)
P_RATE = 6  # 1 / T_tau [1/s] of the continuous torque lag (0 = none)
NP = 7

# --- S rows: state ------------------------------------------------------------------------------
S_CMD = 0  # the controller's latest command u_k (tau_cmd) [N.m]
S_PENDING = 1  # the command waiting one period (computation delay) [N.m]
S_TARGET = 2  # the saturated command the drive is tracking [N.m]
S_TAU = 3  # the torque lag's output [N.m]
S_APPLIED = 4  # the torque applied to the plant (after the speed-torque line) [N.m]
S_Q = 5  # sensed q [rad]
S_Q_PREV = 6  # sensed q at the previous control instant [rad]
S_QD = 7  # sensed qd [rad/s]
NS = 8

# --- C entries: integer settings ---------------------------------------------------------------
C_ACTIVE = 0  # 0: the layer is the identity (profile ideal)
C_SAMPLED = 1  # 1: control at instants k * C_SUB (else at every integrator stage)
C_SUB = 2  # integrator steps per control period
C_DELAY = 3  # 1: one-period computation delay
C_DIFFERENCE = 4  # 1: qd by differencing the sensed q (else the true qd)
C_NOISE = 5  # 1: add noise[j] to q at instant j
C_CLAG = 6  # 1: continuous control with a torque lag: n lag states at the end of x
NC = 7


@dataclass(frozen=True, eq=False)
class ActuatorPack:
    """The layer's arrays for one run (see the module docstring).

    Attributes:
        P: (NP, n) parameters. C: (NC,) settings. S0: (NS, n) initial state (copy it
            per run: the laws write into S). noise: (count, n) scaled noise.
        profile, joints: what they were packed from.
    """

    P: np.ndarray
    C: np.ndarray
    S0: np.ndarray
    noise: np.ndarray
    profile: ActuatorProfile
    joints: JointActuators

    @property
    def active(self) -> bool:
        return bool(self.C[C_ACTIVE])

    @property
    def sampled(self) -> bool:
        return bool(self.C[C_SAMPLED])

    @property
    def substeps(self) -> int:
        return int(self.C[C_SUB])

    def state(self) -> np.ndarray:
        """A fresh copy of the initial state S0."""
        return self.S0.copy()
