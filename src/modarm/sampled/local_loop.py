"""The linearised sampled loop of the paper's law on a drive: its transition matrix, its
spectral radius, and the closed-form stability bound (docs/sampled_design.md, section 2).

The fast part of joint i's loop, with the adaptive parameters frozen and the slow terms
(gravity, Coriolis, the fuzzy f_hat, the reference) left out, is the law's linear part

    w_i = -(k_p e_i + k_d ed_i),   tau_i = w_i / g_hat_i,     k_p = k_1 + p_12 / r,
                                                              k_d = k_2 + p_22 / r   (14), (26)

(w [rad/s^2] the law's acceleration command) acting through the drive on the plant
M(q) qdd = tau. With c_i = 1 / g_hat_i the plant sees qdd = G w, G = M^-1 diag(c) (n, n);
one joint alone is G = mu (a scalar): mu = 1 when g_hat is the joint's true input gain.

The drive (:class:`DriveTiming`, local data): the law runs at t_k = k T_s on the measured
e(t_k), ed(t_k) (the true ed, or a filtered backward difference of e); its command is
applied by a zero-order hold, from t_k (no delay) or from t_{k+1} (one-period computation
delay), through an optional first-order torque lag. With ``predict`` the law is evaluated
on the state predicted at t_{k+1} from the measurement and the command in flight (its own
model: the input gain g_hat, i.e. G = 1).

Closed form (ZOH, one-period delay, true velocity, no lag, no prediction), per eigenvalue
mu of G (all real > 0: G is similar to diag(c)^1/2 M^-1 diag(c)^1/2): with
a = mu k_d T_s and rho_r = k_p T_s / k_d, the characteristic polynomial of the loop is
z^3 - 2 z^2 + (1 + a + beta/2) z + (beta/2 - a), beta = rho_r a, and the Jury conditions
reduce to (for rho_r <= 0.4)

    0 < a < a_max(rho_r) = (4 - 6 rho_r) / (2 - rho_r)^2,          a_max(0) = 1.

The theta_f law (27) as one more state (docs/sampled_design.md, section 4): with xi_f frozen
over a period, f_hat_i moves by eta_f,i |xi_f|^2 s_i per unit time and enters the law's
command as w_i -> w_i - f_hat_i, an integral action on s_i. :class:`IntegralAction` adds
its state F (blocks of n) to :func:`loop_matrix`: F_{k+1} = F_k + T_s K s_k,
w_k -> w_k - F_k, s_k = p_12 e_k + p_22 ed_k on the values the law reads;
:func:`integral_gain_max` is the largest K the loop holds.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from modarm.errors import ModarmError


class SampledDesignError(ModarmError, ValueError):
    """A sampled-data design input is out of range (names the field and what is allowed)."""

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field, self.value, self.allowed = field, value, allowed
        super().__init__(f"sampled design: {field} = {value!r} is not allowed; give {allowed}")


@dataclass(frozen=True)
class DriveTiming:
    """What happens between a joint's measurement and its torque (the drive's own data).

    Args:
        period: control period T_s [s] (> 0).
        delay: one-period computation delay (the command of t_k is applied from t_{k+1}).
        torque_lag: time constant T_tau [s] of the drive's first-order torque lag (0 = none).
        velocity_filter: how ed is measured: None = the true velocity; T_f >= 0 [s] = the
            backward difference of the sensed position over one period, low-passed by
            ed_k = ed_{k-1} + (1 - exp(-T_s / T_f)) (v_k - ed_{k-1}) (0: the raw difference).
        predict: the law is evaluated on the state predicted one period ahead (needs the
            delay; the prediction uses the law's own input gain, G = 1).
    """

    period: float
    delay: bool = True
    torque_lag: float = 0.0
    velocity_filter: float | None = None
    predict: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.period) and self.period > 0.0):
            raise SampledDesignError("period", self.period, "a control period > 0 [s]")
        if not (math.isfinite(self.torque_lag) and self.torque_lag >= 0.0):
            raise SampledDesignError("torque_lag", self.torque_lag, "a time constant >= 0 [s]")
        vf = self.velocity_filter
        if vf is not None and not (math.isfinite(vf) and vf >= 0.0):
            raise SampledDesignError(
                "velocity_filter", vf, "None (true velocity) or a time constant >= 0 [s]"
            )
        if self.predict and not self.delay:
            raise SampledDesignError(
                "predict", True, "prediction only with the one-period delay (delay=True)"
            )

    @property
    def closed_form(self) -> bool:
        """True when the closed-form bound applies (delay, true velocity, no lag, no
        prediction)."""
        return (
            self.delay
            and self.torque_lag == 0.0
            and self.velocity_filter is None
            and not self.predict
        )


def a_max(rho_r: float) -> float:
    """The closed-form bound on a = mu k_d T_s: (4 - 6 rho_r) / (2 - rho_r)^2.

    Args:
        rho_r: k_p T_s / k_d (0 <= rho_r <= 0.4).
    """
    if not (0.0 <= rho_r <= 0.4):
        raise SampledDesignError("k_p T_s / k_d", rho_r, "a ratio in [0, 0.4]")
    return (4.0 - 6.0 * rho_r) / (2.0 - rho_r) ** 2


@functools.lru_cache(maxsize=256)
def _unit_flow(period: float, torque_lag: float) -> tuple[np.ndarray, np.ndarray]:
    """The exact flow over one period of one joint's [e, ed, tau] at unit input gain, under
    a held target: z+ = Phi z + Gamma target (tau only with a lag)."""
    if torque_lag > 0.0:
        a = np.zeros((4, 4))
        a[0, 1] = a[1, 2] = 1.0
        a[2, 2], a[2, 3] = -1.0 / torque_lag, 1.0 / torque_lag
        ex = expm(a * period)
        return ex[:3, :3], ex[:3, 3:]
    t = period
    return np.array([[1.0, t], [0.0, 1.0]]), np.array([[0.5 * t * t], [t]])


def _flow(
    timing: DriveTiming, g: np.ndarray, damping: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The flow of z = [e, ed, (tau)] (blocks of n) under the input gain G: the unit flow with
    the e, ed rows and the input columns scaled by G (e and ed are linear in G's input).
    With ``damping`` d (n,), ed' = G (input - diag(d) ed): the matrix exponential of the
    whole block system (the scaling no longer holds)."""
    n = g.shape[0]
    if damping is not None and np.any(damping != 0.0):
        return _damped_flow(timing, g, damping)
    phi1, gam1 = _unit_flow(timing.period, timing.torque_lag)
    k = phi1.shape[0]
    eye = np.eye(n)
    # with a lag, tau is a state: its rows are not scaled, its columns into e, ed are by G
    scale_rows = [g, g, eye][:k]
    phi = np.zeros((k * n, k * n))
    gamma = np.zeros((k * n, n))
    for a in range(k):
        for b in range(k):
            if phi1[a, b] == 0.0:
                continue
            block = phi1[a, b] * (g if (k == 3 and a < 2 and b == 2) else eye)
            phi[a * n : (a + 1) * n, b * n : (b + 1) * n] = block
        gamma[a * n : (a + 1) * n] = gam1[a, 0] * (scale_rows[a] if k == 3 else g)
    return phi, gamma


def _damped_flow(
    timing: DriveTiming, g: np.ndarray, damping: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The exact flow over one period of [e, ed, (tau)] with e' = ed, ed' = G (v - diag(d)
    ed), v = the held target (no lag) or tau, tau' = (target - tau) / T_tau (lag)."""
    n = g.shape[0]
    key = (timing.period, timing.torque_lag, n, g.tobytes(), np.asarray(damping, float).tobytes())
    return _damped_flow_of(*key)


@functools.lru_cache(maxsize=256)
def _damped_flow_of(
    period: float, torque_lag: float, n: int, g_bytes: bytes, d_bytes: bytes
) -> tuple[np.ndarray, np.ndarray]:
    g = np.frombuffer(g_bytes, dtype=float).reshape(n, n)
    damping = np.frombuffer(d_bytes, dtype=float)
    k = 3 if torque_lag > 0.0 else 2
    a = np.zeros(((k + 1) * n, (k + 1) * n))  # the last block: the held target
    blk = [slice(i * n, (i + 1) * n) for i in range(k + 1)]
    a[blk[0], blk[1]] = np.eye(n)
    a[blk[1], blk[1]] = -g * damping[None, :]
    a[blk[1], blk[2]] = g
    if k == 3:
        a[blk[2], blk[2]] = -np.eye(n) / torque_lag
        a[blk[2], blk[3]] = np.eye(n) / torque_lag
    ex = expm(a * period)
    return ex[: k * n, : k * n], ex[: k * n, k * n :]


@dataclass(frozen=True)
class IntegralAction:
    """The theta_f law (27) in the fast loop: F+ = F + T_s K s, w -> w - F.

    Args:
        gain: K = eta_f eta_scale_f |xi_f|^2 >= 0 [1/s^2 per unit s per s: F is in the law's
            acceleration units, rad/s^2], the same for every joint of the loop.
        p12, p22: s = p_12 e + p_22 ed (eq. 12, 26).
    """

    gain: float
    p12: float
    p22: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.gain) and self.gain >= 0.0):
            raise SampledDesignError("gain", self.gain, "an integral gain K >= 0")


