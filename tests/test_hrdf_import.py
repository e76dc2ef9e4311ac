"""``modarm import hrdf``: HEBI kits as modarm modules + assembly, checked against HEBI.

* the A-2085-06 reference (HEBI's URDF, M, G, h at 20 states, mass, end-effector pose)
  at 1e-6 relative, on the robot modarm builds from the imported modules and YAML;
* HEBI's own xacro (expanded by the PyPI ``xacro`` tool, a peer implementation) for both
  shipped kits and a kit that uses every supported element, at 1e-9 relative.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest
from hebi_oracle import FIXTURES, expand, hrdf_elements, hrdf_text, unbounded_q

from modarm.assembly.robot import load_robot
from modarm.importers.hrdf import import_hrdf

REFERENCE = json.loads((FIXTURES / "A-2085-06.json").read_text())

ALL_ELEMENTS = [
    {"tag": "actuator", "type": "X8-3"},
    {"tag": "bracket", "type": "X5HeavyLeftInside"},
    {"tag": "actuator", "type": "x5-9"},  # HRDF enums are case-insensitive
    {"tag": "link", "type": "X5", "extension": "0.2 + 0.05", "twist": "pi/3", "output": "Inline"},
    {"tag": "actuator", "type": "X5-4"},
    {"tag": "link", "type": "X5", "extension": "0.15", "twist": "-pi/4", "input": "Inline"},
    {"tag": "actuator", "type": "X8-16"},
    {"tag": "bracket", "type": "X5LightLeft"},
    {"tag": "actuator", "type": "X5-1"},
    {
        "tag": "rigid-body",
        "mass": "0.2",
        "com_trans": "0.01 0.02 0.03",
        "com_rot": [("x", math.pi / 2), ("z", 0.3)],
        "output_trans": "0 0 0.05",
        "output_rot": [("y", math.pi / 2)],
    },
    {
        "tag": "link",
        "type": "X5",
        "extension": "0.1",
        "twist": "0.4",
        "input": "Inline",
        "output": "Inline",
    },  # fmt: skip
    {"tag": "actuator", "type": "X5-1"},
    {"tag": "rigid-body", "mass": "0", "output_trans": "0 0.01 0"},
    {"tag": "bracket", "type": "X5HeavyRightInside"},
    {"tag": "actuator", "type": "X8-9"},
    {"tag": "bracket", "type": "X5HeavyLeftOutside"},
    {"tag": "actuator", "type": "X5-4"},
    {"tag": "link", "type": "X5", "extension": "0.3", "twist": "pi/2"},
    {"tag": "actuator", "type": "X5-1"},
    {"tag": "bracket", "type": "X5LightRight"},
    {"tag": "actuator", "type": "X5-1"},
    {"tag": "link", "type": "X5", "extension": "0.1", "twist": "0", "input": "Inline"},
    {
        "tag": "end-effector",
        "mass": "0.05",
        "com_trans": "0 0 0.03",
        "output_trans": "0 0 0.1",
        "output_rot": [("z", math.pi / 2)],
    },
]


def _imported(tmp_path, hrdf):
    """The robot modarm's normal path builds from the imported DIR/<stem>.yaml."""
    (plan,), _ = import_hrdf(hrdf, tmp_path / "lib")
    return load_robot(tmp_path / "lib" / f"{plan.assembly.name}.yaml"), plan


def _rel(a, b) -> float:
    b = np.asarray(b)
    return float(np.abs(np.asarray(a) - b).max() / max(np.abs(b).max(), 1e-300))


def test_a_2085_06_matches_hebi_reference(tmp_path):
    robot, plan = _imported(tmp_path, FIXTURES / "A-2085-06.hrdf")
    plant = robot.plant
    assert plant.n == len(REFERENCE["joints"]) == 6
    assert plant.total_mass == pytest.approx(REFERENCE["mass"], rel=1e-12)
    np.testing.assert_allclose(plant.effort_limits, REFERENCE["effort"], rtol=1e-12)
    np.testing.assert_allclose(plant.model.velocityLimit, REFERENCE["velocity"], rtol=1e-12)
    assert np.all(np.isinf(plant.lower_limits)) and np.all(np.isinf(plant.upper_limits))
    data = robot.model.createData()
    tool = robot.model.getFrameId(robot.tool_frame)
    worst = dict.fromkeys(("M", "G", "h", "ee"), 0.0)
    for k, (q, qd) in enumerate(zip(REFERENCE["q"], REFERENCE["qd"], strict=True)):
        worst["M"] = max(worst["M"], _rel(plant.mass_matrix(q), REFERENCE["M"][k]))
        worst["G"] = max(worst["G"], _rel(plant.gravity_torque(q), REFERENCE["G"][k]))
        worst["h"] = max(worst["h"], _rel(plant.nonlinear_effects(q, qd), REFERENCE["h"][k]))
        pin.framesForwardKinematics(robot.model, data, np.asarray(q))
        worst["ee"] = max(worst["ee"], _rel(data.oMf[tool].homogeneous, REFERENCE["ee_pose"][k]))
    assert len(REFERENCE["q"]) == 20
    assert max(worst.values()) < 1e-6, worst


