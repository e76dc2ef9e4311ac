"""The sampled-data design of the paper's law: per-joint parameters from local data only.

Derivation: docs/sampled_design.md. Inputs per joint (:class:`JointDrive`): the local
inertia bound m_i (:func:`modarm.sampled.inertia.local_inertia`), the torque limit
tau_max,i and the drive's timing (:class:`~modarm.sampled.local_loop.DriveTiming`: T_s,
the one-period delay, torque lag, velocity filter). Never the robot's M.

The budget. With the law's linear part k_p = k_1 + p_12 / r, k_d = k_2 + p_22 / r (eq. 14,
26) and the boundary layer's slope (below), mu_bar(r) is the largest worst-case normalised
input gain mu = g / g_hat for which the joint's sampled loop is stable for every
mu in (0, mu_bar] (:func:`budget`), shrunk by ``margin``. A joint's plant gain is at most
1 / m_i, and the coupled loop's worst mode at most ``coupling`` (kappa_bar) times a joint's
own, so the loop is stable when every joint keeps

    g_hat_i >= g_min,i = kappa_bar / (m_i mu_bar(r_i))                          (design 1)

Each element (:class:`Element`, all on by default; the paper's law is the controller's
default, this is a named variant of it):

* ``GAIN_FLOOR``: the projection g_hat_i >= g_min,i (the division of eq. 14 uses
  max(g_hat_i, g_min,i); the theta_g update that would lower g_hat_i below it is projected
  out), and g_hat_i(0) = max(theta_0, g_min,i). Never above 1 / m_i (the largest input gain
  the joint can have) while ``HIGH_GAIN`` is on. It is above the joint's own input gain
  1 / M_i (M_i its local inertia, M_i >= m_i) wherever M_i > m_i mu_bar / kappa_bar: there
  the projection set does not contain theta_g*, and what the floor guarantees is the
  linearised loop's stability, not eq. (44) (docs/sampled_design.md, section 4).
* ``HIGH_GAIN``: where even g_min,i = 1 / m_i is not enough (mu_bar(r_paper) < kappa_bar),
  r_i is raised to the smallest r with mu_bar(r) >= kappa_bar, so rho_i = sqrt(r_i / 2)
  (eq. 30 needs r_i <= 2 rho_i^2) and the residual set of eq. (43) grows by rho_i / rho.
* ``ADAPTATION_SCALE``: eta_f and eta_p times g_hat_i(0) / theta_0 (>= 1): the adaptive
  torques f_hat / g_hat and p_hat / g_hat then move at the paper's rate.
* ``ADAPTATION_CAP``: eta_f's scale at most K_max,i / eta_f, so that the theta_f law (27),
  an integral action on s_i of gain K = eta_f eta_scale_f,i |xi_f|^2 (|xi_f|^2 <= 1), keeps
  the joint's own loop stable: eta_scale_f,i = min(eta_scale_i, K_max,i / eta_f), K_max,i
  = :func:`fhat_gain_max` (:func:`~modarm.sampled.local_loop.integral_gain_max` of the loop
  with the layer's slope at mu = 1 / (m_i g_min,i), the joint's own largest normalised
  input gain at its floor, 1 where ``HIGH_GAIN`` sets the floor at 1 / m_i; and with the
  joint's own viscous friction b_i from its module data, d = b_i g_min,i in the law's
  units). eta_p keeps its scale.
* ``BOUNDARY_LAYER``: sgn(s_i) p_hat_i -> sat(s_i / phi_i) p_hat_i with
  phi_i = layer_c_i p_hat_i / g_hat_i, layer_c_i = n_phi (1 + d) p_22 kappa_bar T_s / m_i
  (d = 1 with the delay): n_phi times the width the relay cannot resolve in a sampled loop;
  the theta_p law (29) stops inside the layer. Its slope is in the budget.
* ``PREDICTION``: the law runs on the state predicted at t_{k+1} from the measurement and
  the command in flight (its own model f_hat + g_hat u_{k-1}); needs the delay.
* ``ANTI_WINDUP``: no adaptation (27)-(29) at a control instant whose command exceeds
  tau_max,i (theta does not wind up while the torque saturates).

As T_s -> 0 (docs section 6): mu_bar ~ a_max / (k_d T_s) -> inf, so r_i = r_paper (below
:func:`paper_period`), g_min,i = kappa_bar / (m_i mu_bar) -> 0 linearly in T_s,
g_hat_i(0) = theta_0 and the adaptation scale 1 once g_min,i <= theta_0, K_max,i -> inf
(the continuous-time loop with the integral is stable for every K), the layer width
at a given g_hat, p_hat -> 0 linearly in T_s, the prediction's correction -> 0: the
paper's parameters.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from modarm.sampled.local_loop import (
    DriveTiming,
    SampledDesignError,
    a_max,
    integral_gain_max,
    spectral_radius,
)


class Element(enum.Enum):
    """The named, switchable elements of the design (module docstring)."""

    GAIN_FLOOR = "gain_floor"
    HIGH_GAIN = "high_gain"
    ADAPTATION_SCALE = "adaptation_scale"
    ADAPTATION_CAP = "adaptation_cap"
    BOUNDARY_LAYER = "boundary_layer"
    PREDICTION = "prediction"
    ANTI_WINDUP = "anti_windup"


ALL_ELEMENTS = frozenset(Element)

DEFAULT_ELEMENTS = ALL_ELEMENTS - {Element.PREDICTION}
"""The design's default: every element but the prediction, which the derivation supports
only where g_hat is accurate (docs/sampled_design.md, section 5)."""

GRID = 12
"""Points of the mu grid on which stability on (0, mu_bar] is checked (log-spaced)."""


@dataclass(frozen=True)
class SampledDesign:
    """Options of the design.

    Args:
        elements: the elements switched on (:class:`Element`).
        coupling: kappa_bar >= 1, the allowance for the coupled loop: the design holds
            wherever lambda_max(M(q)^-1 diag(m)) <= kappa_bar (a global number the design
            does not know; the study reports it per assembly).
        margin: the budget is mu_bar x (1 - margin) (0 <= margin < 1), room for what the
            linearisation leaves out (the slope of f_hat, Coriolis terms).
        layer_factor: n_phi >= 1, the boundary layer's width in units of the relay's
            unresolvable width.
    """

    elements: frozenset[Element] = DEFAULT_ELEMENTS
    coupling: float = 5.0
    margin: float = 0.1
    layer_factor: float = 2.0

    def __post_init__(self) -> None:
        els = frozenset(self.elements)
        bad = [e for e in els if not isinstance(e, Element)]
        if bad:
            raise SampledDesignError("elements", bad[0], ", ".join(e.value for e in Element))
        object.__setattr__(self, "elements", els)
        if not (math.isfinite(self.coupling) and self.coupling >= 1.0):
            raise SampledDesignError("coupling", self.coupling, "kappa_bar >= 1")
        if not (0.0 <= self.margin < 1.0):
            raise SampledDesignError("margin", self.margin, "a fraction in [0, 1)")
        if not (math.isfinite(self.layer_factor) and self.layer_factor >= 1.0):
            raise SampledDesignError("layer_factor", self.layer_factor, "n_phi >= 1")

    def has(self, element: Element) -> bool:
        return element in self.elements

    def to_dict(self) -> dict:
        return {
            "elements": sorted(e.value for e in self.elements),
            "coupling": self.coupling,
            "margin": self.margin,
            "layer_factor": self.layer_factor,
        }


@dataclass(frozen=True)
class JointDrive:
    """What one joint's controller may know: its own module's data and its drive's timing.

    Args:
        inertia: m_i, the local inertia bound [kg.m^2] (> 0).
        torque_limit: tau_max,i [N.m] (> 0; +inf = none given).
        timing: the drive's timing (T_s, delay, lag, velocity filter).
        damping: b_i, the joint's viscous friction [N.m.s/rad] (>= 0; 0 = none given).
    """

    inertia: float
    torque_limit: float
    timing: DriveTiming
    damping: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.inertia) and self.inertia > 0.0):
            raise SampledDesignError(
                "inertia",
                self.inertia,
                "a local inertia bound > 0 [kg.m^2] (the module gives no rotor inertia and "
                "no carried segment: declare one)",
            )
        if not self.torque_limit > 0.0:
            raise SampledDesignError("torque_limit", self.torque_limit, "> 0 [N.m] or inf")
        if not (math.isfinite(self.damping) and self.damping >= 0.0):
            raise SampledDesignError("damping", self.damping, "a viscous friction >= 0 [N.m.s/rad]")


@dataclass(frozen=True)
class LinearPart:
    """The law's linear part for one r: gains of eq. (14), (26) in acceleration units."""

    r: float
    rho: float
    p12: float
    p22: float
    kp: float
    kd: float


