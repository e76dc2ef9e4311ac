"""Events during a run: a payload picked up, a wrench pulse on a link, a change of friction.

The plant changes at the event's time; the controller is not told (its tables, its model
and its reference stay as they were). Each event acts at a step boundary t_e = k_e h
(:func:`event_step`), so no integration step straddles it.

* :class:`PayloadEvent`: a rigid body of mass m [kg], centre of mass c [m] and inertia
  I_c [kg.m^2] about c (both in the frame's axes), fixed to a frame (default the tool
  frame) from t on: the spatial inertia of the frame's parent body becomes
  Y_i + ^iX_f^* Y_payload ^fX_i (Pinocchio's ``Inertia`` sum, the same as a fixed link
  in the URDF; :func:`payload_inertia`).
* :class:`WrenchEvent`: a force F [N] and torque T [N.m] at the origin of a link's frame
  (or any frame), in world axes (default) or in that frame's own axes (``axes=local``:
  the wrench turns with the link), during [t, t + duration): a pulse from the
  environment. Its generalized force is J_f(q)^T [F; T] (J_f the frame's Jacobian in the
  same axes); the plant applies it as ``pinocchio.aba``'s f_ext (:func:`wrench_on_body`).
* :class:`FrictionEvent`: the viscous b_i [N.m.s/rad] and / or Coulomb c_i [N.m]
  friction of one joint (or every joint) set to new values from t on.

From the command line (a vector is ``a:b:c`` or ``a,b,c``; :func:`parse_event`):

* ``--event payload:t=5,mass=2[,com=0:0:0.05][,inertia=ixx:iyy:izz][,frame=NAME]``
* ``--event wrench:t=3,duration=0.05,force=20,0,0[,torque=0,0,1][,link=NAME | frame=NAME]
  [,axes=world|local]`` (or ``fx=20,...,tz=1``)
* ``--event friction:t=4[,joint=NAME][,damping=B][,coulomb=C]``

A payload heavier than the arm's rating (:func:`payload_rating`) is refused with
:class:`~modarm.errors.EventError`, unless ``allow_overload`` (then a warning names it).
"""

from __future__ import annotations

import enum
import math
import warnings
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from modarm.errors import EventError


class EventKind(enum.Enum):
    """The kinds of run events."""

    PAYLOAD = "payload"
    WRENCH = "wrench"
    FRICTION = "friction"


class PayloadOverload(UserWarning):
    """A payload heavier than the arm's rating was allowed."""


def _finite(name: str, v: object, event: str) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise EventError(f"{name} must be a number, got {v!r}", event=event) from None
    if not math.isfinite(x):
        raise EventError(f"{name} must be finite, got {v!r}", event=event)
    return x


def _vec3(name: str, v: object, event: str) -> tuple[float, float, float]:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise EventError(f"{name} needs 3 finite numbers, got {v!r}", event=event)
    return tuple(float(x) for x in a)


@dataclass(frozen=True)
class PayloadEvent:
    """A payload fixed to ``frame`` from ``time`` on.

    Attributes:
        time: [s] >= 0. mass: [kg] > 0.
        com: centre of mass in the frame [m]. inertia: principal moments about the centre
            of mass, in the frame's axes (ixx, iyy, izz) [kg.m^2] (default 0: a point mass).
        frame: a Pinocchio frame (None: the robot's tool frame).
    """

    time: float
    mass: float
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)
    frame: str | None = None
    kind: EventKind = field(default=EventKind.PAYLOAD, init=False)

    def __post_init__(self) -> None:
        ev = "payload"
        t = _finite("t", self.time, ev)
        m = _finite("mass", self.mass, ev)
        if t < 0.0 or m <= 0.0:
            raise EventError(f"needs t >= 0 s and mass > 0 kg, got t = {t}, mass = {m}", event=ev)
        inertia = _vec3("inertia", self.inertia, ev)
        a, b, c = inertia
        if min(inertia) < 0.0 or a + b < c or b + c < a or a + c < b:
            raise EventError(
                f"inertia {inertia} is not physical (moments >= 0 and triangle inequalities)",
                event=ev,
            )
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "com", _vec3("com", self.com, ev))
        object.__setattr__(self, "inertia", inertia)

    def to_dict(self) -> dict:
        return {
            "kind": self.kind.value,
            "time": self.time,
            "mass": self.mass,
            "com": list(self.com),
            "inertia": list(self.inertia),
            "frame": self.frame,
        }


