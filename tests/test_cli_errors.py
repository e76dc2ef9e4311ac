"""Every failure class of every command: a named ModarmError, exit code 2, nothing written.

Each case asserts the error type (or the exit code of the CLI), key words of the
message (the file, joint or option, and what is allowed) and that the output folder
holds nothing afterwards. An unexpected internal error exits 3 without a traceback.
"""

from __future__ import annotations

import math
import re
import shutil

import numpy as np
import pytest

from modarm.assembly.robot import load_robot, robot_from_urdf
from modarm.assembly.targets import TargetKind, resolve
from modarm.cli import EXIT_BAD_INPUT, EXIT_INTERNAL, main
from modarm.control import ControllerParams
from modarm.decomposition import Decomposition, LocalSplit
from modarm.decomposition.local_terms import QuadratureSpec
from modarm.errors import (
    ControllerConfigError,
    DecompositionError,
    ModarmError,
    OptionError,
    ResourceLimitError,
    UnknownTargetError,
    UnsupportedJointError,
)
from modarm.modules.library import ModuleLibrary
from modarm.plant.plant import Plant
from modarm.util.paths import ASSEMBLIES_DIR, MODULES_DIR
from modarm.util.validate import check_run_fits

PAPER_B = str(ASSEMBLIES_DIR / "paper_b.yaml")
TINY = ["--duration", "0.002", "--step", "1e-4", "--controller", "pd"]


def run_cli(capsys, argv):
    rc = main(argv)
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err
    return rc, cap.out, cap.err


def files_in(folder):
    return sorted(p.name for p in folder.rglob("*"))


# --- non-finite and absurd numbers -------------------------------------------------------------


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--duration", "inf"], ["--duration", "inf", "finite"]),
        (["--duration", "nan"], ["--duration", "nan", "finite"]),
        (["--duration", "-1"], ["--duration", "> 0"]),
        (["--step", "0"], ["--step", "> 0"]),
        (["--q0", "nan", "0"], ["--q0", "nan", "finite"]),
        (["--q0", "1", "2", "3"], ["--q0", "exactly 2"]),
        (["--k", "nan", "10"], ["--k", "finite"]),
        (["--rho", "inf"], ["--rho", "inf", "finite"]),
        (["--mode", "sampled", "--control-period", "nan"], ["--control-period", "finite"]),
    ],
)
def test_non_finite_input_is_refused_up_front(tmp_path, capsys, extra, words):
    out = tmp_path / "out"
    out.mkdir()
    rc, _, err = run_cli(capsys, ["simulate", PAPER_B, *extra, "-o", str(out / "run")])
    assert rc == EXIT_BAD_INPUT
    for w in words:
        assert w in err, (w, err)
    assert files_in(out) == []


def test_a_run_too_large_for_memory_says_how_much(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    argv = ["simulate", PAPER_B, "--duration", "1e6", "--step", "5e-5", "-o", str(out / "r")]
    rc, _, err = run_cli(capsys, argv)
    assert rc == EXIT_BAD_INPUT
    assert "--duration" in err and "GiB" in err and "allowed" in err
    # 1e6 s / 5e-5 s = 2e10 steps, one row every 20 (1 kHz), (1 + 6 * 2) floats of 8 bytes
    need = (2e10 // 20 + 1) * 13 * 8 / 2**30
    assert f"{need:.3g} GiB" in err
    assert files_in(out) == []
    with pytest.raises(ResourceLimitError) as exc:
        check_run_fits(10.0, 1e-3, 2, budget=1000)
    assert exc.value.option == "--duration" and isinstance(exc.value, ValueError)
    assert check_run_fits(10.0, 1e-3, 2, budget=10**9) == 10_000


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"k": (math.nan, 10.0)}, "k"),
        ({"rho": math.inf}, "rho"),
        ({"eta_f": math.inf}, "eta_f"),
        ({"q": ((math.nan, 0.0), (0.0, 10.0))}, "q"),
    ],
)
def test_non_finite_controller_parameters(kwargs, name):
    with pytest.raises(ControllerConfigError, match=f"^{name} must be finite"):
        ControllerParams(**kwargs)


# --- robot arguments: one spelling, URDF and names everywhere ------------------------------


def test_robot_argument_spellings():
    assert resolve("example:panda").kind is TargetKind.EXAMPLE
    assert resolve("paper_b").path == ASSEMBLIES_DIR / "paper_b.yaml"
    with pytest.raises(UnknownTargetError) as exc:
        resolve("panda")
    msg = str(exc.value)
    assert "example:panda" in msg and "did you mean" in msg and "paper_b" in msg
    with pytest.raises(UnknownTargetError, match="no such file"):
        resolve("missing/robot.urdf")


