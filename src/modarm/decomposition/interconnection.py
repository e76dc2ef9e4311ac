"""Assumption 2 (eq. 13): a bound of the interconnection h_i by the filtered errors.

    |h_i(q, qd, qdd)| <= sum_j d_ij E_j,   d_ij >= 0,
    E_j = 1 + |s_j| + |s_j|^2,             s_j = e_j^T P_j B_j                      (13)

Given samples t = 1..T of h (from :meth:`Decomposition.h` along a closed-loop run, or
any sampled set of states) and of s, the smallest coefficients consistent with the
samples are found row by row with a linear programme (``scipy.optimize.linprog``,
HiGHS):

    SUM:  minimise sum_j d_ij      s.t.  sum_j d_ij E_j(t) >= |h_i(t)| for all t,  d_ij >= 0
    MAX:  minimise max_j d_ij      (same constraints; a variable t_i >= d_ij is minimised)

The interconnection strength max_ij d_ij enters p_i = n max_ij d_ij E_i of eq. (18).
The estimate is a lower bound on any valid d over the whole region: it only sees the
samples.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from scipy.optimize import linprog

from modarm.errors import DecompositionError, DimensionError


class BoundObjective(Enum):
    """Which norm of the row (d_i1, ..., d_in) the LP minimises."""

    SUM = "sum"
    MAX = "max"


def assumption2_weights(s: object) -> np.ndarray:
    """E_j = 1 + |s_j| + |s_j|^2 of eq. (13); any shape in, same shape out."""
    s = np.abs(np.asarray(s, dtype=float))
    return 1.0 + s + s * s


def filtered_error(e0: object, e1: object, p: object) -> np.ndarray:
    """s_j = e_j^T P_j B_j with B_j = [0, 1]^T, i.e. P_j[0, 1] e_j0 + P_j[1, 1] e_j1.

    Args:
        e0: position errors, shape (T, n) [rad].
        e1: velocity errors, shape (T, n) [rad/s].
        p: P_j of eq. (30), shape (2, 2) (same for all joints) or (n, 2, 2).

    Returns:
        s, shape (T, n).
    """
    e0 = np.asarray(e0, dtype=float)
    e1 = np.asarray(e1, dtype=float)
    if e0.shape != e1.shape:
        raise DimensionError("e1", e0.shape, e1.shape)
    p = np.asarray(p, dtype=float)
    if p.shape == (2, 2):
        p = np.broadcast_to(p, (e0.shape[-1], 2, 2))
    if p.shape != (e0.shape[-1], 2, 2):
        raise DimensionError("P", f"(2, 2) or ({e0.shape[-1]}, 2, 2)", p.shape)
    return p[:, 0, 1] * e0 + p[:, 1, 1] * e1


@dataclass(frozen=True)
class InterconnectionBound:
    """The estimated coefficients d_ij of eq. (13).

    Attributes:
        d: d_ij >= 0, shape (n, n), row i bounds |h_i|.
        objective: the LP objective used.
        samples: number of samples T.
        joint_names: labels of the rows / columns (may be empty).
    """

    d: np.ndarray
    objective: BoundObjective
    samples: int
    joint_names: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        d = np.array(self.d, dtype=float)
        if d.ndim != 2 or d.shape[0] != d.shape[1]:
            raise DimensionError("d", "(n, n)", d.shape)
        if np.any(d < -1e-9) or not np.all(np.isfinite(d)):
            raise DecompositionError("d_ij must be finite and >= 0")
        d = np.maximum(d, 0.0)
        d.setflags(write=False)
        object.__setattr__(self, "d", d)
        if self.joint_names and len(self.joint_names) != d.shape[0]:
            raise DimensionError("joint_names", (d.shape[0],), (len(self.joint_names),))

    @property
    def strength(self) -> float:
        """Interconnection strength max_ij d_ij (eq. 18)."""
        return float(self.d.max())

    @property
    def argmax(self) -> tuple[int, int]:
        """(i, j) of the largest d_ij."""
        i, j = np.unravel_index(int(np.argmax(self.d)), self.d.shape)
        return int(i), int(j)

    def bound(self, s: object) -> np.ndarray:
        """sum_j d_ij E_j(s) for samples s of shape (T, n) -> (T, n)."""
        return assumption2_weights(s) @ self.d.T

    def p(self, s: object) -> np.ndarray:
        """p_i = n max_ij d_ij E_i of eq. (18); s shape (T, n) -> (T, n)."""
        return self.d.shape[0] * self.strength * assumption2_weights(s)

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return {
            "objective": self.objective.value,
            "samples": self.samples,
            "joint_names": list(self.joint_names),
            "d": self.d.tolist(),
            "strength": self.strength,
        }


def _solve_row(weights: np.ndarray, h_abs: np.ndarray, objective: BoundObjective, row: int):
    t, n = weights.shape
    if objective is BoundObjective.SUM:
        c = np.ones(n)
        a_ub = -weights
        b_ub = -h_abs
    else:
        c = np.zeros(n + 1)
        c[-1] = 1.0
        a_ub = np.vstack(
            [
                np.hstack([-weights, np.zeros((t, 1))]),
                np.hstack([np.eye(n), -np.ones((n, 1))]),
            ]
        )
        b_ub = np.concatenate([-h_abs, np.zeros(n)])
    res = None
    for solver in ("highs", "highs-ipm"):  # dual simplex can stall on degenerate bases
        res = linprog(c, A_ub=a_ub, b_ub=b_ub, bounds=(0.0, None), method=solver)
        if res.status == 0:
            return res.x[:n]
    raise DecompositionError(f"Assumption 2 LP for row {row} failed: {res.message}")


def estimate_interconnection_bound(
    h: object,
    s: object,
    *,
    objective: BoundObjective = BoundObjective.SUM,
    joint_names: tuple[str, ...] = (),
) -> InterconnectionBound:
    """Smallest d_ij >= 0 of eq. (13) consistent with the samples (one LP per row i).

    Args:
        h: interconnection samples h_i(t), shape (T, n) [rad/s^2].
        s: filtered errors s_j(t) = e_j^T P_j B_j, shape (T, n) (see :func:`filtered_error`).
        objective: minimise the row sum (SUM, default) or the row maximum (MAX).
        joint_names: labels.

    Returns:
        the :class:`InterconnectionBound`.
    """
    h = np.asarray(h, dtype=float)
    s = np.asarray(s, dtype=float)
    if h.ndim != 2 or h.shape[0] < 1:
        raise DimensionError("h", "(T, n)", h.shape)
    if s.shape != h.shape:
        raise DimensionError("s", h.shape, s.shape)
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(s))):
        raise DecompositionError("h and s must be finite")
    if not isinstance(objective, BoundObjective):
        raise DecompositionError(
            f"objective must be a BoundObjective ({', '.join(o.name for o in BoundObjective)})"
        )
    weights = assumption2_weights(s)
    d = np.vstack([_solve_row(weights, np.abs(h[:, i]), objective, i) for i in range(h.shape[1])])
    return InterconnectionBound(d, objective, h.shape[0], tuple(joint_names))


def interconnection_bound_along(
    decomposition,
    q: object,
    qd: object,
    qdd: object,
    s: object,
    *,
    objective: BoundObjective = BoundObjective.SUM,
) -> InterconnectionBound:
    """Eq. (13) along a trajectory: h from :meth:`Decomposition.h`, then the LP.

    Args:
        decomposition: a :class:`modarm.decomposition.Decomposition`.
        q, qd, qdd: the visited states, shape (T, n) [rad, rad/s, rad/s^2].
        s: filtered errors e_j^T P_j B_j at the same samples, shape (T, n).
    """
    h = decomposition.h(np.atleast_2d(q), np.atleast_2d(qd), np.atleast_2d(qdd))
    return estimate_interconnection_bound(
        h, s, objective=objective, joint_names=decomposition.local.joint_names
    )
