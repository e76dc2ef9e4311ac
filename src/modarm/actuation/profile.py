"""Named actuator / sensor profiles: how a run's drives and encoders behave.

A profile is a frozen :class:`ActuatorProfile`; :func:`get_profile` returns a named one
with any field overridden. The per-joint numbers (effort and velocity limits, gear
ratio, rotor inertia, friction) come from the module data
(:class:`~modarm.actuation.joints.JointActuators`); the profile says which of them are
used and adds the drive's timing and the encoder.

Profiles (:class:`ProfileName`):

* ``ideal``: the paper's world, the default. No limit, continuous control, the
  controller sees the true q and qd. Bit-identical to a run without the layer.
* ``module``: the module data's effort limits (saturation) and velocity limits (the
  speed-torque line of the drive), continuous control, exact sensors. Joint friction
  comes from the module data in every profile (it is part of the plant).
* ``hebi``: HEBI X-series drives. Sources and assumptions:
  effort / velocity limits and friction from the module data (HEBI's URDF description,
  /work/shared/external/hebi/FACTS.md: X8-16 38 N.m, 1.571 rad/s; X5/X8 damping and
  friction 0.1/0.5); control and feedback at 1 kHz (ASSUMED: HEBI documents a
  feedback / command rate of up to 1 kHz over Ethernet; not checked against a
  datasheet here); one-period computation delay (assumed: the command computed from a
  feedback packet is applied one period later); encoder 2^14 counts per output
  revolution (ASSUMED: a 14-bit absolute magnetic encoder); torque lag 0.5 ms
  (ASSUMED, series-elastic effort loop); noise 0 beyond quantisation; velocity by
  differencing with a 2 ms first-order filter (assumed).
* ``industrial``: a typical industrial servo drive (figures of the brief): 4 kHz
  control with a one-period delay, 2^17 counts per revolution, 0.2 ms torque lag,
  velocity by differencing with a 0.5 ms filter (assumed), module limits.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass

from modarm.actuation.errors import ActuationConfigError, UnknownProfileError


class ProfileName(enum.Enum):
    """The named profiles (see the module docstring)."""

    IDEAL = "ideal"
    MODULE = "module"
    HEBI = "hebi"
    INDUSTRIAL = "industrial"


class VelocityEstimate(enum.Enum):
    """What the controller receives as qd.

    * ``TRUE``: the plant's velocity (an ideal tachometer).
    * ``DIFFERENCE``: backward difference of the sensed positions over one control
      period, then a first-order low-pass filter (as drives do).
    """

    TRUE = "true"
    DIFFERENCE = "difference"


@dataclass(frozen=True)
class ActuatorProfile:
    """Drive and sensor behaviour of one run (every field overridable).

    Args:
        name: the profile this one was derived from.
        effort_limits: saturate the applied torque at the module's effort limit
            |tau| <= tau_max [N.m] (joints without a limit in their data are not limited).
        speed_torque: derate by the speed-torque line of a DC drive: torque in the
            direction of motion is limited to tau_max (1 - |qd| / qd_max) (qd_max the
            module's velocity limit [rad/s], its no-load speed), never below 0.
        effort_limit: one effort limit [N.m] (> 0) for every joint instead of the module
            data's (None = the module data; implies ``effort_limits``).
        effort_scale: multiplies every effort limit (> 0), e.g. for a study.
        control_period: T_s [s] of the drive's loop (None = continuous control: the
            controller is evaluated at every integrator stage). An integer multiple of
            the integrator step.
        computation_delay: the command computed at t_k is applied from t_{k+1} (one
            control period of delay); before the first command the torque is 0.
        torque_lag: time constant T_tau [s] of the first-order lag
            T_tau dtau/dt = sat(u) - tau (0 = none), tau(0) = 0. With a control period it
            is the exact step of the lag for the target held over each integrator step;
            with continuous control the lag's outputs are n more states of the closed
            loop, x = [q, qd, z, tau], integrated with it by RK4 (not by the stiff
            integrator, whose implicit part assumes the torque is the command).
        encoder_counts: counts per revolution of the encoder (0 = no quantisation);
            q_sensed = delta round(q / delta), delta = 2 pi / (counts * N) [rad].
        encoder_on_motor: the encoder is on the motor shaft, so its step at the joint
            is divided by the gear ratio N (False: on the output, N = 1).
        q_noise: standard deviation [rad] of the seeded Gaussian noise added to q
            before quantisation (0 = none): one value for every joint, or a tuple of one
            per joint (its length is checked against the joints when the run is packed,
            :meth:`noise_levels`).
        velocity: how qd is sensed (:class:`VelocityEstimate`).
        velocity_filter: time constant T_f [s] of the first-order filter on the
            differenced velocity (0 = the raw difference).
    """

    name: ProfileName = ProfileName.IDEAL
    effort_limits: bool = False
    speed_torque: bool = False
    effort_limit: float | None = None
    effort_scale: float = 1.0
    control_period: float | None = None
    computation_delay: bool = False
    torque_lag: float = 0.0
    encoder_counts: int = 0
    encoder_on_motor: bool = False
    q_noise: float | tuple[float, ...] = 0.0
    velocity: VelocityEstimate = VelocityEstimate.TRUE
    velocity_filter: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, ProfileName):
            raise UnknownProfileError(str(self.name), [p.value for p in ProfileName])
        if not isinstance(self.velocity, VelocityEstimate):
            raise ActuationConfigError(
                "velocity", self.velocity, ", ".join(v.value for v in VelocityEstimate)
            )
        _nonneg("torque_lag", self.torque_lag)
        if isinstance(self.q_noise, (int, float)):
            _nonneg("q_noise", self.q_noise)
        else:
            levels = _levels(self.q_noise)
            object.__setattr__(self, "q_noise", levels)
        _nonneg("velocity_filter", self.velocity_filter)
        if not (math.isfinite(self.effort_scale) and self.effort_scale > 0.0):
            raise ActuationConfigError("effort_scale", self.effort_scale, "a finite number > 0")
        if self.effort_limit is not None and not self.effort_limit > 0.0:
            raise ActuationConfigError(
                "effort_limit", self.effort_limit, "a limit > 0 [N.m] (+inf = no limit), or None"
            )
        if int(self.encoder_counts) != self.encoder_counts or self.encoder_counts < 0:
            raise ActuationConfigError(
                "encoder_counts", self.encoder_counts, "an integer >= 0 (0 = no quantisation)"
            )
        if self.control_period is not None and not (
            math.isfinite(self.control_period) and self.control_period > 0.0
        ):
            raise ActuationConfigError(
                "control_period", self.control_period, "a period > 0 [s], or None (continuous)"
            )
        if self.control_period is None and self.needs_sampling:
            raise ActuationConfigError(
                "control_period",
                None,
                "a control period > 0 [s] when the profile has a computation delay, "
                "quantisation, noise or a differenced velocity (these act at control "
                f"instants; profile '{self.name.value}')",
            )

    @property
    def needs_sampling(self) -> bool:
        """True if some element acts at control instants only (delay, sensors)."""
        return bool(
            self.computation_delay
            or self.encoder_counts > 0
            or self.has_noise
            or self.velocity is VelocityEstimate.DIFFERENCE
        )

    @property
    def continuous_lag(self) -> bool:
        """True if the torque lag is a state of the continuous closed loop (a lag and no
        control period)."""
        return self.torque_lag > 0.0 and self.control_period is None

    @property
    def has_noise(self) -> bool:
        """True if some joint has measurement noise."""
        if isinstance(self.q_noise, tuple):
            return any(v > 0.0 for v in self.q_noise)
        return self.q_noise > 0.0

    def noise_levels(self, names: list[str] | tuple[str, ...]) -> tuple[float, ...]:
        """The noise standard deviation of each joint [rad], shape (n,) for the joints
        ``names``.

        Raises:
            ActuationConfigError: a tuple of levels whose length is not the number of
                joints (the message lists the joints).
        """
        n = len(names)
        if not isinstance(self.q_noise, tuple):
            return (float(self.q_noise),) * n
        if len(self.q_noise) != n:
            raise ActuationConfigError(
                "q_noise",
                self.q_noise,
                f"one std [rad] for every joint, or {n} values, one per joint in this order: "
                + ", ".join(names),
            )
        return self.q_noise

    @property
    def is_ideal(self) -> bool:
        """True if the layer is the identity (the run is the run without it)."""
        return not (
            self.effort_limits
            or self.effort_limit is not None
            or self.speed_torque
            or self.torque_lag > 0.0
            or self.control_period is not None
        )

    def substeps(self, step: float) -> int:
        """Integrator steps per control period (1 for continuous control).

        Raises:
            ActuationConfigError: the control period is not an integer multiple of ``step``.
        """
        if self.control_period is None:
            return 1
        ratio = self.control_period / step
        m = int(round(ratio))
        if m < 1 or abs(ratio - m) > 1e-9 * max(ratio, 1.0):
            raise ActuationConfigError(
                "control_period",
                self.control_period,
                f"an integer multiple (>= 1) of the integrator step h = {step:g} s, e.g. "
                f"{max(m, 1) * step:g} s",
            )
        return m

    def replace(self, **changes: object) -> ActuatorProfile:
        """This profile with some fields changed (validated again).

        Raises:
            ActuationConfigError: an unknown field name (the message lists the fields).
        """
        fields = [f.name for f in dataclasses.fields(self)]
        bad = [k for k in changes if k not in fields]
        if bad:
            raise ActuationConfigError("field", bad[0], "one of " + ", ".join(fields))
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """JSON-serialisable fields (enums as their values)."""
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.value if isinstance(v, enum.Enum) else v
        if isinstance(out["q_noise"], tuple):
            out["q_noise"] = list(out["q_noise"])
        return out


def _levels(values: object) -> tuple[float, ...]:
    """Per-joint noise levels as a tuple of finite floats >= 0 [rad]."""
    allowed = "a std >= 0 [rad], or a sequence of them (one per joint)"
    if isinstance(values, (str, bytes)):
        raise ActuationConfigError("q_noise", values, allowed)
    try:
        levels = tuple(float(v) for v in values)
    except (TypeError, ValueError) as err:
        raise ActuationConfigError("q_noise", values, allowed) from err
    if not levels or not all(math.isfinite(v) and v >= 0.0 for v in levels):
        raise ActuationConfigError("q_noise", values, allowed)
    return levels


def _nonneg(field: str, value: float) -> None:
    if not (math.isfinite(value) and value >= 0.0):
        raise ActuationConfigError(field, value, "a finite number >= 0 (0 = off)")


_PROFILES: dict[ProfileName, ActuatorProfile] = {
    ProfileName.IDEAL: ActuatorProfile(),
    ProfileName.MODULE: ActuatorProfile(
        name=ProfileName.MODULE, effort_limits=True, speed_torque=True
    ),
    ProfileName.HEBI: ActuatorProfile(
        name=ProfileName.HEBI,
        effort_limits=True,
        speed_torque=True,
        control_period=1e-3,
        computation_delay=True,
        torque_lag=5e-4,
        encoder_counts=2**14,
        velocity=VelocityEstimate.DIFFERENCE,
        velocity_filter=2e-3,
    ),
    ProfileName.INDUSTRIAL: ActuatorProfile(
        name=ProfileName.INDUSTRIAL,
        effort_limits=True,
        speed_torque=True,
        control_period=2.5e-4,
        computation_delay=True,
        torque_lag=2e-4,
        encoder_counts=2**17,
        velocity=VelocityEstimate.DIFFERENCE,
        velocity_filter=5e-4,
    ),
}


def profile_names() -> list[str]:
    """The valid profile names."""
    return [p.value for p in ProfileName]


def get_profile(
    name: str | ProfileName = ProfileName.IDEAL, **overrides: object
) -> ActuatorProfile:
    """The named profile with ``overrides`` applied (any :class:`ActuatorProfile` field).

    Raises:
        UnknownProfileError: ``name`` is not a profile (the message lists them).
        ActuationConfigError: an override is out of range or not a field.
    """
    if not isinstance(name, ProfileName):
        try:
            name = ProfileName(str(name).lower())
        except ValueError as err:
            raise UnknownProfileError(str(name), profile_names()) from err
    base = _PROFILES[name]
    return base.replace(**overrides) if overrides else base
