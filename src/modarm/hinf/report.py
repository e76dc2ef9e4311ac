"""The H-infinity check of a fuzzy run: theta*, w, eq. (44) on several windows, eq. (43),
Assumption 3, for one or more decompositions (AVERAGE and FROZEN splits).

Data path: run -> :func:`~modarm.hinf.disturbance.fit_optimal_parameters` (theta*, d_ij on
the LP samples) -> :func:`~modarm.hinf.disturbance.approximation_errors` (w at every record
sample) -> :func:`~modarm.hinf.inequality.window_terms` per window -> :class:`HinfReport`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from modarm.decomposition import Decomposition, LocalSplit
from modarm.errors import VerificationError
from modarm.hinf.constants import LawConstants, law_constants
from modarm.hinf.disturbance import (
    FIT_STRIDE,
    THETA_STRIDE,
    ApproximationError,
    OptimalParameters,
    approximation_errors,
    fit_optimal_parameters,
)
from modarm.hinf.inequality import (
    WindowTerms,
    cumulative_trapezoid,
    half_rate_difference,
    lyapunov_parts,
    tracking_cost,
    w_l2_norms,
    window_terms,
)
from modarm.results.result import CHECK_TIMES, SimulationResult

WINDOW_STARTS = (0.0, 5.0, 10.0)
"""t0 [s] of the windows [t0, T] on which eq. (44) is evaluated."""


@dataclass(frozen=True, eq=False)
class SplitReport:
    """The check for one decomposition.

    Attributes:
        theta: theta*, d_ij.
        windows: eq. (44) on [t0, T] for each t0 of the run's windows.
        w_l2: Assumption 3, |w|_{L2[0, T']} at the check times [rad/s^1.5].
        w_rms: RMS of w_i over the run per joint, (n,) [rad/s^2].
        w_l2_half_and_end: |w|_{L2[0, T/2]} and |w|_{L2[0, T]} [rad/s^1.5].
        mean_w2_second_half: mean of |w|^2 over [T/2, T]: the rate at which int_0^T |w|^2
            keeps growing once the run is stationary [rad^2/s^4].
        w2_half_rate_difference: relative change of int_0^T |w|^2 on every second sample.
    """

    theta: OptimalParameters
    windows: tuple[WindowTerms, ...]
    w_l2: dict
    w_rms: np.ndarray
    w_l2_half_and_end: tuple[float, float]
    mean_w2_second_half: float
    w2_half_rate_difference: float

    @property
    def split(self) -> LocalSplit:
        return self.theta.split

    def window(self, t0: float) -> WindowTerms:
        for w in self.windows:
            if abs(w.t0 - t0) < 1e-9:
                return w
        raise VerificationError(f"no eq. (44) window starting at {t0} s")

    def to_dict(self) -> dict:
        return {
            "split": self.split.value,
            "windows": [w.to_dict() for w in self.windows],
            "assumption3": {
                "w_l2_norm_0_to": self.w_l2,
                "w_l2_norm_0_to_half_T": self.w_l2_half_and_end[0],
                "w_l2_norm_0_to_T": self.w_l2_half_and_end[1],
                "mean_w2_second_half": self.mean_w2_second_half,
                "grows_with_T": bool(self.w_l2_half_and_end[1] > self.w_l2_half_and_end[0]),
            },
            "w_rms": self.w_rms.tolist(),
            "quadrature": {"int_w2_half_rate_rel_diff": self.w2_half_rate_difference},
            "theta_star": self.theta.to_dict(),
        }


@dataclass(frozen=True, eq=False)
class HinfReport:
    """Eq. (43), (44) and Assumption 3 along one run, per decomposition.

    Attributes:
        splits: one :class:`SplitReport` per decomposition, in the order given.
        record_step: spacing of the record the integrals use [s].
        eqe_half_rate_difference: relative change of int_0^T e^T Q e on every second sample.
        rho: attenuation level; lambda_min_q: lambda_min(Q) of eq. (43).
    """

    splits: tuple[SplitReport, ...]
    record_step: float
    eqe_half_rate_difference: float
    rho: float
    lambda_min_q: float

    def split(self, split: LocalSplit) -> SplitReport:
        for s in self.splits:
            if s.split is split:
                return s
        raise VerificationError(
            f"no report for split {split.name}; have {', '.join(s.split.name for s in self.splits)}"
        )

    def to_dict(self) -> dict:
        return {
            "rho": self.rho,
            "lambda_min_Q": self.lambda_min_q,
            "record_step": self.record_step,
            "quadrature": {"int_eQe_half_rate_rel_diff": self.eqe_half_rate_difference},
            "splits": {s.split.value: s.to_dict() for s in self.splits},
        }


def _split_report(
    result: SimulationResult,
    controller: object,
    const: LawConstants,
    theta: object,
    w: np.ndarray,
    eqe: np.ndarray,
    e_norm: np.ndarray,
    iz: np.ndarray,
    lam: float,
    rho: float,
    starts: Sequence[float],
) -> SplitReport:
    """The report of one decomposition: its approximation error w (N, n), eq. (44) on each
    window [t0, T] (``starts``), eq. (43)'s residual set, the L2 norms of w.

    Args:
        const: the law's constants (per-joint rho when ``const.uniform_rho`` is None).
        theta: the optimal parameters of this decomposition.
        eqe: e'Qe at the record times (N,). e_norm: |(e, ed)| (N,).
        iz: the record index of each controller-state record time.
        lam: lambda_min(Q). rho: the (largest) attenuation level.
    """
    t = result.t
    k_half = int(np.argmin(np.abs(t - t[-1] / 2.0)))
    w2 = (w**2).sum(axis=1)
    c_w2 = cumulative_trapezoid(w2, t)
    if const.uniform_rho is None:  # per-joint levels: sum_i rho_i^2 w_i^2
        rw2 = (w**2 * const.rho**2).sum(axis=1)
        residual = (e_norm <= np.sqrt(rw2) / np.sqrt(lam)).astype(float)  # (43)
    else:
        rw2 = None
        residual = (e_norm <= rho * np.sqrt(w2) / np.sqrt(lam)).astype(float)  # (43)
    v = lyapunov_parts(controller, theta, result.e[iz], result.ed[iz], result.z)
    windows = tuple(
        window_terms(t, eqe, w2, residual, result.t_z, v, rho, t0, rw2) for t0 in starts
    )
    return SplitReport(
        theta,
        windows,
        w_l2_norms(t, w2, CHECK_TIMES),
        np.sqrt((w**2).mean(axis=0)),
        (float(np.sqrt(c_w2[k_half])), float(np.sqrt(c_w2[-1]))),
        float(w2[k_half:].mean()),
        half_rate_difference(t, w2),
    )


def hinf_check(
    result: SimulationResult,
    controller: object,
    decompositions: Sequence[Decomposition],
    *,
    window_starts: Sequence[float] = WINDOW_STARTS,
    fit_stride: int = FIT_STRIDE,
    theta_stride: int = THETA_STRIDE,
) -> HinfReport:
    """Eq. (44) on [t0, T] for every t0 in ``window_starts`` below T, eq. (43), Assumption 3.

    Args:
        result: a run of ``controller``; its record rate is the integrals' resolution, and
            the controller-state record times must be record times.
        controller: the fuzzy law of the run (the paper's, or one with per-joint
            constants: :func:`~modarm.hinf.constants.law_constants`).
        decompositions: one or more decompositions of the run's plant.
        window_starts: window starts t0 [s] (record times).
        fit_stride: record samples per LP sample of d_ij (eq. 13).
        theta_stride: record samples per LP sample of theta* (eq. 16-18).
    """
    const = law_constants(controller)  # the fuzzy laws only (a named error otherwise)
    if not decompositions:
        raise VerificationError("give at least one decomposition")
    rho_all = const.uniform_rho
    rho = float(const.rho.max()) if rho_all is None else rho_all
    t = result.t
    iz = np.clip(np.searchsorted(t, result.t_z), 0, t.size - 1)
    if not np.allclose(t[iz], result.t_z, atol=1e-12):
        raise VerificationError(
            "controller-state record times are not a subset of the record times; "
            "use record_every dividing state_record_every"
        )
    qm = const.q
    eqe = tracking_cost(result.e, result.ed, qm)
    lam = float(np.linalg.eigvalsh(qm).min())
    e_norm = np.sqrt((result.e**2 + result.ed**2).sum(axis=1))
    thetas = [
        fit_optimal_parameters(
            result, controller, d, fit_stride=fit_stride, theta_stride=theta_stride
        )
        for d in decompositions
    ]
    errors: tuple[ApproximationError, ...] = approximation_errors(
        result, controller, list(zip(decompositions, thetas, strict=True))
    )
    starts = [t0 for t0 in window_starts if t0 < t[-1] - 1e-12]
    reports = [
        _split_report(result, controller, const, th, err.w, eqe, e_norm, iz, lam, rho, starts)
        for th, err in zip(thetas, errors, strict=True)
    ]
    step = float(np.median(np.diff(t)))
    return HinfReport(tuple(reports), step, half_rate_difference(t, eqe), rho, lam)
