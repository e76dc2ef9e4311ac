"""The controller interface seen by the simulator.

CONTRACT (the reference simulator and any fast path implement exactly this)::

    ctrl.n                      # number of joints
    ctrl.state_size             # m = length of the controller state z (0 for PD / CT)
    ctrl.initial_state()        # z(0), shape (m,)
    tau, zdot = ctrl.evaluate(t, q, qd, z)
        # t [s] float; q [rad] (n,); qd [rad/s] (n,); z (m,)
        # tau [N.m] (n,) the commanded joint torque; zdot (m,) = dz/dt

The closed-loop state is x = [q, qd, z], shape (2n + m,), and

    dq/dt = qd,  dqd/dt = ABA(q, qd, tau + friction(qd)),  dz/dt = zdot.

``evaluate`` is a pure function of its arguments (no hidden state is updated),
so it can be called at every RK4 stage (continuous-time controller) or once
per sample (zero-order hold). The reference trajectory is part of the
controller: ``ctrl.reference.evaluate(t)`` gives (y, yd, ydd).
"""

from __future__ import annotations

import abc

import numpy as np

from modarm.control.trajectories import Trajectory


class Controller(abc.ABC):
    """A joint-torque controller with optional internal (adaptive) state."""

    name: str = "controller"

    def __init__(self, reference: Trajectory) -> None:
        self.reference = reference

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.reference.n

    @property
    @abc.abstractmethod
    def state_size(self) -> int:
        """Length m of the controller state z."""

    @abc.abstractmethod
    def evaluate(
        self, t: float, q: np.ndarray, qd: np.ndarray, z: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(tau (n,) [N.m], zdot (m,)) at time t [s] for q (n,), qd (n,), z (m,)."""

    def initial_state(self) -> np.ndarray:
        """z(0), shape (m,)."""
        return np.zeros(self.state_size)

    def to_dict(self) -> dict:
        """JSON-serialisable record of the controller and its parameters."""
        return {"name": self.name, "reference": self.reference.to_dict()}