def linear_part(k: tuple[float, float], q: object, r: float, rho: float) -> LinearPart:
    """k_p = k_1 + p_12 / r, k_d = k_2 + p_22 / r with P from eq. (30) at (r, rho)."""
    from modarm.control.riccati import solve_riccati_like

    p = solve_riccati_like(k, q, r, rho)
    p12, p22 = float(p[0, 1]), float(p[1, 1])
    return LinearPart(r, rho, p12, p22, k[0] + p12 / r, k[1] + p22 / r)


def _layer_slope(lin: LinearPart, timing: DriveTiming, mu: float, opts: SampledDesign) -> float:
    """l = p_hat / phi at the worst case mu (g_hat at its floor) [1 / (rad/s^2)]:
    phi = n_phi (1 + d) p_22 mu T_s p_hat."""
    if not opts.has(Element.BOUNDARY_LAYER):
        return 0.0
    d = 1.0 if timing.delay else 0.0
    return 1.0 / (opts.layer_factor * (1.0 + d) * lin.p22 * mu * timing.period)


def stable_up_to(lin: LinearPart, timing: DriveTiming, mu: float, opts: SampledDesign) -> bool:
    """The joint's loop (layer slope designed for mu) is stable on (0, mu]: by (3) on the
    closed-form drive, else at GRID log-spaced points of [1e-3 mu, mu]."""
    slope = _layer_slope(lin, timing, mu, opts)
    kp, kd = lin.kp + lin.p12 * slope, lin.kd + lin.p22 * slope
    ratio = kp * timing.period / kd
    if timing.closed_form and ratio <= 0.4:  # (3) holds on the whole ray (0, mu]
        return mu * kd * timing.period < a_max(ratio)
    for m in np.geomspace(mu * 1e-3, mu, GRID):
        if spectral_radius(timing, kp, kd, float(m)) >= 1.0:
            return False
    return True


