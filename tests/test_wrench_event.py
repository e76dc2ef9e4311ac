"""The wrench pulse (:class:`modarm.tasks.events.WrenchEvent`, issue 21).

The oracle, written here independently of the plant's f_ext (the ABA's pass 1 on the
compiled path, ``pinocchio.aba(..., fext)`` on the plain one): while the pulse acts,

    qdd = M(q)^-1 (tau + J_f(q)^T [F; T] - C(q, qd) qd - G(q)),

with J_f Pinocchio's frame Jacobian in the wrench's axes (LOCAL_WORLD_ALIGNED for world
axes, LOCAL for the frame's own), M by CRBA and C qd + G by ``nonLinearEffects``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402
import pytest  # noqa: E402
from conftest import shipped_robot  # noqa: E402

from modarm.cli import main  # noqa: E402
from modarm.control import ControllerKind, GainSet  # noqa: E402
from modarm.control.trajectories import SumOfSines  # noqa: E402
from modarm.errors import EventError  # noqa: E402
from modarm.plant import aba as A  # noqa: E402
from modarm.sim import Backend, SimulationConfig, simulate  # noqa: E402
from modarm.sim.events import schedule  # noqa: E402
from modarm.sim.experiments import ControllerChoice, make_controller  # noqa: E402
from modarm.sim.plant_eval import PinocchioPlant, compiled_plant, forward_dynamics  # noqa: E402
from modarm.tasks.events import WrenchAxes, WrenchEvent, parse_event  # noqa: E402

RNG = np.random.default_rng(21)
PD = ControllerChoice(ControllerKind.PD, GainSet.FAIR)


def _oracle_qdd(model, fid, axes, wrench, q, qd, tau) -> np.ndarray:
    data = model.createData()
    frame = pin.LOCAL_WORLD_ALIGNED if axes is WrenchAxes.WORLD else pin.LOCAL
    jac = pin.computeFrameJacobian(model, data, q, fid, frame)
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    return np.linalg.solve(m, tau + jac.T @ wrench - pin.nonLinearEffects(model, data, q, qd))


def _qdd(pl, y, tau) -> np.ndarray:
    out = np.zeros(y.size)
    if isinstance(pl, PinocchioPlant):
        forward_dynamics(pl, y, tau, out)
    else:  # the compiled ABA on the compiled plant's own arrays
        A.aba(pl.parent, pl.kind, pl.fm, pl.gravity, y, tau, out, pl.wk, pl.acc, pl.ext)
    return out[y.size // 2 :]


@pytest.mark.parametrize(
    ("name", "axes", "link"),
    [
        ("paper_a", WrenchAxes.WORLD, None),
        ("improv_6dof", WrenchAxes.WORLD, None),
        ("improv_6dof", WrenchAxes.LOCAL, None),
        ("hebi_A-2085-06", WrenchAxes.WORLD, "link"),
    ],
)
def test_pulse_gives_the_jacobian_transpose_of_the_wrench(name, axes, link):
    """During the pulse both plants give M^-1 (tau + J^T w - C qd - G) to 1e-9; after its
    end the tables are back to no wrench and the forward dynamics is bit for bit the
    plant's without it."""
    robot = shipped_robot(name)
    plant = robot.plant
    model = plant.model
    fid = model.getFrameId(robot.tool_frame)
    kw = {}
    if link:  # the URDF link the tool frame sits on, by its name
        kw["link"] = model.frames[model.frames[fid].parentFrame].name
        fid = model.getBodyId(kw["link"])
    ev = WrenchEvent(0.1, 0.05, (3.0, -2.0, 5.0), (0.4, 0.1, -0.3), axes=axes, **kw)
    sw = schedule([ev], plant, 1e-3, 1000, tool_frame=robot.tool_frame)
    assert [s.step for s in sw] == [100, 100, 150]
    assert sw[0].record["applied_end"] == pytest.approx(0.15) and sw[0].record["end_step"] == 150
    cp = compiled_plant(model, plant.damping, plant.coulomb)
    pp = PinocchioPlant(model.copy(), plant.damping, plant.coulomb)
    fresh = compiled_plant(model, plant.damping, plant.coulomb)
    n = plant.n
    states = [
        (RNG.uniform(-1.5, 1.5, n), RNG.uniform(-1, 1, n), RNG.uniform(-5, 5, n)) for _ in range(4)
    ]
    for s in sw[:2]:
        s.apply(cp)
        s.apply(pp)
    w = np.concatenate((ev.force, ev.torque))
    for q, qd, tau in states:
        want = _oracle_qdd(model, fid, axes, w, q, qd, tau)
        free = _qdd(fresh, np.concatenate((q, qd)), tau)
        tol = 1e-9 * max(1.0, np.abs(want).max())
        for pl in (cp, pp):
            np.testing.assert_allclose(_qdd(pl, np.concatenate((q, qd)), tau), want, atol=tol)
        assert np.abs(want - free).max() > 1e-3  # the wrench moves the arm
    sw[2].apply(cp)
    sw[2].apply(pp)
    assert not cp.ext.any() and not pp.ext.any()
    for q, qd, tau in states:
        y = np.concatenate((q, qd))
        np.testing.assert_array_equal(_qdd(cp, y, tau), _qdd(fresh, y, tau))


