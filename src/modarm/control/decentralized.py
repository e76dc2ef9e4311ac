"""The decentralized controller: n identical joint controllers side by side.

The full state is sliced per joint; joint i's controller is given
``JointMeasurement(q[i], qd[i])``, ``JointReference(y[i], yd[i], ydd[i])`` and
its own block z_i = z[i*m_i:(i+1)*m_i] (m_i = 21 with the paper's rules), and
nothing else. The stacked controller state is z = [z_1, ..., z_n], each
z_i = [theta_if, theta_ig, theta_ip]. Every joint uses the same
:class:`~modarm.control.params.ControllerParams`: no per-assembly tuning.
"""

from __future__ import annotations

import numpy as np

from modarm.control.base import Controller
from modarm.control.joint import JointController, JointMeasurement, JointOutput, JointReference
from modarm.control.params import ControllerParams
from modarm.control.trajectories import Trajectory
from modarm.errors import DimensionError


class DecentralizedController(Controller):
    """Decentralized adaptive fuzzy controller (eq. 14, 26-29) for n joints.

    Args:
        reference: joint references, ``reference.n`` joints.
        params: parameters shared by every joint (the paper's by default).
    """

    name = "fuzzy"

    def __init__(self, reference: Trajectory, params: ControllerParams | None = None) -> None:
        super().__init__(reference)
        self.params = params if params is not None else ControllerParams()
        joint = JointController(self.params)
        self.joints: tuple[JointController, ...] = tuple(joint for _ in range(self.n))
        self.joint_state_size = joint.state_size
        self._slices = tuple(
            slice(i * joint.state_size, (i + 1) * joint.state_size) for i in range(self.n)
        )

    @property
    def state_size(self) -> int:
        """m = n x (L_f + L_g + L_p)."""
        return self.n * self.joint_state_size

    def joint_slice(self, i: int) -> slice:
        """Slice of joint i's adaptive state z_i in the stacked z."""
        return self._slices[i]

    def initial_state(self) -> np.ndarray:
        return np.concatenate([j.initial_state() for j in self.joints])

    def evaluate_joints(
        self, t: float, q: np.ndarray, qd: np.ndarray, z: np.ndarray
    ) -> list[JointOutput]:
        """Every joint's :class:`JointOutput` at (t, q, qd, z)."""
        if z.shape != (self.state_size,):
            raise DimensionError("z", (self.state_size,), z.shape)
        y, yd, ydd = self.reference.evaluate(t)
        return [
            jc.evaluate(
                JointMeasurement(float(q[i]), float(qd[i])),
                JointReference(float(y[i]), float(yd[i]), float(ydd[i])),
                z[self._slices[i]],
            )
            for i, jc in enumerate(self.joints)
        ]

    def evaluate(
        self, t: float, q: np.ndarray, qd: np.ndarray, z: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """tau (n,) [N.m] and zdot (m,), see :mod:`modarm.control.base`."""
        outs = self.evaluate_joints(t, q, qd, z)
        tau = np.array([o.u for o in outs])
        zdot = np.concatenate([o.zdot for o in outs])
        return tau, zdot

    def fuzzy_estimates(
        self, q: np.ndarray, qd: np.ndarray, z: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(f_hat (N, n), g_hat (N, n)) along recorded q, qd (N, n) and z (N, m)."""
        q = np.atleast_2d(q)
        qd = np.atleast_2d(qd)
        z = np.atleast_2d(z)
        f = np.empty(q.shape)
        g = np.empty(q.shape)
        for k in range(q.shape[0]):
            for i, jc in enumerate(self.joints):
                f[k, i], g[k, i] = jc.fuzzy_outputs(
                    JointMeasurement(q[k, i], qd[k, i]), z[k, self._slices[i]]
                )
        return f, g

    def to_dict(self) -> dict:
        d = super().to_dict()
        d["params"] = self.params.to_dict()
        return d
