"""Packing of the decentralized controller into the flat arrays of :mod:`modarm.fast.kernels`.

:func:`pack_controller` reads a :class:`~modarm.control.decentralized.DecentralizedController`
(every joint shares one :class:`~modarm.control.params.ControllerParams`) and the
plant's joint friction, and produces ``(fpar, ipar)``:

* ``fpar`` (float64, n blocks of NJ): per joint K_i, p12 and p22 of P_i (eq. 30),
  r_i, eta_f, eta_g, eta_p, the deviations (g_min, dead zone, sigma), the joint's
  damping and Coulomb friction, then per input (q, qd, |s|) the set centres, inverse
  widths, the table T_j = exp(-delta^2 / 2 - j delta^2) of the one-exponential
  Gaussian recurrence, c_0, 1/w_0, delta = spacing / width and a uniform flag;
* ``ipar`` (int64): sizes, kinds, flags, the rule base (q-set and qd-set index of
  every rule of f_hat) and the offsets of theta_f, theta_g, theta_p of every joint
  in z (the reference's joint-major layout z_i = [theta_if, theta_ig, theta_ip]).

Per-run variations for the batched path are whole ``fpar`` rows built by
:func:`pack_params` with other :class:`ControllerParams` of the same shape.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.control.params import ControllerParams
from modarm.errors import ControllerConfigError
from modarm.fast import kernels as K
from modarm.fuzzy import FuzzyBasis, MembershipKind, MembershipSets, RuleBase

_KIND = {MembershipKind.GAUSSIAN: K.KIND_GAUSSIAN, MembershipKind.TRIANGULAR: K.KIND_TRIANGULAR}


@dataclass(frozen=True, eq=False)
class Packed:
    """Flat controller arrays for the kernels.

    Attributes:
        fpar: float64 (n * NJ,).
        ipar: int64 header, rules and theta offsets.
        n: joints; nz: adaptive parameters (m of the reference); ns = 2 n + nz.
    """

    fpar: np.ndarray
    ipar: np.ndarray
    n: int
    nz: int

    @property
    def ns(self) -> int:
        """Closed-loop state size 2 n + nz."""
        return 2 * self.n + self.nz

    @property
    def scratch(self) -> int:
        """Scratch length the controller kernel needs."""
        return K.scratch_width(self.ipar)


def _set_block(sets: MembershipSets) -> np.ndarray:
    m = sets.count
    c = np.asarray(sets.centres, dtype=float)
    iw = 1.0 / np.asarray(sets.widths, dtype=float)
    out = np.zeros(K.set_block_size(m))
    out[:m] = c
    out[m : 2 * m] = iw
    if m >= 2:
        spacing = np.diff(c)
        uniform = bool(
            np.allclose(spacing, spacing[0], rtol=1e-12, atol=0.0)
            and np.allclose(iw, iw[0], rtol=1e-12, atol=0.0)
        )
        delta = float((c[1] - c[0]) * iw[0])
        j = np.arange(m)
        out[2 * m : 3 * m] = np.exp(-0.5 * delta * delta - j * delta * delta)
    else:
        uniform, delta = False, 1.0
    out[3 * m : 3 * m + 4] = (c[0], iw[0], delta, 1.0 if uniform else 0.0)
    return out


def _bases(params: ControllerParams) -> tuple[FuzzyBasis, FuzzyBasis, FuzzyBasis]:
    bf, bg, bp = params.fuzzy.bases()
    return bf, bg, bp


def _rules(bf: FuzzyBasis) -> np.ndarray:
    qs, qds = bf.sets
    if bf.rules is RuleBase.PAIRED:
        idx = np.arange(qs.count)
        return np.stack([idx, idx], axis=1)
    jj, kk = np.meshgrid(np.arange(qs.count), np.arange(qds.count), indexing="ij")
    return np.stack([jj.reshape(-1), kk.reshape(-1)], axis=1)  # l = j * L2 + k


def joint_block(params: ControllerParams, damping: float = 0.0, coulomb: float = 0.0) -> np.ndarray:
    """fpar block of one joint with these parameters and this joint's friction."""
    bf, bg, bp = _bases(params)
    qs, qds = bf.sets
    (ss,) = bp.sets
    head = np.zeros(K.F_SETS)
    head[K.F_K1], head[K.F_K2] = params.k
    head[K.F_P12], head[K.F_P22] = params.s_gains
    head[K.F_R] = params.r
    head[K.F_ETA_F], head[K.F_ETA_G], head[K.F_ETA_P] = params.eta_f, params.eta_g, params.eta_p
    rob = params.robust
    head[K.F_G_MIN] = rob.g_min if rob.g_min is not None else 0.0
    head[K.F_DEAD_ZONE] = rob.dead_zone
    head[K.F_SIGMA] = rob.sigma
    head[K.F_DAMPING] = damping
    head[K.F_COULOMB] = coulomb
    return np.concatenate([head, _set_block(qs), _set_block(qds), _set_block(ss)])


