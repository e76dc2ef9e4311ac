"""Numerical verification of the subsystem split (eq. 2-5) of one assembly.

:func:`verify_plant` draws random states (fixed seed) and checks, on the batch:

============================  =================================================  ==========
check                         value                                              passes if
============================  =================================================  ==========
``quadrature``                max |local torque(3/5 points) - (4/7 points)|      <= tol
``eq2_eq3_split``             max |M_i qdd_i + C_i qd_i + G_i + Z_i - RNEA_i|    <= tol
``eq5_state_space``           max |f_i + g_i u_i + h_i - qdd_i(ABA)|             <= tol
``local_christoffel``         max |k_i - 1/2 dM_i/dq_i|                          <= tol
``local_inertia_positive``    min_i min_{q_i} M_i(q_i)                           > 0
``interconnection_ratio``     max_i max|Z_i| / max|RNEA_i| on the samples        (info)
``assumption2_strength``      max_ij d_ij of eq. (13), s_j := qd_j               (info)
``mujoco_mass_matrix``        max |M - M_mujoco|                                 <= 1e-9
``mujoco_bias``               max |C qd + G - qfrc_bias|                         <= 1e-9
============================  =================================================  ==========

Here Z_i is computed term by term from eq. (3) with the plant's CRBA M, Christoffel C
and G (not from RNEA), so the second and third rows test the split against Pinocchio's
RNEA and ABA. Tolerances are ``rtol * (1 + max |reference|)`` with rtol = 1e-9; the
round-off observed on the shipped assemblies is ~1e-14 relative. The
``assumption2_strength`` row uses s_j := qd_j (errors measured against rest with
P_j B_j = [0, 1]^T) because no controller is involved; call
:func:`modarm.decomposition.interconnection_bound_along` with a closed-loop run's s for
the real figure.

The MuJoCo rows (``Engine.MUJOCO``) load the exported URDF in MuJoCo (visual and
collision elements removed, ``balanceinertia="false"``, armature copied from the model)
and compare the joint-space inertia and the bias forces with Pinocchio.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np

from modarm.decomposition import (
    Decomposition,
    JointKind,
    LocalSplit,
    QuadratureSpec,
    estimate_interconnection_bound,
    joint_kinds,
)
from modarm.errors import VerificationError
from modarm.plant.mujoco_bridge import compare_with_mujoco
from modarm.plant.plant import Plant


class CheckKind(Enum):
    """How a check's value is judged."""

    UPPER_BOUND = "<="  # passes if value <= tolerance
    LOWER_BOUND = ">"  # passes if value > tolerance
    INFO = "info"  # reported, never fails


class Engine(Enum):
    """Second dynamics engines to compare against (the simulation's compiled / plain path is
    :class:`modarm.sim.config.Backend`, another concept)."""

    MUJOCO = "mujoco"


QUANTITY = {
    "quadrature": "max |local torque, 3/5 - 4/7 points|",
    "eq2_eq3_split": "max |split torque - RNEA|",
    "eq5_state_space": "max |f + g u + h - ABA qdd|",
    "local_christoffel": "max |k_i - dM_i/dq_i / 2|",
    "local_inertia_positive": "min over i, q_i of M_i(q_i)",
    "interconnection_ratio": "max_i max|Z_i| / max|RNEA_i|",
    "assumption2_strength": "max d_ij of eq. (13), s = qd",
    "mujoco_mass_matrix": "max |M - M_mujoco|",
    "mujoco_bias": "max |C qd + G - qfrc_bias|",
}
"""What each check's value is (the table's ``value is`` column; rows in the module docstring)."""