def test_a_2085_06_follows_hebi_urdf_not_hebi_api(tmp_path):
    """Where HEBI's API (hebi-py) differs from HEBI's URDF, the import is the URDF's robot."""
    plant = _imported(tmp_path, FIXTURES / "A-2085-06.hrdf")[0].plant
    api = REFERENCE["hebi_api"]
    assert abs(plant.total_mass - api["mass"]) > 0.1  # 3.625 kg (URDF) vs 3.478 kg (API)
    assert np.abs(plant.effort_limits - api["effort"]).max() >= 3.0  # X8: 20/38 vs 23/44 N.m
    g_gap = max(
        _rel(plant.gravity_torque(q), g) for q, g in zip(REFERENCE["q"], api["G"], strict=True)
    )
    assert g_gap > 0.01  # FACTS.md: 4 to 8 % (link, end-effector mass, bracket and link COM)


def _peer_check(robot, urdf: str, seed: int = 3, samples: int = 8) -> None:
    ref = pin.buildModelFromXML(urdf)
    ref.gravity.linear = robot.plant.gravity
    rdata = ref.createData()
    plant = robot.plant
    assert ref.nv == plant.n
    assert plant.total_mass == pytest.approx(sum(i.mass for i in ref.inertias), rel=1e-12)
    np.testing.assert_allclose(plant.effort_limits, ref.effortLimit, rtol=1e-12)
    np.testing.assert_allclose(plant.model.velocityLimit, ref.velocityLimit, rtol=1e-12)
    np.testing.assert_allclose(plant.damping, ref.damping, rtol=1e-12)
    np.testing.assert_allclose(plant.coulomb, ref.friction, rtol=1e-12)
    rng = np.random.default_rng(seed)
    data = robot.model.createData()
    tool = robot.model.getFrameId(robot.tool_frame)
    ref_tool = ref.getFrameId("end_effector_1/output")
    for _ in range(samples):
        q = rng.uniform(-np.pi, np.pi, plant.n)
        qd = rng.uniform(-3, 3, plant.n)
        qr = unbounded_q(ref, q)
        assert _rel(plant.mass_matrix(q), pin.crba(ref, rdata, qr)) < 1e-9
        assert _rel(plant.nonlinear_effects(q, qd), pin.nonLinearEffects(ref, rdata, qr, qd)) < 1e-9
        pin.framesForwardKinematics(robot.model, data, q)
        pin.framesForwardKinematics(ref, rdata, qr)
        assert _rel(data.oMf[tool].homogeneous, rdata.oMf[ref_tool].homogeneous) < 1e-9


@pytest.mark.parametrize("kit", ["A-2085-06", "A-2084-01"])
def test_shipped_kits_match_hebi_xacro(tmp_path, kit):
    robot, _ = _imported(tmp_path, FIXTURES / f"{kit}.hrdf")
    work = tmp_path / "xacro"
    work.mkdir()
    _peer_check(robot, expand(hrdf_elements(FIXTURES / f"{kit}.hrdf"), work))


BASE = {"trans": "0.1 -0.2 0.3", "rot": [("z", math.pi / 3), ("x", 0.2)]}


def test_every_element_matches_hebi_xacro(tmp_path):
    src = tmp_path / "every_element.hrdf"
    src.write_text(hrdf_text(ALL_ELEMENTS, base=BASE))
    robot, plan = _imported(tmp_path, src)
    assert robot.plant.n == 10
    work = tmp_path / "xacro"
    work.mkdir()
    _peer_check(robot, expand(ALL_ELEMENTS, work, base=BASE))
    # modules are reused: one file per distinct part
    assert len(plan.modules) < len(ALL_ELEMENTS)
    assert sum(1 for _, _, m in plan.instances if m == "X5-1") == 4


def test_reference_xacro_reproduces_reference_urdf(tmp_path):
    """The oracle itself: the expanded xacro of A-2085-06 has the reference's dynamics."""
    urdf = expand(hrdf_elements(FIXTURES / "A-2085-06.hrdf"), tmp_path)
    model = pin.buildModelFromXML(urdf)
    model.gravity.linear = np.array(REFERENCE["gravity"])
    data = model.createData()
    for k in (0, 7, 19):
        q = unbounded_q(model, np.array(REFERENCE["q"][k]))
        assert _rel(pin.crba(model, data, q), REFERENCE["M"][k]) < 1e-12
        assert _rel(pin.nonLinearEffects(model, data, q, np.array(REFERENCE["qd"][k])),
                    REFERENCE["h"][k]) < 1e-12  # fmt: skip
