"""`modarm import cobra`: the module files it writes, the commands that follow, bad input."""

from __future__ import annotations

import copy
import filecmp
import json
from pathlib import Path

import numpy as np
import pytest

from modarm.assembly.robot import load_robot
from modarm.cli import main
from modarm.errors import ImportFormatError, ImportOutputError
from modarm.importers.cobra import read_cobra_set, repair_triangle
from modarm.importers.cobra_assembly import instance_names, read_cobra_assembly
from modarm.importers.output import write_import
from modarm.modules.connector import Gender
from modarm.modules.library import ModuleLibrary
from modarm.util.paths import ASSEMBLIES_DIR, MODULES_DIR

TIMOR = Path(__file__).resolve().parents[2] / "shared" / "external" / "timor"
"""../shared/external/timor beside the project checkout (the brief's reference data)."""
FIXTURES = Path(__file__).parent / "fixtures" / "timor"
#: the geometric primitive set as shipped in the timor-python wheel (committed copy, MIT)
GEO_SOURCE = FIXTURES / "geometric_primitive_modules" / "modules.json"
SHIPPED = [
    p for p in sorted(ASSEMBLIES_DIR.glob("*.yaml")) if p.stem.startswith(("improv_", "geo_"))
]

needs_timor_data = pytest.mark.skipif(
    not (TIMOR / "IMPROV" / "modules.json").is_file(), reason="timor sample data not present"
)


def _geo_json() -> dict:
    return json.loads(GEO_SOURCE.read_text())


def _write(tmp_path: Path, data: object, name: str = "modules.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


def _module(data: dict, mid: str) -> dict:
    return next(m for m in data["modules"] if m["header"]["ID"] == mid)


# --- what the importer writes -------------------------------------------------------------------


@pytest.mark.parametrize(
    "source,shipped,options",
    [
        pytest.param(
            TIMOR / "IMPROV" / "modules.json",
            "improv",
            ["--repair-inertia"],
            marks=needs_timor_data,
        ),
        (GEO_SOURCE, "geometric", []),
    ],
    ids=["improv", "geometric"],
)
def test_shipped_sets_are_the_importers_output(tmp_path, source, shipped, options):
    """modules/<set>/ is what `modarm import cobra` writes today (not stale)."""
    out = tmp_path / shipped
    assert main(["import", "cobra", str(source), "-o", str(out), *options]) == 0
    fresh = sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file())
    ship = sorted(p.relative_to(MODULES_DIR / shipped) for p in (MODULES_DIR / shipped).rglob("*"))
    ship = [p for p in ship if (MODULES_DIR / shipped / p).is_file()]
    assert fresh == ship
    for rel in fresh:
        if rel.name == "IMPORTED.md":  # the ship tool appends the attribution
            assert (MODULES_DIR / shipped / rel).read_text().startswith((out / rel).read_text())
        else:
            assert filecmp.cmp(out / rel, MODULES_DIR / shipped / rel, shallow=False), rel


def test_shipped_sets_carry_the_licence_and_attribution():
    for shipped in ("improv", "geometric"):
        folder = MODULES_DIR / shipped
        assert "MIT License" in (folder / "LICENSE").read_text()
        notice = (folder / "IMPORTED.md").read_text()
        assert "timor-python" in notice and "tum-cps" in notice


def test_default_library_finds_the_sets_in_sub_folders():
    lib = ModuleLibrary.load()
    assert {"21", "29", "1", "16"} <= set(lib.modules)  # IMPROV
    assert {"J1", "J2", "base", "eef", "l_45"} <= set(lib.modules)  # geometric primitives
    assert lib.modules["21"].source.parent == MODULES_DIR / "improv"
    # connector IDs verbatim, genders, rotor inertia gearRatio^2 motorInertia
    pb21 = lib.modules["21"]
    assert set(pb21.connectors) == {"21_proximal_connector", "21_distal_connector"}
    assert pb21.connectors["21_proximal_connector"].gender is Gender.FEMALE
    assert pb21.rotor_inertia["21_joint_1"] == pytest.approx(160.0**2 * 5.23e-05, rel=1e-15)
    assert set(lib.modules["l_15"].connectors) == {"8-0", "8-1"}
    assert lib.modules["eef"].connectors["end-effector"].type == "eef"


