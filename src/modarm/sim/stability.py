"""The closed loop's fastest mode, estimated from the model and the controller before a run.

The closed-loop state is x = [q, qd, z] (:mod:`modarm.control.base`) and

    F(t, x) = [qd, ABA(q, qd, tau(t, x) + friction(qd)), zdot(t, x)]

Its Jacobian at fixed t is

    J = [[0,                          I,                                    0        ],
         [dA/dq + M^-1 dtau/dq,       dA/dqd + M^-1 (dtau/dqd - D),         M^-1 dtau/dz],
         [dzdot/dq,                   dzdot/dqd,                            dzdot/dz ]]

with dA/dq, dA/dqd and M^-1 from ``pinocchio.computeABADerivatives`` (exact) and the
controller's columns by central differences of ``controller.evaluate`` (any controller:
the paper's, PD, computed torque); D = diag(viscous damping). The Coulomb term has no
derivative away from qd = 0 and the sgn(s) term of eq. (14) none away from s = 0, so J
is formed at states q = y_r + delta, qd = yd_r (delta = 0.05 rad, s = p12 delta != 0)
at a few times along the reference, where both are smooth.

For a controller that declares its linear high-gain part (:mod:`modarm.control.kernel`)
the fast mode has a closed form; for the paper's law (eq. 14, 26)

    lambda_fast ~ (k2 + p22 / r) / g_hat lambda_max(M^-1 (q)) + damping / M    [1/s],

about 135 lambda_max(M^-1) at g_hat = 1 (the high-gain term u_a = -s / r through
M^-1); :attr:`StiffnessEstimate.bound` reports it beside the Jacobian's.

RK4's amplification factor is R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24; a step h is
stable for an eigenvalue lambda when |R(h lambda)| <= 1 (on the negative real axis:
h |lambda| <= 2.785). :func:`rk4_step_limit` returns the largest such h for all
eigenvalues at once (along each eigenvalue's ray, exactly, by bisection).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from modarm.errors import SimulationError
from modarm.sim.layout import StateLayout

RK4_REAL_LIMIT = 2.785293563405282
"""|h lambda| at which RK4 loses stability on the negative real axis."""

OFFSET = 0.05
"""delta [rad]: the Jacobian is taken at q = y_r + delta (s != 0, sgn smooth)."""

SAMPLES = 6
"""Number of times along the reference at which J is formed."""

DENSE = 200
"""Number of times along the reference at which the closed-form bound is evaluated (one
CRBA each: it catches the peaks of lambda_max(M^-1) between the Jacobian's samples)."""

BOUND_FACTOR = 1.1
"""lambda_bound = BOUND_FACTOR x max(lambda_max, bound): covers the states between the samples
and the drift of g_hat over a run (along 10 s runs the largest |lambda| exceeds the
sampled one by at most 1.6 % on paper_a, 0 on paper_b and UR5)."""

FULL_EIG_SIZE = 96
"""Largest 2n + m for which the eigenvalues of the whole J are computed; above it, those of
its (q, qd) block with z frozen (on the example-robot-data arms the two largest |lambda|
agree to 1e-4 relative: the adaptation couples weakly, eta_f p22 << p22 / r), because
LAPACK's threaded eigensolver takes ~0.5 s on a busy 2-core machine for 161 x 161."""


def rk4_amplification(z: np.ndarray) -> np.ndarray:
    """R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, RK4's amplification factor for y' = lambda y."""
    return 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))