def loop_matrix(
    timing: DriveTiming,
    kp: float,
    kd: float,
    g: object,
    integral: IntegralAction | None = None,
    damping: object = None,
) -> np.ndarray:
    """The transition matrix of the loop from one control instant to the next.

    State (blocks of n, in this order, those that exist): e, ed, the lag's torque, the
    command waiting one period, the filtered velocity estimate, the last sensed e, and
    the integral F of ``integral`` (its eigenvalue is 1 at K = 0: F is then constant).

    Args:
        kp, kd: the law's gains k_p [1/s^2], k_d [1/s] (acceleration units).
        g: G = M^-1 diag(1 / g_hat), shape (n, n), or a scalar mu (one joint).
        integral: the theta_f law as one more state (None: frozen, the budget's loop).
        damping: the plant's viscous friction in the law's units, d_i = b_i g_hat_i [1/s]
            (scalar or (n,); None: none): M e_dd = diag(1 / g_hat) w - diag(b) ed, i.e.
            e_dd = G (w - diag(d) ed) between the instants, on the true velocity.
    """
    g = np.atleast_2d(np.asarray(g, dtype=float))
    n = g.shape[0]
    lag = timing.torque_lag > 0.0
    diff = timing.velocity_filter is not None
    blocks = ["e", "ed"] + (["tau"] if lag else [])
    blocks += ["pending"] if timing.delay else []
    blocks += ["vf", "eprev"] if diff else []
    blocks += ["F"] if integral is not None else []
    at = {b: slice(k * n, (k + 1) * n) for k, b in enumerate(blocks)}
    dim = n * len(blocks)
    d = None if damping is None else np.broadcast_to(np.asarray(damping, dtype=float), (n,))
    phi, gamma = _flow(timing, g, d)
    nz = phi.shape[0]
    t = timing.period
    x = np.eye(dim)  # column j: the basis state j; every update below is linear, row-wise
    out = x.copy()
    e = x[at["e"]]
    if diff:
        tf = timing.velocity_filter
        beta = 1.0 if tf == 0.0 else 1.0 - math.exp(-t / tf)
        vf = x[at["vf"]] + beta * ((e - x[at["eprev"]]) / t - x[at["vf"]])
        out[at["vf"]], out[at["eprev"]] = vf, e
        ed = vf
    else:
        ed = x[at["ed"]]
    if timing.predict:
        p = x[at["pending"]]
        e, ed = e + t * ed + 0.5 * t * t * p, ed + t * p
    w = -(kp * e + kd * ed)
    if integral is not None:
        f = x[at["F"]]
        w = w - f
        out[at["F"]] = f + t * integral.gain * (integral.p12 * e + integral.p22 * ed)
    if timing.delay:
        target = x[at["pending"]]
        out[at["pending"]] = w
    else:
        target = w
    out[:nz] = phi @ x[:nz] + gamma @ target
    return out


