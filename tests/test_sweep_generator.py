"""Inventory files and the assembly generator (random and exhaustive)."""

from __future__ import annotations

import collections

import pytest

from modarm.assembly.robot import build_robot
from modarm.assembly.spec import parse_assembly
from modarm.errors import SweepConfigError, UnknownModuleError
from modarm.modules.connector import check_mate
from modarm.modules.library import ModuleLibrary
from modarm.sweep.generator import enumerate_assemblies, generate_assemblies, reachable_dofs
from modarm.sweep.inventory import Inventory, load_inventory
from modarm.util.paths import REPO_ROOT

DEFAULT = REPO_ROOT / "inventories" / "default.yaml"


@pytest.fixture(scope="module")
def library():
    return ModuleLibrary.load()


@pytest.fixture(scope="module")
def inventory():
    return load_inventory(DEFAULT)


@pytest.fixture(scope="module")
def sixty(inventory, library):
    return generate_assemblies(inventory, 60, seed=11, library=library)


def test_default_inventory_loads(inventory):
    assert (inventory.dof_min, inventory.dof_max) == (2, 7)
    assert inventory.counts["joint_l"] == 3 and inventory.counts["joint_m"] == 4
    assert inventory.twists_deg == (0.0, 90.0, 180.0, 270.0)
    assert set(inventory.base_modules) == {"joint_l", "joint_m"}


def test_same_seed_same_assemblies_other_seed_other_assemblies(inventory, library, sixty):
    again = generate_assemblies(inventory, 60, seed=11, library=library)
    assert [a.spec_yaml for a in again] == [a.spec_yaml for a in sixty]
    other = generate_assemblies(inventory, 60, seed=12, library=library)
    assert [a.spec_yaml for a in other] != [a.spec_yaml for a in sixty]
    assert len({a.spec_yaml for a in sixty}) == 60  # distinct


def test_generated_assemblies_obey_the_inventory_and_the_interface_checks(
    inventory, library, sixty
):
    for a in sixty:
        spec = parse_assembly(a.spec_yaml)
        assert spec == a.spec
        assert inventory.dof_min <= a.dof <= inventory.dof_max
        used = collections.Counter(i.module for i in spec.instances)
        assert all(used[m] <= inventory.counts[m] for m in used), a.name
        assert len(spec.instances) <= inventory.max_modules
        assert spec.instances[0].module in inventory.base_modules
        assert spec.instances[0].parent is None
        for prev, inst in zip(spec.instances, spec.instances[1:], strict=False):
            assert inst.parent == prev.name  # serial: each mates the one before
            assert inst.twist_deg in inventory.twists_deg
            parent_c = library[prev.module].connectors[inst.parent_connector]
            child_c = library[inst.module].connectors[inst.connector]
            assert parent_c.is_output and child_c.is_input
            check_mate(
                parent_c, child_c, inst.twist_deg, parent_label=prev.name, child_label=inst.name
            )
        robot = build_robot(spec, library=library)
        assert robot.plant.n == a.dof == sum(library[i.module].dof for i in spec.instances)


def test_every_reachable_dof_is_sampled(inventory, library, sixty):
    assert reachable_dofs(inventory, library) == [2, 3, 4, 5, 6, 7]
    assert {a.dof for a in sixty} == {2, 3, 4, 5, 6, 7}


def _tiny(twists):
    # two medium joints and one 200 mm link (2 input x 2 output connectors), exactly 2 DOF
    return Inventory(
        name="tiny",
        modules=(("joint_m", 2), ("link_m_200", 1)),
        dof_min=2,
        dof_max=2,
        twists_deg=twists,
    )


@pytest.mark.parametrize(("twists", "expected"), [((0.0,), 11), ((0.0, 90.0), 84)])
def test_enumeration_count_matches_the_closed_form(library, twists, expected):
    # With T twists per mate (and on the base), chains of the tiny inventory:
    #   J J      : 1 connector combination,                      T^2
    #   J J L    : 2 (link input: axial / side),                 T^3
    #   J L J    : 2 link inputs x 2 link outputs,               T^3
    #   L J J    : 2 link inputs on the base x 2 link outputs,   T^3
    # i.e. T^2 + 10 T^3: 11 for T = 1, 84 for T = 2.
    t = len(twists)
    assert expected == t**2 + 10 * t**3
    chains = list(enumerate_assemblies(_tiny(twists), library=library))
    assert len(chains) == expected
    assert len({c.spec_yaml for c in chains}) == expected
    assert all(c.dof == 2 for c in chains)
    # random sampling draws from the same set and, given enough draws, finds all of it
    sampled = generate_assemblies(_tiny(twists), 200, seed=0, library=library, max_attempts=4000)
    assert {s.spec_yaml for s in sampled} == {c.spec_yaml for c in chains}


