"""``verify_plant`` passes on random valid assemblies of the default inventory (fixed seed):
the split identities hold for any chain the module library can make, not only the shipped
ones."""

from __future__ import annotations

import pytest

from modarm.assembly.robot import build_robot
from modarm.decomposition.verify import VerifyOptions, verify_plant
from modarm.sweep.generator import generate_assemblies
from modarm.sweep.inventory import load_inventory
from modarm.util.paths import REPO_ROOT

GENERATED = generate_assemblies(
    load_inventory(REPO_ROOT / "inventories" / "default.yaml"), 8, seed=3
)


@pytest.mark.parametrize("gen", GENERATED, ids=[f"{g.name}-{g.dof}dof" for g in GENERATED])
def test_generated_assembly_verifies(gen):
    robot = build_robot(gen.spec)
    report = verify_plant(robot.plant, VerifyOptions(samples=16, seed=1), name=gen.name)
    assert report.passed, report.table()
    # round-off is far below the tolerance, not just under it
    assert report["eq2_eq3_split"].value <= 1e-2 * report["eq2_eq3_split"].tolerance
