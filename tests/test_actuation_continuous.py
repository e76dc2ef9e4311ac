"""The continuous torque lag, per-joint noise levels, the applied-torque peak and the batch
under a profile, inside the simulation core."""

from __future__ import annotations

import math

import numpy as np
import pytest

from modarm.actuation import ActuationConfigError, ActuatorProfile, get_profile
from modarm.actuation.noise import noise_table
from modarm.control import GainSet
from modarm.sim import Backend, SimulationConfig, simulate
from modarm.sim.config import Integrator
from modarm.sim.experiments import ControllerChoice, ControllerKind, build_controller, paper_case

PD = ControllerChoice(ControllerKind.PD, GainSet.FAIR)
FUZZY = ControllerChoice(ControllerKind.FUZZY)
LAG = 1e-3  # T_tau [s]


@pytest.fixture(scope="module")
def case():
    return paper_case("paper_a")


def _run(case, profile, duration=0.1, choice=PD, backend=Backend.FAST, **kw):
    cfg = SimulationConfig(
        duration=duration, backend=backend, record_rate=None, progress=False, **kw
    )
    ctrl = build_controller(choice, case)
    return simulate(case.robot.plant, ctrl, case.q0, case.qd0, cfg, actuation=profile)


def lag_closed_form(u: np.ndarray, h: float, lag: float) -> np.ndarray:
    """tau(t_k) of T dtau/dt = u(t) - tau, tau(0) = 0, for u linear between the samples u_k:

    tau_{k+1} = a tau_k + (1 - a) u_k + c (u_{k+1} - u_k),  a = exp(-h / T),
    c = (1 - a) - (T - (T + h) a) / h   (the exact convolution of a linear input).
    """
    a = math.exp(-h / lag)
    c = (1.0 - a) - (lag - (lag + h) * a) / h
    tau = np.zeros_like(u)
    for k in range(u.shape[0] - 1):
        tau[k + 1] = a * tau[k] + (1.0 - a) * u[k] + c * (u[k + 1] - u[k])
    return tau


def test_continuous_lag_is_the_first_order_lag_of_the_command(case):
    """The applied torque of a continuous run with a lag is the closed-form lag response to
    the command (a state of the closed loop integrated by RK4 with it).

    The closed form takes u linear between the recorded steps; u's interpolation error is
    at most h^2 / 8 max|u''| and the lag (a unit-gain low-pass) cannot enlarge it, so that
    bounds the difference; it is second order in h (RK4's own error is fourth order):
    halving h divides it by 4 (3..5 allowed)."""
    errs = []
    for h in (5e-5, 2.5e-5):
        res = _run(case, ActuatorProfile(torque_lag=LAG), 0.2, step=h)
        assert res.record["actuation"]["profile"]["torque_lag"] == LAG
        ref = lag_closed_form(res.tau_cmd, h, LAG)
        assert np.all(res.tau[0] == 0.0)  # the drive starts at rest
        udd = np.max(np.abs(np.diff(res.tau_cmd, 2, axis=0))) / h**2  # max |u''| [N.m/s^2]
        err = np.max(np.abs(res.tau - ref))
        assert err <= h**2 / 8.0 * udd, (h, err, udd)
        errs.append(err)
        scale = np.max(np.abs(res.tau_cmd))
        assert np.max(np.abs(res.tau - ref)[res.t > 0.1]) <= 1e-9 * scale  # u smooth there
    assert 3.0 <= errs[0] / errs[1] <= 5.0, errs
    # and it is a lag, not the identity: the first millisecond differs by tens of percent
    assert np.max(np.abs(res.tau - res.tau_cmd)) > 0.1 * scale
    # a lag of 0 is the run without it, bitwise
    a = _run(case, ActuatorProfile(torque_lag=0.0), 0.05)
    b = _run(case, None, 0.05)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)


def test_continuous_lag_keeps_the_limit_and_z_unchanged_in_shape(case):
    prof = get_profile("module", effort_limit=40.0, torque_lag=5e-4)
    res = _run(case, prof, 0.1, choice=FUZZY)
    assert np.all(np.abs(res.tau) <= 40.0)
    assert (np.abs(res.tau_cmd) > 40.0).any()
    ctrl = build_controller(FUZZY, case)
    assert res.z.shape[1] == ctrl.state_size  # the lag states are not the controller's


def test_continuous_lag_plain_and_compiled_agree(case):
    prof = get_profile("module", torque_lag=5e-4)
    a = _run(case, prof, 0.01, choice=FUZZY, backend=Backend.REFERENCE)
    b = _run(case, prof, 0.01, choice=FUZZY, backend=Backend.FAST)
    for name in ("q", "qd", "tau", "tau_cmd", "z"):
        assert np.max(np.abs(getattr(a, name) - getattr(b, name))) <= 1e-9, name


def test_continuous_lag_refuses_the_stiff_integrator(case):
    with pytest.raises(ActuationConfigError, match="rk4") as err:
        _run(case, ActuatorProfile(torque_lag=LAG), 0.01, integrator=Integrator.STIFF)
    assert err.value.field == "integrator"