def test_overlapping_pulses_add_and_are_refused_only_when_ambiguous():
    robot = shipped_robot("improv_6dof")
    plant, model = robot.plant, robot.plant.model
    a = WrenchEvent(0.1, 0.1, (1.0, 0.0, 0.0))
    b = WrenchEvent(0.15, 0.1, (0.0, 2.0, 0.0), (0.0, 0.0, 0.5))
    c = WrenchEvent(0.15, 0.02, (0.0, 0.0, 1.0), axes=WrenchAxes.LOCAL)
    sw = schedule([a, b, c], plant, 1e-3, 1000, tool_frame=robot.tool_frame)
    assert [s.step for s in sw if s.record is None] == [100, 150, 170, 200, 250]
    edges = {s.step: s for s in sw if s.record is None}
    pp = PinocchioPlant(model.copy(), plant.damping, plant.coulomb)
    fid = model.getFrameId(robot.tool_frame)
    q, qd, tau = RNG.uniform(-1, 1, (3, plant.n))
    edges[150].apply(pp)  # a + b (world axes) + c (local axes)
    data = model.createData()
    jw = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
    jl = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    gen = jw.T @ np.array([1.0, 2.0, 0.0, 0.0, 0.0, 0.5]) + jl.T @ np.array([0, 0, 1.0, 0, 0, 0])
    want = np.linalg.solve(m, tau + gen - pin.nonLinearEffects(model, data, q, qd))
    np.testing.assert_allclose(_qdd(pp, np.concatenate((q, qd)), tau), want, atol=1e-9)
    edges[250].apply(pp)
    assert not pp.ext.any()
    # two world-axes pulses at once on one body at different points: one point per body
    other = model.frames[model.frames[fid].parentFrame].name  # the link: another point
    with pytest.raises(EventError, match="at different points"):
        schedule([a, WrenchEvent(0.12, 0.1, (0, 1.0, 0), link=other)], plant, 1e-3, 1000,
                 tool_frame=robot.tool_frame)  # fmt: skip
    for ev, match in [
        (WrenchEvent(0.1, 1e-4, (1.0, 0, 0)), "under half a step"),
        (WrenchEvent(0.1, 0.1, (1.0, 0, 0), link="elbow"), "no link 'elbow' in the model; links: "),
        (WrenchEvent(0.1, 0.1, (1.0, 0, 0), frame="elbow"), "no frame 'elbow'"),
        (WrenchEvent(0.1, 0.1, (1.0, 0, 0), link="base_link"), "on the fixed base"),
    ]:
        with pytest.raises(EventError, match=match):
            schedule([ev], plant, 1e-3, 1000, tool_frame=robot.tool_frame)
    with pytest.raises(EventError, match="not both"):
        WrenchEvent(0.1, 0.1, link="a", frame="b")
    with pytest.raises(EventError, match="axes 'up' unknown; valid: world, local"):
        WrenchEvent(0.1, 0.1, axes="up")


def test_parse_wrench():
    ev = parse_event("wrench:t=5,duration=0.1,link=l2,force=1,2,3,torque=0:0:1,axes=local")
    assert ev == WrenchEvent(5.0, 0.1, (1.0, 2.0, 3.0), (0.0, 0.0, 1.0), None, "l2", "local")
    assert parse_event("wrench:t=3,duration=0.05,fx=20,tz=1").axes is WrenchAxes.WORLD
    with pytest.raises(EventError, match="give force= or fx, fy, fz, not both"):
        parse_event("wrench:t=3,duration=0.05,force=1,2,3,fx=1")
    with pytest.raises(EventError, match="force needs 3 finite numbers"):
        parse_event("wrench:t=3,duration=0.05,force=1,2")