def pack_params(params: ControllerParams, damping: object, coulomb: object) -> Packed:
    """Pack n identical joint controllers with per-joint friction (shape (n,) each).

    Raises:
        ControllerConfigError: a rule base / membership combination the kernels do not cover.
    """
    damping = np.asarray(damping, dtype=float).reshape(-1)
    coulomb = np.asarray(coulomb, dtype=float).reshape(-1)
    n = damping.size
    if n < 1 or coulomb.shape != damping.shape:
        raise ControllerConfigError(
            f"fast path: need friction for every joint, got damping {damping.shape}, "
            f"coulomb {coulomb.shape}"
        )
    bf, bg, bp = _bases(params)
    qs, qds = bf.sets
    (ss,) = bp.sets
    rules = _rules(bf)
    nr, mq, mqd, ms = rules.shape[0], qs.count, qds.count, ss.count
    if bf.size != nr or bg.size != mq or bp.size != ms:
        raise ControllerConfigError("fast path: basis sizes do not match the rule base")
    fpar = np.concatenate(
        [joint_block(params, float(damping[i]), float(coulomb[i])) for i in range(n)]
    )
    nj = fpar.size // n
    per = nr + mq + ms
    ipar = np.zeros(K.HEADER + 2 * nr + 3 * n, dtype=np.int64)
    ipar[K.I_N] = n
    ipar[K.I_MQ], ipar[K.I_MQD], ipar[K.I_MS], ipar[K.I_R] = mq, mqd, ms, nr
    ipar[K.I_NJ] = nj
    ipar[K.I_KQ] = _KIND[qs.kind]
    ipar[K.I_KS] = _KIND[ss.kind]
    ipar[K.I_FLAGS] = K.FLAG_G_PROJECTION if params.robust.g_min is not None else 0
    ipar[K.I_NZ] = n * per
    ipar[K.I_NS] = 2 * n + n * per
    h = K.HEADER
    ipar[h : h + nr] = rules[:, 0]
    ipar[h + nr : h + 2 * nr] = rules[:, 1]
    base = np.arange(n) * per
    ipar[h + 2 * nr : h + 2 * nr + n] = base
    ipar[h + 2 * nr + n : h + 2 * nr + 2 * n] = base + nr
    ipar[h + 2 * nr + 2 * n :] = base + nr + mq
    return Packed(fpar=fpar, ipar=ipar, n=n, nz=n * per)


def pack_controller(controller: object, plant: object) -> Packed:
    """Pack a :class:`~modarm.control.decentralized.DecentralizedController` for ``plant``.

    Raises:
        NotImplementedError: the controller is not the decentralized fuzzy controller
            (the FAST backend contract: :func:`modarm.sim.simulate` then names the
            valid alternative).
    """
    from modarm.control.decentralized import DecentralizedController

    if not isinstance(controller, DecentralizedController):
        raise NotImplementedError(
            f"the fast path runs the decentralized fuzzy controller only, got "
            f"'{getattr(controller, 'name', type(controller).__name__)}'"
        )
    packed = pack_params(controller.params, plant.damping, plant.coulomb)
    if packed.nz != controller.state_size:
        raise ControllerConfigError(
            f"fast path: packed {packed.nz} adaptive parameters, the controller has "
            f"{controller.state_size}"
        )
    return packed


def batch_fpar(
    params: list[ControllerParams], damping: object, coulomb: object, like: Packed
) -> np.ndarray:
    """(B, NF) per-run parameter rows for :class:`modarm.fast.batch.BatchLoop`.

    Raises:
        ControllerConfigError: a run's parameters change the layout of ``like``.
    """
    rows = []
    for b, prm in enumerate(params):
        p = pack_params(prm, damping, coulomb)
        if p.fpar.size != like.fpar.size or not np.array_equal(p.ipar, like.ipar):
            raise ControllerConfigError(
                f"fast path: run {b} has a fuzzy configuration or deviations of another "
                "shape than run 0; batched runs must share them"
            )
        rows.append(p.fpar)
    return np.ascontiguousarray(np.stack(rows))
