"""Every bad-input case raises its specific ModarmError naming the parts involved."""

from __future__ import annotations

import shutil
import textwrap

import pytest

from modarm.assembly.robot import build_robot, load_robot
from modarm.assembly.spec import load_assembly, parse_assembly
from modarm.cli import main
from modarm.errors import (
    AssemblyFormatError,
    ConnectorMismatchError,
    ConnectorNotFoundError,
    ConnectorReusedError,
    DanglingModuleError,
    DuplicateInstanceError,
    MeshPathError,
    ModarmError,
    ModuleFormatError,
    NoActuatedJointError,
    NonPhysicalInertiaError,
    TwistNotAllowedError,
    UnknownInstanceError,
    UnknownModuleError,
)
from modarm.modules.library import ModuleLibrary
from modarm.modules.parse import parse_module
from modarm.util.paths import MODULES_DIR

HEAD = """\
name: bad
gravity: [0, 0, -9.81]
chain:
  - {name: j1, module: joint_m, mount: {connector: input, twist_deg: 0}}
"""


def write(tmp_path, body: str, name="bad.yaml"):
    path = tmp_path / name
    path.write_text(HEAD + textwrap.indent(textwrap.dedent(body), "  "))
    return path


def build(path):
    return load_robot(path)


def test_unknown_module_lists_valid(tmp_path):
    path = write(
        tmp_path,
        "  - {name: l1, module: link_m_999, mate: {to: j1.output, connector: proximal_axial}}\n",
    )
    with pytest.raises(UnknownModuleError) as exc:
        build(path)
    msg = str(exc.value)
    assert str(path) in msg and "'l1'" in msg and "link_m_999" in msg
    assert "link_m_200" in msg and "joint_m" in msg
    assert isinstance(exc.value, LookupError)


@pytest.mark.parametrize(
    ("body", "words"),
    [
        (
            "  - {name: l1, module: paper_link, "
            "mate: {to: j1.output, connector: proximal_axial}}\n",
            ["type 'paper' != 'flange'"],
        ),
        (
            "  - {name: j2, module: joint_l, mate: {to: j1.output, connector: input}}\n",
            ["size 'L' != 'M'"],
        ),
    ],
)
def test_type_and_size_mismatch(tmp_path, body, words):
    path = write(tmp_path, body)
    with pytest.raises(ConnectorMismatchError) as exc:
        build(path)
    msg = str(exc.value)
    assert "j1.output" in msg and str(path) in msg
    for w in words:
        assert w in msg


def test_gender_mismatch(tmp_path):
    lib_dir = tmp_path / "lib"
    shutil.copytree(MODULES_DIR, lib_dir)
    src = (lib_dir / "joint_m.urdf").read_text()
    (lib_dir / "joint_f.urdf").write_text(
        src.replace('name="joint_m"', 'name="joint_f"').replace(
            'name="output" link="output" type="flange" size="M" gender="male"',
            'name="output" link="output" type="flange" size="M" gender="female"',
        )
    )
    lib = ModuleLibrary.load(lib_dir)
    spec = parse_assembly(
        HEAD.replace("joint_m", "joint_f")
        + ("  - {name: j2, module: joint_m, mate: {to: j1.output, connector: input}}\n"),
        source="gender.yaml",
    )
    with pytest.raises(ConnectorMismatchError) as exc:
        build_robot(spec, lib)
    assert "gender female cannot mate female" in str(exc.value)
    assert "j2.input" in str(exc.value)


def test_connector_used_twice(tmp_path):
    path = write(
        tmp_path,
        """\
      - {name: l1, module: link_m_200, mate: {to: j1.output, connector: proximal_axial}}
      - {name: l2, module: link_m_200, mate: {to: j1.output, connector: proximal_axial}}
    """,
    )
    with pytest.raises(ConnectorReusedError) as exc:
        build(path)
    assert "'j1.output'" in str(exc.value) and "'l1'" in str(exc.value)
    assert "'l2'" in str(exc.value)


def test_twist_not_allowed_lists_allowed(tmp_path):
    path = write(
        tmp_path,
        "  - {name: l1, module: link_m_200, mate: {to: j1.output, "
        "connector: proximal_axial, twist_deg: 45}}\n",
    )
    with pytest.raises(TwistNotAllowedError) as exc:
        build(path)
    msg = str(exc.value)
    assert "45" in msg and "'l1'" in msg and "proximal_axial" in msg and "0, 90, 180, 270" in msg


