"""The module search path: shipped modules, two user folders and an imported set in one
assembly, through every command; its order, duplicates, and the named errors of its folders."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sqlite3

import numpy as np
import pytest
from library_fixtures import FOLDERS, mixed_library

from modarm.assembly.robot import load_robot
from modarm.assembly.spec import dump_assembly, load_assembly, parse_assembly
from modarm.cli import main
from modarm.errors import (
    AssemblyFormatError,
    DuplicateModuleError,
    LibraryFolderError,
    OptionError,
    SweepConfigError,
    UnknownModuleError,
)
from modarm.modules.library import ModuleLibrary
from modarm.modules.search_path import (
    ENV,
    Origin,
    default_path,
    env_folders,
    search_path,
)
from modarm.sweep.bundle import LibraryBundle
from modarm.sweep.inventory import load_inventory
from modarm.util.paths import ASSEMBLIES_DIR, MODULES_DIR


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    return mixed_library(tmp_path_factory.mktemp("lab"))


def _flags(lab):
    return [a for f in FOLDERS for a in ("--modules", str(lab / f))]


# --- the mixed assembly through every command -------------------------------------------------


def test_library_list_and_modules_flags_build_the_same_robot(lab):
    listed = load_robot(lab / "arm.yaml")
    flagged = load_robot(lab / "arm_plain.yaml", modules=[lab / f for f in FOLDERS])
    assert listed.dof == flagged.dof == 3
    assert [i.module for i in listed.instances] == [
        "joint_m",
        "link_m_200",
        "my_joint",
        "m_to_geo",
        "lab_J2",
    ]
    q = np.array([0.3, -0.7, 1.1])
    np.testing.assert_allclose(
        listed.plant.mass_matrix(q), flagged.plant.mass_matrix(q), rtol=0, atol=1e-14
    )
    np.testing.assert_allclose(listed.plant.gravity_torque(q), flagged.plant.gravity_torque(q))
    # the modules came from where the path says: shipped, each own folder, the kit
    lib = ModuleLibrary.load(load_assembly(lab / "arm.yaml").library_path())
    assert lib.folder_of["joint_m"].origin is Origin.SHIPPED
    assert lib.folder_of["my_joint"].path == lab / "mylab_a"
    assert lib.folder_of["m_to_geo"].path == lab / "mylab_b"
    assert lib.folder_of["lab_J2"].path == lab / "kits/lab"


def test_assemble_and_verify_take_the_folders(lab, tmp_path, capsys):
    assert main(["assemble", str(lab / "arm.yaml"), "-o", str(tmp_path / "a.urdf")]) == 0
    assert main(["assemble", str(lab / "arm_plain.yaml"), *_flags(lab)]) == 0
    assert "DOF         3" in capsys.readouterr().out
    assert (tmp_path / "a.urdf").is_file()
    out = tmp_path / "v.json"
    code = main(["verify", str(lab / "arm_plain.yaml"), *_flags(lab), "--samples", "8"])
    assert code == 0
    assert main(["verify", str(lab / "arm.yaml"), "--samples", "8", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["passed"] is True


def test_simulate_and_view_take_the_folders(lab, tmp_path, capsys):
    stem = tmp_path / "run"
    args = ["simulate", str(lab / "arm_plain.yaml"), *_flags(lab), "--duration", "0.05"]
    assert main([*args, "-o", str(stem)]) == 0
    assert (tmp_path / "run.npz").is_file()
    html = tmp_path / "run.html"
    view = ["view", str(lab / "arm.yaml"), "--results", str(stem) + ".npz", "--html", str(html)]
    assert main(view) == 0
    assert html.stat().st_size > 10_000
    capsys.readouterr()


def test_sweep_reads_the_inventorys_library_list(lab, tmp_path, capsys):
    inv = load_inventory(lab / "lab.yaml")
    assert inv.library == ("mylab_a", "mylab_b", "kits/lab", "shipped")
    bundle = LibraryBundle.from_library(ModuleLibrary.load(inv.library_path()))
    assert bundle.folder_count == 4
    worker = ModuleLibrary.load([bundle.unpack(tmp_path) / str(i) for i in range(4)])
    assert set(worker.modules) == set(ModuleLibrary.load(inv.library_path()).modules)
    db = tmp_path / "s.sqlite"
    args = ["sweep", "--inventory", str(lab / "lab.yaml"), "--count", "1", "--db", str(db)]
    args += ["--duration", "0.05", "--settle", "0.01", "--workers", "1"]
    assert main(args) == 0
    capsys.readouterr()
    with sqlite3.connect(db) as con:
        status, spec = con.execute("SELECT status, spec_yaml FROM runs").fetchone()
    assert status == "done", status
    assert "lab_J2" in spec and "my_joint" in spec


def test_studio_and_the_study_take_the_folders(lab, tmp_path):
    from modarm.benchmark.prepare import prepare_suite
    from modarm.commands.studio import add_arguments
    from modarm.studies.robustness import StudySize, profiles_suite
    from modarm.studio.library_sets import SEARCH_PATH, discover_sets
    from modarm.studio.session import StudioSession

    # the studio's own parser, then what its run() builds
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args([str(lab / "arm_plain.yaml"), *_flags(lab)])
    sets = discover_sets(args.modules)
    assert sets[SEARCH_PATH].library is not None
    read = [ASSEMBLIES_DIR, *(s.directory for s in sets.values()), lab]
    session = StudioSession(sets, tmp_path / "out", read)
    session.open(lab / "arm_plain.yaml")
    assert session.complete and session.robot.dof == 3
    saved = session.save(tmp_path / "out" / "saved.yaml", "yaml")
    entries = load_assembly(saved).library
    assert entries[-1] == "shipped" and len(entries) == 4
    assert load_robot(saved).dof == 3  # the saved file builds with no option
    shipped = discover_sets()
    other = StudioSession(
        shipped, tmp_path / "out2", [*(s.directory for s in shipped.values()), lab]
    )
    other.open(lab / "arm.yaml")  # its library: list, loaded on open
    assert other.complete and other.robot.dof == 3
    size = StudySize(
        assemblies=(str(lab / "arm_plain.yaml"),), modules=tuple(str(lab / f) for f in FOLDERS)
    )
    (built,) = prepare_suite(profiles_suite(size)).assemblies.assemblies
    assert built.robot.dof == 3


# --- the path itself ----------------------------------------------------------------------------


def test_default_path_is_the_environment_then_the_shipped_library(tmp_path, monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    monkeypatch.setenv(ENV, os.pathsep.join([str(a), "", str(b)]))
    assert [f.path for f in env_folders()] == [a, b]
    path = default_path()
    assert path.paths == (a, b, MODULES_DIR)
    assert [f.origin for f in path.folders] == [Origin.ENV, Origin.ENV, Origin.SHIPPED]
    with pytest.raises(LibraryFolderError) as exc:
        ModuleLibrary.load()
    assert str(a) in str(exc.value) and "MODARM_MODULES" in str(exc.value)
    shutil.copytree(MODULES_DIR / "improv", a)
    b.mkdir()
    (b / "x.urdf").write_text((MODULES_DIR / "gripper.urdf").read_text().replace("gripper", "x"))
    # modules/improv is also inside the shipped library: the same names from other files
    with pytest.raises(DuplicateModuleError):
        ModuleLibrary.load()
    shutil.rmtree(a)
    a.mkdir()
    shutil.copy(b / "x.urdf", a / "y.urdf")
    (a / "y.urdf").write_text((b / "x.urdf").read_text().replace('"x"', '"y"'))
    lib = ModuleLibrary.load()
    assert {"x", "y", "joint_m"} <= set(lib.modules)
    assert list(lib.modules)[:2] == ["y", "x"]  # search order


def test_a_duplicate_across_folders_names_both_files_and_folders(lab, tmp_path):
    other = tmp_path / "other"
    other.mkdir()
    shutil.copy(lab / "mylab_a" / "my_joint.urdf", other / "my_joint.urdf")
    with pytest.raises(DuplicateModuleError) as exc:
        load_robot(lab / "arm.yaml", modules=[other])
    msg = str(exc.value)
    assert str(other / "my_joint.urdf") in msg
    assert str(lab / "mylab_a" / "my_joint.urdf") in msg
    assert "(--modules)" in msg and f"library: of {lab / 'arm.yaml'}" in msg
    assert "rename one file" in msg
    assert exc.value.files == (str(other / "my_joint.urdf"), str(lab / "mylab_a/my_joint.urdf"))
    # the CLI prints it as a named error (exit 2), the same on every command
    args = ["--modules", str(other)]
    assert main(["assemble", str(lab / "arm.yaml"), *args]) == 2
    assert main(["verify", str(lab / "arm.yaml"), *args]) == 2


def test_a_folder_given_twice_or_nested_is_read_once(tmp_path):
    lib = ModuleLibrary.load([MODULES_DIR / "improv", MODULES_DIR, MODULES_DIR / "improv"])
    assert set(lib.modules) == set(ModuleLibrary.load(MODULES_DIR).modules)
    assert lib.folder_of["21"].path == MODULES_DIR / "improv"
    assert lib.folder_of["joint_m"].path == MODULES_DIR


def test_a_shipped_module_off_the_path_says_add_shipped(lab, tmp_path):
    f = tmp_path / "arm.yaml"
    text = (lab / "arm.yaml").read_text().replace(", shipped]", "]")
    f.write_text(text.replace("[mylab_a", f"[{lab}/mylab_a").replace(", kits", f", {lab}/kits"))
    f.write_text(f.read_text().replace(", mylab_b", f", {lab}/mylab_b"))
    with pytest.raises(UnknownModuleError) as exc:
        load_robot(f)
    msg = str(exc.value)
    assert str(f) in msg and "line 5" in msg and "'joint_m'" in msg
    assert "add 'shipped' to the file's library: list" in msg


def test_library_key_is_a_folder_or_a_list(tmp_path):
    head = "name: x\nchain:\n  - {name: j1, module: joint_m, mount: {connector: input}}\n"
    spec = parse_assembly("library: [a, shipped]\n" + head, source=str(tmp_path / "x.yaml"))
    assert spec.library == ("a", "shipped")
    assert spec.library_path().paths == (tmp_path / "a", MODULES_DIR)
    assert parse_assembly(dump_assembly(spec)).library == ("a", "shipped")
    assert parse_assembly("library: a\n" + head).library == ("a",)
    for bad in ("[]", "[1]", "{a: b}", "['']"):
        with pytest.raises(AssemblyFormatError, match="library must be a folder path"):
            parse_assembly(f"library: {bad}\n" + head)
    inv = tmp_path / "inv.yaml"
    inv.write_text("name: i\nlibrary: []\nmodules: {joint_m: 2}\ndof: 2\n")
    with pytest.raises(SweepConfigError, match="library must be a folder path"):
        load_inventory(inv)


def test_modules_flag_is_refused_where_it_cannot_apply(tmp_path):
    from modarm.assembly.targets import load_target

    with pytest.raises(OptionError, match="assembly file"):
        load_target("example:ur5", modules=[tmp_path])


def test_modules_command_lists_each_folder(lab, capsys):
    assert main(["modules", str(lab / "arm.yaml")]) == 0
    out = capsys.readouterr().out
    for f in FOLDERS:
        assert f"{lab / f} (library: of {lab / 'arm.yaml'})" in out
    assert f"{MODULES_DIR} (the shipped library)" in out
    assert main(["modules", str(lab / "lab.yaml")]) == 0  # an inventory's library too
    assert "lab_J2" in capsys.readouterr().out
    assert main(["modules", "--modules", str(lab / "mylab_a")]) == 0
    out = capsys.readouterr().out
    assert "my_joint" in out and f"{lab / 'mylab_a'} (--modules)" in out
    assert search_path(modules=[lab]).folders[0].origin is Origin.OPTION