@functools.lru_cache(maxsize=1024)
def budget(lin: LinearPart, timing: DriveTiming, opts: SampledDesign) -> float:
    """mu_bar: the largest mu with :func:`stable_up_to`, times (1 - margin).

    Scans mu = 4^j 1e-3 / (k_d T_s) upwards to the first failure after a success, then
    bisects (1e-3 relative); inf if still stable at 1e6 / (k_d T_s).

    Raises:
        SampledDesignError: no mu of the scan is stable (the law cannot run on this drive).
    """
    t = timing.period
    mu, top = 1e-3 / (lin.kd * t), 1e6 / (lin.kd * t)
    lo = None
    while mu <= top:
        if stable_up_to(lin, timing, mu, opts):
            lo = mu
        elif lo is not None:
            break
        mu *= 4.0
    else:
        if lo is not None:
            return math.inf
    if lo is None:
        raise SampledDesignError(
            "r", lin.r, f"a law whose sampled loop is stable for some input gain (T_s = {t:g} s)"
        )
    hi = 4.0 * lo
    while hi - lo > 1e-3 * lo:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if stable_up_to(lin, timing, mid, opts) else (lo, mid)
    return lo * (1.0 - opts.margin)


@functools.lru_cache(maxsize=1024)
def fhat_gain_max(
    lin: LinearPart,
    timing: DriveTiming,
    opts: SampledDesign,
    mu_bar: float,
    mu: float,
    damping: float = 0.0,
) -> float:
    """K_max: the largest gain K = eta_f eta_scale_f |xi_f|^2 of the theta_f law (27), an
    integral action on s_i (:class:`~modarm.sampled.local_loop.IntegralAction`), with which
    the joint's loop (the law's linear part at ``lin`` and the layer's slope designed for
    ``mu_bar``; the plant's viscous friction ``damping`` = b g_hat [1/s]) is stable at input
    gain ``mu`` [1/s^3 in acceleration units per unit s];
    :func:`~modarm.sampled.local_loop.integral_gain_max`, 1e-6 relative."""
    slope = _layer_slope(lin, timing, mu_bar, opts)
    kp, kd = lin.kp + lin.p12 * slope, lin.kd + lin.p22 * slope
    return integral_gain_max(timing, kp, kd, lin.p12, lin.p22, mu, damping)