class WrenchAxes(enum.Enum):
    """The axes a wrench is given in (both at the frame's origin)."""

    WORLD = "world"  # fixed world axes (Pinocchio's LOCAL_WORLD_ALIGNED)
    LOCAL = "local"  # the frame's own axes: the wrench turns with the link (LOCAL)


@dataclass(frozen=True)
class WrenchEvent:
    """A wrench at the origin of a link's frame during [time, time + duration).

    Attributes:
        time: [s] >= 0. duration: [s] > 0.
        force: [N] (3,). torque: [N.m] (3,), about the frame's origin.
        frame: any Pinocchio frame; link: a URDF link (its body frame); neither: the
            robot's tool frame.
        axes: world (default) or the frame's own (local) axes.
    """

    time: float
    duration: float
    force: tuple[float, float, float] = (0.0, 0.0, 0.0)
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)
    frame: str | None = None
    link: str | None = None
    axes: WrenchAxes = WrenchAxes.WORLD
    kind: EventKind = field(default=EventKind.WRENCH, init=False)

    def __post_init__(self) -> None:
        ev = "wrench"
        t = _finite("t", self.time, ev)
        d = _finite("duration", self.duration, ev)
        if t < 0.0 or d <= 0.0:
            raise EventError(f"needs t >= 0 s and duration > 0 s, got {t}, {d}", event=ev)
        if self.frame is not None and self.link is not None:
            raise EventError("give link= or frame=, not both", event=ev)
        try:
            axes = WrenchAxes(self.axes.value if isinstance(self.axes, WrenchAxes) else self.axes)
        except ValueError:
            valid = ", ".join(a.value for a in WrenchAxes)
            raise EventError(f"axes '{self.axes}' unknown; valid: {valid}", event=ev) from None
        object.__setattr__(self, "axes", axes)
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "duration", d)
        object.__setattr__(self, "force", _vec3("force", self.force, ev))
        object.__setattr__(self, "torque", _vec3("torque", self.torque, ev))

    @property
    def end(self) -> float:
        return self.time + self.duration

    def to_dict(self) -> dict:
        return {
            "kind": self.kind.value,
            "time": self.time,
            "duration": self.duration,
            "force": list(self.force),
            "torque": list(self.torque),
            "frame": self.frame,
            "link": self.link,
            "axes": self.axes.value,
        }


@dataclass(frozen=True)
class FrictionEvent:
    """New joint friction from ``time`` on.

    Attributes:
        time: [s] >= 0. joint: a joint name (None: every joint).
        damping: b [N.m.s/rad] >= 0 (None: unchanged). coulomb: c [N.m] >= 0 (None: unchanged).
    """

    time: float
    joint: str | None = None
    damping: float | None = None
    coulomb: float | None = None
    kind: EventKind = field(default=EventKind.FRICTION, init=False)

    def __post_init__(self) -> None:
        ev = "friction"
        t = _finite("t", self.time, ev)
        if t < 0.0:
            raise EventError(f"needs t >= 0 s, got {t}", event=ev)
        if self.damping is None and self.coulomb is None:
            raise EventError("give damping= and / or coulomb=", event=ev)
        for name in ("damping", "coulomb"):
            v = getattr(self, name)
            if v is not None:
                x = _finite(name, v, ev)
                if x < 0.0:
                    raise EventError(f"{name} must be >= 0, got {x}", event=ev)
                object.__setattr__(self, name, x)
        object.__setattr__(self, "time", t)

    def to_dict(self) -> dict:
        return {
            "kind": self.kind.value,
            "time": self.time,
            "joint": self.joint,
            "damping": self.damping,
            "coulomb": self.coulomb,
        }


Event = PayloadEvent | WrenchEvent | FrictionEvent

