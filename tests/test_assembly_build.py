"""The assembly builds its plant from data it holds: one composed tree, one URDF text.

Peer check: Pinocchio's own reading of the exported URDF file (``buildModelFromUrdf``,
continuous joints as its unit-circle joints, no modarm code in between) gives the same
M, C, G and limits as the robot's plant, to 1e-12, on every shipped assembly and on
random ones; the armature equals the modules' rotor inertia (the library's data, not
the text read back); Pinocchio reads exactly the text the robot exports.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import ASSEMBLY_IDS, shipped_robot

from modarm.assembly.compose import compose_urdf
from modarm.assembly.robot import build_robot
from modarm.modules.library import ModuleLibrary
from modarm.sweep.generator import generate_assemblies
from modarm.sweep.inventory import load_inventory
from modarm.util.paths import REPO_ROOT

RANDOM = generate_assemblies(load_inventory(REPO_ROOT / "inventories" / "default.yaml"), 4, seed=7)


def _robots():
    for stem in ASSEMBLY_IDS:
        yield stem, lambda stem=stem: shipped_robot(stem)
    for g in RANDOM:
        yield g.name, lambda g=g: build_robot(g.spec)


CASES = list(_robots())


def _pinocchio_from_file(robot, tmp_path) -> pin.Model:
    path = tmp_path / f"{robot.name}.urdf"
    path.write_text(robot.urdf)
    model = pin.buildModelFromUrdf(str(path))
    model.gravity.linear = np.asarray(robot.spec.gravity, dtype=float)
    return model


def _module_rotor(robot) -> np.ndarray:
    """The armature the modules declare, per joint in q order (0 where none)."""
    library = ModuleLibrary.load(robot.spec.library_dir()) if robot.spec.library else None
    library = library or ModuleLibrary.load()
    by_joint = {}
    for inst in robot.spec.instances:
        for j, val in library.get(inst.module).rotor_inertia.items():
            by_joint[f"{inst.name}_{j}"] = val
    return np.array([by_joint.get(n, 0.0) for n in robot.plant.joint_names])


@pytest.mark.parametrize("name,make", CASES, ids=[c[0] for c in CASES])
def test_plant_equals_pinocchio_reading_the_exported_file(name, make, tmp_path):
    robot = make()
    plant = robot.plant
    peer = _pinocchio_from_file(robot, tmp_path)
    assert [peer.names[i] for i in range(1, peer.njoints)] == plant.joint_names
    armature = _module_rotor(robot)
    np.testing.assert_array_equal(plant.armature, armature)
    data = peer.createData()
    rng = np.random.default_rng(11)
    for _ in range(4):
        q, qd = rng.uniform(-2.0, 2.0, plant.n), rng.uniform(-1.5, 1.5, plant.n)
        qp = pin.integrate(peer, pin.neutral(peer), q)  # unit-circle joints: (cos q, sin q)
        m = pin.crba(peer, data, qp) + np.diag(armature)
        np.testing.assert_allclose(plant.mass_matrix(q), m, rtol=1e-12, atol=1e-12)
        c = pin.computeCoriolisMatrix(peer, data, qp, qd)
        np.testing.assert_allclose(plant.coriolis_matrix(q, qd), c, rtol=1e-12, atol=1e-12)
        g = pin.computeGeneralizedGravity(peer, data, qp)
        np.testing.assert_allclose(plant.gravity_torque(q), g, rtol=1e-12, atol=1e-12)
    # limits: as written for revolute / prismatic joints, none for continuous joints
    for k in range(1, peer.njoints):
        j, iv = peer.joints[k], peer.joints[k].idx_v
        if j.nq == 1:
            assert plant.lower_limits[iv] == peer.lowerPositionLimit[j.idx_q]
            assert plant.upper_limits[iv] == peer.upperPositionLimit[j.idx_q]
        else:
            assert plant.lower_limits[iv] == -np.inf and plant.upper_limits[iv] == np.inf
        assert plant.model.effortLimit[iv] == peer.effortLimit[iv] or (
            j.nq == 2 and np.isinf(plant.effort_limits[iv])
        )
        assert plant.model.velocityLimit[iv] == peer.velocityLimit[iv] or (
            j.nq == 2 and np.isinf(plant.velocity_limits[iv])
        )


@pytest.mark.parametrize("stem", ASSEMBLY_IDS)
def test_pinocchio_reads_the_exported_text(stem):
    """Pinocchio's text is the robot's URDF itself unless continuous joints are rewritten."""
    robot = shipped_robot(stem)
    library = ModuleLibrary.load(robot.spec.library_dir()) if robot.spec.library else None
    comp = compose_urdf(robot.spec, library or ModuleLibrary.load())
    assert comp.urdf == robot.urdf
    has_continuous = 'type="continuous"' in comp.urdf
    assert bool(comp.plant_urdf.unlimited) == has_continuous
    if not has_continuous:
        assert comp.plant_urdf.text is comp.urdf
    else:
        assert 'type="continuous"' not in comp.plant_urdf.text
        assert set(comp.plant_urdf.unlimited) == {
            n
            for n, lo in zip(robot.plant.joint_names, robot.plant.lower_limits, strict=True)
            if lo == -np.inf
        }


def test_composition_leaves_the_library_as_parsed():
    """Composing copies the held module trees: the library's data do not change."""
    library = ModuleLibrary.load()
    before = {n: m.urdf for n, m in library.modules.items()}
    robot = shipped_robot("arm7_redundant")
    first = compose_urdf(robot.spec, library).urdf
    assert compose_urdf(robot.spec, library).urdf == first
    assert {n: m.urdf for n, m in library.modules.items()} == before
