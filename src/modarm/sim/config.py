"""Simulation settings: integrator step, control mode, backend, divergence bounds."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from modarm.errors import SimulationError

DEFAULT_STEP = 5e-5
"""Default RK4 step h [s] (20 kHz) for the fuzzy controller.

The closed loop is stiff: u_ia = -s_i / r_i with r_i = 0.005 gives the error
dynamics a fast eigenvalue of about 135 x lambda_max(M^-1) / g_hat (~5,000 1/s on
paper_a), and classic RK4 is stable only for h lambda < 2.8: h = 1 ms diverges at
once, and h = 2e-4 s leaves the trajectory within 20 s on both paper configurations.
h = 1e-4 s is stable over 20 s but not converged in the sense of the step study
(halving it changes max |e| over [5, 20] s of paper_b joint 2 by 1.6e-3 rad, from
2.6e-3 to 1.0e-3: the sgn term's chattering); halving 5e-5 s to 2.5e-5 s changes every
joint's max |e| by < 1e-3 rad on both configurations, so 5e-5 s is the step.
"""

BASELINE_STEP = 1e-4
"""RK4 step [s] used for the PD and computed-torque baselines in ``modarm reproduce``.

They have no switching term, so their results are smooth in h; their fastest mode
(the fair PD, Kd = 135 over M) has h lambda < 1 at this step.
"""


class ControlMode(enum.Enum):
    """How the controller is coupled to the integrator.

    * ``CONTINUOUS``: the torque and the adaptive rates are recomputed at every
      RK4 stage; z is integrated with the plant by the same RK4 step.
    * ``SAMPLED``: sampled-data controller. At t_k = k T_s (T_s = ``control_period``,
      an integer multiple of the step) the controller is evaluated once; the torque
      is held (zero-order hold) while the plant is integrated by RK4 steps of h
      over [t_k, t_k + T_s), and z is updated by explicit Euler,
      z_{k+1} = z_k + T_s zdot_k (the discrete adaptive law a digital controller runs).
    """

    CONTINUOUS = "continuous"
    SAMPLED = "sampled"


class Backend(enum.Enum):
    """How the one loop of :mod:`modarm.sim.driver` runs.

    ``FAST`` (default): compiled with numba, the compiled plant (:mod:`modarm.plant.aba`);
    a model it does not cover runs on the plain path with a printed note.
    ``REFERENCE``: the same functions as plain Python with ``pinocchio.aba`` (to read,
    step and debug; about 100x slower). Both give the same run to rounding.
    """

    REFERENCE = "reference"
    FAST = "fast"


class Integrator(enum.Enum):
    """Fixed-step integrator of the closed loop (:mod:`modarm.sim.integrators`).

    * ``RK4``: classic Runge-Kutta 4 (explicit; stable for |lambda| h < 2.785).
    * ``STIFF``: ROS2 with the high-gain part implicit (:mod:`modarm.sim.stiff`).
    * ``AUTO``: chosen before the run from the stability estimate by
      :func:`modarm.sim.step_plan.plan_step` (a SimulationConfig holds RK4 or STIFF).
    """

    RK4 = "rk4"
    STIFF = "stiff"
    AUTO = "auto"


DEFAULT_RECORD_RATE = 1000.0
"""Rate [Hz] at which q, qd, tau and the reference are kept."""
DEFAULT_STATE_RECORD_RATE = 100.0
"""Rate [Hz] at which the adaptive parameters z are kept."""


def _every(rate: float | None, step: float) -> int:
    """Steps between records for ``rate`` [Hz] (None or faster than 1 / step: every step)."""
    if rate is None:
        return 1
    return max(1, int(round(1.0 / (rate * step))))


@dataclass(frozen=True)
class SimulationConfig:
    """Settings of one closed-loop run.

    Args:
        duration: simulated time T [s].
        step: RK4 step h [s].
        mode: continuous-time or sampled-data controller.
        control_period: T_s [s] for SAMPLED (an integer multiple of ``step``).
        record_rate: keep q, qd, tau every 1 / record_rate [Hz] (rounded to whole steps;
            None = every step). Metrics are computed at every step regardless.
        state_record_rate: keep the controller state z at this rate [Hz] (None = every step).
        record_every, state_record_every: the same spacings in steps; when given they
            take the place of the rates (``record_steps`` / ``state_record_steps`` are the
            spacings used).
        max_error: divergence bound on |q_i - y_ir| [rad] (inf = off).
        max_velocity: divergence bound on |qd_i| [rad/s].
        integrator: RK4 or STIFF (AUTO is resolved by :mod:`modarm.sim.step_plan`).
        check_every: bounds are checked every this many steps (non-finite values
            are caught at every step).
        backend: compiled (FAST, default) or plain Python (REFERENCE).
        progress: show a tqdm bar on stderr; None = when stderr is a terminal.
        seed: recorded in the results (the reference loop itself is deterministic).
        error_window: (t0, t1) [s] of the max / RMS error metrics; None =
            :func:`modarm.results.result.error_window` of the duration ([5, 20] s, or [T/4, T]).
    """

    duration: float = 20.0
    step: float = DEFAULT_STEP
    mode: ControlMode = ControlMode.CONTINUOUS
    control_period: float | None = None
    record_rate: float | None = DEFAULT_RECORD_RATE
    state_record_rate: float | None = DEFAULT_STATE_RECORD_RATE
    record_every: int | None = None
    state_record_every: int | None = None
    max_error: float = 2.0 * math.pi
    max_velocity: float = 1.0e3
    check_every: int = 10
    backend: Backend = Backend.FAST
    integrator: Integrator = Integrator.RK4
    progress: bool | None = None
    seed: int = 0
    error_window: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        finite = math.isfinite(self.duration) and math.isfinite(self.step)
        if not (finite and self.duration > 0.0 and self.step > 0.0) or self.step > self.duration:
            raise SimulationError(
                f"need finite duration > 0 and 0 < step <= duration, got duration = "
                f"{self.duration} s, "
                f"step = {self.step} s"
            )
        if not isinstance(self.mode, ControlMode) or not isinstance(self.backend, Backend):
            raise SimulationError(
                f"mode must be one of {', '.join(m.name for m in ControlMode)} and backend one "
                f"of {', '.join(b.name for b in Backend)}"
            )
        for name in ("check_every", "record_every", "state_record_every"):
            value = getattr(self, name)
            if value is not None and int(value) < 1:
                raise SimulationError(f"{name} must be >= 1 step, got {value}")
        for name in ("record_rate", "state_record_rate"):
            rate = getattr(self, name)
            if rate is not None and not (rate > 0.0 and math.isfinite(rate)):
                raise SimulationError(f"{name} must be > 0 [Hz] (or None = every step), got {rate}")
        if not isinstance(self.integrator, Integrator) or self.integrator is Integrator.AUTO:
            raise SimulationError(
                f"integrator must be RK4 or STIFF, got {self.integrator!r} (AUTO is chosen "
                "before the run by modarm.sim.step_plan.plan_step)"
            )
        if self.mode is ControlMode.SAMPLED:
            if self.control_period is None or self.control_period < self.step:
                raise SimulationError(
                    f"SAMPLED mode needs control_period >= step = {self.step} s, "
                    f"got {self.control_period}"
                )
            ratio = self.control_period / self.step
            if abs(ratio - round(ratio)) > 1e-9 * ratio:
                raise SimulationError(
                    f"control_period {self.control_period} s is not an integer multiple of "
                    f"step {self.step} s"
                )

    @property
    def n_steps(self) -> int:
        """Number of RK4 steps N = round(T / h)."""
        return int(round(self.duration / self.step))

    @property
    def record_steps(self) -> int:
        """Steps between records of q, qd, tau (``record_every``, else from ``record_rate``)."""
        if self.record_every is not None:
            return int(self.record_every)
        return _every(self.record_rate, self.step)

    @property
    def state_record_steps(self) -> int:
        """Steps between records of z (``state_record_every``, else from the rate)."""
        if self.state_record_every is not None:
            return int(self.state_record_every)
        return _every(self.state_record_rate, self.step)

    @property
    def substeps(self) -> int:
        """Plant steps per controller sample (1 in CONTINUOUS mode)."""
        if self.mode is ControlMode.CONTINUOUS:
            return 1
        return int(round(self.control_period / self.step))

    def to_dict(self) -> dict:
        return {
            "duration": self.duration,
            "step": self.step,
            "mode": self.mode.value,
            "control_period": self.control_period,
            "record_rate": self.record_rate,
            "state_record_rate": self.state_record_rate,
            "record_every": self.record_steps,
            "state_record_every": self.state_record_steps,
            "integrator": self.integrator.value,
            "error_window": None if self.error_window is None else list(self.error_window),
            "max_error": self.max_error,
            "max_velocity": self.max_velocity,
            "check_every": self.check_every,
            "backend": self.backend.value,
            "seed": self.seed,
        }
