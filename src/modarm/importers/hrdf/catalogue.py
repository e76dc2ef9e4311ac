"""HEBI X-series parts as HEBI's own URDF description (hebi_description) defines them.

Numbers (masses [kg], centres of mass [m], inertias about the COM [kg.m^2], effort [N.m] and
velocity [rad/s] limits, output offsets [m], friction) are those of hebi_description's
``urdf/components/*.xacro`` at commit 49ee000 (HEBI Robotics, Apache-2.0), tabled in
``../shared/external/hebi/FACTS.md``. Where HEBI's C++ API (hebi-py ``import_from_hrdf``)
disagrees with that URDF, this module follows the URDF (see :data:`URDF_OVER_API`).

Products are evaluated in the xacro's order so that the floats are bit-identical to the
URDF that xacro writes (e.g. ``0.4 * 0.215 * 0.06 * 0.06``).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

LINK_EDGE_TO_CENTER = 0.02
"""d: distance from a tube link's input face to the tube axis [m] (xacro ``edge_to_center``)."""

END_EFFECTOR_MASS = 0.001
"""Mass of a ``Custom`` end effector without ``mass`` [kg] (the xacro default; HRDF: 0)."""

RIGID_BODY_INERTIA = (0.001, 0.001, 0.001, 0.0, 0.0, 0.0)
"""Default rigid-body inertia (ixx, iyy, izz, ixy, ixz, iyz) [kg.m^2] (xacro; HRDF: 0)."""

RIGID_BODY_ZERO_MASS = 0.01
"""Mass HEBI's URDF generator writes for a rigid body of mass 0 [kg]."""

ROTATION_DECIMALS = 4
"""HEBI's generator rounds each URDF rpy angle it derives from an HRDF rotation to 4 decimals."""

URDF_OVER_API = (
    "actuator output offset h: URDF 0.031 m (X5) / 0.045 m (X8), API 0.03105 / 0.0451 m",
    "X8-3/9/16 effort and velocity limits: URDF 7/20/38 N.m, 8.796/3.142/1.571 rad/s; "
    "API 8/23/44 N.m, 11.519/4.084/2.094 rad/s",
    "X5 link mass: URDF 0.4 (e + 0.03) + 0.26 kg; API 0.199 + 0.4 e (+0.015 Inline input, "
    "+0.013 Inline output)",
    "X5 link COM: URDF (e/2, 0, d) for every input type; API (0, 0, e/2) for an Inline input",
    "heavy bracket COM y: URDF half the output y offset; API +-0.02 m",
    "Custom end effector: URDF mass 0.001 kg, inertia 2/5 m L^2; API (and HRDF) mass 0",
    "rigid body: URDF inertia 0.001 kg.m^2 on the diagonal by default (HRDF: 0), mass 0 -> 0.01 kg",
    "rotations: the URDF generator rounds each rpy angle to 4 decimals",
)
"""Where modarm's HEBI import follows HEBI's URDF description and not HEBI's API."""


class Interface(enum.Enum):
    """HRDF interface types (FORMAT.md, "Interface types") modarm's importer supports."""

    X_AH = "X-AH"  # X actuator housing
    X_AO = "X-AO"  # X actuator output


class Polarity(enum.Enum):
    """HRDF interface polarity: two interfaces mate if their types agree and polarities differ."""

    A = "A"
    B = "B"

    @property
    def other(self) -> Polarity:
        return Polarity.B if self is Polarity.A else Polarity.A


@dataclass(frozen=True)
class Port:
    """One side of an HRDF element: interface type and polarity."""

    interface: Interface
    polarity: Polarity

    def mates(self, other: Port) -> bool:
        """True if ``other`` may be connected to this port (same type, other polarity)."""
        return self.interface is other.interface and self.polarity is not other.polarity

    @property
    def label(self) -> str:
        return f"{self.interface.value}-{self.polarity.value}"


ACTUATOR_INPUT = Port(Interface.X_AH, Polarity.A)
ACTUATOR_OUTPUT = Port(Interface.X_AO, Polarity.A)
PASSIVE_INPUT = Port(Interface.X_AO, Polarity.B)
"""Input of X brackets and X5 links."""
PASSIVE_OUTPUT = Port(Interface.X_AH, Polarity.B)
"""Output of X brackets and X5 links."""
ANY_PORTS = tuple(Port(i, p) for i in Interface for p in Polarity)
"""The ports of an HRDF element that is "compatible with anything" (rigid body, Custom end
effector): modarm gives it one connector per port, all at the same frame."""


@dataclass(frozen=True)
class Inertial:
    """A link's mass [kg], COM [m] (3,), COM frame rpy [rad] (3,) and inertia about the COM
    (ixx, iyy, izz, ixy, ixz, iyz) [kg.m^2]."""

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]
    com_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class ActuatorType:
    """An X-series actuator: all inertia on the housing; a revolute joint about +z at (0, 0, h)."""

    name: str
    inertial: Inertial
    effort: float  # [N.m]
    velocity: float  # [rad/s]
    output_h: float  # [m]
    damping: float  # [N.m.s/rad]
    friction: float  # [N.m]


_X5_COM = (-0.0142, -0.0031, 0.0165)
_X5_INERTIA = (0.00015, 0.000255, 0.000350, 0.0000341, 0.0000118, 0.00000229)
_X8_COM = (-0.0145, -0.0031, 0.0242)
_X8_INERTIA = (0.000246, 0.000380, 0.000463, 0.0000444, 0.0000266, 0.00000422)


def _x5(name: str, mass: float, effort: float, velocity: float) -> ActuatorType:
    return ActuatorType(
        name, Inertial(mass, _X5_COM, _X5_INERTIA), effort, velocity, 0.031, 0.1, 0.1
    )


