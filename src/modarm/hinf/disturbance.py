"""theta* of eq. (16)-(18) and the approximation error w of eq. (19)-(21) along a run.

    w_i1 = [f_i - theta_if*^T xi_if(q_i, qd_i)] + [g_i - theta_ig*^T xi_ig(q_i)] u_i       (19)
    w_i2 = p_i(|s_i|) - theta_ip*^T xi_ip(|s_i|),   p_i = n max_ij d_ij E_i               (18, 20)
    w_i  = |w_i1| + |w_i2|                                                               (21)

with s_i = e_i^T P_i B_i, E_i = 1 + |s_i| + s_i^2 (eq. 13) and f_i, g_i the subsystem of
eq. (5) of one :class:`~modarm.decomposition.Decomposition` (AVERAGE or FROZEN split).

theta* is not known in closed form. The sets U of eq. (16)-(18) are replaced by the
visited samples: every :data:`THETA_STRIDE`-th record sample is used for the minimax LP
of :func:`modarm.decomposition.minimax_fit` (smallest sup error, then smallest |theta|_1
among its minimisers, inside the box Omega of :data:`OMEGA_FACTOR`), every
:data:`FIT_STRIDE`-th for the Assumption 2 LP giving d_ij (eq. 13,
:func:`modarm.decomposition.interconnection_bound_along`). w is then evaluated at
*every* record sample with these constants, in chunks (the basis is evaluated once per
sample and shared by the splits).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from modarm.decomposition import (
    Decomposition,
    LocalSplit,
    assumption2_weights,
    filtered_error,
    interconnection_bound_along,
    minimax_fit,
)
from modarm.errors import VerificationError
from modarm.hinf.constants import LawConstants, law_constants
from modarm.results.result import SimulationResult

FIT_STRIDE = 20
"""Record samples per LP sample of the Assumption 2 fit of d_ij (1 kHz at h = 5e-5 s)."""

THETA_STRIDE = 100
"""Record samples per LP sample of the theta* fits (200 Hz at h = 5e-5 s: q_i, qd_i and
the range of |s_i| are resolved; the LPs cost seconds instead of a minute)."""

OMEGA_FACTOR = 2.0
"""The bounded set Omega of eq. (16)-(18): |theta_l| <= OMEGA_FACTOR x max_k |y_k| on the
samples. The normalised basis is a partition of unity, so consequents of the size of the
target suffice wherever one rule dominates; without a bound, rules that barely fire on a
short run get coefficients of order 1e10 that change the sup error by nothing but dominate
V (eq. 31)."""


def _frozen(a: object) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class OptimalParameters:
    """theta* of eq. (16)-(18) for every joint of one decomposition, fitted on a run.

    Attributes:
        split: the decomposition's local split.
        theta_f: theta_if*, shape (n, L_f). theta_g: theta_ig*, (n, L_g).
            theta_p: theta_ip*, (n, L_p).
        sup_f, sup_g, sup_p: the LP optimum (sup error on the fit samples) per joint, (n,)
            [rad/s^2, 1/(kg.m^2), rad/s^2].
        d: d_ij of eq. (13) on the fit samples, (n, n) [rad/s^2].
        fit_samples: number of samples the theta* LPs saw.
    """

    split: LocalSplit
    theta_f: np.ndarray
    theta_g: np.ndarray
    theta_p: np.ndarray
    sup_f: np.ndarray
    sup_g: np.ndarray
    sup_p: np.ndarray
    d: np.ndarray
    fit_samples: int

    def __post_init__(self) -> None:
        for name in ("theta_f", "theta_g", "theta_p", "sup_f", "sup_g", "sup_p", "d"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def strength(self) -> float:
        """Interconnection strength max_ij d_ij (eq. 18)."""
        return float(self.d.max())

    def to_dict(self) -> dict:
        return {
            "split": self.split.value,
            "fit_samples": self.fit_samples,
            "theta_f": self.theta_f.tolist(),
            "theta_g": self.theta_g.tolist(),
            "theta_p": self.theta_p.tolist(),
            "sup_f": self.sup_f.tolist(),
            "sup_g": self.sup_g.tolist(),
            "sup_p": self.sup_p.tolist(),
            "d": self.d.tolist(),
            "interconnection_strength": self.strength,
        }


@dataclass(frozen=True, eq=False)
class ApproximationError:
    """w of eq. (19)-(21) at every record sample of a run, for one decomposition.

    Attributes:
        split: the decomposition's local split.
        w1, w2, w: shape (N, n) [rad/s^2], with w = |w1| + |w2|.
    """

    split: LocalSplit
    w1: np.ndarray
    w2: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "w1", _frozen(self.w1))
        object.__setattr__(self, "w2", _frozen(self.w2))

    @property
    def w(self) -> np.ndarray:
        """w_i = |w_i1| + |w_i2| (eq. 21), shape (N, n)."""
        return np.abs(self.w1) + np.abs(self.w2)


def _check(result: SimulationResult, controller: object) -> LawConstants:
    const = law_constants(controller)  # eq. (16)-(21) apply to the fuzzy laws only
    if result.t.size < 2:
        raise VerificationError("the run has fewer than 2 record samples")
    return const


def _sliding(result: SimulationResult, const: LawConstants, idx) -> np.ndarray:
    return filtered_error(result.e[idx], result.ed[idx], const.p)  # s_i = e_i^T P_i B_i


def fit_optimal_parameters(
    result: SimulationResult,
    controller: object,
    decomposition: Decomposition,
    *,
    fit_stride: int = FIT_STRIDE,
    theta_stride: int = THETA_STRIDE,
) -> OptimalParameters:
    """theta* of eq. (16)-(18) on every ``theta_stride``-th record sample and d_ij of
    eq. (13) on every ``fit_stride``-th.

    Args:
        result: a run of ``controller`` (q, qd, tau at the record times).
        controller: the fuzzy law of the run (its bases and P_i,
            :func:`~modarm.hinf.constants.law_constants`).
        decomposition: f_i, g_i, h_i of eq. (5) (AVERAGE or FROZEN split).
        fit_stride: record samples per LP sample of d_ij.
        theta_stride: record samples per LP sample of theta*.
    """
    ctrl = _check(result, controller)
    idx = np.arange(0, result.t.size, max(1, int(fit_stride)))
    plant = decomposition.plant
    q, qd, u = result.q[idx], result.qd[idx], result.tau[idx]
    s = _sliding(result, ctrl, idx)
    friction = np.array([plant.friction_torque(v) for v in qd])
    qdd = plant.forward_dynamics_batch(q, qd, u + friction)
    bound = interconnection_bound_along(decomposition, q, qd, qdd, s)
    idx = np.arange(0, result.t.size, max(1, int(theta_stride)))
    q, qd, s = result.q[idx], result.qd[idx], _sliding(result, ctrl, idx)
    p_true = decomposition.n * bound.strength * assumption2_weights(s)  # eq. (18)
    jc = ctrl.joint
    thetas: dict[str, list] = {k: [] for k in ("f", "g", "p")}
    sups: dict[str, list] = {k: [] for k in ("f", "g", "p")}
    for i, sub in enumerate(decomposition.subsystems):
        xf = jc.basis_f.xi_batch(np.column_stack([q[:, i], qd[:, i]]))
        xg = jc.basis_g.xi_batch(q[:, i])
        xp = jc.basis_p.xi_batch(np.abs(s[:, i]))
        for key, x, y in (
            ("f", xf, sub.f(q[:, i], qd[:, i])),  # eq. (16)
            ("g", xg, sub.g(q[:, i])),  # eq. (17)
            ("p", xp, p_true[:, i]),  # eq. (18)
        ):
            th = minimax_fit(x, y, max(OMEGA_FACTOR * float(np.abs(y).max()), 1e-12))
            thetas[key].append(th)
            sups[key].append(float(np.abs(x @ th - y).max()))
    return OptimalParameters(
        decomposition.local.split,
        np.array(thetas["f"]),
        np.array(thetas["g"]),
        np.array(thetas["p"]),
        np.array(sups["f"]),
        np.array(sups["g"]),
        np.array(sups["p"]),
        bound.d,
        int(idx.size),
    )


def approximation_errors(
    result: SimulationResult,
    controller: object,
    fits: Sequence[tuple[Decomposition, OptimalParameters]],
    *,
    chunk: int = 20_000,
) -> tuple[ApproximationError, ...]:
    """w of eq. (19)-(21) at every record sample, one entry per (decomposition, theta*).

    The fuzzy bases are evaluated once per chunk of ``chunk`` samples and shared.
    """
    ctrl = _check(result, controller)
    jc = ctrl.joint
    total, n = result.q.shape
    w1 = [np.empty((total, n)) for _ in fits]
    w2 = [np.empty((total, n)) for _ in fits]
    for start in range(0, total, chunk):
        sl = slice(start, min(start + chunk, total))
        q, qd, u = result.q[sl], result.qd[sl], result.tau[sl]
        s = _sliding(result, ctrl, sl)
        e_weight = assumption2_weights(s)
        for i in range(n):
            xf = jc.basis_f.xi_batch(np.column_stack([q[:, i], qd[:, i]]))
            xg = jc.basis_g.xi_batch(q[:, i])
            xp = jc.basis_p.xi_batch(np.abs(s[:, i]))
            for k, (dec, th) in enumerate(fits):
                sub = dec.subsystems[i]
                f_err = sub.f(q[:, i], qd[:, i]) - xf @ th.theta_f[i]
                g_err = sub.g(q[:, i]) - xg @ th.theta_g[i]
                w1[k][sl, i] = f_err + g_err * u[:, i]  # (19)
                p_true = n * th.strength * e_weight[:, i]  # (18)
                w2[k][sl, i] = p_true - xp @ th.theta_p[i]  # (20)
    return tuple(
        ApproximationError(th.split, a, b) for (_, th), a, b in zip(fits, w1, w2, strict=True)
    )
