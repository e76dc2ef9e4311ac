"""The compiled ABA of the fast path equals pinocchio.aba (and the layout packs the controller)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from modarm.control.params import ControllerParams, FuzzyConfig
from modarm.errors import ControllerConfigError
from modarm.fast import kernels as K
from modarm.fast.aba import UnsupportedJointError, compile_model, forward_dynamics
from modarm.fast.layout import batch_fpar, pack_params
from modarm.fuzzy import RuleBase
from modarm.paths import ASSEMBLIES_DIR
from modarm.robot import load_robot


@pytest.fixture(scope="module")
def models():
    out = {}
    for name in (
        "paper_a",
        "paper_b",
        "arm3_spatial",
        "arm4",
        "arm6_anthropomorphic",
        "arm7_redundant",
    ):
        out[name] = load_robot(ASSEMBLIES_DIR / f"{name}.yaml").plant.model
    from pathlib import Path

    root = Path(pin.__file__).resolve()
    for parent in root.parents:
        cand = parent / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if cand.is_dir():
            out["ur5"] = pin.buildModelFromUrdf(str(cand / "ur_description/urdf/ur5_robot.urdf"))
            # panda: revolute joints and two prismatic fingers (PY, PrismaticUnaligned)
            out["panda"] = pin.buildModelFromUrdf(str(cand / "panda_description/urdf/panda.urdf"))
            break
    return out


def test_compiled_aba_equals_pinocchio(models):
    assert {"ur5", "panda"} <= set(models)
    rng = np.random.default_rng(7)
    for name, model in models.items():
        m = model.copy()
        m.armature = rng.uniform(0.0, 0.2, m.nv)  # rotor inertia is part of D_i
        cm = compile_model(m)
        data = m.createData()
        for _ in range(25):
            q = rng.uniform(-3.0, 3.0, m.nq)
            qd = rng.uniform(-4.0, 4.0, m.nv)
            tau = rng.uniform(-20.0, 20.0, m.nv)
            ref = pin.aba(m, data, q, qd, tau)
            got = forward_dynamics(cm, q, qd, tau)
            assert np.abs(got - ref).max() <= 1e-12 * max(1.0, np.abs(ref).max()), name


def test_compiled_aba_inverts_rnea(models):
    """qdd = ABA(q, qd, RNEA(q, qd, qdd)) for a random qdd (an identity, not a comparison)."""
    rng = np.random.default_rng(3)
    m = models["arm7_redundant"]
    cm = compile_model(m)
    data = m.createData()
    q, qd, qdd = (rng.uniform(-2.0, 2.0, m.nv) for _ in range(3))
    tau = pin.rnea(m, data, q, qd, qdd)
    np.testing.assert_allclose(forward_dynamics(cm, q, qd, tau), qdd, rtol=0, atol=1e-10)


def test_unsupported_joint_is_refused():
    m = pin.Model()
    m.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(UnsupportedJointError, match="compiled ABA"):
        compile_model(m)


def test_packed_layout_offsets_follow_the_reference():
    """z_i = [theta_f (L_f), theta_g (L_g), theta_p (L_p)], joint-major, as the controller."""
    p = pack_params(
        ControllerParams(fuzzy=FuzzyConfig(rules=RuleBase.GRID)), np.zeros(3), np.zeros(3)
    )
    ip = p.ipar
    nr, mq, ms = ip[K.I_R], ip[K.I_MQ], ip[K.I_MS]
    assert (nr, mq, ms) == (49, 7, 7)
    per = nr + mq + ms
    h = K.HEADER
    off_f = ip[h + 2 * nr : h + 2 * nr + 3]
    off_g = ip[h + 2 * nr + 3 : h + 2 * nr + 6]
    off_p = ip[h + 2 * nr + 6 : h + 2 * nr + 9]
    np.testing.assert_array_equal(off_f, np.arange(3) * per)
    np.testing.assert_array_equal(off_g, np.arange(3) * per + nr)
    np.testing.assert_array_equal(off_p, np.arange(3) * per + nr + mq)
    # GRID rule l = j * 7 + k fires q-set j and qd-set k
    np.testing.assert_array_equal(ip[h : h + nr], np.repeat(np.arange(7), 7))
    np.testing.assert_array_equal(ip[h + nr : h + 2 * nr], np.tile(np.arange(7), 7))
    assert p.nz == 3 * per


def test_batch_rows_must_share_the_layout():
    like = pack_params(ControllerParams(), np.zeros(2), np.zeros(2))
    rows = batch_fpar(
        [ControllerParams(k=(3.0, 9.0)), ControllerParams()], np.zeros(2), np.zeros(2), like
    )
    assert rows.shape == (2, like.fpar.size)
    assert rows[0, K.F_K1] == 3.0 and rows[1, K.F_K1] == 4.0
    with pytest.raises(ControllerConfigError, match="run 1"):
        batch_fpar(
            [ControllerParams(), ControllerParams(fuzzy=FuzzyConfig(count=5))],
            np.zeros(2),
            np.zeros(2),
            like,
        )