@dataclass(frozen=True)
class Check:
    """One row of the verification table.

    Attributes:
        name: check identifier (see the module table).
        value: the measured figure (max error, minimum, ratio, ...).
        tolerance: the bound it is compared with (None for INFO rows).
        kind: how value and tolerance are compared.
        unit: unit of value and tolerance.
        detail: where the figure was attained (joint, sample), free text.
    """

    name: str
    value: float
    tolerance: float | None
    kind: CheckKind
    unit: str = ""
    detail: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.kind, CheckKind):
            raise VerificationError(f"check '{self.name}': kind must be a CheckKind")
        if self.kind is not CheckKind.INFO and self.tolerance is None:
            raise VerificationError(f"check '{self.name}': a tolerance is required")

    @property
    def passed(self) -> bool:
        """Whether the check passes (INFO rows always pass; NaN never does)."""
        if self.kind is CheckKind.INFO:
            return True
        if not np.isfinite(self.value):
            return False
        if self.kind is CheckKind.UPPER_BOUND:
            return bool(self.value <= self.tolerance)
        return bool(self.value > self.tolerance)

    def to_dict(self) -> dict:
        """JSON-ready row."""
        return {
            "check": self.name,
            "value_is": QUANTITY.get(self.name, ""),
            "value": float(self.value),
            "tolerance": None if self.tolerance is None else float(self.tolerance),
            "comparison": self.kind.value,
            "unit": self.unit,
            "passed": self.passed,
            "detail": self.detail,
        }