def _x8(name: str, mass: float, effort: float, velocity: float) -> ActuatorType:
    return ActuatorType(
        name, Inertial(mass, _X8_COM, _X8_INERTIA), effort, velocity, 0.045, 0.5, 0.5
    )


ACTUATORS: dict[str, ActuatorType] = {
    a.name: a
    for a in (
        _x5("X5-1", 0.315, 2.5, 9.425),
        _x5("X5-4", 0.335, 7.0, 3.351),
        _x5("X5-9", 0.360, 13.0, 1.466),
        _x8("X8-3", 0.460, 7.0, 8.796),
        _x8("X8-9", 0.480, 20.0, 3.142),
        _x8("X8-16", 0.500, 38.0, 1.571),
    )
}
"""Supported actuator types, by HRDF name."""


@dataclass(frozen=True)
class BracketType:
    """An X5 bracket: one body and one output frame (xyz [m], rpy [rad]) in its input frame."""

    name: str
    inertial: Inertial
    output_xyz: tuple[float, float, float]
    output_rpy: tuple[float, float, float]


def _bracket(
    name: str, mass: float, com_y: float, com_z: float, out_y: float, out_z: float, roll: float
) -> BracketType:
    i = 0.4 * mass * 0.06 * 0.06
    return BracketType(
        name,
        Inertial(mass, (0.0, com_y, com_z), (i, i, i, 0.0, 0.0, 0.0)),
        (0.0, out_y, out_z),
        (roll, 0.0, 0.0),
    )


BRACKETS: dict[str, BracketType] = {
    b.name: b
    for b in (
        _bracket("X5LightLeft", 0.1, 0.0215, 0.02, 0.043, 0.04, -math.pi / 2),
        _bracket("X5LightRight", 0.1, -0.0215, 0.02, -0.043, 0.04, math.pi / 2),
        _bracket("X5HeavyLeftInside", 0.215, 0.5 * -0.0225, 0.0275, -0.0225, 0.055, -math.pi / 2),
        _bracket("X5HeavyLeftOutside", 0.215, 0.5 * 0.0375, 0.0275, 0.0375, 0.055, -math.pi / 2),
        _bracket("X5HeavyRightInside", 0.215, 0.5 * 0.0225, 0.0275, 0.0225, 0.055, math.pi / 2),
        _bracket("X5HeavyRightOutside", 0.215, 0.5 * -0.0375, 0.0275, -0.0375, 0.055, math.pi / 2),
    )
}
"""Supported bracket types, by HRDF name."""

LINK_TYPES = ("X5",)
"""Supported ``<link type>`` values (X5 tubes fit X5 and X8 actuators)."""


class LinkEnd(enum.Enum):
    """Input or output style of an X5 link. ``NONE`` (no output cap) is what HEBI's generator
    writes for a link followed directly by the end effector."""

    RIGHT_ANGLE = "RightAngle"
    INLINE = "Inline"
    NONE = "None"


def link_inertial(extension: float) -> Inertial:
    """X5 tube link of extension e [m]: m = 0.4 (e + 0.03) + 0.26 at (e/2, 0, d), thin rod."""
    d = LINK_EDGE_TO_CENTER
    mass = 0.4 * (extension + 0.03) + 0.26
    ixx = mass * d * d / 2.0
    iyy = mass * (extension * extension + 6 * d * d) / 12.0
    return Inertial(mass, (extension / 2, 0.0, d), (ixx, iyy, iyy, 0.0, 0.0, 0.0))


def link_output(
    extension: float, twist: float, inp: LinkEnd, out: LinkEnd
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Output frame (xyz [m], URDF rpy [rad]) of an X5 link in its input frame.

    e = extension [m], t = twist [rad], d = :data:`LINK_EDGE_TO_CENTER`:

    ===================== ======================================= ==============================
    input -> output       xyz                                     rpy
    ===================== ======================================= ==============================
    RightAngle -> RA      (e, -d sin t, d (1 + cos t))            (t, 0, 0)
    RightAngle -> Inline  (e, 0, d)                               (pi/2, t + pi/2, pi/2)
    RightAngle -> None    (e, 0, d)                               (pi/2, t + pi/2, pi/2)
    Inline -> RightAngle  (d sin(t - pi/2), -d cos(t - pi/2), e)  (pi/2, -pi/2, t - pi/2)
    Inline -> Inline      (0, 0, e)                               (0, 0, t)
    Inline -> None        (0, 0, e)                               (0, 0, t)
    ===================== ======================================= ==============================
    """
    d, e, t = LINK_EDGE_TO_CENTER, extension, twist
    if inp is LinkEnd.RIGHT_ANGLE:
        if out is LinkEnd.RIGHT_ANGLE:
            return (e, -math.sin(t) * d, d * (1 + math.cos(t))), (t, 0.0, 0.0)
        return (e, 0.0, d), (math.pi / 2, t + math.pi / 2, math.pi / 2)
    if out is LinkEnd.RIGHT_ANGLE:
        return (
            (d * math.sin(t - math.pi / 2), d * -math.cos(t - math.pi / 2), e),
            (math.pi / 2, -math.pi / 2, t - math.pi / 2),
        )
    return (0.0, 0.0, e), (0.0, 0.0, t)


def end_effector_inertia(mass: float, com: tuple[float, float, float]) -> float:
    """Diagonal inertia of a Custom end effector [kg.m^2]: 2/5 m L^2, L = |com| if the
    components of com sum to >= 0.01 m, else L = 0.1 m (hebi_description's ``gripper``)."""
    length = math.sqrt(sum(c * c for c in com)) if sum(com) >= 0.01 else 0.1
    return 2.0 / 5.0 * mass * length**2
