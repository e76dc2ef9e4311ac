"""The actuator and sensor laws as mathematics (modarm.actuation.laws).

Each law is checked against its closed form or an identity; the composed layer is
driven alone (no plant) by a given true trajectory and a given command sequence,
once as plain Python and once compiled by numba from the same source.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from modarm.actuation import ActuatorProfile, JointActuators, get_profile, pack
from modarm.actuation import hooks as H
from modarm.actuation import laws as L
from modarm.actuation.layout import S_APPLIED, S_CMD, S_TARGET
from modarm.actuation.noise import noise_table

finite = st.floats(-1e6, 1e6, allow_nan=False)


def _joints(n=2, limit=10.0, vmax=5.0, gear=1.0):
    return JointActuators(
        tuple(f"j{i}" for i in range(n)),
        np.full(n, limit),
        np.full(n, vmax),
        np.full(n, gear),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
    )


# --- saturation ---------------------------------------------------------------------------------


@settings(max_examples=300, deadline=None)
@given(u=finite, limit=st.floats(1e-6, 1e5))
def test_saturation_bounds_and_identity_inside(u, limit):
    s = L.saturate(u, limit)
    assert abs(s) <= limit
    if abs(u) <= limit:
        assert s == u
    else:
        assert s == math.copysign(limit, u)


def test_saturation_without_limit_is_identity_bitwise():
    u = np.random.default_rng(1).standard_normal(1000) * 1e3
    assert all(L.saturate(x, math.inf) == x for x in u)
    assert math.isnan(L.saturate(math.nan, 5.0))  # divergence stays visible


# --- speed-torque line --------------------------------------------------------------------------


@settings(max_examples=300, deadline=None)
@given(tau=finite, qd=st.floats(-50, 50), limit=st.floats(0.1, 100), vmax=st.floats(0.1, 20))
def test_speed_torque_line(tau, qd, limit, vmax):
    t_in = L.saturate(tau, limit)
    out = L.speed_torque(t_in, qd, limit, vmax)
    assert abs(out) <= limit
    if t_in * qd <= 0.0:  # braking or at rest: untouched
        assert out == t_in
    else:  # motoring: |out| <= limit (1 - |qd| / vmax)^+, same sign or zero
        cap = max(limit * (1.0 - abs(qd) / vmax), 0.0)
        assert abs(out) <= cap + 1e-12 * limit
        assert out * t_in >= 0.0
        assert out == t_in or abs(out) == pytest.approx(cap, rel=1e-12, abs=1e-300)


# --- lag, filter: closed forms ------------------------------------------------------------------


def test_lag_step_response_is_the_exponential():
    h, big_t, target = 5e-5, 2e-4, 3.7
    alpha = 1.0 - math.exp(-h / big_t)
    tau = 0.0
    for k in range(1, 200):
        tau = L.lag(tau, target, alpha)
        assert tau == pytest.approx(target * (1.0 - math.exp(-k * h / big_t)), rel=1e-12)
    assert L.lag(-2.0, target, 1.0) == target  # no lag: the target exactly


def test_filtered_difference_of_a_ramp():
    ts, tf, v = 1e-3, 2e-3, 0.8
    beta = 1.0 - math.exp(-ts / tf)
    qd = 0.0
    for j in range(1, 50):
        qd = L.filtered_difference(qd, v * j * ts, v * (j - 1) * ts, ts, beta)
        assert qd == pytest.approx(v * (1.0 - (1.0 - beta) ** j), rel=1e-9)
    assert L.filtered_difference(0.3, 2.0, 1.0, 0.5, 1.0) == 2.0  # raw difference


# --- encoder ------------------------------------------------------------------------------------


@settings(max_examples=500, deadline=None)
@given(q=st.floats(-20.0, 20.0), counts=st.sampled_from([2**10, 2**14, 2**17, 4096 * 50]))
def test_quantised_position_is_an_exact_multiple_of_the_step(q, counts):
    delta = 2.0 * math.pi / counts
    qs = L.quantise(q, delta)
    k = round(qs / delta)
    assert qs == k * delta  # bitwise: an exact multiple of the encoder step
    assert abs(qs - q) <= 0.5 * delta * (1 + 1e-9)  # nearest count
    assert L.quantise(qs, delta) == qs  # idempotent


# --- noise --------------------------------------------------------------------------------------


def test_noise_is_seeded_and_has_the_set_variance():
    sigma = np.array([1e-3, 4e-4])
    a = noise_table(7, 200_000, sigma)
    assert np.array_equal(a, noise_table(7, 200_000, sigma))  # same seed: identical
    assert not np.array_equal(a, noise_table(8, 200_000, sigma))
    # sample variance of N i.i.d. N(0, s^2): relative std sqrt(2 / (N - 1)) = 0.32 %;
    # tolerance 5 of those (1.6 %)
    rel = np.var(a, axis=0, ddof=1) / sigma**2 - 1.0
    assert np.all(np.abs(rel) < 5.0 * math.sqrt(2.0 / (a.shape[0] - 1)))
    assert np.all(np.abs(a.mean(axis=0)) < 5.0 * sigma / math.sqrt(a.shape[0]))


# --- the composed layer, driven alone -----------------------------------------------------------


def drive(act, X, U, sub, tau_out, cmd_out, qs_out, qds_out):
    """The layer's hooks alone over K steps, in the core's order (no plant).

    X: (K, 2n) true states [q, qd]; U: (K // sub + 1, n) commands of the control instants.
    """
    n = act.S.shape[1]
    meas = np.zeros(2 * n)
    for k in range(X.shape[0]):
        x = X[k]
        if k % sub == 0:
            H.at_sample(act, k, x, n)
            H.after_command(act, U[k // sub])
        H.before_step(act, x, n)
        H.measure(act, x, meas, n)
        for i in range(n):
            tau_out[k, i] = H.actuator_torque(act, i, U[k // sub, i], x, n)
            cmd_out[k, i] = act.S[S_CMD, i]
            qs_out[k, i] = meas[i]
            qds_out[k, i] = meas[n + i]


drive_compiled = njit(cache=False)(drive)


def _run(profile, h=5e-5, steps=4000, compiled=False, seed=3, joints=None):
    joints = joints or _joints()
    n = joints.n
    t = np.arange(steps) * h
    q = np.stack([np.sin(3 * t + i) for i in range(n)], axis=1)
    qd = np.stack([3 * np.cos(3 * t + i) for i in range(n)], axis=1)
    pk = pack(profile, joints, h, steps, q[0], qd[0], seed)
    rng = np.random.default_rng(0)
    u = rng.standard_normal((steps // pk.substeps + 1, n)) * 15.0  # often beyond the limit
    outs = [np.zeros((steps, n)) for _ in range(4)]
    fn = drive_compiled if compiled else drive
    fn(H.actuation_arrays(pk, n), np.hstack([q, qd]), u, pk.substeps, *outs)
    return pk, q, qd, u, outs


HEBI_NOISY = get_profile("hebi", q_noise=2e-4)


@pytest.mark.parametrize("profile", [get_profile("industrial"), HEBI_NOISY])
def test_plain_and_compiled_layers_agree(profile):
    a = _run(profile)[4]
    b = _run(profile, compiled=True)[4]
    for x, y in zip(a, b, strict=True):
        assert np.max(np.abs(x - y)) <= 1e-9
        assert np.array_equal(x, y)  # the same IEEE operations: bitwise in fact


def test_applied_torque_never_exceeds_the_limit_and_is_held():
    prof = get_profile("hebi", torque_lag=0.0, computation_delay=False, speed_torque=False)
    pk, q, qd, u, (tau, cmd, qs, qds) = _run(prof)
    limit = pk.P[0]
    assert np.all(np.abs(tau) <= limit)
    sub = pk.substeps
    sat = np.clip(u[np.arange(q.shape[0]) // sub], -limit, limit)
    assert np.array_equal(tau, sat)  # = the command inside the limit, the limit outside
    inside = np.abs(u[np.arange(q.shape[0]) // sub]) <= limit
    assert inside.any() and (~inside).any()
    assert np.array_equal(tau[inside], cmd[inside])
    # zero-order hold: constant over each control period
    per = tau.reshape(-1, sub, tau.shape[1])
    assert np.all(per == per[:, :1, :])


def test_delay_lag_and_speed_torque_keep_the_limit():
    pk, q, qd, u, (tau, cmd, qs, qds) = _run(get_profile("hebi", q_noise=1e-3))
    assert np.all(np.abs(tau) <= pk.P[0])
    sub = pk.substeps
    # one period of delay: the target over period j is sat(u_{j-1}), 0 over the first
    S_first = tau[:sub]
    assert np.all(S_first == 0.0)


def test_delay_shifts_the_command_by_one_period():
    base = dict(torque_lag=0.0, speed_torque=False)
    pk, q, qd, u, (tau_d, *_rest) = _run(get_profile("industrial", **base))
    _, _, _, _, (tau_0, *_r) = _run(get_profile("industrial", computation_delay=False, **base))
    sub = pk.substeps
    assert np.array_equal(tau_d[sub:], tau_0[:-sub])


def test_sensed_positions_are_encoder_multiples_and_velocity_is_their_difference():
    prof = get_profile("industrial", velocity_filter=0.0, q_noise=1e-4)
    pk, q, qd, u, (tau, cmd, qs, qds) = _run(prof)
    delta = pk.P[3]
    k = np.rint(qs / delta)
    assert np.array_equal(qs, k * delta)
    sub, ts = pk.substeps, prof.control_period
    qs_i = qs[::sub]
    assert np.allclose(qds[::sub][1:], np.diff(qs_i, axis=0) / ts, rtol=1e-12, atol=0)


def test_ideal_profile_senses_the_truth():
    prof = ActuatorProfile(control_period=5e-5 * 4)  # only a hold: exact sensors
    pk, q, qd, u, (tau, cmd, qs, qds) = _run(prof)
    assert np.array_equal(qs[::4], q[::4]) and np.array_equal(qds[::4], qd[::4])
    assert pk.active and not get_profile("ideal").needs_sampling
    assert pack(get_profile("ideal"), _joints(), 5e-5, 10, [0, 0], [0, 0]).active is False


def test_encoder_on_the_motor_divides_the_step_by_the_gear_ratio():
    j = _joints(gear=100.0)
    a = pack(get_profile("hebi"), j, 5e-5, 10, [0, 0], [0, 0]).P[3]
    b = pack(get_profile("hebi", encoder_on_motor=True), j, 5e-5, 10, [0, 0], [0, 0]).P[3]
    assert np.allclose(a, 2 * math.pi / 2**14) and np.allclose(b, a / 100.0, rtol=1e-15)


def test_continuous_profile_saturates_every_stage():
    pk = pack(get_profile("module"), _joints(limit=4.0, vmax=math.inf), 1e-3, 10, [0, 0], [0, 0])
    act = H.actuation_arrays(pk, 2)
    y = np.zeros(4)
    assert [H.actuator_torque(act, i, u, y, 2) for i, u in enumerate((7.0, -2.0))] == [4.0, -2.0]
    assert pk.S0[S_TARGET].tolist() == [0.0, 0.0] and pk.S0[S_APPLIED].tolist() == [0.0, 0.0]
    idle = H.actuation_arrays(None, 2)  # the ideal profile: the identity
    assert H.actuator_torque(idle, 0, 1e9, np.full(4, 3.0), 2) == 1e9


def test_ideal_hooks_are_the_identity_bitwise():
    act = H.actuation_arrays(pack(get_profile("ideal"), _joints(), 5e-5, 10, [0, 0], [0, 0]), 2)
    rng = np.random.default_rng(5)
    x = rng.standard_normal(4)
    meas = np.zeros(4)
    H.at_sample(act, 0, x, 2)
    H.after_command(act, np.array([1e3, -1e3]))
    H.before_step(act, x, 2)
    H.measure(act, x, meas, 2)
    assert np.array_equal(meas, x)
    u = rng.standard_normal(100) * 1e3
    assert all(H.actuator_torque(act, 1, v, x, 2) == v for v in u)