def rk4_step_limit(eigenvalues: object) -> float:
    """The largest h [s] with |R(h lambda)| <= 1 for every eigenvalue lambda [1/s].

    Eigenvalues with Re lambda > 0 (modes unstable in continuous time, which no step
    makes decay) count by their imaginary part alone; eigenvalues of modulus < 1e-9 do
    not limit the step. Returns inf when nothing limits it.
    """
    lam = np.asarray(eigenvalues, dtype=complex).reshape(-1)
    lam = np.minimum(lam.real, 0.0) + 1j * lam.imag
    lam = lam[np.abs(lam) > 1e-9]
    if lam.size == 0:
        return float("inf")
    # along each ray: stable on (0, h*] with h* |lambda| in (0, 2.9]; scan, then bisect
    grid = np.linspace(1e-3, 2.9, 600)
    hi = np.full(lam.size, 2.9)
    bad = np.abs(rk4_amplification(grid[None, :] * (lam / np.abs(lam))[:, None])) > 1.0 + 1e-12
    # each ray's first unstable grid point brackets h* (none: stable up to 2.9)
    hit = bad.any(axis=1)
    first = np.argmax(bad, axis=1)
    hi = np.where(hit, grid[first], hi)
    lo = np.where(hit, np.where(first > 0, grid[np.maximum(first - 1, 0)], 0.0), hi)
    unit = lam / np.abs(lam)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        ok = np.abs(rk4_amplification(mid * unit)) <= 1.0 + 1e-12
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    return float(np.min(lo / np.abs(lam)))


def _column_groups(controller, lay: StateLayout) -> list[list[tuple[int, slice, slice]]]:
    """Columns of x = [q, qd, z] perturbed together, each with the outputs it moves.

    A decentralized controller (a :class:`~modarm.control.kernel.DecentralizedLaw`: the
    paper's, PD, PID, a user's) gives joint i's torque and z_i' from joint i's own
    (q_i, qd_i, z_i) only, so the same local column of every joint can be perturbed at
    once (2 + m_j evaluation pairs instead of 2n + m); any other controller is
    differenced column by column (every output moves).
    """
    from modarm.control.kernel import DecentralizedLaw

    n, m = lay.n, lay.state
    if isinstance(controller, DecentralizedLaw):
        size = lay.joint_state
        groups = []
        for c in range(2 + size):
            cols = []
            for i in range(n):
                col = (i, n + i, lay.joint(i).start + c - 2)[min(c, 2)]
                cols.append((col, slice(i, i + 1), lay.joint_in_z(i)))
            groups.append(cols)
        return groups
    return [[(c, slice(0, n), slice(0, m))] for c in range(2 * n + m)]


def _controller_columns(controller, t, q, qd, z) -> tuple[np.ndarray, np.ndarray]:
    """d tau / d x (n, ns) and d zdot / d x (m, ns) by central differences, x = [q, qd, z]."""
    lay = layout_of(controller)
    n, m = lay.n, lay.state
    x = np.concatenate((q, qd, z))
    ns = x.size
    dtau = np.zeros((n, ns))
    dz = np.zeros((m, ns))
    for group in _column_groups(controller, lay):
        xp = x.copy()
        xm = x.copy()
        eps = {}
        for col, _, _ in group:
            eps[col] = 1e-6 * max(1.0, abs(x[col]))
            xp[col] += eps[col]
            xm[col] -= eps[col]
        tp, zp = controller.evaluate(t, xp[lay.q], xp[lay.qd], xp[lay.z])
        tm, zm = controller.evaluate(t, xm[lay.q], xm[lay.qd], xm[lay.z])
        dt = np.asarray(tp) - np.asarray(tm)
        dzz = np.asarray(zp) - np.asarray(zm)
        for col, rows_tau, rows_z in group:
            dtau[rows_tau, col] = dt[rows_tau] / (2.0 * eps[col])
            dz[rows_z, col] = dzz[rows_z] / (2.0 * eps[col])
    return dtau, dz


@dataclass(frozen=True)
class PlantLinearisation:
    """The plant of eq. (1) linearised at (q, qd, tau): qdd ~ A_q dq + A_v dqd + M^-1 dtau.

    Attributes (n x n each): a_q = d qdd / d q, a_v = d qdd / d qd (friction's viscous
    part included), minv = M(q)^-1 [1/(kg m^2)].
    """

    a_q: np.ndarray
    a_v: np.ndarray
    minv: np.ndarray