def test_peak_applied_torque_is_the_peak_of_the_applied_torque(case):
    res = _run(case, get_profile("module", effort_limit=40.0), 0.1, choice=FUZZY)
    m = res.metrics()
    peak_cmd = np.max(np.abs(res.tau_cmd), axis=0)
    peak_app = np.max(np.abs(res.tau), axis=0)
    assert m["peak_tau"] == peak_cmd.tolist()  # every step is recorded: exact
    assert m["peak_tau_applied"] == peak_app.tolist()
    assert max(m["peak_tau_applied"]) == 40.0 < max(m["peak_tau"])
    ideal = _run(case, None, 0.05, choice=FUZZY).metrics()
    assert ideal["peak_tau_applied"] == ideal["peak_tau"]


def test_per_joint_noise_levels_are_the_seeded_table(case):
    """q_sensed - q at the control instants is, bitwise, the noise table of the seed with
    one standard deviation per joint (no encoder: nothing else acts on q)."""
    sigma = (1e-4, 0.0)
    prof = ActuatorProfile(control_period=2e-4, q_noise=sigma)
    res = _run(case, prof, 0.1, seed=9)
    sub = 4
    got = (res.q_sensed - res.q)[::sub]
    table = noise_table(9, 0.1 / 5e-5 // sub + 1, np.array(sigma))
    ref = (res.q[::sub] + table[: got.shape[0]]) - res.q[::sub]
    assert np.array_equal(got, ref)
    assert np.all(got[:, 1] == 0.0) and np.all(got[1:, 0] != 0.0)
    assert res.record["actuation"]["profile"]["q_noise"] == list(sigma)


def test_per_joint_noise_of_the_wrong_length_names_the_joints(case):
    prof = get_profile("industrial", q_noise=(1e-4, 2e-4, 3e-4))
    with pytest.raises(ActuationConfigError, match="q_noise") as err:
        _run(case, prof, 0.01)
    for name in case.robot.plant.joint_names:
        assert name in str(err.value)
    assert "2 values" in str(err.value)
    for bad in ((1e-4, -1.0), (1e-4, math.nan), "1e-4", ()):
        with pytest.raises(ActuationConfigError, match="q_noise"):
            get_profile("industrial", q_noise=bad)


def test_batch_under_a_profile_is_the_single_run(case):
    from modarm.sim.batch import run_batch

    plant = case.robot.plant
    prof = get_profile("hebi", q_noise=1e-4)
    ctrls = [build_controller(FUZZY, case) for _ in range(2)]
    x0 = np.stack([np.concatenate((case.q0, case.qd0, c.initial_state())) for c in ctrls])
    x0[1, :2] += [0.1, -0.2]
    cfg = SimulationConfig(duration=0.05, record_rate=None, progress=False, seed=3)
    res = run_batch(plant, ctrls, x0, cfg, num_threads=2, actuation=prof)
    assert not res.diverged.any()
    for b in range(2):
        single = simulate(plant, ctrls[b], x0[b, :2], x0[b, 2:4], cfg, actuation=prof)
        for name in ("q", "qd", "tau", "tau_cmd", "q_sensed", "qd_sensed", "z"):
            np.testing.assert_array_equal(getattr(res.runs[b], name), getattr(single, name))
        assert res.runs[b].metrics() == single.metrics()
    # the profile acted: saturated, held torque and quantised positions, not the ideal run
    ideal = run_batch(plant, ctrls, x0, cfg)
    assert not np.array_equal(ideal.runs[0].q, res.runs[0].q)


# --- the command line ---------------------------------------------------------------------------


def _cli(capsys, argv):
    from modarm.cli import main

    rc = main(argv)
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err
    return rc, cap.out, cap.err


def test_cli_per_joint_noise_and_both_peaks(tmp_path, capsys):
    from modarm.util.paths import ASSEMBLIES_DIR

    paper = str(ASSEMBLIES_DIR / "paper_a.yaml")
    tiny = ["--duration", "0.02", "--controller", "pd", "--gains", "fair", "-q"]
    out = tmp_path / "out"
    out.mkdir()
    argv = ["simulate", paper, *tiny, "--profile", "industrial", "--q-noise", "1e-4,2e-4,3e-4"]
    rc, _, err = _cli(capsys, [*argv, "-o", str(out / "bad")])
    assert rc == 2 and "q_noise" in err and "2 values" in err
    assert "j1_joint" in err and "j2_joint" in err  # the joints, in order
    assert list(out.iterdir()) == []  # nothing written
    argv[-1] = "1e-4,0"
    rc, text, _ = _cli(capsys, [*argv, "--effort-limit", "40", "-o", str(out / "r")])
    assert rc == 0
    assert "peak|tau_cmd| [N.m]" in text and "peak|tau| applied [N.m]" in text
    from modarm.results.result import SimulationResult

    res = SimulationResult.load(out / "r.npz")
    assert res.record["actuation"]["profile"]["q_noise"] == [1e-4, 0.0]
    m = res.metrics()
    rows = [line.split() for line in text.splitlines() if line.strip().startswith("j")]
    rows = [r for r in rows if r[0] in ("j1_joint", "j2_joint")]
    assert len(rows) == 2
    for j, row in enumerate(rows):
        assert float(row[3]) == pytest.approx(m["peak_tau"][j], rel=1e-3)
        assert float(row[4]) == pytest.approx(m["peak_tau_applied"][j], rel=1e-3)
    assert max(m["peak_tau_applied"]) <= 40.0 < max(m["peak_tau"])
