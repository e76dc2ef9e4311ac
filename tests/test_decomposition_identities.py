"""Identities of the split of eq. (2)-(5) on every shipped assembly and on UR5.

For random states (fixed seeds):
* local torque (eq. 2) + Z_i from eq. (3) (CRBA M, Christoffel C, G) == RNEA_i;
* f_i + g_i u_i + h_i (eq. 5) == qdd_i from ABA, for random torques u;
* M_i(q_i) > 0;
* C_i(q_i, qd_i) qd_i = k_i qd_i^2 with k_i = 1/2 dM_i/dq_i (Christoffel symbol Gamma_iii);
* exactness of the averaging quadrature: recomputing with 4 points per other angle and
  7 own samples changes nothing;
* the defining property of LocalSplit.AVERAGE: the mean of Z_i over the other angles,
  with the other velocities and accelerations zero, vanishes.

Tolerance: 1e-9 relative to (1 + max |reference|), ~1e4 x the round-off observed (1e-14).
"""

from __future__ import annotations

import numpy as np
import pytest

from modarm.assembly.example_robots import load_example_robot
from modarm.assembly.robot import load_robot
from modarm.decomposition import Decomposition, JointKind, LocalSplit, QuadratureSpec
from modarm.plant.plant import Plant
from modarm.util.paths import ASSEMBLIES_DIR, example_robot_data_dir

RTOL = 1e-9
ASSEMBLIES = sorted(p.stem for p in ASSEMBLIES_DIR.glob("*.yaml"))
PLANTS = [*ASSEMBLIES, "ur5", "ur5_armature", "panda"]


def _plant(name: str) -> Plant:
    if name == "panda":  # 7-DOF arm of example-robot-data (fingers locked)
        return load_example_robot("panda").plant
    if name.startswith("ur5"):
        urdf = example_robot_data_dir() / "ur_description" / "urdf" / "ur5_robot.urdf"
        plant = Plant.from_urdf(urdf, name=name)
        if name == "ur5_armature":  # rotor inertia enters M, hence M_i
            plant.model.armature[:] = np.linspace(0.05, 0.3, plant.n)
        return plant
    return load_robot(ASSEMBLIES_DIR / f"{name}.yaml").plant


@pytest.fixture(scope="module", params=PLANTS)
def case(request):
    plant = _plant(request.param)
    return plant, Decomposition.from_plant(plant)


def _states(plant: Plant, seed: int, count: int = 48):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-np.pi, np.pi, (count, plant.n)),
        rng.uniform(-2, 2, (count, plant.n)),
        rng.uniform(-5, 5, (count, plant.n)),
    )


def test_local_plus_interconnection_is_rnea(case):
    plant, dec = case
    q, qd, qdd = _states(plant, 0)
    tau = plant.inverse_dynamics_batch(q, qd, qdd)
    recon = np.stack(
        [
            dec.local.torque(q[b], qd[b], qdd[b]) + dec.interconnection_eq3(q[b], qd[b], qdd[b])
            for b in range(len(q))
        ]
    )
    assert np.abs(recon - tau).max() <= RTOL * (1 + np.abs(tau).max())


def test_state_space_reproduces_aba(case):
    plant, dec = case
    q, qd, a = _states(plant, 1)
    u = np.stack(
        [plant.gravity_torque(q[b]) + plant.mass_matrix(q[b]) @ a[b] for b in range(len(q))]
    )
    qdd = plant.forward_dynamics_batch(q, qd, u)
    h = np.stack([dec.h_eq3(q[b], qd[b], qdd[b]) for b in range(len(q))])
    lhs = dec.f(q, qd) + dec.g(q) * u + h
    assert np.abs(lhs - qdd).max() <= RTOL * (1 + np.abs(qdd).max())
    # the batched h (RNEA based) agrees with the term-by-term eq. (3)
    assert np.abs(dec.h(q, qd, qdd) - h).max() <= RTOL * (1 + np.abs(h).max())


def test_local_inertia_positive(case):
    plant, dec = case
    for sub in dec.subsystems:
        assert sub.mass.minimum_on_grid() > 0.0
    # M_i is a mean of M_ii(q) >= lambda_min(M(q)) > 0, so it is bounded below by that too
    q, _, _ = _states(plant, 2)
    lam = min(np.linalg.eigvalsh(plant.mass_matrix(qb))[0] for qb in q)
    assert dec.local.mass_local(q).min() >= lam * (1 - 1e-12)


