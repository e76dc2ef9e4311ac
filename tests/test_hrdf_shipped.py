"""The shipped HEBI kits (modules/hebi/, assemblies/hebi_*.yaml) and ``modarm import hrdf``."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
from hebi_oracle import FIXTURES

from modarm.assembly.robot import load_robot
from modarm.cli import main

ROOT = Path(__file__).resolve().parents[1]
ASSEMBLIES_DIR = ROOT / "assemblies"
MODULES_DIR = ROOT / "modules"
_spec = importlib.util.spec_from_file_location(
    "ship_hebi_kits", ROOT / "tools" / "ship_hebi_kits.py"
)
ship = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ship)


def test_shipped_files_are_what_the_importer_writes(tmp_path):
    out = tmp_path / "hebi"
    args = ["import", "hrdf", *(str(FIXTURES / f"{k}.hrdf") for k in ship.KITS), "-o", str(out)]
    for k in ship.KITS:
        args += ["--name", f"hebi_{k}"]
    assert main(args) == 0
    shipped = MODULES_DIR / "hebi"
    modules = sorted(p.name for p in out.glob("*.urdf"))
    assert modules == sorted(p.name for p in shipped.glob("*.urdf"))
    for name in modules:
        assert (out / name).read_text() == (shipped / name).read_text(), name
    assert (shipped / "IMPORTED.md").read_text().startswith((out / "IMPORTED.md").read_text())
    for k in ship.KITS:
        text = (ASSEMBLIES_DIR / f"hebi_{k}.yaml").read_text()
        assert text == ship.shipped_assembly(out / f"hebi_{k}.yaml", k)


def test_shipped_a_2085_06_is_hebis_robot():
    ref = json.loads((FIXTURES / "A-2085-06.json").read_text())
    plant = load_robot(ASSEMBLIES_DIR / "hebi_A-2085-06.yaml").plant
    assert plant.total_mass == pytest.approx(ref["mass"], rel=1e-12)
    np.testing.assert_allclose(plant.velocity_limits, ref["velocity"], rtol=1e-12)
    for k in (0, 11, 19):
        m = np.asarray(ref["M"][k])
        assert np.abs(plant.mass_matrix(ref["q"][k]) - m).max() <= 1e-6 * np.abs(m).max()


def test_cli_bad_kit_exits_2_and_writes_nothing(tmp_path, capsys):
    src = tmp_path / "bad.hrdf"
    src.write_text('<robot version="1.2.0"><actuator type="X5-77"/></robot>')
    assert main(["import", "hrdf", str(src), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "bad.hrdf" in err and "<actuator> #1" in err and "X5-4" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.hrdf"]


def test_cli_two_kits_share_parts(tmp_path, capsys):
    kits = [str(FIXTURES / f"{k}.hrdf") for k in ship.KITS]
    assert main(["import", "hrdf", *kits, "-o", str(tmp_path / "k")]) == 0
    out = capsys.readouterr().out
    assert "A-2085-06: 12 elements, 6 joints" in out and "A-2084-01: 8 elements, 4 joints" in out
    # X5-1, X5HeavyRightOutside and the end effector are used by both kits, written once
    assert len(list((tmp_path / "k").glob("*.urdf"))) == 11
    for k in ship.KITS:
        assert load_robot(tmp_path / "k" / f"{k}.yaml").dof == (6 if k == "A-2085-06" else 4)