_FIELDS = {
    EventKind.PAYLOAD: {"t", "mass", "com", "inertia", "frame"},
    EventKind.WRENCH: {
        "t",
        "duration",
        "force",
        "torque",
        "fx",
        "fy",
        "fz",
        "tx",
        "ty",
        "tz",
        "frame",
        "link",
        "axes",
    },  # fmt: skip
    EventKind.FRICTION: {"t", "joint", "damping", "coulomb"},
}


_VECTORS = {"com", "inertia", "force", "torque"}


def parse_event(text: str) -> Event:
    """An event from its command-line form (see the module docstring).

    Raises:
        EventError: an unknown kind or field, a missing ``t``, or a bad value (named).
    """
    head, _, rest = text.partition(":")
    try:
        kind = EventKind(head.strip().lower())
    except ValueError:
        valid = ", ".join(sorted(k.value for k in EventKind))
        raise EventError(f"unknown kind '{head}'; valid: {valid}", event=text) from None
    fields = _event_fields(kind, rest, text)
    try:
        return _event(kind, fields, text)
    except ValueError as err:
        raise EventError(f"a value is not a number ({err})", event=text) from None


def _event_fields(kind: EventKind, rest: str, text: str) -> dict[str, str]:
    """The ``k=v`` fields of ``rest`` (a vector's further values after commas, ``force=1,2,3``,
    joined as ``1:2:3``), checked to be fields of ``kind``, with ``t``, and a vector not given
    both whole and by component.

    Raises:
        EventError: it is not so (naming the event ``text``).
    """
    fields: dict[str, str] = {}
    key = None
    for item in filter(None, (s.strip() for s in rest.split(","))):
        if "=" not in item and key in _VECTORS:  # force=1,2,3: the vector goes on
            fields[key] += ":" + item
            continue
        key, eq, value = item.partition("=")
        key = key.strip().lower()
        if not eq or key not in _FIELDS[kind]:
            raise EventError(
                f"'{item}' is not a field of {kind.value}; fields: "
                f"{', '.join(sorted(_FIELDS[kind]))} (k=v, vectors as a:b:c)",
                event=text,
            )
        fields[key] = value.strip()
    if "t" not in fields:
        raise EventError("needs t=<time in s>", event=text)
    for name, parts in (("force", ("fx", "fy", "fz")), ("torque", ("tx", "ty", "tz"))):
        if name in fields and any(p in fields for p in parts):
            raise EventError(f"give {name}= or {', '.join(parts)}, not both", event=text)
    return fields


def _event(kind: EventKind, fields: dict[str, str], text: str) -> Event:
    """The event of ``kind`` from its text ``fields``.

    Raises:
        EventError: a field the kind needs is missing; ValueError: a value is no number.
    """

    def vec(key: str) -> list[str]:
        return fields[key].split(":")

    if kind is EventKind.PAYLOAD:
        if "mass" not in fields:
            raise EventError("needs mass=<kg>", event=text)
        return PayloadEvent(
            float(fields["t"]),
            float(fields["mass"]),
            tuple(map(float, vec("com"))) if "com" in fields else (0.0, 0.0, 0.0),
            tuple(map(float, vec("inertia"))) if "inertia" in fields else (0.0, 0.0, 0.0),
            fields.get("frame"),
        )
    if kind is EventKind.WRENCH:
        if "duration" not in fields:
            raise EventError("needs duration=<s>", event=text)
        f = (
            tuple(map(float, vec("force")))
            if "force" in fields
            else tuple(float(fields.get(k, 0.0)) for k in ("fx", "fy", "fz"))
        )
        m = (
            tuple(map(float, vec("torque")))
            if "torque" in fields
            else tuple(float(fields.get(k, 0.0)) for k in ("tx", "ty", "tz"))
        )
        return WrenchEvent(
            float(fields["t"]),
            float(fields["duration"]),
            f,
            m,
            fields.get("frame"),
            fields.get("link"),
            fields.get("axes", WrenchAxes.WORLD.value).lower(),
        )
    return FrictionEvent(
        float(fields["t"]),
        fields.get("joint"),
        float(fields["damping"]) if "damping" in fields else None,
        float(fields["coulomb"]) if "coulomb" in fields else None,
    )


