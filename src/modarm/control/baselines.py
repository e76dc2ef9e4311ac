"""Baseline controllers on the same plants: decentralized PD and computed torque.

* :class:`PDController` (decentralized, model-free)::

      tau_i = -Kp e_i0 - Kd ed_i0,   e_i0 = q_i - y_ir

The laws are :func:`modarm.control.law.pd_law` and
:func:`~modarm.control.law.ct_acceleration` (also compiled into the simulation loop).

* :class:`ComputedTorqueController` (centralized, exact Pinocchio model)::

      tau = M(q) (ydd_r - Kd ed - Kp e) + C(q, qd) qd + G(q) - friction(qd)

  i.e. RNEA at the commanded acceleration, minus the plant's joint friction
  torque (which the simulator adds), so the closed loop is exactly
  edd + Kd ed + Kp e = 0.

Gains: :attr:`GainSet.PAPER` is K_i = [4, 10] (Kp = 4, Kd = 10);
:attr:`GainSet.FAIR` is the fuzzy law's linear part at g_hat = 1,
K_i + B_i^T P_i / r_i, about Kp = 254, Kd = 135 (the fair comparison).
"""

from __future__ import annotations

import enum

import numpy as np
import pinocchio as pin

from modarm.control.base import Controller
from modarm.control.law import ct_acceleration, pd_law
from modarm.control.params import ControllerParams
from modarm.control.trajectories import Trajectory
from modarm.errors import ControllerConfigError
from modarm.plant.plant import Plant


class GainSet(enum.Enum):
    """Which gains a baseline uses."""

    PAPER = "paper"
    FAIR = "fair"


def baseline_gains(gains: GainSet, params: ControllerParams | None = None) -> tuple[float, float]:
    """(Kp, Kd) of a gain set, derived from the fuzzy controller's parameters."""
    prm = params if params is not None else ControllerParams()
    if gains is GainSet.PAPER:
        return prm.k
    if gains is GainSet.FAIR:
        return prm.fair_gains()
    raise ControllerConfigError(
        f"unknown gain set {gains!r}; valid: {', '.join(g.name for g in GainSet)}"
    )


def _check_gains(kp: float, kd: float) -> None:
    if not (kp > 0.0 and kd > 0.0):
        raise ControllerConfigError(f"PD gains must be > 0, got Kp = {kp}, Kd = {kd}")


class PDController(Controller):
    """Decentralized PD: tau_i = -Kp (q_i - y_ir) - Kd (qd_i - yd_ir), no state."""

    name = "pd"

    def __init__(self, reference: Trajectory, kp: float, kd: float, label: str = "") -> None:
        super().__init__(reference)
        _check_gains(kp, kd)
        self.kp, self.kd = float(kp), float(kd)
        self.label = label

    @property
    def state_size(self) -> int:
        return 0

    def evaluate(self, t, q, qd, z):
        y, yd, _ = self.reference.evaluate(t)
        return pd_law(self.kp, self.kd, q, qd, y, yd), np.zeros(0)

    def to_dict(self) -> dict:
        return {**super().to_dict(), "kp": self.kp, "kd": self.kd, "label": self.label}


class ComputedTorqueController(Controller):
    """Computed torque with the exact plant model (RNEA), see the module docstring."""

    name = "ct"

    def __init__(
        self, reference: Trajectory, plant: Plant, kp: float, kd: float, label: str = ""
    ) -> None:
        super().__init__(reference)
        _check_gains(kp, kd)
        if plant.n != reference.n:
            raise ControllerConfigError(
                f"computed torque: plant '{plant.name}' has {plant.n} joints, "
                f"the reference {reference.n}"
            )
        self.kp, self.kd = float(kp), float(kd)
        self.label = label
        self._model = plant.model
        self._data = plant.model.createData()
        self._damping = np.array(plant.model.damping, dtype=float)
        self._coulomb = np.array(plant.model.friction, dtype=float)

    @property
    def state_size(self) -> int:
        return 0

    def evaluate(self, t, q, qd, z):
        y, yd, ydd = self.reference.evaluate(t)
        v = ct_acceleration(self.kp, self.kd, q, qd, y, yd, ydd)
        tau = pin.rnea(self._model, self._data, q, qd, v)
        # cancel the friction the simulator applies: -(damping qd + coulomb sgn qd)
        tau = tau + self._damping * qd + self._coulomb * np.sign(qd)
        return np.array(tau), np.zeros(0)

    def to_dict(self) -> dict:
        return {**super().to_dict(), "kp": self.kp, "kd": self.kd, "label": self.label}