# --- runs across a pulse: a set-point PD, so a run is time-invariant --------------------------


def _setpoint(q) -> SumOfSines:
    q = np.asarray(q, dtype=float)
    return SumOfSines(np.zeros((q.size, 1)), np.ones((q.size, 1)), offsets=q, label="hold")


def _run(robot, q0, qd0, duration, events=(), backend=Backend.FAST):
    ctrl = make_controller(PD, _setpoint([0.3, -0.4]), robot.plant)
    cfg = SimulationConfig(duration=duration, progress=False, record_rate=None, backend=backend)
    return simulate(robot.plant, ctrl, q0, qd0, cfg, robot=robot, events=events)


PULSE = WrenchEvent(0.05, 0.05, (0.0, 15.0, -20.0), (0.0, 0.0, 2.0))


def test_compiled_and_plain_agree_across_a_pulse():
    robot = shipped_robot("paper_a")
    runs = [
        _run(robot, [0.3, -0.4], None, 0.15, [PULSE], b) for b in (Backend.FAST, Backend.REFERENCE)
    ]
    assert {r.record["controller"]["path"] for r in runs} == {"kernel"}
    np.testing.assert_allclose(runs[1].q, runs[0].q, rtol=0, atol=1e-9)
    np.testing.assert_allclose(runs[1].qd, runs[0].qd, rtol=0, atol=1e-9)


def test_the_run_is_the_run_without_it_outside_the_pulse():
    """Before t_on the run is bit for bit the run without the pulse; from t_off on it is
    the wrench-free run started from the state the pulse left (time-invariant loop)."""
    robot = shipped_robot("paper_a")
    q0 = [0.3, -0.4]
    base = _run(robot, q0, None, 0.15)
    ev = _run(robot, q0, None, 0.15, [PULSE])
    (rec,) = ev.record["events"]
    on, off = rec["step"], rec["end_step"]
    assert (on, off) == (1000, 2000)  # h = 5e-5 s (the API default)
    np.testing.assert_array_equal(ev.q[: on + 1], base.q[: on + 1])
    assert np.abs(ev.q[off] - base.q[off]).max() > 1e-4  # the push moved the arm (3.8e-4 rad)
    after = _run(robot, ev.q[off], ev.qd[off], 0.05)
    np.testing.assert_allclose(after.q, ev.q[off:], rtol=0, atol=1e-12)
    np.testing.assert_allclose(after.qd, ev.qd[off:], rtol=0, atol=1e-10)


def test_cli_wrench_event_plot_marker_and_refusal(tmp_path, capsys):
    out = tmp_path / "run"
    spec = "wrench:t=0.02,duration=0.01,force=0,10,0,link=l2_body"
    code = main(["simulate", "paper_a", "--duration", "0.05", "--controller", "pd", "--event",
                 spec, "-o", str(out), "-q"])  # fmt: skip
    text = capsys.readouterr()
    assert code == 0, text.err
    assert "event wrench at t = 0.02 s (step 200)" in text.out
    from matplotlib import pyplot as plt

    from modarm.results.plots import event_markers
    from modarm.results.result import SimulationResult

    res = SimulationResult.load(out)
    (rec,) = res.record["events"]
    assert rec["link"] == "l2_body" and rec["applied_end"] == pytest.approx(0.03)
    fig, ax = plt.subplots()
    assert event_markers(ax, res, label=True) == 1
    (span,) = ax.patches
    assert (span.get_x(), span.get_x() + span.get_width()) == pytest.approx((0.02, 0.03))
    assert ax.get_legend_handles_labels()[1] == ["wrench pulse at 0.02 s"]
    plt.close(fig)
    bad = tmp_path / "bad"
    code = main(["simulate", "paper_a", "--duration", "0.05", "--event",
                 "wrench:t=0.02,duration=0.01,fx=1,link=elbow", "-o", str(bad), "-q"])  # fmt: skip
    assert code == 2
    assert "no link 'elbow' in the model; links: " in capsys.readouterr().err
    assert not list(tmp_path.glob("bad*"))
