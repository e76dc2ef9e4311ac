"""Joint limits as given, with the URDF conventions for "no limit" read as no limit.

Real URDF files write missing limits in several ways: example-robot-data's double
pendulum has ``lower="0" upper="0" effort="0" velocity="0"`` on revolute joints,
continuous joints have no position limits (Pinocchio: +-inf or a huge value), and
``effort`` / ``velocity`` may be absent (Pinocchio: 0 or inf). Taken literally these
would be an empty reference range or a torque limit of 0 N.m. Here:

* position: lower == upper == 0, or a non-finite bound, is "no limit given" (+-inf);
  lower == upper != 0 and lower > upper stay as written (a joint that cannot move is
  refused by :func:`modarm.control.trajectories.default_reference`, naming it);
* effort, velocity: a value <= 0 or non-finite is "no limit given" (inf).

Each joint whose limit is read as "not given" is reported once per (plant, joint,
quantity) with a :class:`NoLimitGiven` warning.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np


class NoLimitGiven(UserWarning):
    """A joint limit is missing or written as 0 and is treated as no limit."""


_REPORTED: set[tuple[str, str, str]] = set()


@dataclass(frozen=True)
class LimitNote:
    """One limit read as "not given": the joint, the quantity and what the model holds."""

    joint: str
    quantity: str
    written: str


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Joint limits with inf where none is given, shape (n,) each.

    Attributes:
        lower, upper: position limits [rad or m]. effort: [N.m or N].
        velocity: [rad/s or m/s]. notes: the limits read as "not given".
    """

    lower: np.ndarray
    upper: np.ndarray
    effort: np.ndarray
    velocity: np.ndarray
    notes: tuple[LimitNote, ...]


def _positive_or_inf(
    values: np.ndarray, names: list[str], quantity: str, notes: list
) -> np.ndarray:
    out = values.copy()
    for j, v in enumerate(values):
        if not (np.isfinite(v) and v > 0.0):
            out[j] = np.inf
            if np.isfinite(v):  # an explicit 0 (or negative) is worth a note; inf is already none
                notes.append(LimitNote(names[j], quantity, f"{v:g}"))
    return out


def joint_limits(plant, *, report: bool = True) -> JointLimits:
    """:class:`JointLimits` of ``plant`` (a :class:`modarm.plant.plant.Plant`).

    See the module docstring.

    Args:
        report: warn (:class:`NoLimitGiven`) once per joint and quantity read as not given.
    """
    names = list(plant.joint_names)
    lo = np.asarray(plant.lower_limits, dtype=float).copy()
    hi = np.asarray(plant.upper_limits, dtype=float).copy()
    notes: list[LimitNote] = []
    for j in range(lo.size):
        if lo[j] == 0.0 and hi[j] == 0.0:
            notes.append(LimitNote(names[j], "position", "lower = upper = 0"))
            lo[j], hi[j] = -np.inf, np.inf
        elif not np.isfinite(lo[j]) or not np.isfinite(hi[j]):
            lo[j] = lo[j] if np.isfinite(lo[j]) else -np.inf
            hi[j] = hi[j] if np.isfinite(hi[j]) else np.inf
    effort = _positive_or_inf(np.asarray(plant.effort_limits, dtype=float), names, "effort", notes)
    velocity = _positive_or_inf(
        np.asarray(plant.velocity_limits, dtype=float), names, "velocity", notes
    )
    if report:
        for note in notes:
            key = (getattr(plant, "name", ""), note.joint, note.quantity)
            if key in _REPORTED:
                continue
            _REPORTED.add(key)
            warnings.warn(
                f"{key[0]}: joint '{note.joint}': no {note.quantity} limit given "
                f"({note.written} in the model); treated as no limit",
                NoLimitGiven,
                stacklevel=2,
            )
    return JointLimits(lo, hi, effort, velocity, tuple(notes))
