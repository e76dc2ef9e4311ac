"""``fuzzy_sampled``: the paper's law with the sampled-data design, a plugin controller.

The law is the paper's (eq. 10-14, 26-29: :func:`modarm.control.law.joint_law`, called
unchanged), with per-joint numbers from :func:`modarm.sampled.design.design`
(docs/sampled_design.md): r_i, rho_i and P_i (``HIGH_GAIN``), the projection floor g_min,i
and theta_g's start value (``GAIN_FLOOR``), eta_p scaled by eta_scale_i and eta_f by
eta_scale_f,i (``ADAPTATION_SCALE``, capped by ``ADAPTATION_CAP``), and
two elements the kernel adds around the paper's law:

* boundary layer (``BOUNDARY_LAYER``, layer_c_i > 0): with phi_i = layer_c_i p_hat_i /
  g_div_i, the switching term -sgn(s_i) p_hat_i of (14) becomes -p_hat_i sat(s_i / phi_i)
  = -clip(s_i g_div_i / layer_c_i, -p_hat_i, p_hat_i), and the theta_p law (29) is off while
  |s_i| <= phi_i. Both by the paper's own law: the reference acceleration handed to it is
  ydd_ir + (sgn(s_i) - sat(s_i / phi_i)) p_hat_i (so eq. 14 gives the layer's torque and eq.
  28 adapts with it), and its dead zone is max(dead_zone, phi_i);
* anti-windup (``ANTI_WINDUP``, limit tau_max,i): every d z_i / dt is 0 while |u_i| >
  tau_max,i (the drive saturates the torque; theta does not wind up).

With every element off the tables are the paper's and the law is the paper's
(``tests/test_sampled_controller.py``). The one-step prediction (``PREDICTION``) is derived
in the note but not in this kernel: asking for it is an error, never a silent substitute.

The drive the design is for is the run's actuator profile (``drive``, which the core
passes: ``modarm simulate paper_a --profile hebi --controller fuzzy_sampled``), or the
profile named by ``profile`` (to run the design made for one drive on another, e.g. its
continuous-time ideal run: ``--profile ideal --param profile=hebi``), with ``period`` and
``delay`` overriding its control period and computation delay. Each joint's data: its
local inertia bound m_i from its own module data
(:func:`modarm.sampled.inertia.local_inertia`) and its effort limit under that profile;
never the robot's M.
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from modarm.actuation.profile import ActuatorProfile, get_profile
from modarm.control import law as L
from modarm.control.kernel import DecentralizedLaw, kernel
from modarm.control.params import ControllerParams
from modarm.control.tables import fuzzy_tables, gains_row
from modarm.fuzzy.kernels import basis_1d, membership_grades, weighted_sum
from modarm.fuzzy.tables import law_scratch
from modarm.sampled.design import Design, Element, SampledDesign, design
from modarm.sampled.drives import joint_drives, timing_of
from modarm.sampled.inertia import InertiaBound
from modarm.sampled.local_loop import SampledDesignError


class SampledTables(NamedTuple):
    """Tables of ``fuzzy_sampled``: one gains row per joint (``law.G_*``, shape (n,
    GAINS_SIZE)), the boundary layer's layer_c_i (n,) (0 = off), the anti-windup limits
    tau_max,i (n,) [N.m] (inf = off), the fuzzy systems and the law's scratch (shared), and
    ``row``, a (GAINS_SIZE,) buffer for the row the law is called with."""

    gains: np.ndarray
    layer: np.ndarray
    limit: np.ndarray
    fuzzy: object
    scratch: object
    row: np.ndarray


@kernel
def sampled_law(tab, i, q, qd, y, yd, ydd, z, dz):
    """u_i and d z_i / dt of joint i (module docstring).

    Returns:
        (u_i [N.m], g_div_i (the law's divisor), inside: 1.0 while |s_i| < phi_i else 0.0).
    """
    g = tab.gains[i]
    row = tab.row
    for k in range(len(row)):
        row[k] = g[k]
    c = tab.layer[i]
    ydd_law = ydd
    inside = 0.0
    fz = tab.fuzzy
    sc = tab.scratch
    nr = len(sc.xi_f)
    mq = len(sc.mu_q)
    ms = len(sc.mu_s)
    membership_grades(fz.q, q, sc.mu_q)
    basis_1d(fz.q, q, sc.mu_q)
    g_hat = weighted_sum(z, nr, sc.mu_q, mq)  # (11)
    g_div = g_hat
    if g[L.G_PROJECTION] != 0.0 and g_hat < g[L.G_G_MIN]:
        g_div = g[L.G_G_MIN]
    if c > 0.0 and g_div > 0.0:
        s = g[L.G_P12] * (q - y) + g[L.G_P22] * (qd - yd)
        abs_s = abs(s)
        membership_grades(fz.s, abs_s, sc.mu_s)
        basis_1d(fz.s, abs_s, sc.mu_s)
        p_hat = weighted_sum(z, nr + mq, sc.mu_s, ms)  # (12)
        if p_hat > 0.0:
            w = s * g_div / c  # p_hat s / phi
            sat = w
            if sat > p_hat:
                sat = p_hat
            elif sat < -p_hat:
                sat = -p_hat
            else:
                inside = 1.0
            ydd_law = ydd + L.sgn(s) * p_hat - sat
            phi = c * p_hat / g_div
            if phi > row[L.G_DEAD_ZONE]:
                row[L.G_DEAD_ZONE] = phi
    u = L.joint_law(row, fz, sc, q, qd, y, yd, ydd_law, z, 0, dz)[0]
    if abs(u) > tab.limit[i]:
        for k in range(nr + mq + ms):
            dz[k] = 0.0
    return u, g_div, inside


@kernel
def sampled_kernel(tab, i, t, q, qd, y, yd, ydd, z, dz):
    """u_i of ``fuzzy_sampled`` (:func:`sampled_law`)."""
    return sampled_law(tab, i, q, qd, y, yd, ydd, z, dz)[0]


@kernel
def sampled_stiff(tab, i, t, q, qd, y, yd, ydd, z, dz):
    """The linear high-gain part through M^-1: kp_i = (k1 + p12 / r_i) / g_div_i + p12 /
    layer_c_i inside the layer (its slope), kd_i likewise with k2, p22; (0, 0) while
    g_div_i <= 0."""
    g = tab.gains[i]
    u, g_div, inside = sampled_law(tab, i, q, qd, y, yd, ydd, z, dz)
    if g_div <= 0.0:
        return 0.0, 0.0
    kp = (g[L.G_K1] + g[L.G_P12] / g[L.G_R]) / g_div
    kd = (g[L.G_K2] + g[L.G_P22] / g[L.G_R]) / g_div
    if inside != 0.0:
        c = tab.layer[i]
        kp += g[L.G_P12] / c
        kd += g[L.G_P22] / c
    return kp, kd


def _elements(value: object) -> frozenset[Element]:
    """``"default"``, ``"all"``, ``"none"`` / ``""``, names joined by ',' or '+', or Elements."""
    from modarm.sampled.design import ALL_ELEMENTS, DEFAULT_ELEMENTS

    if value is None or value == "default":
        return DEFAULT_ELEMENTS
    if isinstance(value, str):
        if value == "all":
            return ALL_ELEMENTS
        names = [v.strip() for v in value.replace("+", ",").split(",") if v.strip()]
        if names == ["none"]:
            names = []
        out = []
        for nm in names:
            try:
                out.append(Element(nm))
            except ValueError as err:
                allowed = "default, all, none or names joined by '+': " + ", ".join(
                    e.value for e in Element
                )
                raise SampledDesignError("elements", nm, allowed) from err
        return frozenset(out)
    return frozenset(value)


def _profile(profile: object, drive: object, period: object, delay: object) -> ActuatorProfile:
    """The drive the design is for: ``profile`` (a name or a profile), else the run's
    ``drive``, with ``period`` / ``delay`` overriding its timing.

    Raises:
        SampledDesignError: neither gives a control period (a continuous-time run, e.g.
            ``ideal``, with no ``profile`` naming the drive to design for).
    """
    given = profile if profile is not None else drive
    if given is None:
        raise SampledDesignError(
            "profile", None, "the drive the design is for (--param profile=NAME)"
        )
    prof = given if isinstance(given, ActuatorProfile) else get_profile(str(given))
    changes: dict[str, object] = {}
    if period is not None:
        changes["control_period"] = float(period)
    if delay is not None:
        changes["computation_delay"] = bool(delay)
    prof = prof.replace(**changes) if changes else prof
    if prof.control_period is None:
        raise SampledDesignError(
            "profile",
            prof.name.value,
            "a drive with a control period (module, hebi, industrial with "
            "--control-period), or --param profile=NAME naming the drive the design is for",
        )
    return prof


def effort_limits(model, profile: ActuatorProfile) -> np.ndarray:
    """Each joint's torque limit [N.m] under ``profile`` (inf where it applies none)."""
    n = model.nv
    if profile.effort_limit is not None:
        lim = np.full(n, float(profile.effort_limit))
    elif profile.effort_limits:
        lim = np.asarray(model.effortLimit, dtype=float).copy()
    else:
        return np.full(n, math.inf)
    lim = lim * profile.effort_scale
    return np.where(np.isfinite(lim) & (lim > 0.0), lim, math.inf)


class SampledFuzzyController(DecentralizedLaw):
    """The paper's law with the sampled-data design (module docstring).

    Args:
        reference: joint references.
        plant: the plant (its module data give each joint's local inertia bound and effort
            limit; the design never uses its M(q)).
        drive: the run's actuator profile (the core passes it); the design's drive unless
            ``profile`` names another.
        profile: the drive the design is for: an actuator profile name (``module``,
            ``hebi``, ``industrial``) or an
            :class:`~modarm.actuation.profile.ActuatorProfile` with a control period (None:
            ``drive``).
        period: T_s [s] overriding the profile's control period.
        delay: 1 / 0 overriding the profile's one-period computation delay.
        elements: the design's elements (``default``: all but prediction; ``none``: the
            paper's numbers; names joined by '+').
        coupling, margin, layer_factor: :class:`~modarm.sampled.design.SampledDesign`.
        bound: the local inertia bound, ``segment`` or ``rotor``
            (:class:`~modarm.sampled.inertia.InertiaBound`).
        params: the paper's parameters the design starts from (the paper's by default).
    """

    name = "fuzzy_sampled"
    accuracy_step = 5e-5  # outside its layer the switching term still chatters (eq. 14)
    joint_kernel = sampled_kernel
    stiff_kernel = sampled_stiff

    def __init__(
        self,
        reference,
        plant,
        drive: ActuatorProfile | None = None,
        profile: object = None,
        period: float | None = None,
        delay: float | None = None,
        elements: object = "default",
        coupling: float = 5.0,
        margin: float = 0.1,
        layer_factor: float = 2.0,
        bound: str = "segment",
        params: ControllerParams | None = None,
    ) -> None:
        super().__init__(reference)
        self.params = params if params is not None else ControllerParams()
        self.profile = _profile(profile, drive, period, delay)
        els = _elements(elements)
        if Element.PREDICTION in els:
            raise SampledDesignError(
                "elements",
                "prediction",
                "the elements this controller implements (the prediction of "
                "docs/sampled_design.md section 5 is derived, not implemented): "
                + ", ".join(e.value for e in Element if e is not Element.PREDICTION),
            )
        self.options = SampledDesign(
            elements=els,
            coupling=float(coupling),
            margin=float(margin),
            layer_factor=float(layer_factor),
        )
        try:
            self.bound = InertiaBound(str(getattr(bound, "value", bound)))
        except ValueError as err:
            raise SampledDesignError(
                "bound", bound, ", ".join(b.value for b in InertiaBound)
            ) from err
        model = plant.model
        if model.nv != self.n:
            raise SampledDesignError(
                "plant", f"{model.nv} joints", f"a plant of the reference's {self.n} joints"
            )
        self.timing = timing_of(self.profile)
        self.limits = effort_limits(model, self.profile)
        drives = joint_drives(model, self.limits, self.timing, self.bound)
        self.design: Design = design(self.params, drives, self.options)
        fz = fuzzy_tables(self.params)
        self._sizes = (len(fz.rule_q), len(fz.q.centres), len(fz.s.centres))
        self.joint_state_size = sum(self._sizes)

    def joint_params(self, i: int) -> ControllerParams:
        """The paper's parameters with joint i's r_i, rho_i (P_i from eq. 30 at them)."""
        j = self.design.joints[i]
        if j.r == self.params.r and j.rho == self.params.rho:
            return self.params
        return dataclasses.replace(self.params, r=j.r, rho=j.rho)

    def gains(self) -> np.ndarray:
        """The gains rows (n, GAINS_SIZE) (``law.G_*``), one per joint."""
        rows = np.empty((self.n, L.GAINS_SIZE))
        for i, j in enumerate(self.design.joints):
            g = gains_row(self.joint_params(i))
            g[L.G_ETA_F] *= j.eta_scale_f
            g[L.G_ETA_P] *= j.eta_scale
            if j.g_floor is not None:
                base = g[L.G_G_MIN] if g[L.G_PROJECTION] != 0.0 else 0.0
                g[L.G_G_MIN] = max(base, j.g_floor)
                g[L.G_PROJECTION] = 1.0
            rows[i] = g
        return rows

    def law_constants(self):
        """The per-joint constants the guarantees read (:mod:`modarm.hinf.constants`): P_i of
        eq. (30) at r_i, rho_i; rho_i; eta_f and eta_p scaled (each by its own factor), eta_g
        the paper's; the paper's bases and Q (the design keeps them)."""
        from modarm.control.joint import JointController
        from modarm.hinf.constants import LawConstants

        js = self.design.joints
        prm = self.params
        return LawConstants(
            np.array([np.asarray(self.joint_params(i).p, dtype=float) for i in range(self.n)]),
            np.asarray(prm.q, dtype=float),
            np.array([j.rho for j in js], dtype=float),
            np.array([prm.eta_f * j.eta_scale_f for j in js]),
            np.full(self.n, float(prm.eta_g)),
            np.array([prm.eta_p * j.eta_scale for j in js]),
            JointController(prm),
            tuple(self.joint_slice(i) for i in range(self.n)),
        )

    def tables(self) -> SampledTables:
        fz = fuzzy_tables(self.params)
        joints = self.design.joints
        layer = np.array([j.layer_c if j.layer_c is not None else 0.0 for j in joints])
        limit = np.array(
            [j.anti_windup_limit if j.anti_windup_limit is not None else math.inf for j in joints]
        )
        return SampledTables(
            self.gains(), layer, limit, fz, law_scratch(fz), np.zeros(L.GAINS_SIZE)
        )

    def initial_state(self) -> np.ndarray:
        """z_i = [theta_f = theta_0, theta_g = theta_g0,i, theta_p = theta_0] per joint."""
        nr, mq, _ = self._sizes
        z = np.full((self.n, self.joint_state_size), float(self.params.theta0))
        for i, j in enumerate(self.design.joints):
            z[i, nr : nr + mq] = j.theta_g0
        return z.ravel()

    def to_dict(self) -> dict:
        d = super().to_dict()
        d["params"] = self.params.to_dict()
        d["profile"] = self.profile.to_dict()
        d["bound"] = self.bound.value
        d["design"] = self.design.to_dict()
        d["gains"] = self.gains().tolist()
        return d

    def describe(self) -> str:
        js = self.design.joints
        r = ", ".join(f"{j.r:.3g}" for j in js)
        floor = ", ".join(f"{j.g_floor:.3g}" if j.g_floor is not None else "-" for j in js)
        els = "+".join(sorted(e.value for e in self.options.elements)) or "none"
        return (
            f"fuzzy_sampled ({els}; T_s = {self.timing.period:g} s, "
            f"delay {int(self.timing.delay)}; r = [{r}], g_min = [{floor}])"
        )
