"""Run events on the plant's tables: what changes, at which step.

:func:`schedule` turns the events of :mod:`modarm.tasks.events` into switches (:class:`Switch`),
each a step k_e (the event acts at t_e = k_e h, at a step boundary, so no integration step
straddles it) and an in-place change of the simulated plant's tables:

* payload: the spatial inertia of the frame's parent body, Y_i += ^iX_f^* Y_p ^fX_i: the
  36 entries ``fm[i, M_I6:]`` of the compiled plant (:mod:`modarm.plant.aba`), or
  ``model.inertias[i]`` of the plain path's own copy of the model;
* friction: ``damping[j]`` / ``coulomb[j]`` (arrays on the compiled path, lists on the plain);
* wrench: the plant's external-wrench table ``ext`` (:mod:`modarm.plant.aba`, E_*; the same
  table on both paths), written whole at each edge of every pulse (t_on = k_on h and
  t_off = k_off h): the sum of the pulses acting over [k, next edge), all zeros (every
  row off, so the ABA skips it) once none acts. The compiled ABA applies it in its pass
  1; the plain path passes it to ``pinocchio.aba`` as f_ext.

Only the simulated plant changes; the controller's tables and model are its own and are
not told. The loop (:func:`modarm.sim.loop.run_prepared`) ends a chunk at each switch's
step and applies it before the next chunk, whose first action is F(t_k, x_k) with the
new plant (CONTINUOUS mode; SAMPLED mode evaluates the plant at every stage anyway).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from modarm.errors import EventError
from modarm.plant import aba as A
from modarm.tasks.events import (
    FrictionEvent,
    PayloadEvent,
    WrenchEvent,
    check_payload,
    event_step,
    payload_inertia,
    wrench_frame,
    wrench_on_body,
)


@dataclass(frozen=True, eq=False)
class Switch:
    """One change of the plant's tables.

    Attributes:
        step: k_e; applied before step k_e is integrated (t_e = k_e h).
        apply: mutates the simulated plant (compiled or plain) in place.
        record: what the result's ``record["events"]`` keeps about it (None: an edge of
            a wrench pulse, recorded with the pulse).
    """

    step: int
    apply: Callable[[object], None]
    record: dict | None


@dataclass(frozen=True)
class _Pulse:
    """A scheduled wrench pulse: steps [on, off), its body joint and its table parts."""

    on: int
    off: int
    joint: int
    local: np.ndarray
    point: np.ndarray
    world: np.ndarray
    name: str


def _wrench_table(pulses: Sequence[_Pulse], step: int, n: int) -> np.ndarray:
    """The ``ext`` table over [step, next edge): the sum of the pulses acting at ``step``.

    Raises:
        EventError: two world-axes pulses at once on one body at different points (the
            table keeps one point per body).
    """
    tab = A.no_wrench(n)
    for p in pulses:
        if not p.on <= step < p.off:
            continue
        row = tab[p.joint - 1]
        row[A.E_ON] = 1.0
        row[A.E_LOC : A.E_LOC + 6] += p.local
        if np.any(p.world):
            has = np.any(row[A.E_F : A.E_F + 6])
            if has and not np.array_equal(row[A.E_R : A.E_R + 3], p.point):
                raise EventError(
                    f"two world-axes pulses act at once on the body of '{p.name}' at "
                    "different points; give them at one frame, or one in local axes",
                    event="wrench",
                )
            row[A.E_R : A.E_R + 3] = p.point
            row[A.E_F : A.E_F + 6] += p.world
    return tab


def _write_wrench(table: np.ndarray) -> Callable[[object], None]:
    def apply(pl) -> None:
        pl.ext[:] = table

    return apply


def _payload(joint: int, inertia) -> Callable[[object], None]:
    """Add the spatial inertia ``inertia`` (in joint ``joint``'s frame) to that body."""
    mat = np.asarray(inertia.matrix(), dtype=float).reshape(-1)

    def apply(pl) -> None:
        if hasattr(pl, "fm"):  # CompiledPlant: row joint - 1, linear part first as Pinocchio
            pl.fm[joint - 1, A.M_I6 : A.M_I6 + 36] += mat
        else:  # PinocchioPlant: its own copy of the model
            pl.model.inertias[joint] = pl.model.inertias[joint] + inertia

    return apply


def _friction(joints: Sequence[int], damping, coulomb) -> Callable[[object], None]:
    def apply(pl) -> None:
        for j in joints:
            if damping is not None:
                pl.damping[j] = float(damping)
            if coulomb is not None:
                pl.coulomb[j] = float(coulomb)

    return apply


def _joint_index(name: str | None, joint_names: Sequence[str], event: str) -> list[int]:
    if name is None:
        return list(range(len(joint_names)))
    if name not in joint_names:
        raise EventError(
            f"no joint '{name}'; the robot's joints: {', '.join(joint_names)}", event=event
        )
    return [list(joint_names).index(name)]


def schedule(
    events: Sequence[object],
    plant,
    h: float,
    n_steps: int,
    *,
    tool_frame: str | None = None,
    allow_overload: bool = False,
) -> list[Switch]:
    """The switches of ``events`` on ``plant`` (a :class:`~modarm.plant.plant.Plant`) for a
    run of ``n_steps`` steps of ``h`` [s], in step order (stable: events at the same step
    apply in the order given). A payload is checked against the arm's rating
    (:func:`modarm.tasks.events.check_payload`: refused, or warned with ``allow_overload``).

    Raises:
        EventError: an event at or after the run's end, a frame or joint the robot does not
            have, a frame left unnamed without a tool frame, a payload above the rating.
    """
    model, joint_names = plant.model, list(plant.joint_names)
    out: list[Switch] = []
    pulses: list[_Pulse] = []
    for ev in events:
        k = event_step(ev.time, h)
        name = ev.kind.value
        if k >= n_steps:
            raise EventError(
                f"at t = {ev.time:g} s, at or after the run's end ({n_steps * h:g} s)", event=name
            )
        base = {**ev.to_dict(), "step": k, "applied_time": k * h}
        if isinstance(ev, PayloadEvent):
            frame = ev.frame or tool_frame
            if frame is None:
                raise EventError("name the frame (the robot has no tool frame)", event=name)
            joint, inertia = payload_inertia(model, ev, frame)
            rating = check_payload(plant, ev, frame, allow_overload=allow_overload)
            rec = {**base, "frame": frame, "body_joint": model.names[joint], "rating": rating}
            out.append(Switch(k, _payload(joint, inertia), rec))
        elif isinstance(ev, FrictionEvent):
            joints = _joint_index(ev.joint, joint_names, name)
            out.append(Switch(k, _friction(joints, ev.damping, ev.coulomb), base))
        elif isinstance(ev, WrenchEvent):
            fid = wrench_frame(model, ev, tool_frame)
            frame = model.frames[fid].name
            joint, local, point, world = wrench_on_body(model, ev, fid)
            if joint == 0:
                raise EventError(
                    f"frame '{frame}' is on the fixed base: it moves nothing", event=name
                )
            off = event_step(ev.end, h)
            if off == k:
                raise EventError(
                    f"duration {ev.duration:g} s is under half a step (h = {h:g} s)", event=name
                )
            pulses.append(_Pulse(k, off, joint, local, point, world, frame))
            rec = {**base, "frame": frame, "body_joint": model.names[joint]}
            rec |= {"end_step": off, "applied_end": min(off, n_steps) * h}
            out.append(Switch(k, lambda pl: None, rec))
        else:
            raise EventError(f"not a run event: {type(ev).__name__}")
    edges = sorted({s for p in pulses for s in (p.on, p.off) if s < n_steps})
    n = len(joint_names)
    # the edges come after the records of their step (stable sort): the table is written whole
    out += [Switch(k, _write_wrench(_wrench_table(pulses, k, n)), None) for k in edges]
    return sorted(out, key=lambda s: s.step)