@dataclass(frozen=True)
class JointDesign:
    """The design of one joint.

    Attributes:
        r, rho: r_i, rho_i of eq. (26), (30) (the paper's unless ``HIGH_GAIN`` raised them).
        kp, kd: the law's linear gains at r_i (acceleration units).
        mu_bar: the budget: worst-case normalised input gain the loop holds.
        g_floor: g_min,i (None: ``GAIN_FLOOR`` off).
        theta_g0: g_hat_i(0) (the start value of every theta_g entry).
        eta_scale: factor on eta_p (1: ``ADAPTATION_SCALE`` off).
        eta_scale_f: factor on eta_f: eta_scale, at most fhat_gain_max / eta_f with
            ``ADAPTATION_CAP``.
        fhat_gain_max: K_max,i, the largest theta_f integral gain eta_f eta_scale_f the
            joint's loop holds (:func:`fhat_gain_max`; None: ``ADAPTATION_CAP`` off).
        damping: b_i [N.m.s/rad], the joint's viscous friction the cap's loop counts.
        layer_c: phi_i = layer_c p_hat / g_hat [same units as s] (None: layer off).
        predict: the one-step prediction is on.
        anti_windup_limit: tau_max,i for the anti-windup (None: off).
        inertia: m_i [kg.m^2]; timing: the drive's timing.
        guarantee: what the linearised analysis covers, in words.
    """

    r: float
    rho: float
    kp: float
    kd: float
    mu_bar: float
    g_floor: float | None
    theta_g0: float
    eta_scale: float
    eta_scale_f: float
    fhat_gain_max: float | None
    layer_c: float | None
    predict: bool
    anti_windup_limit: float | None
    inertia: float
    timing: DriveTiming
    guarantee: str
    damping: float = 0.0

    def to_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out["timing"] = dataclasses.asdict(self.timing)
        for k in ("mu_bar", "anti_windup_limit", "fhat_gain_max"):
            if out[k] is not None and not math.isfinite(out[k]):
                out[k] = None
        return out


@dataclass(frozen=True)
class Design:
    """The design of every joint, with the options and the paper's parameters it started
    from (``base``: a :class:`~modarm.control.ControllerParams`)."""

    joints: tuple[JointDesign, ...]
    options: SampledDesign
    base: object = field(repr=False)

    def to_dict(self) -> dict:
        return {
            "options": self.options.to_dict(),
            "joints": [j.to_dict() for j in self.joints],
        }


def _high_gain_r(base, timing: DriveTiming, opts: SampledDesign, need: float) -> LinearPart:
    """The smallest r >= r_paper with budget(r) >= need (bisection on log r)."""
    k, q = base.k, base.q
    lo_r = base.r
    hi_r = lo_r
    for _ in range(40):
        hi_r *= 2.0
        lin = linear_part(k, q, hi_r, max(base.rho, math.sqrt(hi_r / 2.0)))
        if budget(lin, timing, opts) >= need:
            break
    else:
        raise SampledDesignError(
            "coupling",
            opts.coupling,
            f"an allowance the drive can hold: even r = {hi_r:g} (k_d -> k_2 = {k[1]:g}) "
            f"leaves the budget below {need:g} at T_s = {timing.period:g} s",
        )
    for _ in range(50):
        mid = math.sqrt(lo_r * hi_r)
        lin = linear_part(k, q, mid, max(base.rho, math.sqrt(mid / 2.0)))
        if budget(lin, timing, opts) >= need:
            hi_r = mid
        else:
            lo_r = mid
        if hi_r / lo_r < 1.0 + 1e-3:
            break
    return linear_part(k, q, hi_r, max(base.rho, math.sqrt(hi_r / 2.0)))


def _timing(drive: JointDrive, opts: SampledDesign) -> DriveTiming:
    predict = opts.has(Element.PREDICTION) and drive.timing.delay
    return dataclasses.replace(drive.timing, predict=predict)


