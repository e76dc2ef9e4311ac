"""Bad input to the decomposition raises modarm errors that name the joint and the options."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from modarm.assembly.robot import load_robot
from modarm.decomposition import (
    Decomposition,
    JointKind,
    LocalFunction,
    LocalSplit,
    QuadratureSpec,
    compute_local_terms,
)
from modarm.errors import DecompositionError, DimensionError
from modarm.plant.plant import Plant
from modarm.util.paths import ASSEMBLIES_DIR


@pytest.fixture(scope="module")
def paper_b():
    return load_robot(ASSEMBLIES_DIR / "paper_b.yaml").plant


def test_unsupported_joint_is_named():
    model = pin.Model()
    jid = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "slider3d")
    model.appendBodyToJoint(jid, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity())
    with pytest.raises(DecompositionError, match="slider3d.*valid: revolute, prismatic"):
        compute_local_terms(Plant(model))


def test_grid_too_large_suggests_frozen(paper_b):
    with pytest.raises(DecompositionError, match="LocalSplit.FROZEN"):
        compute_local_terms(paper_b, quadrature=QuadratureSpec(max_evaluations=10))
    # the frozen split needs only the own samples
    compute_local_terms(paper_b, LocalSplit.FROZEN, quadrature=QuadratureSpec(max_evaluations=10))


@pytest.mark.parametrize(
    "kwargs", [{"own_points": 4}, {"other_points": 0}, {"prismatic_step": 0.0}, {"chunk": 0}]
)
def test_bad_quadrature(kwargs):
    with pytest.raises(DecompositionError):
        QuadratureSpec(**kwargs)


def test_bad_split_and_nominal(paper_b):
    with pytest.raises(DecompositionError, match="AVERAGE, FROZEN"):
        compute_local_terms(paper_b, "average")
    with pytest.raises(DimensionError, match="nominal"):
        compute_local_terms(paper_b, LocalSplit.FROZEN, nominal=[0.0])


def test_bad_state_shapes(paper_b):
    dec = Decomposition.from_plant(paper_b)
    with pytest.raises(DimensionError):
        dec.f(np.zeros(3), np.zeros(3))
    with pytest.raises(DimensionError):
        dec.local.mass_local(np.zeros((4, 3)))


def test_local_function_roundtrip_and_validation():
    """from_samples is exact for a degree-2 trigonometric polynomial and a quadratic."""
    theta = 2 * np.pi * np.arange(5) / 5
    f = LocalFunction.from_samples(
        JointKind.REVOLUTE, 1.0 + 2 * np.cos(theta) - 0.5 * np.sin(2 * theta)
    )
    np.testing.assert_allclose(f.coefficients, [1.0, 2.0, 0.0, 0.0, -0.5], atol=1e-14)
    x = np.linspace(-3, 3, 7)
    np.testing.assert_allclose(f.derivative(x), -2 * np.sin(x) - np.cos(2 * x), atol=1e-13)
    p = LocalFunction.from_samples(JointKind.PRISMATIC, [4.0, 1.0, 0.0], center=0.1, scale=0.1)
    np.testing.assert_allclose(p(np.array([0.0, 0.2, 0.3])), [4.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(p.derivative(0.0), -40.0, atol=1e-10)  # 100 (x - 0.2)^2
    with pytest.raises(DecompositionError):
        LocalFunction(JointKind.REVOLUTE, (1.0, 2.0))
    with pytest.raises(DecompositionError):
        LocalFunction(JointKind.PRISMATIC, (1.0,), scale=0.0)