def test_twist_not_allowed_on_base(tmp_path):
    path = tmp_path / "b.yaml"
    path.write_text(HEAD.replace("twist_deg: 0", "twist_deg: 30"))
    with pytest.raises(TwistNotAllowedError):
        build(path)


def test_dangling_instance(tmp_path):
    path = write(tmp_path, "  - {name: l1, module: link_m_200}\n")
    with pytest.raises(DanglingModuleError) as exc:
        build(path)
    assert "'l1'" in str(exc.value) and "mate" in str(exc.value)


def test_joint_moving_no_mass_is_dangling(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(
        textwrap.dedent("""\
        name: p
        chain:
          - {name: j1, module: paper_joint, mount: {connector: input}}
    """)
    )
    with pytest.raises(DanglingModuleError) as exc:
        build(path)
    assert "j1_joint" in str(exc.value) and "moves no mass" in str(exc.value)


def test_unknown_connector_lists_valid(tmp_path):
    path = write(
        tmp_path,
        "  - {name: l1, module: link_m_200, mate: {to: j1.outlet, connector: proximal_axial}}\n",
    )
    with pytest.raises(ConnectorNotFoundError) as exc:
        build(path)
    assert "outlet" in str(exc.value) and "valid: output" in str(exc.value)
    path = write(
        tmp_path,
        "  - {name: l1, module: link_m_200, mate: {to: j1.output, connector: distal_axial}}\n",
    )
    with pytest.raises(ConnectorNotFoundError) as exc:
        build(path)
    assert "proximal_axial, proximal_side" in str(exc.value)


def test_unknown_parent_instance(tmp_path):
    path = write(
        tmp_path,
        "  - {name: l1, module: link_m_200, mate: {to: j9.output, connector: proximal_axial}}\n",
    )
    with pytest.raises(UnknownInstanceError) as exc:
        build(path)
    assert "'j9'" in str(exc.value) and "valid parents: j1" in str(exc.value)


def test_duplicate_instance_names(tmp_path):
    path = write(
        tmp_path,
        "  - {name: j1, module: link_m_200, mate: {to: j1.output, connector: proximal_axial}}\n",
    )
    with pytest.raises(DuplicateInstanceError) as exc:
        load_assembly(path)
    assert "'j1'" in str(exc.value) and str(path) in str(exc.value)


def test_no_actuated_joint(tmp_path):
    path = tmp_path / "links.yaml"
    path.write_text(
        textwrap.dedent("""\
        name: links
        chain:
          - {name: l1, module: link_m_200, mount: {connector: proximal_axial}}
          - {name: l2, module: link_m_400, mate: {to: l1.distal_axial, connector: proximal_axial}}
    """)
    )
    with pytest.raises(NoActuatedJointError) as exc:
        build(path)
    assert "joint_m" in str(exc.value) and str(path) in str(exc.value)


def test_malformed_yaml_has_line_number(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nchain:\n  - {name: j1, module: joint_m\n  - oops: [\n")
    with pytest.raises(AssemblyFormatError) as exc:
        load_assembly(path)
    assert exc.value.line is not None and exc.value.line >= 3
    assert f"line {exc.value.line}" in str(exc.value) and str(path) in str(exc.value)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("name: x\n", "missing key 'chain'"),
        ("name: x\nchain: []\n", "non-empty list"),
        ("name: x\nchainz: []\n", "valid keys"),
        ("name: x\ngravity: [0, 0]\nchain: [{name: a, module: joint_m}]\n", "gravity"),
        ("- just a list\n", "mapping"),
        (
            "name: x\nchain:\n  - {name: a, module: joint_m, mount: {connector: input, "
            "twist_deg: abc}}\n",
            "twist_deg",
        ),
    ],
)
def test_schema_errors(text, words):
    with pytest.raises(AssemblyFormatError) as exc:
        parse_assembly(text, source="s.yaml")
    assert words in str(exc.value) and "s.yaml" in str(exc.value)


MODULE = """\
<?xml version="1.0"?>
<robot name="{name}">
  <module kind="link" description="test"/>
  <link name="body">
    <inertial><mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>
    <visual><geometry>{geometry}</geometry></visual>
  </link>
  <connector name="input" link="body" type="flange" size="M" gender="female" role="input"
             twists="0 90"/>
</robot>
"""


def module_file(
    tmp_path, name="m1", mass=1.0, ixx=0.1, iyy=0.1, izz=0.1, geometry='<box size="0.1 0.1 0.1"/>'
):
    lib = tmp_path / "lib"
    lib.mkdir(exist_ok=True)
    path = lib / f"{name}.urdf"
    path.write_text(
        MODULE.format(name=name, mass=mass, ixx=ixx, iyy=iyy, izz=izz, geometry=geometry)
    )
    return path


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"mass": 0.0}, "mass 0 kg must be > 0"),
        ({"mass": -2.0}, "must be > 0"),
        ({"ixx": -0.1}, "not positive definite"),
        ({"ixx": 0.01, "iyy": 0.01, "izz": 0.5}, "triangle inequality"),
    ],
)
def test_non_physical_inertia(tmp_path, kwargs, words):
    path = module_file(tmp_path, **kwargs)
    with pytest.raises(NonPhysicalInertiaError) as exc:
        parse_module(path)
    assert words in str(exc.value) and "'m1'" in str(exc.value) and "'body'" in str(exc.value)