def test_simulate_takes_a_urdf_and_a_shipped_name(tmp_path, capsys):
    urdf = tmp_path / "paper_b.urdf"
    assert main(["assemble", "paper_b", "-o", str(urdf)]) == 0
    for target, stem in ((str(urdf), "from_urdf"), ("paper_b", "by_name")):
        rc, out, _ = run_cli(capsys, ["simulate", target, *TINY, "-o", str(tmp_path / stem)])
        assert rc == 0, out
        assert (tmp_path / f"{stem}.npz").is_file()
    rc, out, _ = run_cli(capsys, ["verify", str(urdf), "--samples", "4"])
    assert rc == 0 and "all checks pass" in out


def test_unknown_robot_lists_the_names(tmp_path, capsys):
    for cmd in (["simulate", "nope", "-o", str(tmp_path / "r")], ["verify", "nope"]):
        rc, _, err = run_cli(capsys, cmd)
        assert rc == EXIT_BAD_INPUT
        assert "'nope'" in err and "example:ur5" in err and "paper_a" in err
    assert files_in(tmp_path) == []


# --- joint types ---------------------------------------------------------------------------


FLOATING = """<?xml version="1.0"?>
<robot name="flyer">
  <link name="world"/>
  <link name="body">
    <inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial><origin xyz="0.1 0 0"/><mass value="1"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="base_free" type="floating"><parent link="world"/><child link="body"/></joint>
  <joint name="shoulder" type="revolute"><parent link="body"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>
"""


def test_floating_base_urdf_is_refused_by_every_command(tmp_path, capsys):
    urdf = tmp_path / "flyer.urdf"
    urdf.write_text(FLOATING)
    out = tmp_path / "out"
    out.mkdir()
    for cmd in (
        ["verify", str(urdf), "--json", str(out / "v.json")],
        ["view", str(urdf), "--html", str(out / "v.html"), "--no-open"],
        ["simulate", str(urdf), *TINY, "-o", str(out / "run")],
    ):
        rc, _, err = run_cli(capsys, cmd)
        assert rc == EXIT_BAD_INPUT, (cmd, err)
        assert "flyer.urdf" in err and "'base_free'" in err and "'floating'" in err
        assert "supported joint types: continuous, fixed, prismatic, revolute" in err
    assert files_in(out) == []
    with pytest.raises(UnsupportedJointError) as exc:
        robot_from_urdf(urdf)
    assert exc.value.joint == "base_free" and isinstance(exc.value, ValueError)


def _continuous(text: str) -> str:
    """joint_m with its revolute joint made continuous (limit element dropped)."""
    text = text.replace('type="revolute"', 'type="continuous"')
    return re.sub(r"<limit [^>]*/>", "", text)


def test_continuous_joint_is_an_unlimited_revolute(tmp_path):
    """A module with a continuous joint: listed, assembled, same M(q), G(q) as revolute."""
    lib = tmp_path / "lib"
    shutil.copytree(MODULES_DIR, lib)
    (lib / "joint_c.urdf").write_text(
        _continuous((lib / "joint_m.urdf").read_text()).replace("joint_m", "joint_c")
    )
    library = ModuleLibrary.load(lib)
    assert "joint_c" in library.modules
    spec = (ASSEMBLIES_DIR / "arm4.yaml").read_text()
    assert "joint_m" in spec
    (tmp_path / "arm4c.yaml").write_text(spec.replace("module: joint_m", "module: joint_c"))
    rev = load_robot(ASSEMBLIES_DIR / "arm4.yaml", library).plant
    cont = load_robot(tmp_path / "arm4c.yaml", library).plant
    assert cont.n == rev.n and cont.model.nq == cont.model.nv
    changed = np.isinf(cont.lower_limits)
    assert changed.any() and np.all(np.isinf(cont.upper_limits[changed]))
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd = rng.uniform(-2, 2, rev.n), rng.uniform(-1, 1, rev.n)
        np.testing.assert_allclose(cont.mass_matrix(q), rev.mass_matrix(q), rtol=1e-12)
        np.testing.assert_allclose(
            cont.nonlinear_effects(q, qd), rev.nonlinear_effects(q, qd), rtol=1e-12, atol=1e-12
        )


def test_continuous_joint_urdf_in_verify_view_simulate(tmp_path, capsys):
    urdf = tmp_path / "paper_b.urdf"
    assert main(["assemble", "paper_b", "-o", str(urdf)]) == 0
    cont = tmp_path / "paper_b_cont.urdf"
    cont.write_text(_continuous(urdf.read_text()))
    assert 'type="continuous"' in cont.read_text()
    plant = Plant.from_urdf(cont)
    np.testing.assert_allclose(
        plant.mass_matrix([0.3, -0.2]), Plant.from_urdf(urdf).mass_matrix([0.3, -0.2])
    )
    assert np.all(np.isinf(plant.lower_limits))
    rc, out, _ = run_cli(capsys, ["verify", str(cont), "--samples", "4"])
    assert rc == 0 and "all checks pass" in out
    assert main(["view", str(cont), "--html", str(tmp_path / "v.html"), "--no-open"]) == 0
    rc, _, _ = run_cli(capsys, ["simulate", str(cont), *TINY, "-o", str(tmp_path / "c")])
    assert rc == 0


# --- write failures ------------------------------------------------------------------------


UNWRITABLE = "/sys"  # not writable even for root


@pytest.mark.parametrize(
    "cmd",
    [
        ["assemble", PAPER_B, "-o", f"{UNWRITABLE}/robot.urdf"],
        ["verify", PAPER_B, "--samples", "4", "--json", f"{UNWRITABLE}/verify.json"],
        ["simulate", PAPER_B, *TINY, "-o", f"{UNWRITABLE}/run"],
        ["view", PAPER_B, "--html", f"{UNWRITABLE}/v.html", "--no-open"],
    ],
)
def test_unwritable_folder_is_a_named_error(capsys, cmd):
    rc, _, err = run_cli(capsys, cmd)
    assert rc == EXIT_BAD_INPUT
    assert f"{UNWRITABLE}/" in err and "cannot write" in err and "permission denied" in err


def test_missing_output_folder_is_a_named_error(tmp_path, capsys):
    rc, _, err = run_cli(capsys, ["assemble", PAPER_B, "-o", str(tmp_path / "no" / "r.urdf")])
    assert rc == EXIT_BAD_INPUT and "does not exist" in err and "r.urdf" in err
    assert files_in(tmp_path) == []


# --- internal errors and the small things --------------------------------------------------


def test_internal_error_asks_for_a_report(monkeypatch, capsys):
    from modarm.commands import modules as modules_cmd

    def boom(args):
        return 1 // 0

    monkeypatch.setattr(modules_cmd, "run", boom)
    rc, _, err = run_cli(capsys, ["modules"])
    assert rc == EXIT_INTERNAL
    assert "internal error" in err and "ZeroDivisionError" in err and "report" in err


def test_averaging_grid_refusal_names_the_cli_option():
    plant = load_robot(PAPER_B).plant
    with pytest.raises(DecompositionError) as exc:
        Decomposition.from_plant(
            plant, LocalSplit.AVERAGE, quadrature=QuadratureSpec(max_evaluations=2)
        )
    assert "--split frozen" in str(exc.value)


def test_every_new_error_is_a_modarm_error():
    for cls in (OptionError, ResourceLimitError, UnknownTargetError, UnsupportedJointError):
        assert issubclass(cls, ModarmError)


@pytest.mark.parametrize(
    ("entry", "words"),
    [
        ("{name: l1, module: link_m_999, mate: {to: j1.output, connector: proximal_axial}}",
         ["unknown module 'link_m_999'"]),
        ("{name: l1, module: link_m_200, mate: {to: j1.output, connector: proximal_axial, "
         "twist_deg: 45}}", ["twist 45 deg is not allowed"]),
        ("{name: l1, module: link_m_200, mate: {to: j9.output, connector: proximal_axial}}",
         ["parent 'j9'"]),
        ("{name: l1, module: link_m_200, mate: {to: j1.output, connector: nope}}",
         ["no input connector 'nope'"]),
        ("{name: l1, module: link_m_200, mate: {to: j1.output}}", ["needs 'connector'"]),
    ],
)  # fmt: skip
def test_assembly_errors_carry_the_yaml_line(tmp_path, capsys, entry, words):
    path = tmp_path / "bad.yaml"
    path.write_text(
        "name: bad\n"
        "gravity: [0, 0, -9.81]\n"
        "chain:\n"
        "  - {name: j1, module: joint_m, mount: {connector: input, twist_deg: 0}}\n"
        "\n"
        f"  - {entry}\n"
    )
    with pytest.raises(ModarmError) as exc:
        load_robot(path)
    assert exc.value.line == 6
    assert str(exc.value).startswith(f"{path}: line 6: ")
    rc, _, err = run_cli(capsys, ["assemble", str(path)])
    assert rc == EXIT_BAD_INPUT and f"{path}: line 6: " in err
    for w in words:
        assert w in err


def test_view_takes_the_same_robot_arguments(tmp_path, capsys):
    for target in ("paper_b", "example:ur5"):
        out = tmp_path / f"{target.replace(':', '_')}.html"
        rc, _, err = run_cli(capsys, ["view", target, "--html", str(out), "--no-open"])
        assert rc == 0, err
        assert out.read_text().startswith("<!DOCTYPE html>") or out.stat().st_size > 1000
    rc, _, err = run_cli(capsys, ["view", "nope", "--html", str(tmp_path / "n.html")])
    assert rc == EXIT_BAD_INPUT and "example:ur5" in err
