"""What the guarantees read from a fuzzy law, per joint: P_i, Q, rho_i, eta_i, the bases.

Eq. (19)-(21), (31), (43) and (44) are written for the paper's law, every joint with the
same numbers. A law with per-joint numbers (the sampled-data design ``fuzzy_sampled``:
r_i, rho_i and P_i of eq. 30 at them, eta_f and eta_p scaled per joint) keeps the paper's
fuzzy bases and the same adaptive state layout, so the same check applies joint by joint:
s_i = e_i^T P_i B_i, V = sum_i [e_i^T P_i e_i / 2 + |theta~_if|^2 / (2 eta_if) + ...], and
the right-hand side of (44) is int sum_i rho_i^2 w_i^2 dt (rho^2 int |w|^2 dt when every
rho_i = rho). :func:`law_constants` gives them for the paper's controller; another law
gives them by a ``law_constants()`` method.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.control.decentralized import DecentralizedController
from modarm.control.joint import JointController
from modarm.errors import VerificationError


@dataclass(frozen=True, eq=False)
class LawConstants:
    """A fuzzy law's constants per joint.

    Attributes:
        p: P_i of eq. (30), (n, 2, 2). q: Q of eq. (30), (2, 2) (every joint's).
        rho: rho_i, (n,). eta_f, eta_g, eta_p: the adaptation gains of eq. (27)-(29), (n,).
        joint: a :class:`~modarm.control.joint.JointController` with the law's bases
            xi_f, xi_g, xi_p and the slices of z_i (every joint's).
        slices: z_i's slice of the stacked adaptive state, per joint.
    """

    p: np.ndarray
    q: np.ndarray
    rho: np.ndarray
    eta_f: np.ndarray
    eta_g: np.ndarray
    eta_p: np.ndarray
    joint: JointController
    slices: tuple[slice, ...]

    @property
    def n(self) -> int:
        return len(self.slices)

    @property
    def uniform_rho(self) -> float | None:
        """rho when every joint has the same, else None."""
        r = self.rho
        return float(r[0]) if np.all(r == r[0]) else None


def paper_constants(controller: DecentralizedController) -> LawConstants:
    """The paper's law: every joint with ``controller.params``."""
    prm, n = controller.params, controller.n
    return LawConstants(
        np.broadcast_to(np.asarray(prm.p, dtype=float), (n, 2, 2)).copy(),
        np.asarray(prm.q, dtype=float),
        np.full(n, float(prm.rho)),
        np.full(n, float(prm.eta_f)),
        np.full(n, float(prm.eta_g)),
        np.full(n, float(prm.eta_p)),
        controller.joints[0],
        tuple(controller.joint_slice(i) for i in range(n)),
    )


def law_constants(controller: object) -> LawConstants:
    """The constants of ``controller`` (the paper's law, or one with ``law_constants()``).

    Raises:
        VerificationError: a controller the guarantees do not apply to.
    """
    if isinstance(controller, DecentralizedController):
        return paper_constants(controller)
    own = getattr(controller, "law_constants", None)
    if own is None:
        raise VerificationError(
            "the H-infinity check applies to the fuzzy laws only (fuzzy, fuzzy_sampled), not "
            f"{type(controller).__name__}"
        )
    return own()