def spectral_radius(
    timing: DriveTiming,
    kp: float,
    kd: float,
    g: object,
    integral: IntegralAction | None = None,
    damping: object = None,
) -> float:
    """max |eig| of :func:`loop_matrix` (< 1: the linearised loop is stable)."""
    a = loop_matrix(timing, kp, kd, g, integral, damping)
    return float(np.abs(np.linalg.eigvals(a)).max())


def mu_max(timing: DriveTiming, kp: float, kd: float, *, rel_tol: float = 1e-6) -> float:
    """The largest mu such that the one-joint loop is stable for every mu' in (0, mu).

    Closed form when :attr:`DriveTiming.closed_form` (a_max(k_p T_s / k_d) / (k_d T_s));
    otherwise a scan on a geometric grid from mu = 1e-6 / (k_d T_s) and a bisection of the
    first crossing of spectral radius 1 (``rel_tol`` on mu).
    """
    if not (kd > 0.0 and kp > 0.0):
        raise SampledDesignError("k_p, k_d", (kp, kd), "gains > 0")
    t = timing.period
    if timing.closed_form:
        return a_max(kp * t / kd) / (kd * t)

    def stable(mu: float) -> bool:
        return spectral_radius(timing, kp, kd, mu) < 1.0

    lo = 1e-6 / (kd * t)
    if not stable(lo):
        raise SampledDesignError(
            "gains", (kp, kd), f"gains whose loop is stable at small input gain (T_s = {t:g} s)"
        )
    hi = lo
    while stable(hi):
        lo, hi = hi, hi * 1.25
        if hi > 1e6 / (kd * t):
            return math.inf
    while hi - lo > rel_tol * lo:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