def payload_inertia(model: pin.Model, event: PayloadEvent, frame: str) -> tuple[int, pin.Inertia]:
    """(joint index i, the payload's spatial inertia expressed in joint i's frame) for a
    payload fixed to ``frame``: ^iM_f.act(Inertia(m, c, diag(I))).

    Raises:
        EventError: an unknown frame (the message lists the model's frames).
    """
    if not model.existFrame(frame):
        names = ", ".join(f.name for f in model.frames)
        raise EventError(f"no frame '{frame}' in the model; frames: {names}", event="payload")
    f = model.frames[model.getFrameId(frame)]
    local = pin.Inertia(event.mass, np.array(event.com), np.diag(event.inertia))
    return int(f.parentJoint), f.placement.act(local)


def wrench_frame(model: pin.Model, event: WrenchEvent, tool_frame: str | None) -> int:
    """The id of the frame ``event`` acts at: its ``link``'s body frame, its ``frame``, or
    the tool frame.

    Raises:
        EventError: no such link / frame (the message lists the model's), or none named
            on a robot without a tool frame.
    """
    if event.link is not None:
        if not model.existBodyName(event.link):
            names = ", ".join(f.name for f in model.frames if f.type == pin.FrameType.BODY)
            raise EventError(f"no link '{event.link}' in the model; links: {names}", event="wrench")
        return int(model.getBodyId(event.link))
    frame = event.frame or tool_frame
    if frame is None:
        raise EventError("name the link or frame (the robot has no tool frame)", event="wrench")
    if not model.existFrame(frame):
        names = ", ".join(f.name for f in model.frames)
        raise EventError(f"no frame '{frame}' in the model; frames: {names}", event="wrench")
    return int(model.getFrameId(frame))


def wrench_on_body(
    model: pin.Model, event: WrenchEvent, frame_id: int
) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Where and how the wrench of ``event`` at frame ``frame_id`` acts on the bodies:
    (joint i of the frame's body, the part in joint i's frame [f; n] (6,), the point r of
    the frame's origin in joint i's frame (3,), the part in world axes [F; T] (6,)).

    A local-axes wrench is constant in joint i's frame: ^iX_f^* [F; T] (``iMf.act``); a
    world-axes one is turned into it at each q: f = ^0R_i^T F, n = ^0R_i^T T + r x f.
    """
    f = model.frames[frame_id]
    wrench = np.concatenate((event.force, event.torque))
    if event.axes is WrenchAxes.LOCAL:
        local = f.placement.act(pin.Force(wrench[:3], wrench[3:])).vector
        return int(f.parentJoint), np.asarray(local), np.zeros(3), np.zeros(6)
    return int(f.parentJoint), np.zeros(6), np.array(f.placement.translation), wrench


def with_payload(model: pin.Model, event: PayloadEvent, frame: str) -> pin.Model:
    """A copy of ``model`` with the payload attached (the oracle of the event's plant)."""
    out = model.copy()
    i, y = payload_inertia(model, event, frame)
    out.inertias[i] = out.inertias[i] + y
    return out


def _is_prismatic(model: pin.Model, j: int) -> bool:
    kind = model.joints[j].shortname()
    return kind.startswith("JointModelP") and not kind.startswith("JointModelPlanar")


def _world_axis(model: pin.Model, data, j: int) -> np.ndarray:
    """The unit axis of the 1-DOF joint j in world axes (its Jacobian column; data holds
    computeJointJacobians)."""
    col = pin.getJointJacobian(model, data, j, pin.LOCAL_WORLD_ALIGNED)[:, model.joints[j].idx_v]
    v = col[:3] if _is_prismatic(model, j) else col[3:]
    return v / np.linalg.norm(v)


def _gravity_factor(model: pin.Model, data, j: int, ghat: np.ndarray) -> float:
    """max |sin(a_j, g)| over configurations (|cos| for a prismatic joint, which carries the
    load along its axis): its value at the neutral configuration when every revolute joint
    upstream of j turns about an axis parallel to g (a_j's angle to g is then fixed), else 1."""
    k = model.parents[j]
    while k > 0:
        tilts = np.linalg.norm(np.cross(_world_axis(model, data, k), ghat)) > 1e-12
        if not _is_prismatic(model, k) and tilts:
            return 1.0
        k = model.parents[k]
    aj = _world_axis(model, data, j)
    if _is_prismatic(model, j):
        return float(abs(aj @ ghat))
    return float(np.linalg.norm(np.cross(aj, ghat)))


def payload_rating(plant, frame: str) -> dict:
    """The arm's static payload rating at ``frame`` [kg], from the joints' effort limits.

    The gravity torque on joint j (axis a_j) of a mass m at a point r from its axis is
    m g . (a_j x r), at most m |g| s_j d_j with s_j = max |sin(a_j, g)| (0 for an axis that
    stays vertical: nothing upstream tilts it) and d_j >= |r| (the chain's length from joint
    j's origin to the frame, through the joint origins). With the arm's own load bounded
    the same way, G_j,max = |g| s_j sum_b m_b d_jb (b in j's subtree, d_jb the distance of
    its centre of mass from joint j's origin at the neutral configuration, plus the chain
    length for moving bodies), the rating is min_j (E_j - G_j,max) / (|g| s_j d_j) over the
    joints with an effort limit E_j (inf if none bounds it). Conservative (a lower bound).

    Returns:
        {"rating_kg": float, "joint": the limiting joint or None, "method": text}.
    """
    from modarm.plant.joint_limits import joint_limits

    model = plant.model
    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    g = float(np.linalg.norm(model.gravity.linear))
    ghat = model.gravity.linear / g if g > 0 else np.zeros(3)
    lim = joint_limits(plant, report=False)
    fid = model.getFrameId(frame)
    chain = []
    j = model.frames[fid].parentJoint
    while j > 0:
        chain.append(j)
        j = model.parents[j]
    chain.reverse()  # base to tip
    pts = [data.oMi[k].translation for k in chain] + [data.oMf[fid].translation]
    seg = [float(np.linalg.norm(b - a)) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    best, who = math.inf, None
    for idx, j in enumerate(chain):
        effort = lim.effort[j - 1]
        s = _gravity_factor(model, data, j, ghat) if g > 0 else 0.0
        if not math.isfinite(effort) or s == 0.0:
            continue
        lever = sum(seg[idx:])
        own = 0.0
        for b in range(1, model.njoints):
            k = b
            while k > 0 and k != j:
                k = model.parents[k]
            if k == j:
                com = data.oMi[b].act(model.inertias[b].lever)
                reach = float(np.linalg.norm(com - data.oMi[b].translation))
                # the body's joint origin is within the chain's length of j's origin
                depth = 0.0
                k = b
                while k != j:
                    depth += float(
                        np.linalg.norm(
                            data.oMi[k].translation - data.oMi[model.parents[k]].translation
                        )
                    )
                    k = model.parents[k]
                own += model.inertias[b].mass * (depth + reach)
        if lever <= 0.0:
            continue
        r = (effort - g * s * own) / (g * s * lever)
        if r < best:
            best, who = r, model.names[j]
    return {
        "rating_kg": float(max(best, 0.0)),
        "joint": who,
        "method": "static bound min_j (E_j - |g| s_j sum m_b d_jb) / (|g| s_j d_j)",
    }


def check_payload(plant, event: PayloadEvent, frame: str, *, allow_overload: bool = False) -> dict:
    """The payload's rating check: refused (EventError naming the limiting joint) when the
    mass exceeds :func:`payload_rating`, or a :class:`PayloadOverload` warning when
    ``allow_overload``. Returns the rating record."""
    rating = payload_rating(plant, frame)
    if event.mass > rating["rating_kg"]:
        msg = (
            f"mass {event.mass:g} kg is above the arm's rating {rating['rating_kg']:.3g} kg at "
            f"'{frame}' (limited by joint '{rating['joint']}'s effort limit; "
            f"{rating['method']})"
        )
        if not allow_overload:
            raise EventError(msg + "; allow it explicitly to run anyway", event="payload")
        warnings.warn(msg, PayloadOverload, stacklevel=2)
        rating = {**rating, "overload_allowed": True}
    return rating


def event_step(time: float, h: float) -> int:
    """k_e = round(t / h): the step at whose start the event acts (t_e = k_e h)."""
    return int(round(time / h))