def test_improv_meshes_are_copied_and_relative():
    urdf = (MODULES_DIR / "improv" / "4.urdf").read_text()
    assert 'filename="STLfiles/L1.stl"' in urdf
    assert (MODULES_DIR / "improv" / "STLfiles" / "L1.stl").is_file()
    robot = load_robot(ASSEMBLIES_DIR / "improv_4dof.yaml")
    meshes = [g.meshPath for g in robot.visual_model.geometryObjects if g.meshPath.endswith(".stl")]
    assert any(m.endswith("improv/STLfiles/L1.stl") for m in meshes)


def test_import_then_assemble_with_no_options(tmp_path, capsys):
    out = tmp_path / "kit"
    record = FIXTURES / "records" / "geo_3dof_prism.json"
    src = _write(tmp_path, _geo_json())
    assert main(["import", "cobra", str(src), "--assembly", str(record), "-o", str(out)]) == 0
    text = (out / "geo_3dof_prism.yaml").read_text()
    assert "library: ." in text
    urdf = tmp_path / "robot.urdf"
    assert main(["assemble", str(out / "geo_3dof_prism.yaml"), "-o", str(urdf)]) == 0
    printed = capsys.readouterr().out
    assert urdf.is_file()
    # the limits table: the prismatic joint is unlimited in effort and velocity
    row = next(
        line for line in printed.splitlines() if "J1_Prismatic" in line and "P [m,N]" in line
    )
    assert row.split()[-3:] == ["inf", "inf", "0"]
    assert "1000" in next(
        line for line in printed.splitlines() if "J2_Revolute " in line and "R [rad" in line
    )


def test_plant_limits_come_from_the_module_data():
    plant = load_robot(ASSEMBLIES_DIR / "improv_6dof.yaml").plant
    np.testing.assert_array_equal(plant.effort_limits[:2], [75.504, 75.504])  # PB21 peakTorque
    np.testing.assert_array_equal(plant.velocity_limits[:2], [1.2566, 1.2566])
    np.testing.assert_array_equal(plant.lower_limits[:2], [-2.9671, -2.9671])
    plant = load_robot(ASSEMBLIES_DIR / "geo_prism_5dof.yaml").plant
    assert np.isinf(plant.effort_limits[0]) and np.isinf(plant.velocity_limits[0])
    np.testing.assert_array_equal([plant.lower_limits[0], plant.upper_limits[0]], [0.0, 0.06])


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_verify_against_mujoco_passes(path, capsys):
    assert main(["verify", str(path), "--against", "mujoco", "--samples", "8"]) == 0
    out = capsys.readouterr().out
    assert "mujoco_mass_matrix" in out and "all checks pass" in out


def test_instance_names_follow_timor():
    assert instance_names(["J2", "l_15", "J2", "J2"]) == ["J2", "l_15", "J2-1", "J2-2"]


def test_repair_triangle_is_minimal_and_physical():
    rng = np.random.default_rng(3)
    axes, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    bad = axes @ np.diag([1.0, 2.0, 4.0]) @ axes.T
    fixed = repair_triangle(bad)
    np.testing.assert_allclose(np.linalg.eigvalsh(fixed), [1.5, 2.5, 4.0], rtol=1e-12)
    np.testing.assert_allclose(fixed @ axes[:, 2], 4.0 * axes[:, 2], rtol=1e-12)  # axes kept


@needs_timor_data
def test_improv_needs_the_inertia_repair(tmp_path):
    with pytest.raises(ImportFormatError) as exc:
        read_cobra_set(TIMOR / "IMPROV" / "modules.json")
    msg = str(exc.value)
    assert "module '7', body '7'" in msg and "triangle inequality" in msg
    assert "--repair-inertia" in msg
    cset = read_cobra_set(TIMOR / "IMPROV" / "modules.json", repair_inertia=True)
    assert len(cset.repairs) == 1 and "module '7'" in cset.repairs[0]