def test_local_inertia_is_constant_and_local_coriolis_zero(case):
    """In a kinematic tree the subtree driven by joint i moves rigidly about / along axis i,
    so M_ii does not depend on q_i: M_i is a constant and C_i = 1/2 dM_i/dq_i qd_i = 0."""
    plant, dec = case
    for sub in dec.subsystems:
        scale = abs(sub.mass.coefficients[0])
        assert np.abs(sub.mass.coefficients[1:]).max() <= RTOL * scale
        assert np.abs(sub.coriolis.coefficients).max() <= RTOL * scale


def test_local_coriolis_is_christoffel(case):
    plant, dec = case
    q, _, _ = _states(plant, 3)
    k = dec.local.coriolis_factor(q)
    dm = 0.5 * dec.local.mass_local_derivative(q)
    assert np.abs(k - dm).max() <= RTOL * (1 + np.abs(dec.local.mass_local(q)).max())


def test_quadrature_is_exact(case):
    plant, dec = case
    fine = Decomposition.from_plant(plant, quadrature=QuadratureSpec(other_points=4, own_points=7))
    q, qd, qdd = _states(plant, 4)
    a = dec.local.torque(q, qd, qdd)
    b = fine.local.torque(q, qd, qdd)
    assert np.abs(a - b).max() <= RTOL * (1 + np.abs(a).max())


def test_average_of_interconnection_vanishes(case):
    """<Z_i(q, qd_i e_i, qdd_i e_i)>_{other angles} = 0 on a 4-point grid (not the 3-point
    grid the local terms were built on); other prismatic joints at their nominal value,
    where the AVERAGE split holds them."""
    plant, dec = case
    rng = np.random.default_rng(5)
    rev = [j for j, k in enumerate(dec.local.kinds) if k is JointKind.REVOLUTE]
    for i in range(plant.n):
        others = [j for j in rev if j != i]  # 4^r points, r <= 6 for the shipped arms
        grid = np.stack(
            np.meshgrid(*[np.arange(4) * np.pi / 2] * len(others), indexing="ij"), -1
        ).reshape(-1, len(others))
        q = np.tile(rng.uniform(-np.pi, np.pi, plant.n), (len(grid), 1))
        q[:, others] = grid
        held = [j for j, k in enumerate(dec.local.kinds) if k is not JointKind.REVOLUTE and j != i]
        q[:, held] = np.asarray(dec.local.nominal)[held]
        qd = np.zeros_like(q)
        qdd = np.zeros_like(q)
        qd[:, i] = rng.uniform(-2, 2)
        qdd[:, i] = rng.uniform(-5, 5)
        z = dec.interconnection(q, qd, qdd)[:, i]
        tau = plant.inverse_dynamics_batch(q, qd, qdd)[:, i]
        assert abs(z.mean()) <= RTOL * (1 + np.abs(tau).max())


@pytest.mark.parametrize("name", ["paper_b", "ur5"])
def test_frozen_split_identities(name):
    plant = _plant(name)
    rng = np.random.default_rng(6)
    dec = Decomposition.from_plant(plant, LocalSplit.FROZEN, nominal=rng.uniform(-1, 1, plant.n))
    q, qd, qdd = _states(plant, 7)
    tau = plant.inverse_dynamics_batch(q, qd, qdd)
    recon = np.stack(
        [
            dec.local.torque(q[b], qd[b], qdd[b]) + dec.interconnection_eq3(q[b], qd[b], qdd[b])
            for b in range(len(q))
        ]
    )
    assert np.abs(recon - tau).max() <= RTOL * (1 + np.abs(tau).max())
    # frozen means: at the nominal pose with the other joints at rest, Z_i = 0
    nom = np.tile(np.array(dec.local.nominal), (plant.n, 1))
    qd1 = np.diag(rng.uniform(-2, 2, plant.n))
    qdd1 = np.diag(rng.uniform(-5, 5, plant.n))
    z = dec.interconnection(nom, qd1, qdd1)
    assert np.abs(np.diag(z)).max() <= RTOL * (1 + np.abs(tau).max())


def test_friction_moves_into_f():
    plant = _plant("ur5")
    plant.model.damping[:] = 0.7
    plant.model.friction[:] = 0.4
    dec = Decomposition.from_plant(plant, include_friction=True)
    q, qd, a = _states(plant, 8)
    u = np.stack([plant.mass_matrix(q[b]) @ a[b] for b in range(len(q))])
    qdd = plant.forward_dynamics_batch(q, qd, u + np.stack([plant.friction_torque(v) for v in qd]))
    lhs = dec.f(q, qd) + dec.g(q) * u + dec.h(q, qd, qdd)
    assert np.abs(lhs - qdd).max() <= RTOL * (1 + np.abs(qdd).max())
