"""Run events (:mod:`modarm.tasks.events`, :mod:`modarm.sim.events`).

The oracle of a payload is the robot with the payload written into its URDF as a fixed
link (mass, centre of mass, inertia) on the tool frame's link, loaded by the same URDF
reader: its M(q) is what the plant's tables must give after the event, to 1e-12, on the
compiled tables (M by the compiled RNEA, column by column) and on the plain path's model
(CRBA).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import shipped_robot

from modarm.errors import EventError
from modarm.plant import aba as A
from modarm.plant.urdf_joints import build_model, read_urdf
from modarm.sim.events import schedule
from modarm.sim.plant_eval import PinocchioPlant, compiled_plant
from modarm.tasks.events import (
    FrictionEvent,
    PayloadEvent,
    check_payload,
    parse_event,
    payload_rating,
)

RNG = np.random.default_rng(5)
PAYLOAD = PayloadEvent(0.5, 2.0, com=(0.01, -0.02, 0.05), inertia=(0.004, 0.005, 0.003))


def urdf_with_payload(robot, ev: PayloadEvent) -> pin.Model:
    """The robot's URDF with the payload as a fixed link on the tool frame, loaded."""
    model = robot.model
    op = model.frames[model.getFrameId(robot.tool_frame)]
    body = model.frames[op.parentFrame]  # the URDF link the tool frame sits on
    rel = body.placement.inverse() * op.placement
    xyz = " ".join(repr(float(v)) for v in rel.translation)
    rpy = " ".join(repr(float(v)) for v in pin.rpy.matrixToRpy(rel.rotation))
    ixx, iyy, izz = ev.inertia
    cx, cy, cz = ev.com
    extra = f"""
  <link name="payload_link">
    <inertial>
      <origin xyz="{cx!r} {cy!r} {cz!r}" rpy="0 0 0"/>
      <mass value="{ev.mass!r}"/>
      <inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{iyy!r}" iyz="0" izz="{izz!r}"/>
    </inertial>
  </link>
  <joint name="payload_fixed" type="fixed">
    <parent link="{body.name}"/>
    <child link="payload_link"/>
    <origin xyz="{xyz}" rpy="{rpy}"/>
  </joint>
</robot>"""
    text = robot.urdf.replace("</robot>", extra)
    out = build_model(read_urdf(text, source="payload"), source="payload")
    out.gravity = model.gravity
    return out


def _mass_matrix_compiled(pl, q: np.ndarray) -> np.ndarray:
    """M(q) from the compiled plant's tables: columns RNEA(q, 0, e_j) with gravity 0."""
    cm = A.CompiledModel(pl.parent, pl.kind, pl.fm, np.zeros(3))
    n = q.size
    return np.column_stack([A.inverse_dynamics(cm, q, np.zeros(n), np.eye(n)[j]) for j in range(n)])


@pytest.mark.parametrize("name", ["paper_a", "improv_6dof", "hebi_A-2085-06"])
def test_payload_switch_gives_the_mass_matrix_of_the_robot_with_the_payload(name):
    robot = shipped_robot(name)
    plant = robot.plant
    oracle = urdf_with_payload(robot, PAYLOAD)
    odata = oracle.createData()
    sw = schedule([PAYLOAD], plant, 1e-3, 1000, tool_frame=robot.tool_frame, allow_overload=True)
    assert [s.step for s in sw] == [500] and sw[0].record["applied_time"] == 0.5
    cp = compiled_plant(plant.model, plant.damping, plant.coulomb)
    pp = PinocchioPlant(plant.model.copy(), plant.damping, plant.coulomb)
    before = [_mass_matrix_compiled(cp, q) for q in RNG.uniform(-1, 1, (4, plant.n))]
    for s in sw:
        s.apply(cp)
        s.apply(pp)
    for q, m0 in zip(RNG.uniform(-1, 1, (4, plant.n)), before, strict=True):
        want = pin.crba(oracle, odata, q)
        want = np.triu(want) + np.triu(want, 1).T
        scale = np.abs(want).max()
        got = _mass_matrix_compiled(cp, q)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * scale)
        mp = pin.crba(pp.model, pp.data if hasattr(pp, "data") else pp.model.createData(), q)
        mp = np.triu(mp) + np.triu(mp, 1).T
        np.testing.assert_allclose(mp, want, rtol=0, atol=1e-12 * scale)
        assert np.abs(got - m0).max() > 1e-6  # the payload changed M (a different q: no tie)
    # the robot itself is untouched (the plain path switched its own copy)
    q = np.zeros(plant.n)
    assert not np.allclose(plant.mass_matrix(q), pin.crba(oracle, odata, q))


