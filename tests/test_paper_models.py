"""The paper's closed-form M, C qd, G (section IV) against the Pinocchio models of the modules."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import shipped_robot
from paper_reference import PAPER

N_SAMPLES = 1000


@pytest.mark.parametrize("stem", ["paper_a", "paper_b"])
def test_paper_closed_form_matches_modules(stem):
    mass, coriolis, gravity = PAPER[stem]
    plant = shipped_robot(stem).plant
    rng = np.random.default_rng(20240501)
    qs = rng.uniform(-np.pi, np.pi, size=(N_SAMPLES, 2))
    qds = rng.uniform(-5.0, 5.0, size=(N_SAMPLES, 2))
    err_m = err_g = err_c = 0.0
    for q, qd in zip(qs, qds, strict=True):
        err_m = max(err_m, np.abs(plant.mass_matrix(q) - mass(q)).max())
        err_g = max(err_g, np.abs(plant.gravity_torque(q) - gravity(q)).max())
        cqd = plant.coriolis_matrix(q, qd) @ qd
        err_c = max(err_c, np.abs(cqd - coriolis(q, qd) @ qd).max() / (qd @ qd))
    # 4-digit rounding of the paper: 0.6066 for 0.60667 etc.
    assert err_m <= 1e-3
    assert err_g <= 1e-3
    # 0.1166 / 0.0583 printed for 7/60 / 7/120: up to 3.3e-5 |qd|^2 expected
    assert err_c <= 1e-4


def test_configurations_differ_only_in_connections():
    """Both configurations use the same modules; only connectors/twists differ."""
    a = shipped_robot("paper_a").spec
    b = shipped_robot("paper_b").spec
    assert [i.module for i in a.instances] == [i.module for i in b.instances]
    assert a.gravity == b.gravity == (0.0, 0.0, -9.8)
    diffs = [
        (x.connector, x.twist_deg, y.connector, y.twist_deg)
        for x, y in zip(a.instances, b.instances, strict=True)
        if x != y
    ]
    assert len(diffs) == 1  # link l1 mates joint j1 through another connector


def test_exact_link_values():
    """With exact module values the paper's rounded 0.1233 is 0.09 + 1/30 and so on."""
    plant = shipped_robot("paper_a").plant
    m = plant.mass_matrix(np.array([0.0, np.pi / 2]))
    np.testing.assert_allclose(m[1, 1], 4 * 0.15**2 + 1 / 30, rtol=0, atol=1e-14)
    np.testing.assert_allclose(m[0, 0], 2 * (4 * 0.15**2 + 1 / 30) + 4 * 0.3**2, atol=1e-14)
