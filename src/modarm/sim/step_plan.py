"""Choosing the integration step and the integrator from the stability estimate.

:func:`plan_step` turns a :class:`~modarm.sim.stability.StiffnessEstimate` into a
:class:`StepPlan`:

* RK4 at h = min(h_acc, STEP_MARGIN h_max), rounded down to h_acc / k (k integer), where
  h_max is RK4's stability limit for every sampled eigenvalue and h_acc the accuracy step
  of the controller (the paper's law: DEFAULT_STEP = 5e-5 s, set by its sgn term's
  chattering, so an automatic step never exceeds it; any other controller its own
  ``accuracy_step`` or BASELINE_STEP);
* the stiff integrator (:mod:`modarm.sim.stiff`) at h_acc: its implicit part takes the
  high-gain term through M^-1, so its step is not bounded by lambda_max;
* AUTO keeps RK4 whenever it can run at h_acc (the paper's runs are unchanged) and takes
  the stiff integrator when RK4's stability forces a smaller step and the stiff run has
  the smaller estimated wall time (steps x cost per step).

Sampled-data mode: the plant runs under a held torque between samples, so the step is
bounded by the plant alone (``plant_rk4_step``), kept accurate for it (PLANT_ACCURACY)
and must divide T_s; the period itself
is checked against the sampled loop's linear stability (``period_max``) with
SAMPLED_MARGIN. Every problem found is a warning string in the plan (an explicit step
beyond the bound, a loop unstable in continuous time, a period beyond the bound, an
estimated wall time beyond the budget), printed before the run starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from modarm.actuation.profile import ActuatorProfile
from modarm.errors import SimulationError
from modarm.sim.config import BASELINE_STEP, Integrator
from modarm.sim.stability import RK4_REAL_LIMIT, StiffnessEstimate

STEP_MARGIN = 0.8
"""Automatic RK4 step = STEP_MARGIN x the stability limit (|lambda| h <= 0.8 x 2.785 = 2.23
on the real axis): stable, while twice that step is beyond the limit."""

SAMPLED_MARGIN = 0.5
"""A sample period above SAMPLED_MARGIN x the linear limit draws a warning: on paper_a
the linear limit is 3.8e-4 s and T_s = 2e-4 s leaves the trajectory at 11.4 s (the
adaptation is not in the linear map), 1e-4 s tracks."""

PLANT_ACCURACY = 1.0
"""In sampled mode the automatic step also satisfies |lambda_plant| h <= PLANT_ACCURACY
(lambda_plant the plant's fastest mode under a held torque, RK4_REAL_LIMIT /
plant_rk4_step): STEP_MARGIN x the bound is stable there but not accurate. Measured on
hebi_A-2084-01 (light X5 wrist, bound 1.1e-4 s), computed torque under the ``hebi``
profile, 5 s: max |e| 3.12 rad at 8.3e-5 s, 0.631 at 4.2e-5 s, 0.619 at 2.1e-5 s."""

WALL_BUDGET_S = 600.0
"""Default wall-time budget [s] beyond which a run is announced with its estimate."""

RK4_STEP_COST = (1.0e-6, 1.7e-6)
"""Compiled RK4 cost per step c0 + c1 n [s] (``python -m bench``: 4.4 us paper_a, 12.8 us
xArm7, measured on the loaded 2-core machine)."""

STIFF_COST_RATIO = (0.75, 0.07)
"""Cost of one stiff step over one RK4 step, a + b n: two evaluations of F, n + 1 RNEA, the
law once for g_hat and an n x n LU against four evaluations of F (``python -m bench``,
compiled core, interleaved: 0.89 on paper_a, 1.06 on UR3, 1.23 on xArm7)."""


def declares_stiff_part(controller) -> bool:
    """The controller declares a linear high-gain part (a diagonal gain through M^-1, its
    ``stiff_kernel``, :mod:`modarm.control.kernel`): the stiff integrator treats it
    implicitly, and AUTO may choose it. A controller without one (computed torque: its loop
    edd + Kd ed + Kp e = 0 is not stiff) still runs on the stiff integrator when asked,
    its law explicit."""
    kernels = getattr(type(controller), "kernels", None)
    if kernels is None:
        return False
    try:
        return kernels().get("stiff_kernel") is not None
    except NotImplementedError:
        return False


def accuracy_step(controller) -> float:
    """h_acc [s]: the controller's own ``accuracy_step`` (the paper's law: DEFAULT_STEP, set
    by its sgn term), else BASELINE_STEP."""
    own = getattr(controller, "accuracy_step", None)
    return float(own) if own else BASELINE_STEP


def step_cost(n: int, integrator: Integrator) -> float:
    """Estimated wall time of one compiled step [s] for n joints."""
    c = RK4_STEP_COST[0] + RK4_STEP_COST[1] * n
    if integrator is Integrator.STIFF:
        c *= STIFF_COST_RATIO[0] + STIFF_COST_RATIO[1] * n
    return c


def _divisor_step(h_top: float, h_want: float) -> float:
    """h_top / k with the smallest integer k >= 1 such that the result is <= h_want."""
    if not h_want < h_top:
        return h_top
    return h_top / math.ceil(h_top / h_want * (1.0 - 1e-12))


@dataclass(frozen=True)
class StepPlan:
    """The step and integrator of a run, with the bound they came from.

    Attributes:
        integrator: RK4 or STIFF (never AUTO).
        step: h [s].
        rk4_step_max: RK4's stability limit h_max [s] (the bound).
        accuracy_step: h_acc [s].
        lambda_max: the estimate's largest |lambda| [1/s].
        wall_time_estimate: steps x cost per step [s].
        automatic: the step was chosen here (not given by the user).
        warnings: problems to print before the run.
    """

    integrator: Integrator
    step: float
    rk4_step_max: float
    accuracy_step: float
    lambda_max: float
    wall_time_estimate: float
    automatic: bool
    warnings: tuple[str, ...]
    estimate: StiffnessEstimate

    def summary(self) -> str:
        """One line: step, integrator, bound."""
        parts = (
            f"step h = {self.step:.3g} s ({'auto' if self.automatic else 'given'}), "
            f"integrator {self.integrator.value}",
            f"|lambda|_max = {self.lambda_max:.3g} 1/s, RK4 bound h < {self.rk4_step_max:.3g} s, "
            f"estimated wall time {self.wall_time_estimate:.3g} s",
        )
        return "; ".join(parts)

    def to_dict(self) -> dict:
        return {
            "integrator": self.integrator.value,
            "step": self.step,
            "automatic": self.automatic,
            "rk4_step_max": self.rk4_step_max,
            "step_margin": STEP_MARGIN,
            "accuracy_step": self.accuracy_step,
            "wall_time_estimate_s": self.wall_time_estimate,
            "warnings": list(self.warnings),
            "estimate": self.estimate.to_dict(),
        }


def plan_step(
    estimate: StiffnessEstimate,
    controller,
    duration: float,
    *,
    step: float | None = None,
    integrator: Integrator = Integrator.AUTO,
    control_period: float | None = None,
    budget: float = WALL_BUDGET_S,
) -> StepPlan:
    """The :class:`StepPlan` for a run of ``duration`` [s] (see the module docstring).

    Args:
        step: an explicit h [s] (None: automatic).
        integrator: AUTO, RK4 or STIFF.
        control_period: T_s [s] of the sampled-data mode (None: continuous).
        budget: wall time [s] beyond which the plan warns.

    Raises:
        SimulationError: STIFF asked for a controller it does not cover, or in the
            sampled-data mode.
    """
    n = controller.n
    name = getattr(controller, "name", "")
    h_acc = accuracy_step(controller)
    stiff_ok = declares_stiff_part(controller) and control_period is None
    warn = _loop_warnings(estimate, name, integrator, control_period, stiff_ok)
    if control_period is not None:
        h, h_max, chosen = _sampled_step(estimate, h_acc, control_period, step, warn)
    else:
        h, h_max, chosen = _continuous_step(estimate, n, h_acc, step, integrator, stiff_ok)
    if step is not None:
        warn += _explicit_step_warnings(step, chosen, integrator, h_max, h_acc, estimate, name)
    wall = duration / h * step_cost(n, chosen)
    if wall > budget:
        hint = (
            "; the stiff integrator (--integrator stiff) takes larger steps"
            if chosen is Integrator.RK4 and stiff_ok
            else ""
        )
        warn.append(
            f"estimated wall time {wall:.3g} s ({duration / h:.3g} steps of {h:.3g} s) exceeds "
            f"the budget of {budget:g} s{hint}"
        )
    return StepPlan(
        chosen,
        float(h),
        float(h_max),
        h_acc,
        estimate.lambda_max,
        wall,
        step is None,
        tuple(warn),
        estimate,
    )


def _loop_warnings(
    estimate: StiffnessEstimate,
    name: str,
    integrator: Integrator,
    control_period: float | None,
    stiff_ok: bool,
) -> list[str]:
    """The warnings on the loop itself: unstable in continuous time; the stiff integrator
    asked for controller ``name`` when it declares no stiff part (``stiff_ok`` False).

    Raises:
        SimulationError: STIFF in the sampled-data mode.
    """
    warn: list[str] = []
    if estimate.continuous_unstable:
        lam = estimate.eigenvalues[estimate.eigenvalues.real.argmax()]
        warn.append(
            f"the closed loop is unstable in continuous time: eigenvalue {lam.real:.3g} "
            f"{lam.imag:+.3g}i 1/s (Re > 0) at t = {estimate.worst_time:g} s; no step or "
            "integrator makes it track"
        )
    if integrator is Integrator.STIFF and control_period is not None:
        raise SimulationError(
            "the stiff integrator does not cover the sampled-data mode; valid: --integrator "
            "rk4 or auto (stiff runs in continuous mode)"
        )
    if integrator is Integrator.STIFF and not stiff_ok:
        warn.append(
            f"controller '{name}' declares no linear high-gain part: the stiff integrator "
            "treats only the plant's friction implicitly, the law explicitly"
        )
    return warn


def _sampled_step(
    estimate: StiffnessEstimate,
    h_acc: float,
    period: float,
    step: float | None,
    warn: list[str],
) -> tuple[float, float, Integrator]:
    """(h, the bound h_max, RK4) in the sampled-data mode: the plant under a held torque
    bounds the step, which divides T_s = ``period``; a period beyond the sampled loop's
    linear limit adds a warning to ``warn``."""
    h_max = estimate.plant_rk4_step
    top = min(h_acc, period)
    h_plant = min(STEP_MARGIN, PLANT_ACCURACY / RK4_REAL_LIMIT) * h_max
    h = _divisor_step(period, min(top, h_plant)) if step is None else step
    if period > SAMPLED_MARGIN * estimate.period_max:
        warn.append(
            f"sample period T_s = {period:g} s is beyond {SAMPLED_MARGIN:g} x the "
            f"sampled loop's linear stability limit {estimate.period_max:.3g} s "
            f"(|lambda|_max = {estimate.lambda_max:.3g} 1/s): expect it to diverge; "
            f"use T_s <= {SAMPLED_MARGIN * estimate.period_max:.2g} s"
        )
    return h, h_max, Integrator.RK4


def _continuous_step(
    estimate: StiffnessEstimate,
    n: int,
    h_acc: float,
    step: float | None,
    integrator: Integrator,
    stiff_ok: bool,
) -> tuple[float, float, Integrator]:
    """(h, RK4's bound h_max, the integrator) in continuous time: AUTO takes the stiff
    integrator when RK4's stability (not accuracy) sets its step and the stiff run costs
    less, or for an explicit step beyond RK4's bound."""
    h_max = estimate.rk4_step
    h_rk4 = _divisor_step(h_acc, STEP_MARGIN * h_max)
    if integrator is Integrator.AUTO and step is not None:
        chosen = Integrator.STIFF if stiff_ok and step > h_max else Integrator.RK4
    elif integrator is Integrator.AUTO:
        cost_rk4 = step_cost(n, Integrator.RK4) / h_rk4
        cost_stiff = step_cost(n, Integrator.STIFF) / h_acc
        limited = h_rk4 < h_acc  # RK4's stability, not accuracy, sets its step
        chosen = (
            Integrator.STIFF if stiff_ok and limited and cost_stiff < cost_rk4 else Integrator.RK4
        )
    else:
        chosen = integrator
    h = step if step is not None else (h_rk4 if chosen is Integrator.RK4 else h_acc)
    return h, h_max, chosen


def _explicit_step_warnings(
    step: float,
    chosen: Integrator,
    integrator: Integrator,
    h_max: float,
    h_acc: float,
    estimate: StiffnessEstimate,
    name: str,
) -> list[str]:
    """The warnings on an explicit ``step`` h [s]: beyond RK4's bound h_max [s], the stiff
    integrator taken for it, above the accuracy step h_acc [s] of controller ``name``."""
    warn: list[str] = []
    if chosen is Integrator.RK4 and step > h_max:
        warn.append(
            f"explicit step h = {step:g} s is beyond RK4's stability bound {h_max:.3g} s "
            f"(|lambda|_max = {estimate.lambda_max:.3g} 1/s, |lambda| h < 2.785): the run is "
            "expected to diverge; use --step auto or --integrator stiff"
        )
    if chosen is Integrator.STIFF and integrator is Integrator.AUTO:
        warn.append(
            f"explicit step h = {step:g} s is beyond RK4's stability bound {h_max:.3g} s: "
            "running the stiff integrator (--integrator rk4 forces RK4)"
        )
    if step > h_acc:
        warn.append(
            f"explicit step h = {step:g} s is above the accuracy step {h_acc:g} s of controller "
            f"'{name}' (errors not converged in the step study)"
        )
    return warn


def step_argument(text: str) -> float | None:
    """argparse type of ``--step``: "auto" (None) or a number (checked finite and > 0 by
    the command, :func:`modarm.util.validate.finite`, which names the option).

    Raises:
        argparse.ArgumentTypeError: neither "auto" nor a number.
    """
    import argparse

    if text.strip().lower() == "auto":
        return None
    try:
        return float(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(
            f"expected 'auto' or a step > 0 [s], got '{text}'"
        ) from err


def plan_run(plant, controller, duration: float, *, announce=print, **options) -> StepPlan:
    """Estimate, plan and announce (``announce`` gets the summary, then each warning)
    before a run; ``options`` are those of :func:`plan_step` (step, integrator,
    control_period, budget)."""
    from modarm.sim.stability import estimate_stiffness

    sampled = options.get("control_period") is not None
    est = estimate_stiffness(plant, controller, duration, sampled=sampled)
    plan = plan_step(est, controller, duration, **options)
    if announce is not None:
        announce(plan.summary())
        for w in plan.warnings:
            announce(f"warning: {w}")
    return plan


def profile_period(profile: ActuatorProfile | None) -> float | None:
    """The control period [s] a run under ``profile`` has (None: continuous control)."""
    if profile is None or profile.is_ideal:
        return None
    return profile.control_period


def plan_actuated(
    plant,
    controller,
    profile: ActuatorProfile | None,
    duration: float,
    *,
    control_period: float | None = None,
    announce=None,
    **options,
):
    """The :class:`StepPlan` of a run under ``profile``, as the robustness study and
    ``modarm simulate`` plan it: at the profile's control period (or
    ``control_period`` [s], the core's own sampled mode, when the profile has none), so the
    period is a multiple of the step; with a continuous torque lag an automatic integrator
    is RK4 (the lag's states are not in the stiff integrator's implicit part).

    Args:
        announce: as :func:`plan_run` (None: nothing printed).
        options: the other options of :func:`plan_run` (step, integrator, budget).
    """
    period = profile_period(profile)
    if period is None:
        period = control_period
    lag = profile is not None and profile.continuous_lag
    if lag and options.get("integrator", Integrator.AUTO) is Integrator.AUTO:
        options["integrator"] = Integrator.RK4
    return plan_run(
        plant, controller, duration, control_period=period, announce=announce, **options
    )
