"""The compiled plant (ABA and RNEA in numba) equals pinocchio.aba / pinocchio.rnea."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from modarm.assembly.robot import load_robot
from modarm.plant.aba import (
    UnsupportedJointError,
    compile_model,
    forward_dynamics,
    inverse_dynamics,
)
from modarm.util.paths import ASSEMBLIES_DIR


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


def test_compiled_rnea_equals_pinocchio(models):
    """tau = RNEA(q, qd, qdd) (armature included) equals pinocchio.rnea on every model."""
    rng = np.random.default_rng(5)
    for name, m in models.items():
        cm = compile_model(m)
        data = m.createData()
        for _ in range(5):
            q, qd, qdd = (rng.uniform(-2.0, 2.0, m.nv) for _ in range(3))
            ref = pin.rnea(m, data, q, qd, qdd)
            got = inverse_dynamics(cm, q, qd, qdd)
            np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-10, err_msg=name)