@dataclass(frozen=True)
class VerificationReport:
    """The result table of :func:`verify_plant`.

    Attributes:
        robot: robot name.
        checks: the rows, in order.
        samples: number of random states.
        seed: seed of the state sampler.
        split: the local split verified.
        d: the Assumption 2 coefficients d_ij behind ``assumption2_strength``, (n, n).
    """

    robot: str
    checks: tuple[Check, ...]
    samples: int
    seed: int
    split: LocalSplit
    d: tuple[tuple[float, ...], ...] = field(default=())

    @property
    def passed(self) -> bool:
        """True if every check passes."""
        return all(c.passed for c in self.checks)

    @property
    def failed(self) -> tuple[Check, ...]:
        """The failing checks."""
        return tuple(c for c in self.checks if not c.passed)

    def __getitem__(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise VerificationError(
            f"no check '{name}'; valid: {', '.join(c.name for c in self.checks)}"
        )

    def table(self) -> str:
        """Plain-text table: check | value is | value | passes if | result (the value of
        each row is named in its ``value is`` column; ``info`` rows never fail)."""
        rows = [("check", "value is", "value", "passes if", "result")]
        for c in self.checks:
            bound = "(info)" if c.tolerance is None else f"{c.kind.value} {c.tolerance:.3g}"
            status = "info" if c.kind is CheckKind.INFO else ("PASS" if c.passed else "FAIL")
            rows.append(
                (
                    c.name,
                    QUANTITY.get(c.name, ""),
                    f"{c.value:.3e} {c.unit}".rstrip(),
                    f"{bound} {c.unit}".rstrip() if c.tolerance is not None else bound,
                    status,
                )
            )
        widths = [max(len(r[k]) for r in rows) for k in range(len(rows[0]))]
        lines = [
            f"{self.robot}: {self.samples} random states, seed {self.seed}, split {self.split.name}"
        ]
        for k, r in enumerate(rows):
            lines.append("  ".join(x.ljust(w) for x, w in zip(r, widths, strict=True)).rstrip())
            if k == 0:
                lines.append("  ".join("-" * w for w in widths))
        verdict = (
            "all checks pass"
            if self.passed
            else ("FAILED: " + ", ".join(c.name for c in self.failed))
        )
        lines.append(verdict)
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """JSON-ready report."""
        return {
            "robot": self.robot,
            "samples": self.samples,
            "seed": self.seed,
            "split": self.split.value,
            "passed": self.passed,
            "checks": [c.to_dict() for c in self.checks],
            "assumption2_d": [list(r) for r in self.d],
        }

    def write_json(self, path: str | Path) -> None:
        """Write :meth:`to_dict` to ``path`` atomically (OutputWriteError if it cannot)."""
        from modarm.util.atomic import write_atomic

        write_atomic(path, json.dumps(self.to_dict(), indent=2) + "\n")


@dataclass(frozen=True)
class VerifyOptions:
    """Parameters of :func:`verify_plant`.

    Attributes:
        samples: number of random states B.
        seed: seed of ``numpy.random.default_rng``.
        split: the local split to verify.
        rtol: relative tolerance of the identity checks.
        qd_max: velocities are uniform in [-qd_max, qd_max] [rad/s].
        qdd_max: accelerations are uniform in [-qdd_max, qdd_max] [rad/s^2].
        mujoco_tol: absolute tolerance of the MuJoCo comparison [kg.m^2], [N.m].
        against: second engines to compare with.
    """

    samples: int = 64
    seed: int = 0
    split: LocalSplit = LocalSplit.AVERAGE
    rtol: float = 1e-9
    qd_max: float = 2.0
    qdd_max: float = 5.0
    mujoco_tol: float = 1e-9
    against: tuple[Engine, ...] = ()

    def __post_init__(self) -> None:
        if self.samples < 2:
            raise VerificationError(f"samples must be >= 2, got {self.samples}")
        if not (self.rtol > 0 and self.qd_max >= 0 and self.qdd_max >= 0 and self.mujoco_tol > 0):
            raise VerificationError("rtol and mujoco_tol must be > 0, qd_max, qdd_max >= 0")
        if not isinstance(self.split, LocalSplit):
            raise VerificationError(f"split must be a LocalSplit, got {self.split!r}")
        for b in self.against:
            if not isinstance(b, Engine):
                raise VerificationError(
                    f"unknown engine {b!r}; valid: {', '.join(x.value for x in Engine)}"
                )


def sample_states(plant: Plant, options: VerifyOptions) -> tuple[np.ndarray, ...]:
    """Random (q, qd, qdd), each (B, n): q uniform within the joint limits clipped to
    [-pi, pi] (prismatic: to [-0.5, 0.5] m), qd, qdd uniform in their boxes."""
    rng = np.random.default_rng(options.seed)
    span = np.array([np.pi if k is JointKind.REVOLUTE else 0.5 for k in joint_kinds(plant)])
    lo = np.clip(np.nan_to_num(plant.lower_limits, nan=-np.inf), -span, span)
    hi = np.clip(np.nan_to_num(plant.upper_limits, nan=np.inf), -span, span)
    hi = np.where(hi > lo, hi, lo + 2 * span)
    b, n = options.samples, plant.n
    q = rng.uniform(lo, hi, (b, n))
    qd = rng.uniform(-options.qd_max, options.qd_max, (b, n))
    qdd = rng.uniform(-options.qdd_max, options.qdd_max, (b, n))
    return q, qd, qdd


def _tol(options: VerifyOptions, ref: np.ndarray) -> float:
    return options.rtol * (1.0 + float(np.max(np.abs(ref))))


def _worst(err: np.ndarray, names: list[str]) -> str:
    b, j = np.unravel_index(int(np.argmax(err)), err.shape)
    return f"joint {names[j]}, sample {b}"


def _upper_check(
    name: str, err: np.ndarray, ref: np.ndarray, unit: str, opt: VerifyOptions, names
) -> Check:
    """The UPPER_BOUND check ``name``: the largest of ``err`` (B, n) against the relative
    tolerance on ``ref``, the worst joint and sample named."""
    return Check(
        name, float(err.max()), _tol(opt, ref), CheckKind.UPPER_BOUND, unit, _worst(err, names)
    )


def _identity_checks(
    plant: Plant,
    dec: Decomposition,
    opt: VerifyOptions,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    tau: np.ndarray,
) -> list[Check]:
    """The identities on the samples (each (B, n); tau = ID(q, qd, qdd)): the local torque
    against a finer quadrature, eqs. (2)-(3) local + interconnection = tau, the state space
    of eq. (5) against forward dynamics, the local Christoffel identity C_i = dM_i/dt / 2."""
    names = plant.joint_names
    b = q.shape[0]
    fine = Decomposition.from_plant(
        plant, opt.split, quadrature=QuadratureSpec(other_points=4, own_points=7)
    )
    loc = dec.local.torque(q, qd, qdd)
    err = np.abs(loc - fine.local.torque(q, qd, qdd))
    checks = [_upper_check("quadrature", err, loc, "N.m", opt, names)]
    z = np.stack([dec.interconnection_eq3(q[k], qd[k], qdd[k]) for k in range(b)])
    checks.append(_upper_check("eq2_eq3_split", np.abs(loc + z - tau), tau, "N.m", opt, names))
    u = np.stack([plant.mass_matrix(q[k]) @ qdd[k] for k in range(b)])
    u = u + plant.inverse_dynamics_batch(q, np.zeros_like(q), np.zeros_like(q))
    acc = plant.forward_dynamics_batch(q, qd, u)
    h = np.stack([dec.h_eq3(q[k], qd[k], acc[k]) for k in range(b)])
    err = np.abs(dec.f(q, qd) + dec.g(q) * u + h - acc)
    checks.append(_upper_check("eq5_state_space", err, acc, "rad/s^2", opt, names))
    m_loc = dec.local.mass_local(q)
    err = np.abs(dec.local.coriolis_factor(q) - 0.5 * dec.local.mass_local_derivative(q))
    checks.append(_upper_check("local_christoffel", err, m_loc, "kg.m^2", opt, names))
    return checks


def _inertia_check(dec: Decomposition, names) -> Check:
    """The smallest local inertia M_i on its grid [kg.m^2]; it must be > 0."""
    mins = [s.mass.minimum_on_grid() for s in dec.subsystems]
    j = int(np.argmin(mins))
    return Check(
        "local_inertia_positive",
        float(mins[j]),
        0.0,
        CheckKind.LOWER_BOUND,
        "kg.m^2",
        f"joint {names[j]}",
    )


def _ratio_check(dec: Decomposition, names, q, qd, qdd, tau: np.ndarray) -> Check:
    """The largest max|z_i| / max|tau_i| over the joints (z: the RNEA interconnection)."""
    z_rnea = dec.interconnection(q, qd, qdd)
    ratio = np.abs(z_rnea).max(axis=0) / np.maximum(np.abs(tau).max(axis=0), 1e-300)
    j = int(np.argmax(ratio))
    return Check(
        "interconnection_ratio", float(ratio[j]), None, CheckKind.INFO, "", f"joint {names[j]}"
    )


def _mujoco_checks(
    plant: Plant, urdf: str | None, opt: VerifyOptions, q: np.ndarray, qd: np.ndarray
) -> tuple[Check, Check]:
    """M(q) [kg.m^2] and the bias C(q, qd) qd + G(q) [N.m] against MuJoCo on the samples.

    Raises:
        VerificationError: no URDF text given.
    """
    if urdf is None:
        raise VerificationError("the MuJoCo comparison needs the URDF text of the plant")
    m_err, bias_err = compare_with_mujoco(plant, urdf, q, qd)
    return (
        Check("mujoco_mass_matrix", m_err, opt.mujoco_tol, CheckKind.UPPER_BOUND, "kg.m^2"),
        Check("mujoco_bias", bias_err, opt.mujoco_tol, CheckKind.UPPER_BOUND, "N.m"),
    )


def verify_plant(
    plant: Plant,
    options: VerifyOptions | None = None,
    *,
    urdf: str | None = None,
    name: str | None = None,
) -> VerificationReport:
    """Run all checks of the module table on ``plant``.

    Args:
        plant: the plant (any :class:`Plant`, including subclasses).
        options: sampling and tolerances; default :class:`VerifyOptions()`.
        urdf: URDF text of the plant, needed for ``Engine.MUJOCO``.
        name: label of the report (default ``plant.name``).

    Returns:
        the :class:`VerificationReport`; it does not raise on failing checks.
    """
    opt = options or VerifyOptions()
    names = plant.joint_names
    dec = Decomposition.from_plant(plant, opt.split)
    q, qd, qdd = sample_states(plant, opt)
    b = q.shape[0]
    tau = plant.inverse_dynamics_batch(q, qd, qdd)
    checks = _identity_checks(plant, dec, opt, q, qd, qdd, tau)
    checks.append(_inertia_check(dec, names))
    checks.append(_ratio_check(dec, names, q, qd, qdd, tau))
    bound = estimate_interconnection_bound(dec.h(q, qd, qdd), qd, joint_names=tuple(names))
    i, j = bound.argmax
    checks.append(
        Check(
            "assumption2_strength",
            bound.strength,
            None,
            CheckKind.INFO,
            "rad/s^2",
            f"d[{names[i]}, {names[j]}], s_j := qd_j",
        )
    )
    if Engine.MUJOCO in opt.against:
        checks.extend(_mujoco_checks(plant, urdf, opt, q, qd))
    return VerificationReport(
        robot=name or plant.name,
        checks=tuple(checks),
        samples=b,
        seed=opt.seed,
        split=opt.split,
        d=tuple(tuple(float(x) for x in row) for row in bound.d),
    )