def test_hermaphroditic_connectors_mate_each_other_only(tmp_path):
    data = _geo_json()
    for m in data["modules"]:
        for b in m["bodies"]:
            for c in b.get("connectors", []):
                if c["type"] == "default":
                    c["gender"] = "h"
    cset = read_cobra_set(_write(tmp_path, data))
    assert cset.connectors["J2"]["J2_distal"].gender is Gender.NEUTRAL
    spec = read_cobra_assembly(FIXTURES / "records" / "geo_3dof_prism.json", cset)
    result = write_import(tmp_path / "h", cset.modules, assemblies=[spec])
    assert load_robot(result.directory / "geo_3dof_prism.yaml").dof == 3
    _module(data, "J2")["bodies"][0]["connectors"][0]["gender"] = "m"
    cset = read_cobra_set(_write(tmp_path, data, "mixed.json"))
    with pytest.raises(ImportFormatError, match="gender"):
        read_cobra_assembly(FIXTURES / "records" / "geo_3dof_prism.json", cset)


# --- bad input: named errors, nothing written ---------------------------------------------------


def _bad_geo(mutate) -> dict:
    data = copy.deepcopy(_geo_json())
    mutate(data)
    return data


def _set_joint_parent(d):
    _module(d, "J2")["joints"][0]["parent"] = "J2_nowhere"


def _duplicate_connector(d):
    body = _module(d, "l_15")["bodies"][0]
    body["connectors"][1]["ID"] = body["connectors"][0]["ID"]


def _bad_gender(d):
    _module(d, "J2")["bodies"][0]["connectors"][0]["gender"] = "x"


def _bad_joint_type(d):
    _module(d, "J2")["joints"][0]["type"] = "spherical"


def _bad_limit(d):
    _module(d, "J2")["joints"][0]["limits"]["peakTorque"] = "lots"


def _bad_pose(d):
    _module(d, "J2")["joints"][0]["poseParent"][0][0] = 2.0