INTEGRAL_REL_TOL = 1e-6
"""Relative tolerance of :func:`integral_gain_max` on K (its bisection's bracket)."""


def integral_gain_max(
    timing: DriveTiming,
    kp: float,
    kd: float,
    p12: float,
    p22: float,
    mu: float = 1.0,
    damping: float = 0.0,
    *,
    rel_tol: float = INTEGRAL_REL_TOL,
) -> float:
    """K_max: the largest integral gain K with the one-joint loop with :class:`IntegralAction`
    stable (spectral radius < 1) at input gain ``mu``.

    Doubles K from K_0 = 1e-6 k_p until the loop is unstable, then bisects that first
    crossing to ``rel_tol`` relative (the returned K is the stable end: radius < 1 there,
    >= 1 at K (1 + rel_tol)); inf if still stable at 1e12 K_0. At K = 0 the state F adds
    the eigenvalue z = 1; for K > 0 small it moves inside the unit circle wherever the
    frozen loop is stable and p_12 > 0 (F is then a negative feedback on e), so the scan
    starts stable.

    Args:
        kp, kd: the loop's gains (acceleration units; with the layer's slope if it is on).
        p12, p22: s = p_12 e + p_22 ed.
        mu: the input gain G of the one joint (> 0).
        damping: the joint's viscous friction in the law's units, b g_hat [1/s] (>= 0).

    Raises:
        SampledDesignError: the loop is unstable at K_0 (the gains fail without F).
    """
    if not (math.isfinite(mu) and mu > 0.0):
        raise SampledDesignError("mu", mu, "an input gain > 0")
    if not (math.isfinite(damping) and damping >= 0.0):
        raise SampledDesignError("damping", damping, "a viscous friction b g_hat >= 0 [1/s]")

    def stable(k: float) -> bool:
        a = IntegralAction(k, p12, p22)
        return spectral_radius(timing, kp, kd, mu, a, damping) < 1.0

    k0 = 1e-6 * kp
    if not stable(k0):
        raise SampledDesignError(
            "k_p, k_d", (kp, kd), f"gains whose loop is stable at mu = {mu:g} without F"
        )
    lo, hi = k0, 2.0 * k0
    while stable(hi):
        lo, hi = hi, 2.0 * hi
        if hi > 1e12 * k0:
            return math.inf
    while hi - lo > rel_tol * lo:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo
