"""Bad actuator / sensor input: named errors that list what is allowed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from modarm.actuation import (
    ActuationConfigError,
    JointActuators,
    UnknownProfileError,
    get_profile,
    joint_actuators,
    pack,
    profile_names,
)
from modarm.errors import ModarmError


def _joints(limit):
    return JointActuators(("a", "b"), limit, [1.0, 1.0], [1, 1], [0, 0], [0, 0], [0, 0])


def test_unknown_profile_lists_the_profiles():
    with pytest.raises(UnknownProfileError) as err:
        get_profile("fancy")
    assert isinstance(err.value, ModarmError) and isinstance(err.value, LookupError)
    for name in ("ideal", "module", "hebi", "industrial"):
        assert name in str(err.value)
    assert profile_names() == ["ideal", "module", "hebi", "industrial"]


@pytest.mark.parametrize("limit", [0.0, -1.0, math.nan])
def test_effort_limit_must_be_positive(limit):
    with pytest.raises(ActuationConfigError, match="effort_limit") as err:
        _joints([10.0, limit])
    assert err.value.joint == "b" and "> 0" in str(err.value)
    with pytest.raises(ActuationConfigError, match="effort_limit"):
        get_profile("module", effort_limit=limit)


def test_control_period_must_be_a_multiple_of_the_step():
    prof = get_profile("hebi", control_period=1.3e-4)
    with pytest.raises(ActuationConfigError, match="integer multiple") as err:
        pack(prof, _joints([1.0, 1.0]), 5e-5, 100, [0, 0], [0, 0])
    assert err.value.field == "control_period" and "1.5e-04" in str(err.value).replace(
        "0.00015", "1.5e-04"
    )
    assert get_profile("hebi", control_period=1e-4).substeps(5e-5) == 2
    with pytest.raises(ActuationConfigError, match="control_period"):
        get_profile("hebi", control_period=-1e-3)


@pytest.mark.parametrize("field", ["torque_lag", "q_noise", "velocity_filter"])
def test_negative_noise_or_lag_is_refused(field):
    with pytest.raises(ActuationConfigError, match=field) as err:
        get_profile("industrial", **{field: -1e-4})
    assert ">= 0" in str(err.value)


def test_sensor_effects_need_a_control_period():
    with pytest.raises(ActuationConfigError, match="control period"):
        get_profile("module", q_noise=1e-4)


def test_unknown_field_lists_the_fields():
    with pytest.raises(ActuationConfigError, match="control_period"):
        get_profile("hebi", period=1e-3)


def test_no_limit_in_the_data_means_no_limit_not_zero():
    from modarm.assembly.robot import load_robot
    from modarm.util.paths import ASSEMBLIES_DIR

    plant = load_robot(ASSEMBLIES_DIR / "paper_a.yaml").plant
    plant.model.effortLimit[:] = np.array([0.0, 500.0])
    j = joint_actuators(plant)
    assert j.effort_limit[0] == math.inf and j.effort_limit[1] == 500.0
    pk = pack(get_profile("module"), j, 5e-5, 10, [0, 0], [0, 0])
    assert pk.P[0].tolist() == [math.inf, 500.0]