def test_friction_switch_sets_the_named_joint():
    robot = shipped_robot("paper_a")
    plant = robot.plant
    cp = compiled_plant(plant.model, plant.damping, plant.coulomb)
    pp = PinocchioPlant(plant.model.copy(), plant.damping, plant.coulomb)
    ev = FrictionEvent(1.0, "j2_joint", damping=3.0, coulomb=0.5)
    (sw,) = schedule([ev], plant, 1e-3, 2000)
    for pl in (cp, pp):
        sw.apply(pl)
        assert list(pl.damping) == [plant.damping[0], 3.0]
        assert list(pl.coulomb) == [plant.coulomb[0], 0.5]
    with pytest.raises(EventError, match="no joint 'elbow'; the robot's joints: j1_joint"):
        schedule([FrictionEvent(1.0, "elbow", damping=1.0)], plant, 1e-3, 2000)
    with pytest.raises(EventError, match="after the run's end"):
        schedule([ev], plant, 1e-3, 1000)


def test_parse_event():
    ev = parse_event("payload:t=5,mass=2,com=0:0:0.05,inertia=0.001:0.001:0.002")
    assert ev == PayloadEvent(5.0, 2.0, (0.0, 0.0, 0.05), (0.001, 0.001, 0.002))
    assert parse_event("friction:t=4,joint=j1_joint,damping=2") == FrictionEvent(
        4.0, "j1_joint", 2.0, None
    )
    w = parse_event("wrench:t=3,duration=0.05,fx=20,tz=1")
    assert (w.force, w.torque, w.end) == ((20.0, 0.0, 0.0), (0.0, 0.0, 1.0), 3.05)
    for text, match in [
        ("push:t=1", "unknown kind 'push'; valid: friction, payload, wrench"),
        ("payload:mass=2", "needs t="),
        ("payload:t=1", "needs mass="),
        ("payload:t=1,mass=-2", "mass > 0"),
        ("payload:t=1,mass=2,weight=3", "'weight=3' is not a field of payload"),
        ("payload:t=1,mass=2,inertia=1:1:5", "not physical"),
        ("friction:t=1", "damping= and / or coulomb="),
        ("wrench:t=1,fx=2", "needs duration="),
        ("payload:t=x,mass=2", "not a number"),
    ]:
        with pytest.raises(EventError, match=match):
            parse_event(text)


def test_payload_above_the_rating_is_refused_by_name():
    robot = shipped_robot("hebi_A-2085-06")
    rating = payload_rating(robot.plant, robot.tool_frame)
    assert 0.1 < rating["rating_kg"] < 2.0 and rating["joint"] is not None
    with pytest.raises(EventError, match=rf"above the arm's rating .* joint '{rating['joint']}'"):
        check_payload(robot.plant, PayloadEvent(5.0, 2.0), robot.tool_frame)
    with pytest.warns(UserWarning, match="above the arm's rating"):
        check_payload(robot.plant, PayloadEvent(5.0, 2.0), robot.tool_frame, allow_overload=True)
    ok = check_payload(robot.plant, PayloadEvent(5.0, 0.1), robot.tool_frame)
    assert ok["rating_kg"] == rating["rating_kg"]


def test_rating_bounds_the_static_torque():
    """At random configurations the gravity torque of the arm with the rated payload stays
    within the effort limits (the rating is a lower bound), and a vertical base joint does
    not limit it."""
    for name in ("improv_6dof", "hebi_A-2085-06", "paper_a"):
        robot = shipped_robot(name)
        rating = payload_rating(robot.plant, robot.tool_frame)
        ev = PayloadEvent(0.0, rating["rating_kg"])
        oracle = urdf_with_payload(robot, ev)
        data = oracle.createData()
        effort = robot.plant.effort_limits
        for q in RNG.uniform(-np.pi, np.pi, (200, robot.plant.n)):
            g = pin.computeGeneralizedGravity(oracle, data, q)
            assert np.all(np.abs(g) <= effort * (1 + 1e-9)), (name, q)


# --- runs across an event ---------------------------------------------------------------------