def design_joint(base, drive: JointDrive, opts: SampledDesign | None = None) -> JointDesign:
    """The design of one joint (module docstring) from the paper's parameters ``base`` (a
    :class:`~modarm.control.ControllerParams`) and the joint's local data."""
    opts = SampledDesign() if opts is None else opts
    timing = _timing(drive, opts)
    m = drive.inertia
    theta0 = base.theta0
    lin = linear_part(base.k, base.q, base.r, base.rho)
    mu = budget(lin, timing, opts)
    floor_on, high_on = opts.has(Element.GAIN_FLOOR), opts.has(Element.HIGH_GAIN)
    if floor_on:
        # the worst joint input gain 1 / m_i times kappa_bar must fit: g_min = kappa / (m mu)
        if high_on and mu < opts.coupling:
            lin = _high_gain_r(base, timing, opts, opts.coupling)
            mu = budget(lin, timing, opts)
        g_floor = opts.coupling / (m * mu) if math.isfinite(mu) else 0.0
        theta_g0 = max(theta0, g_floor)
        guarantee = (
            f"linearised loop stable wherever lambda_max(M^-1 diag(m)) <= {opts.coupling:g} "
            "and g_hat >= g_floor (projection)"
        )
    else:
        g_floor = None
        theta_g0 = theta0
        need = opts.coupling / (m * theta0)
        if high_on and mu < need:
            lin = _high_gain_r(base, timing, opts, need)
            mu = budget(lin, timing, opts)
        guarantee = (
            f"linearised loop stable wherever lambda_max(M^-1 diag(m)) <= {opts.coupling:g} "
            f"while g_hat stays >= theta_0 = {theta0:g} (no floor: not enforced)"
        )
    if not high_on and floor_on is False and mu < opts.coupling / (m * theta0):
        guarantee = "none: the paper's parameters exceed the budget of this drive"
    eta_scale = max(1.0, theta_g0 / theta0) if opts.has(Element.ADAPTATION_SCALE) else 1.0
    eta_scale_f, k_max = eta_scale, None
    if opts.has(Element.ADAPTATION_CAP):
        # the joint's own largest normalised gain: plant gain <= 1 / m_i, g_hat >= its floor
        g_low = g_floor if g_floor is not None and g_floor > 0.0 else theta0
        mu_own = 1.0 / (m * g_low)
        try:
            k_max = fhat_gain_max(lin, timing, opts, mu, mu_own, drive.damping * g_low)
        except SampledDesignError:  # the frozen loop itself fails there: nothing to cap
            guarantee += f"; adaptation cap: none (the loop fails at mu = {mu_own:g} without F)"
        else:
            eta_scale_f = min(eta_scale, k_max / base.eta_f)
    layer_c = None
    if opts.has(Element.BOUNDARY_LAYER):
        d = 1.0 if timing.delay else 0.0
        layer_c = opts.layer_factor * (1.0 + d) * lin.p22 * opts.coupling * timing.period / m
    limit = drive.torque_limit if opts.has(Element.ANTI_WINDUP) else None
    return JointDesign(
        r=lin.r,
        rho=lin.rho,
        kp=lin.kp,
        kd=lin.kd,
        mu_bar=mu,
        g_floor=g_floor,
        theta_g0=theta_g0,
        eta_scale=eta_scale,
        eta_scale_f=eta_scale_f,
        fhat_gain_max=k_max,
        layer_c=layer_c,
        predict=timing.predict,
        anti_windup_limit=limit,
        inertia=m,
        timing=timing,
        guarantee=guarantee,
        damping=drive.damping,
    )


def design(base, drives, opts: SampledDesign | None = None) -> Design:
    """:func:`design_joint` for every joint (each from its own data only)."""
    opts = SampledDesign() if opts is None else opts
    return Design(tuple(design_joint(base, d, opts) for d in drives), opts, base)


def paper_period(base, timing: DriveTiming, opts: SampledDesign | None = None) -> float:
    """The longest T_s (same drive otherwise) at which the design keeps r = r_paper: the
    budget at the paper's gains reaches kappa_bar (bisection on log T_s, 1e-4 relative)."""
    opts = SampledDesign() if opts is None else opts
    lin = linear_part(base.k, base.q, base.r, base.rho)

    def ok(t: float) -> bool:
        return (
            budget(
                lin,
                _timing(JointDrive(1.0, math.inf, dataclasses.replace(timing, period=t)), opts),
                opts,
            )
            >= opts.coupling
        )

    lo, hi = 1e-7, 1e-7
    while ok(hi):
        lo, hi = hi, hi * 2.0
    while hi / lo > 1.0 + 1e-4:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo
