"""modarm's CoBRA robots against robots built by Timor itself (golden data).

``tests/fixtures/timor/<record>.json`` were written by ``tools/timor_golden.py``
(timor-python 1.1.1 in its own venv) from the assembly records in
``tests/fixtures/timor/records/``; the shipped ``assemblies/<record>.yaml`` were
imported from the same records (``tools/ship_cobra_sets.py``). Timor's M is plain
CRBA (Pinocchio 2.7 has no armature); Timor adds the rotor only in ``robot.id``,
as gearRatio^2 motorInertia qdd, which is what modarm's M carries as armature.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from modarm.assembly.robot import load_robot
from modarm.util.paths import ASSEMBLIES_DIR

FIXTURES = Path(__file__).parent / "fixtures" / "timor"
RECORDS = sorted(p.stem for p in (FIXTURES / "records").glob("*.json"))
REL = 1e-9


def _rel(a: object, b: object) -> float:
    """max |a - b| / max |b| over all states (b the reference, shape (states, ...)): the
    error relative to the quantity's scale on this robot (a single G can be ~0)."""
    b = np.asarray(b, dtype=float)
    return float(np.abs(np.asarray(a) - b).max() / np.abs(b).max())


@pytest.fixture(scope="module", params=RECORDS)
def case(request):
    golden = json.loads((FIXTURES / f"{request.param}.json").read_text())
    robot = load_robot(ASSEMBLIES_DIR / f"{request.param}.yaml")
    return request.param, golden, robot


def test_the_cases_cover_both_sets_a_prismatic_joint_and_a_repeated_module():
    goldens = [json.loads((FIXTURES / f"{r}.json").read_text()) for r in RECORDS]
    assert len(goldens) >= 6
    assert {g["module_set"] for g in goldens} == {"IMPROV", "geometric_primitive_modules"}
    assert any("JointModelPZ" in g["joint_types"] for g in goldens)
    for g in goldens:
        order = json.loads((FIXTURES / g["record"]).read_text())["moduleOrder"]
        g["repeats"] = len(order) != len(set(order))
    assert any(g["repeats"] for g in goldens if g["module_set"] == "IMPROV")
    assert any(g["repeats"] for g in goldens if g["module_set"] != "IMPROV")


def test_joints_limits_and_mass_match(case):
    _, golden, robot = case
    plant = robot.plant
    # Timor names joints "<instance>.<joint>", modarm "<instance>_<joint>".
    assert plant.joint_names == [n.replace(".", "_", 1) for n in golden["joint_names"]]
    kinds = [robot.model.joints[i].shortname() for i in range(1, robot.model.njoints)]
    assert kinds == golden["joint_types"]
    np.testing.assert_array_equal(plant.lower_limits, golden["lower"])
    np.testing.assert_array_equal(plant.upper_limits, golden["upper"])
    np.testing.assert_array_equal(plant.effort_limits, golden["effort_limit"])
    np.testing.assert_array_equal(plant.velocity_limits, golden["velocity_limit"])
    gr2im = np.array(golden["gear_ratio"]) ** 2 * np.array(golden["motor_inertia"])
    np.testing.assert_allclose(plant.armature, gr2im, rtol=1e-15, atol=0.0)
    np.testing.assert_array_equal(plant.damping, golden["friction_viscous"])
    np.testing.assert_array_equal(plant.coulomb, golden["friction_coulomb"])
    np.testing.assert_array_equal(plant.gravity, golden["gravity"])
    assert plant.total_mass == pytest.approx(golden["mass"], rel=1e-12)


def test_mass_matrix_gravity_and_bias_match_timor(case):
    _, golden, robot = case
    plant = robot.plant
    rotor = np.diag(plant.armature)
    qs, qds = np.array(golden["q"]), np.array(golden["qd"])
    m = np.array([plant.mass_matrix(q) for q in qs])
    assert _rel(m, golden["M_with_rotor"]) < REL
    assert _rel(m - rotor, golden["M"]) < REL
    assert _rel([plant.gravity_torque(q) for q in qs], golden["G"]) < REL
    assert (
        _rel([plant.nonlinear_effects(q, qd) for q, qd in zip(qs, qds, strict=True)], golden["h"])
        < REL
    )
    # the rotor term is not negligible where the set has one (IMPROV: gr^2 Im = 1.34 kg.m^2)
    if plant.armature.any():
        assert _rel(m, golden["M"]) > 1e3 * REL


def test_inverse_dynamics_with_friction_matches_timor_id(case):
    """Timor's robot.id = rnea + gr^2 Im qdd + damping qd + coulomb sin(atan(100 qd))
    (its smooth sign); modarm's RNEA carries the rotor, the friction is added here."""
    _, golden, robot = case
    plant = robot.plant
    taus = []
    for q, qd, qdd in zip(*(np.array(golden[k]) for k in ("q", "qd", "qdd")), strict=True):
        tau = plant.inverse_dynamics(q, qd, qdd)
        taus.append(tau + plant.damping * qd + plant.coulomb * np.sin(np.arctan(100.0 * qd)))
    assert _rel(taus, golden["tau_timor_id"]) < REL


def test_tool_frame_pose_matches_timor_tcp(case):
    _, golden, robot = case
    model = robot.model
    data = model.createData()
    fid = model.getFrameId(robot.tool_frame)
    for k, q in enumerate(np.array(golden["q"])):
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(
            data.oMf[fid].homogeneous, golden["ee_pose"][k], rtol=0.0, atol=1e-12
        )