from modarm.cli import main  # noqa: E402
from modarm.control import ControllerKind, GainSet  # noqa: E402
from modarm.plant.plant import Plant  # noqa: E402
from modarm.sim import Backend, SimulationConfig, simulate  # noqa: E402
from modarm.sim.experiments import ControllerChoice, make_controller, paper_case  # noqa: E402

PD = ControllerChoice(ControllerKind.PD, GainSet.FAIR)


def _run(plant, robot, ref, choice, duration, events=(), backend=Backend.FAST, q0=(2.0, 2.0)):
    ctrl = make_controller(choice, ref, plant)
    cfg = SimulationConfig(duration=duration, progress=False, record_rate=None, backend=backend)
    return simulate(plant, ctrl, q0, None, cfg, robot=robot, events=events)


@pytest.mark.parametrize("choice", [PD, ControllerChoice(ControllerKind.FUZZY)])
def test_compiled_and_plain_agree_across_a_payload(choice):
    case = paper_case("paper_a")
    ev = [PayloadEvent(0.1, 2.0, com=(0.0, 0.0, 0.02))]
    runs = [
        _run(case.robot.plant, case.robot, case.reference, choice, 0.2, ev, backend=b)
        for b in (Backend.FAST, Backend.REFERENCE)
    ]
    assert runs[0].record["events"][0]["step"] == 2000
    np.testing.assert_allclose(runs[1].q, runs[0].q, rtol=0, atol=1e-9)
    np.testing.assert_allclose(runs[1].qd, runs[0].qd, rtol=0, atol=1e-9)
    assert np.all(np.isfinite(runs[0].q))


def test_payload_changes_the_run_exactly_at_its_step():
    """Before t_e the run equals the run without the event bit for bit; after, it differs;
    a payload at t = 0 gives the run of the robot built with the payload (the URDF oracle)."""
    case = paper_case("paper_a")
    robot, ref = case.robot, case.reference
    m_before = robot.plant.mass_matrix([0.3, -0.4])
    base = _run(robot.plant, robot, ref, PD, 0.2)
    ev = _run(robot.plant, robot, ref, PD, 0.2, [PayloadEvent(0.1, 2.0)])
    k = 2000
    np.testing.assert_array_equal(ev.q[: k + 1], base.q[: k + 1])  # record row k is t_e
    assert np.abs(ev.q[k + 2 :] - base.q[k + 2 :]).max() > 1e-7
    at0 = _run(robot.plant, robot, ref, PD, 0.1, [PayloadEvent(0.0, 2.0)])
    oracle = Plant(urdf_with_payload(robot, PayloadEvent(0.0, 2.0)), name="oracle")
    want = _run(oracle, None, ref, PD, 0.1)
    np.testing.assert_allclose(at0.q, want.q, rtol=0, atol=1e-12)
    # the robot is unchanged by the runs (each run switched its own plant's tables)
    np.testing.assert_array_equal(robot.plant.mass_matrix([0.3, -0.4]), m_before)


def test_friction_event_acts_from_its_step():
    case = paper_case("paper_a")
    robot, ref = case.robot, case.reference
    base = _run(robot.plant, robot, ref, PD, 0.1)
    ev = _run(robot.plant, robot, ref, PD, 0.1, [FrictionEvent(0.05, "j1_joint", damping=20.0)])
    np.testing.assert_array_equal(ev.q[:1001], base.q[:1001])
    assert np.abs(ev.q[1002:, 0] - base.q[1002:, 0]).max() > 1e-6
    assert ev.record["events"][0]["damping"] == 20.0


def test_cli_payload_event_and_refusal(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["simulate", "paper_a", "--duration", "0.05", "--event", "payload:t=0.02,mass=2",
                 "--controller", "pd", "-o", str(out), "-q"])  # fmt: skip
    assert code == 0
    assert "event payload at t = 0.02 s (step 200)" in capsys.readouterr().out  # h = 1e-4 s
    from modarm.results.result import SimulationResult

    rec = SimulationResult.load(out).record["events"][0]
    assert rec["mass"] == 2.0 and rec["frame"] == "l2_distal_axial_connector"
    bad = tmp_path / "bad"
    code = main(["simulate", "hebi_A-2085-06", "--duration", "0.05", "--event",
                 "payload:t=0.02,mass=2", "-o", str(bad), "-q"])  # fmt: skip
    assert code == 2
    assert "above the arm's rating" in capsys.readouterr().err
    assert not list(tmp_path.glob("bad*"))