def linearise_plant(plant, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> PlantLinearisation:
    """:class:`PlantLinearisation` at (q, qd) under the commanded torque tau [N.m]."""
    model = plant.model
    data = model.createData()
    tau_total = tau + plant.friction_torque(qd)
    pin.computeABADerivatives(model, data, q, qd, tau_total)
    minv = np.array(data.Minv)
    minv = np.triu(minv) + np.triu(minv, 1).T  # Pinocchio fills the upper triangle
    a_v = np.array(data.ddq_dv) - minv * plant.damping[None, :]
    return PlantLinearisation(np.array(data.ddq_dq), a_v, minv)


def _pieces(plant, controller, t: float, q, qd, z):
    """(plant linearisation, d tau / dx, d zdot / dx) at (t, x = [q, qd, z])."""
    tau, _ = controller.evaluate(t, q, qd, z)
    lin = linearise_plant(plant, q, qd, np.asarray(tau, dtype=float))
    dtau, dz = _controller_columns(controller, t, q, qd, z)
    return lin, dtau, dz


def closed_loop_jacobian(plant, controller, t: float, q, qd, z) -> np.ndarray:
    """J = dF/dx of the closed loop at (t, x = [q, qd, z]), shape (2n + m, 2n + m) [1/s]."""
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    z = np.asarray(z, dtype=float)
    return _assemble(*_pieces(plant, controller, t, q, qd, z))


def _assemble(lin: PlantLinearisation, dtau: np.ndarray, dz: np.ndarray) -> np.ndarray:
    n = lin.minv.shape[0]
    ns = dtau.shape[1]
    jac = np.zeros((ns, ns))
    jac[:n, n : 2 * n] = np.eye(n)
    jac[n : 2 * n] = lin.minv @ dtau
    jac[n : 2 * n, :n] += lin.a_q
    jac[n : 2 * n, n : 2 * n] += lin.a_v
    jac[2 * n :] = dz
    return jac


def plant_matrix(lin: PlantLinearisation) -> np.ndarray:
    """A_p = [[0, I], [A_q, A_v]] (2n, 2n): the plant alone with the torque held [1/s]."""
    n = lin.minv.shape[0]
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = lin.a_q
    a[n:, n:] = lin.a_v
    return a


def sampled_radius(lin: PlantLinearisation, dtau: np.ndarray, period: float) -> float:
    """Spectral radius of the sampled-data loop's one-period map (ZOH, no delay, z frozen).

    With w = [q, qd], w' = A_p w + B u (B = [0; M^-1]) and u_k = K w_k held over T_s
    (K = d tau / d[q, qd]): w_{k+1} = (A_d + B_d K) w_k, [[A_d, B_d], [0, I]] =
    expm([[A_p, B], [0, 0]] T_s). Stable when the radius is < 1.
    """
    from scipy.linalg import expm

    n = lin.minv.shape[0]
    big = np.zeros((3 * n, 3 * n))
    big[: 2 * n, : 2 * n] = plant_matrix(lin)
    big[n : 2 * n, 2 * n :] = lin.minv
    e = expm(big * period)
    phi = e[: 2 * n, : 2 * n] + e[: 2 * n, 2 * n :] @ dtau[:, : 2 * n]
    return float(np.max(np.abs(np.linalg.eigvals(phi))))


def max_stable_period(lin: PlantLinearisation, dtau: np.ndarray, lam_max: float) -> float:
    """The largest T_s [s] (on a grid of ratio 2^(1/8) from 0.01 / lam_max up) below which
    :func:`sampled_radius` stays < 1."""
    period = 0.01 / lam_max
    ratio = 2.0 ** (1.0 / 8.0)
    while period < 1e3 / lam_max and sampled_radius(lin, dtau, period * ratio) < 1.0:
        period *= ratio
    return period


def fast_mode_bound(controller, plant, t: float, q: np.ndarray, z: np.ndarray) -> float:
    """Closed form of the fast mode [1/s]: (max_i kd_i + damping) lambda_max(M^-1(q)).

    kd_i is the controller's declared linear gain on the velocity error at (t, q, qd = yd_r,
    z) (:meth:`~modarm.control.kernel.DecentralizedLaw.linear_gains`): (k2 + p22 / r) /
    g_hat_i for the paper's law (eq. 14, 26; g_hat_i of eq. 11 at z), Kd for PD and PID.
    A controller that declares no linear part (computed torque, whose loop is exactly
    edd + Kd ed + Kp e = 0; a Python-callback controller) has no closed form: nan, and
    the estimate rests on the Jacobian alone.
    """
    _, yd, _ = controller.reference.evaluate(t)
    yd = np.asarray(yd, dtype=float)
    return float(fast_mode_bounds(controller, plant, [t], np.array([q]), [yd], np.array([z]))[0])


def fast_mode_bounds(controller, plant, times, q: np.ndarray, yd, z: np.ndarray) -> np.ndarray:
    """:func:`fast_mode_bound` at N states at once: times (N,) [s], q (N, n) [rad], yd the
    reference's velocity at each time (N, n) [rad/s], z (N, m); returns (N,) [1/s]
    (the same floats state by state: one eigvalsh over the stack of M(q))."""
    out = np.full(len(times), np.nan)
    gains = getattr(controller, "linear_gains", None)
    if gains is None:
        return out
    kd_max: dict[int, float] = {}
    for k, t in enumerate(times):
        lin = gains(t, q[k], yd[k], z[k])
        if lin is None:
            continue
        kd = lin[1]
        if not np.all(np.isfinite(kd)):
            out[k] = np.inf
            continue
        kd_max[k] = float(np.max(kd))
    if not kd_max:
        return out
    rows = list(kd_max)
    low = np.linalg.eigvalsh(np.array([plant.mass_matrix(q[k]) for k in rows]))[:, 0]
    damp = float(np.max(plant.damping)) if plant.n else 0.0
    for k, w in zip(rows, low.tolist(), strict=True):
        out[k] = (kd_max[k] + damp) * w**-1
    return out


def layout_of(controller) -> StateLayout:
    """The :class:`~modarm.sim.layout.StateLayout` of ``controller`` (no actuator states)."""
    from modarm.control.kernel import DecentralizedLaw

    joint = int(controller.joint_state_size) if isinstance(controller, DecentralizedLaw) else 0
    return StateLayout.of(controller.n, controller.state_size, joint)


@dataclass(frozen=True)
class StiffnessEstimate:
    """The closed loop's fastest mode over :data:`SAMPLES` states along the reference.

    Attributes:
        lambda_max: max |lambda| of J over the states [1/s].
        max_real: max Re lambda of J over the states [1/s] (> 0: a mode unstable in
            continuous time, which no integrator step fixes).
        bound: :func:`fast_mode_bound`, max over DENSE states along the reference [1/s].
        rk4_step: largest RK4-stable step for every eigenvalue of every state [s].
        plant_rk4_step: the same for the plant alone with the torque held (the
            integrator's step inside a sample period of the sampled-data mode) [s].
        period_max: largest stable sample period T_s of the sampled-data loop
            (:func:`max_stable_period`, min over the states) [s].
        eigenvalues: the eigenvalues at the state with the largest |lambda|.
        times: the sample times [s].
        states: the sample states x = [q, qd, z], shape (SAMPLES, 2n + m).
        worst_time: the sample time of ``eigenvalues`` [s].
    """

    lambda_max: float
    max_real: float
    bound: float
    rk4_step: float
    plant_rk4_step: float
    period_max: float
    eigenvalues: np.ndarray = field(repr=False)
    times: tuple[float, ...]
    states: np.ndarray = field(repr=False)
    worst_time: float = 0.0

    @property
    def lambda_bound(self) -> float:
        """An upper bound of the fastest mode over a run, BOUND_FACTOR max(lambda_max, bound)
        (lambda_max alone when the controller declares no linear part: bound nan)."""
        bound = 0.0 if math.isnan(self.bound) else self.bound
        return BOUND_FACTOR * max(self.lambda_max, bound)

    @property
    def continuous_unstable(self) -> bool:
        """A mode grows in continuous time (Re lambda > 1e-6 |lambda|_max + 1e-9)."""
        return self.max_real > 1e-6 * self.lambda_max + 1e-9

    def to_dict(self) -> dict:
        top = self.eigenvalues[np.argsort(-np.abs(self.eigenvalues))[:4]]
        return {
            "lambda_max": self.lambda_max,
            "max_real": self.max_real,
            "bound": self.bound,
            "lambda_bound": self.lambda_bound,
            "rk4_step_max": self.rk4_step,
            "rk4_real_limit": RK4_REAL_LIMIT,
            "plant_rk4_step_max": self.plant_rk4_step,
            "sample_period_max": self.period_max,
            "times": list(self.times),
            "worst_time": self.worst_time,
            "largest_eigenvalues": [[float(v.real), float(v.imag)] for v in top],
        }


def sample_states(controller, duration: float, samples: int = SAMPLES, offset: float = OFFSET):
    """(times, states): x = [y_r + offset, yd_r, z0] at ``samples`` times in [0, duration)."""
    times, states, _ = _sample(controller, duration, samples, offset)
    return times, states


def _sample(controller, duration: float, samples: int, offset: float):
    """(times, states, yd): :func:`sample_states` and the reference's yd_r at each time
    (samples, n) [rad/s] (before the Coulomb clamp)."""
    times = tuple(float(v) for v in np.linspace(0.0, duration, samples, endpoint=False))
    z0 = controller.initial_state()
    rows, yds = [], []
    for t in times:
        y, yd, _ = controller.reference.evaluate(t)
        yd = np.asarray(yd, dtype=float)
        qd = yd.copy()
        qd[np.abs(qd) < 1e-5] = 1e-5  # away from the Coulomb kink at qd = 0
        rows.append(np.concatenate((np.asarray(y, dtype=float) + offset, qd, z0)))
        yds.append(yd)
    return times, np.array(rows), yds


def estimate_stiffness(
    plant,
    controller,
    duration: float = 10.0,
    *,
    samples: int = SAMPLES,
    offset: float = OFFSET,
    sampled: bool = False,
) -> StiffnessEstimate:
    """:class:`StiffnessEstimate` of ``controller`` on ``plant`` over [0, duration] [s].

    ``sampled`` also computes the largest stable sample period (a few matrix
    exponentials per state; ``period_max`` is inf otherwise).

    Raises:
        SimulationError: the controller and the plant have different joint counts.
    """
    n = plant.n
    if controller.n != n:
        raise SimulationError(
            f"stability estimate: controller has {controller.n} joints, plant '{plant.name}' {n}"
        )
    times, states = sample_states(controller, duration, samples, offset)
    lam_max, max_re, bound, step, p_step, period = 0.0, -np.inf, np.nan, np.inf, np.inf, np.inf
    worst, t_worst = np.zeros(0, complex), 0.0
    lay = layout_of(controller)
    eigs, plant_eigs = [], []
    for t, x in zip(times, states, strict=True):
        q, qd, z = x[lay.q], x[lay.qd], x[lay.z]
        lin, dtau, dz = _pieces(plant, controller, t, q, qd, z)
        jac = _assemble(lin, dtau, dz)
        if jac.shape[0] > FULL_EIG_SIZE:
            jac = jac[: 2 * n, : 2 * n]
        eig = np.linalg.eigvals(jac)
        mag = float(np.max(np.abs(eig)))
        if mag >= lam_max:
            lam_max, worst, t_worst = mag, eig, t
        max_re = max(max_re, float(np.max(eig.real)))
        eigs.append(eig)
        plant_eigs.append(np.linalg.eigvals(plant_matrix(lin)))
        if sampled and mag > 0.0:
            period = min(period, max_stable_period(lin, dtau, mag))
    # the limit is a min over eigenvalues, each on its own: all the states' at once
    if eigs:
        step = rk4_step_limit(np.concatenate(eigs))
        p_step = rk4_step_limit(np.concatenate(plant_eigs))
    dense_t, dense, dense_yd = _sample(controller, duration, DENSE, offset)
    for b in fast_mode_bounds(
        controller, plant, dense_t, dense[:, lay.q], dense_yd, dense[:, lay.z]
    ).tolist():
        bound = b if math.isnan(bound) or b > bound else bound
    return StiffnessEstimate(
        lam_max, max_re, bound, step, p_step, period, worst, times, states, t_worst
    )