def test_inventory_that_can_make_no_assembly_is_refused(library):
    # an L joint and an M joint, no adapter: neither output mates the other's input
    inv = Inventory(name="mismatch", modules=(("joint_l", 1), ("joint_m", 1)), dof_min=2, dof_max=2)
    with pytest.raises(SweepConfigError, match="can make no valid serial assembly") as err:
        generate_assemblies(inv, 5, seed=0, library=library)
    assert "flange/L" in str(err.value) and "flange/M" in str(err.value)
    with pytest.raises(SweepConfigError, match="can make no valid"):
        list(enumerate_assemblies(inv, library=library))


def test_impossible_dof_ranges_are_refused(inventory, library):
    too_many = Inventory(name="x", modules=inventory.modules, dof_min=8, dof_max=9)
    with pytest.raises(SweepConfigError, match="impossible: the inventory holds 7 DOF"):
        generate_assemblies(too_many, 5, seed=0, library=library)
    with pytest.raises(SweepConfigError, match="empty"):
        Inventory(name="x", modules=inventory.modules, dof_min=5, dof_max=3)
    with pytest.raises(SweepConfigError, match="max_modules"):
        Inventory(name="x", modules=inventory.modules, dof_min=5, dof_max=6, max_modules=4)
    short = Inventory(
        name="x",
        modules=(("joint_m", 4), ("link_m_200", 1)),
        dof_min=3,
        dof_max=3,
        max_modules=3,
        base_modules=("link_m_200",),
    )
    with pytest.raises(SweepConfigError, match="can make no valid"):  # link + 2 joints only
        generate_assemblies(short, 1, seed=0, library=library)


def test_unknown_module_lists_the_library(library):
    inv = Inventory(name="x", modules=(("joint_xl", 2),), dof_min=2, dof_max=2)
    with pytest.raises(UnknownModuleError, match="joint_xl.*valid modules:.*joint_m"):
        generate_assemblies(inv, 1, seed=0, library=library)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("modules: {joint_m: 2}\ndof: [2, 2]\ncolour: red\n", "unknown inventory keys"),
        ("dof: [2, 3]\n", "needs 'modules'"),
        ("modules: {joint_m: 0}\ndof: [1, 1]\n", "count must be an integer >= 1"),
        ("modules: {joint_m: 2}\ndof: [2, 3, 4]\n", "'dof' must be"),
        ("modules: {joint_m: 2}\ndof: 2\ntwists_deg: [0, 400]\n", "twists_deg"),
        ("modules: {joint_m: 2}\ndof: 2\nbase_modules: [gripper]\n", "not in the inventory"),
        ("modules: [joint_m\n", "not valid YAML"),
    ],
)
def test_bad_inventory_files_name_the_problem(tmp_path, text, match):
    f = tmp_path / "inv.yaml"
    f.write_text(text)
    with pytest.raises(SweepConfigError, match=match) as err:
        load_inventory(f)
    assert str(f) in str(err.value)


def test_missing_inventory_file(tmp_path):
    with pytest.raises(SweepConfigError, match="not found"):
        load_inventory(tmp_path / "nope.yaml")


def test_count_must_be_positive(inventory, library):
    with pytest.raises(SweepConfigError, match="--count"):
        generate_assemblies(inventory, 0, seed=0, library=library)


def test_same_seed_same_assemblies_in_another_process(inventory, library):
    import hashlib
    import os
    import subprocess
    import sys

    here = generate_assemblies(inventory, 15, seed=5, library=library)
    digest = hashlib.sha256("".join(a.spec_yaml for a in here).encode()).hexdigest()
    script = (
        "import hashlib, sys; from modarm.sweep.inventory import load_inventory;"
        "from modarm.sweep.generator import generate_assemblies;"
        "a = generate_assemblies(load_inventory(sys.argv[1]), 15, seed=5);"
        "print(hashlib.sha256(''.join(x.spec_yaml for x in a).encode()).hexdigest())"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345"}  # another str-hash order
    out = subprocess.run(
        [sys.executable, "-c", script, str(DEFAULT)],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    assert out.stdout.strip() == digest
