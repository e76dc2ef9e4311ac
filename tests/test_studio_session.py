"""The studio's session without a browser: mates from the library's rule, the CLI's
errors, undo/redo, saving that round-trips through the assembler, and paths."""

from __future__ import annotations

import dataclasses

import pytest
from studio_fixtures import assert_same_dynamics

from modarm.assembly.robot import load_robot
from modarm.assembly.spec import InstanceSpec, dump_assembly
from modarm.cli import main
from modarm.errors import ConnectorMismatchError, ModarmError
from modarm.modules.connector import check_mate, common_twists
from modarm.modules.library import ModuleLibrary
from modarm.studio.draft import BASE_KEY, Draft, attach, mate_options
from modarm.studio.library_sets import discover_sets
from modarm.studio.security import RequestRefused, resolve_inside
from modarm.studio.session import StudioSession
from modarm.util.paths import ASSEMBLIES_DIR

#: paper_b.yaml as the clicks that build it: (module, own connector, twist, parent key).
PAPER_B_STEPS = (
    ("paper_joint", "input", 0.0, BASE_KEY),
    ("paper_link", "proximal_axial", 90.0, "j1.output"),
    ("paper_joint", "input", 0.0, "l1.distal_side"),
    ("paper_link", "proximal_side", 180.0, "j2.output"),
)


@pytest.fixture(scope="module")
def library():
    return ModuleLibrary.load()


def test_options_are_exactly_what_check_mate_accepts(library):
    draft = attach(
        Draft(), library, module="joint_m", connector="input", twist_deg=0.0, parent_key=BASE_KEY
    )
    parent = library["joint_m"].connectors["output"]
    for module in library.modules.values():
        options = {o.connector: o for o in mate_options(draft, library, "j1.output", module.name)}
        assert set(options) == {c.name for c in module.inputs()}
        for conn in module.inputs():
            opt = options[conn.name]
            mates = True
            try:
                check_mate(parent, conn, 0.0, parent_label="p", child_label="c")
            except ModarmError:
                mates = False
            assert opt.ok == mates, (module.name, conn.name, opt)
            if opt.ok:
                assert opt.twists == common_twists(parent, conn)
            else:
                assert opt.error.split(":")[0] in ("ConnectorMismatchError", "TwistNotAllowedError")


def test_paper_b_built_step_by_step_saves_the_same_robot(tmp_path):
    session = StudioSession(discover_sets(), tmp_path)
    session.new(
        name="paper_b", set_name="shipped", base_xyz=[0, 0, 0], base_rpy_deg=[-90, 0, 0],
        gravity=[0, 0, -9.8],
    )  # fmt: skip
    for module, connector, twist, parent in PAPER_B_STEPS:
        offered = session.options(parent, module)["options"]
        assert any(
            o["ok"] and o["connector"] == connector and twist in o["twists"] for o in offered
        )
        session.attach(module=module, connector=connector, twist_deg=twist, parent=parent)
    assert session.complete
    saved = session.save(tmp_path / "paper_b.yaml", "yaml")
    assert_same_dynamics(load_robot(saved), load_robot(ASSEMBLIES_DIR / "paper_b.yaml"))
    urdf = session.save(tmp_path / "paper_b.urdf", "urdf")
    assert urdf.read_text() == session.robot.urdf
    # undo / redo walk the history
    session.undo()
    assert [i.name for i in session.draft.instances] == ["j1", "l1", "j2"]
    session.redo()
    assert len(session.draft.instances) == 4
    with pytest.raises(ModarmError, match="nothing to redo"):
        session.redo()


def test_a_refused_mate_raises_the_assemblers_named_error(library, tmp_path, capsys):
    draft = attach(
        Draft(), library, module="joint_m", connector="input", twist_deg=0.0, parent_key=BASE_KEY
    )
    with pytest.raises(ConnectorMismatchError) as err:
        attach(draft, library, module="joint_l", connector="input", twist_deg=0.0,
               parent_key="j1.output", name="j2")  # fmt: skip
    # the CLI on the same assembly prints the same named error
    refused = InstanceSpec("j2", "joint_l", "input", "j1", "output", 0.0)
    spec = dataclasses.replace(draft, instances=(*draft.instances, refused)).spec()
    path = tmp_path / "refused.yaml"
    path.write_text(dump_assembly(spec))
    assert main(["assemble", str(path)]) == 2
    assert str(err.value) in capsys.readouterr().err


def test_paths_outside_the_allowed_folders_are_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (tmp_path / "secret").write_text("x")
    (out / "link").symlink_to(tmp_path / "secret")
    assert resolve_inside("a.yaml", [out], default_folder=out) == (out / "a.yaml").resolve()
    for bad in ("../secret", str(tmp_path / "secret"), "link", "/etc/passwd", "", "a\x00b"):
        with pytest.raises(RequestRefused) as err:
            resolve_inside(bad, [out], default_folder=out)
        assert 400 <= err.value.status < 500