@pytest.mark.parametrize(
    "fname",
    ["../../../etc/passwd.stl", "/etc/x.stl", "http://example.com/x.stl", "package://foo/x.stl"],
)
def test_mesh_path_escaping_library(tmp_path, fname):
    path = module_file(tmp_path, geometry=f'<mesh filename="{fname}"/>')
    with pytest.raises(MeshPathError) as exc:
        parse_module(path, library=path.parent)
    assert fname in str(exc.value) and "'m1'" in str(exc.value)


def test_mesh_inside_library_is_accepted(tmp_path):
    path = module_file(tmp_path, geometry='<mesh filename="meshes/x.stl"/>')
    (path.parent / "meshes").mkdir()
    (path.parent / "meshes" / "x.stl").write_text("solid x\nendsolid x\n")
    assert parse_module(path, library=path.parent).name == "m1"


def test_malformed_urdf_has_line_number(tmp_path):
    path = module_file(tmp_path)
    path.write_text(path.read_text().replace("</link>", "</lnk>"))
    with pytest.raises(ModuleFormatError) as exc:
        parse_module(path)
    assert exc.value.line == 8 and "line 8" in str(exc.value) and str(path) in str(exc.value)


def test_entities_are_never_expanded(tmp_path):
    path = module_file(tmp_path)
    text = path.read_text().replace(
        '<?xml version="1.0"?>',
        '<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]>',
    )
    path.write_text(text.replace('description="test"', 'description="&x;"'))
    with pytest.raises(ModuleFormatError) as exc:
        parse_module(path)
    assert "entit" in str(exc.value)


def test_bad_module_in_library_names_file(tmp_path):
    module_file(tmp_path, mass=0.0)
    with pytest.raises(NonPhysicalInertiaError) as exc:
        ModuleLibrary.load(tmp_path / "lib")
    assert "m1.urdf" in str(exc.value)


def test_cli_writes_nothing_on_failure(tmp_path, capsys):
    bad = write(
        tmp_path,
        "  - {name: l1, module: link_m_200, mate: {to: j1.output, "
        "connector: proximal_axial, twist_deg: 45}}\n",
    )
    out = tmp_path / "robot.urdf"
    assert main(["assemble", str(bad), "-o", str(out)]) == 2
    assert not out.exists()
    assert "twist 45 deg is not allowed" in capsys.readouterr().err
    out.write_text("previous content")
    assert main(["assemble", str(bad), "-o", str(out)]) == 2
    assert out.read_text() == "previous content"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml", "robot.urdf"]


def test_cli_assemble_writes_loadable_urdf(tmp_path, capsys, assemblies_dir):
    out = tmp_path / "robot.urdf"
    assert main(["assemble", str(assemblies_dir / "paper_b.yaml"), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "DOF         2" in text and "total mass  8.000 kg" in text and "reach" in text
    assert out.read_text().startswith("<?xml")


def test_all_errors_share_the_root():
    for cls in (
        UnknownModuleError,
        ConnectorMismatchError,
        TwistNotAllowedError,
        MeshPathError,
        NonPhysicalInertiaError,
        AssemblyFormatError,
    ):
        assert issubclass(cls, ModarmError)