@pytest.mark.parametrize(
    "mutate,words",
    [
        (
            _set_joint_parent,
            ["module 'J2', joint 'Revolute'", "J2_nowhere", "allowed: J2_distal, J2_proximal"],
        ),
        (_duplicate_connector, ["module 'l_15'", "two connectors with ID '8-0'"]),
        (_bad_gender, ["connector", "gender 'x'", "allowed: f, h, m"]),
        (_bad_joint_type, ["'spherical'", "allowed: continuous, fixed, prismatic, revolute"]),
        (_bad_limit, ["peakTorque", "'lots' is not a number"]),
        (_bad_pose, ["poseParent", "not a rigid transform"]),
    ],
    ids=["joint-missing-body", "duplicate-connector", "gender", "joint-type", "limit", "pose"],
)
def test_bad_module_json_is_named_and_nothing_is_written(tmp_path, mutate, words, capsys):
    src = _write(tmp_path, _bad_geo(mutate))
    out = tmp_path / "out"
    assert main(["import", "cobra", str(src), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(src) in err and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["modules.json"]


def _mesh_set(tmp_path: Path, filename: str) -> Path:
    (tmp_path / "set" / "meshes").mkdir(parents=True)
    (tmp_path / "set" / "meshes" / "a.stl").write_text("solid a\nendsolid a\n")
    (tmp_path / "outside.stl").write_text("solid a\nendsolid a\n")
    data = _bad_geo(lambda d: None)
    body = _module(data, "i_15")["bodies"][0]
    body["visual"] = [{"type": "mesh", "parameters": {"file": filename, "scale": [1, 1, 1]}}]
    return _write(tmp_path / "set", data)


@pytest.mark.parametrize(
    "filename,words",
    [
        ("meshes/missing.stl", ["module 'i_15'", "mesh file 'meshes/missing.stl' not found"]),
        ("../outside.stl", ["module 'i_15'", "'../outside.stl' leaves the module set folder"]),
        ("/etc/passwd", ["'/etc/passwd' leaves the module set folder"]),
    ],
    ids=["missing", "leaves-folder", "absolute"],
)
def test_bad_mesh_paths(tmp_path, filename, words):
    src = _mesh_set(tmp_path, filename)
    with pytest.raises(ImportFormatError) as exc:
        read_cobra_set(src)
    for w in words:
        assert w in str(exc.value)


def test_mesh_inside_the_set_is_copied(tmp_path):
    src = _mesh_set(tmp_path, "meshes/a.stl")
    cset = read_cobra_set(src)
    result = write_import(tmp_path / "out", cset.modules, assets=cset.meshes)
    assert (result.directory / "meshes" / "a.stl").is_file()
    assert 'filename="meshes/a.stl"' in (result.directory / "i_15.urdf").read_text()


def _record(**changes) -> dict:
    rec = json.loads((FIXTURES / "records" / "geo_3dof_prism.json").read_text())
    rec.update(changes)
    return rec


@pytest.mark.parametrize(
    "record,words",
    [
        (
            _record(moduleConnection=[[1, "J2_nope", 0, "base2robot"]]),
            [
                "moduleConnection[0]",
                "module 'J2' (index 1) has no connector 'J2_nope'",
                "J2_distal",
            ],
        ),
        (
            _record(moduleConnection=[[1, "J2_distal", 0, "base2robot"]]),
            ["'J2.J2_distal' and 'base.base2robot' do not mate", "gender male cannot mate male"],
        ),
        (
            _record(baseConnection=[[1, "J2_distal", 0]]),
            [
                "baseConnection[0]",
                "connector 'J2_distal' of module 'J2' is on body",
                "not on the module's root body",
                "allowed: J2_proximal",
            ],
        ),
        (_record(moduleOrder=["base", "J9"]), ["moduleOrder[1]", "unknown module 'J9'"]),
        (
            _record(moduleConnection=[[1, "J2_proximal", 0, "base2robot"]]),
            ["not connected to the base"],
        ),
    ],
    ids=["missing-connector", "do-not-mate", "base-off-root", "unknown-module", "unconnected"],
)
def test_bad_assembly_record(tmp_path, record, words, capsys):
    src = _write(tmp_path, _geo_json())
    rec = _write(tmp_path, record, "rec.json")
    out = tmp_path / "out"
    assert main(["import", "cobra", str(src), "--assembly", str(rec), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(rec) in err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


@pytest.mark.parametrize("cid", [["J2_distal"], {"id": "J2_distal"}, 2])
def test_a_connector_id_that_is_no_text_is_named(tmp_path, cid):
    """A connector given as a list, a mapping or a number is an unknown connector, named
    with the row and the module's connectors (not a TypeError)."""
    cset = read_cobra_set(_write(tmp_path, _geo_json()))
    rec = _write(tmp_path, _record(moduleConnection=[[1, cid, 0, "base2robot"]]), "r.json")
    with pytest.raises(ImportFormatError) as exc:
        read_cobra_assembly(rec, cset)
    msg = str(exc.value)
    assert "moduleConnection[0]" in msg and "module 'J2' (index 1) has no connector" in msg
    assert "J2_distal" in msg


def test_size_mismatch_does_not_mate(tmp_path):
    data = _bad_geo(lambda d: _module(d, "J2")["bodies"][1]["connectors"][0].update(size=[0.1]))
    cset = read_cobra_set(_write(tmp_path, data))
    with pytest.raises(ImportFormatError, match=r"size '0.1' != '0.08'"):
        read_cobra_assembly(FIXTURES / "records" / "geo_3dof_prism.json", cset)


def test_output_folder_must_be_empty_unless_forced(tmp_path):
    cset = read_cobra_set(_write(tmp_path, _geo_json()))
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(ImportOutputError, match="not empty"):
        write_import(out, cset.modules)
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    write_import(out, cset.modules, force=True)
    assert not (out / "keep.txt").exists() and (out / "J1.urdf").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["modules.json", "out"]


def test_entering_a_module_through_a_non_root_body_is_named(tmp_path):
    """Timor can traverse a module backwards; modarm enters modules through the root body."""
    data = _bad_geo(lambda d: _module(d, "J2")["bodies"][0]["connectors"][0].update(gender="f"))
    assert _module(data, "J2")["bodies"][0]["ID"] == "J2_distal"  # the joint's child body
    cset = read_cobra_set(_write(tmp_path, data))
    rec = _write(tmp_path, _record(moduleConnection=[[1, "J2_distal", 0, "base2robot"]]), "r.json")
    with pytest.raises(ImportFormatError) as exc:
        read_cobra_assembly(rec, cset)
    msg = str(exc.value)
    assert "entered through connector 'J2_distal' on body 'J2_distal'" in msg
    assert "allowed: J2_proximal" in msg
