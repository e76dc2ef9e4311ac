"""HRDF elements -> modarm module specs (written by :mod:`modarm.importers.module_writer`).

Each element becomes one reusable module whose name says what it is, so two kits (or two
places in one kit) that use the same part share one file:

============================ ====================================== =========================
element                      module name                            links
============================ ====================================== =========================
``<actuator type="X8-9">``   ``X8-9``                               ``body`` -> ``output``
``<bracket type=...>``       the type, e.g. ``X5LightRight``        ``body``
``<link type="X5">``         ``X5-link-e325mm-t180deg`` (+ input/   ``body``
                             output style when not RightAngle)
``<rigid-body>``             ``hebi-rigid_body-<hash of numbers>``  ``body``
``<end-effector>``           ``hebi-end_effector`` (HEBI defaults)  ``body`` -> ``output``
                             or ``hebi-end_effector-<hash>``
============================ ====================================== =========================

Frames follow HEBI's URDF: an element's input frame is its ``body`` link frame and the next
element's input frame is its output frame. A modarm mate places the child at
``T_out · Rz(twist) · Rx(pi) · T_in^-1`` (see :mod:`modarm.assembly.robot`); every input connector
here sits at ``Rx(pi)`` (its z axis is the outward normal of the input face, -z of the body)
and every output connector at the element's output frame, so a mate at twist 0 reproduces
HEBI's chain exactly. Connector ``type`` is the HRDF interface (``X-AO`` actuator output,
``X-AH`` actuator housing), size ``X``, gender from the HRDF polarity (A male, B female):
two connectors mate exactly when HRDF says the interfaces are compatible. Elements that HRDF
calls compatible with anything (rigid body, Custom end effector) get one connector per
interface and polarity, all at the same frame. The end effector's output is a connector of
type ``eef`` (modarm's tool frame). The actuator joint is ``continuous`` (HEBI actuators
turn without limit), with HEBI's effort and velocity limits and friction.

Visual geometry is a plain primitive per part (HEBI's meshes are not shipped): it is for
orientation only and plays no part in the dynamics.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from modarm.assembly.robot import TOOL_CONNECTOR_TYPE
from modarm.importers.hrdf import catalogue as cat
from modarm.importers.hrdf.kit import (
    Actuator,
    Body,
    Bracket,
    Element,
    Link,
    input_ports,
    output_ports,
)
from modarm.importers.module_writer import (
    ConnectorSpec,
    Geometry,
    GeometryKind,
    JointSpec,
    JointType,
    LinkSpec,
    ModuleSpec,
)
from modarm.modules.connector import Gender, Role
from modarm.modules.module import ModuleKind
from modarm.util.geometry import rpy_to_matrix, transform

INPUT_POSE = transform(rpy=(math.pi, 0.0, 0.0))
"""Input connector frame in the body frame (z out of the input face), (4, 4)."""

TOOL_CONNECTOR = "tcp"
"""The end effector's output connector (modarm's tool frame)."""

SIZE = "X"
"""Connector size of every X-series interface."""

_GENDER = {cat.Polarity.A: Gender.MALE, cat.Polarity.B: Gender.FEMALE}
_COMMENT = "written by 'modarm import hrdf' from HEBI hebi_description data (Apache-2.0)"


def _num(x: float, scale: float) -> str:
    return f"{x * scale:.6g}".replace("-", "m").replace(".", "p").replace("+", "")


def _digest(*values: object) -> str:
    return hashlib.sha256(repr(values).encode()).hexdigest()[:8]


def _default_end_effector() -> Body:
    m = cat.END_EFFECTOR_MASS
    i = cat.end_effector_inertia(m, (0.0, 0.0, 0.0))
    inertial = cat.Inertial(m, (0.0, 0.0, 0.0), (i, i, i, 0.0, 0.0, 0.0))
    return Body("", inertial, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), True)


def module_name(el: Element) -> str:
    """The module name of an element (see the module docstring)."""
    if isinstance(el, Actuator | Bracket):
        return el.type.name
    if isinstance(el, Link):
        parts = ["X5-link"]
        if (el.input, el.output) != (cat.LinkEnd.RIGHT_ANGLE, cat.LinkEnd.RIGHT_ANGLE):
            parts += [el.input.value, el.output.value]
        parts += [f"e{_num(el.extension, 1000)}mm", f"t{_num(el.twist, 180 / math.pi)}deg"]
        exact = float(f"{el.extension * 1000:.6g}") == el.extension * 1000 and float(
            f"{math.degrees(el.twist):.6g}"
        ) == math.degrees(el.twist)
        if not exact:
            parts.append(_digest(el.extension, el.twist))
        return "-".join(parts)
    numbers = (el.inertial, el.output_xyz, el.output_rpy)
    if el.end_effector:
        ref = _default_end_effector()
        if numbers == (ref.inertial, ref.output_xyz, ref.output_rpy):
            return "hebi-end_effector"
        return f"hebi-end_effector-{_digest(*numbers)}"
    return f"hebi-rigid_body-{_digest(*numbers)}"


def _inertia_matrix(inertial: cat.Inertial) -> np.ndarray:
    """Inertia about the COM in link axes [kg.m^2], (3, 3): R I R^T for the COM frame R."""
    ixx, iyy, izz, ixy, ixz, iyz = inertial.inertia
    local = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if not any(inertial.com_rpy):
        return local
    rot = rpy_to_matrix(inertial.com_rpy)
    return rot @ local @ rot.T


def _body(inertial: cat.Inertial, visual: Geometry) -> LinkSpec:
    return LinkSpec(
        "body", inertial.mass, inertial.com, _inertia_matrix(inertial), visuals=(visual,)
    )


def _connectors(el: Element, in_link: str, out_link: str, out_pose: np.ndarray):
    ins, outs = input_ports(el), output_ports(el)
    inputs = {p: (f"in-{p.label}" if len(ins) > 1 else "input") for p in ins}
    outputs = {p: (f"out-{p.label}" if len(outs) > 1 else "output") for p in outs}
    specs = [
        ConnectorSpec(
            n, in_link, p.interface.value, SIZE, _GENDER[p.polarity], Role.INPUT, INPUT_POSE
        )
        for p, n in inputs.items()
    ] + [
        ConnectorSpec(
            n, out_link, p.interface.value, SIZE, _GENDER[p.polarity], Role.OUTPUT, out_pose
        )
        for p, n in outputs.items()
    ]
    return tuple(specs), inputs, outputs


def build_module(el: Element) -> tuple[ModuleSpec, dict, dict]:
    """The module of one element and its connector names by HRDF port (inputs, outputs)."""
    name = module_name(el)
    if isinstance(el, Actuator):
        return _actuator_module(el, name)
    if isinstance(el, Bracket):
        return _bracket_module(el, name)
    if isinstance(el, Link):
        return _link_module(el, name)
    return _body_module(el, name)


def _actuator_module(el: Actuator, name: str) -> tuple[ModuleSpec, dict, dict]:
    """An actuator: its housing, a continuous joint about +z at the output height, the
    output link."""
    a = el.type
    shape = Geometry(GeometryKind.CYLINDER, transform((0, 0, a.output_h / 2)), (0.03, a.output_h))
    joint = JointSpec(
        "joint",
        JointType.CONTINUOUS,
        "body",
        "output",
        transform((0.0, 0.0, a.output_h)),
        effort=a.effort,
        velocity=a.velocity,
        damping=a.damping,
        coulomb=a.friction,
    )
    conns, ins, outs = _connectors(el, "body", "output", np.eye(4))
    spec = ModuleSpec(
        name,
        ModuleKind.JOINT,
        f"HEBI {a.name} actuator ({a.effort:g} N.m, {a.velocity:g} rad/s)",
        (_body(a.inertial, shape), LinkSpec("output")),
        (joint,),
        conns,
        _COMMENT,
    )
    return spec, ins, outs


def _bracket_module(el: Bracket, name: str) -> tuple[ModuleSpec, dict, dict]:
    """A bracket: one body, its output frame from the catalogue."""
    b = el.type
    shape = Geometry(GeometryKind.SPHERE, transform(b.inertial.com), (0.02,))
    conns, ins, outs = _connectors(el, "body", "body", transform(b.output_xyz, b.output_rpy))
    spec = ModuleSpec(
        name, ModuleKind.ADAPTER, f"HEBI {b.name} bracket", (_body(b.inertial, shape),),
        (), conns, _COMMENT,
    )  # fmt: skip
    return spec, ins, outs


def _link_module(el: Link, name: str) -> tuple[ModuleSpec, dict, dict]:
    """An X5 tube link: its tube by extension and input style, the output frame of
    :func:`~modarm.importers.hrdf.catalogue.link_output`."""
    e, d = el.extension, cat.LINK_EDGE_TO_CENTER
    tube = (
        transform((e / 2, 0.0, d), (0.0, math.pi / 2, 0.0))
        if el.input is cat.LinkEnd.RIGHT_ANGLE
        else transform((0.0, 0.0, e / 2))
    )
    shape = Geometry(GeometryKind.CYLINDER, tube, (0.016, max(e - 0.0254, 0.001)))
    xyz, rpy = cat.link_output(e, el.twist, el.input, el.output)
    conns, ins, outs = _connectors(el, "body", "body", transform(xyz, rpy))
    spec = ModuleSpec(
        name,
        ModuleKind.LINK,
        f"HEBI X5 tube link, extension {e:g} m, twist {el.twist:g} rad, "
        f"{el.input.value} input, {el.output.value} output",
        (_body(cat.link_inertial(e), shape),),
        (),
        conns,
        _COMMENT,
    )
    return spec, ins, outs


def _body_module(el: Body, name: str) -> tuple[ModuleSpec, dict, dict]:
    """A rigid body (one body, its output frame) or the custom end effector (a tool: the
    body, a fixed joint to the output frame and the tool-centre connector)."""
    out_pose = transform(el.output_xyz, el.output_rpy)
    if not el.end_effector:
        shape = Geometry(GeometryKind.SPHERE, transform(el.inertial.com), (0.01,))
        conns, ins, outs = _connectors(el, "body", "body", out_pose)
        spec = ModuleSpec(
            name, ModuleKind.LINK, "HEBI HRDF rigid body", (_body(el.inertial, shape),), (),
            conns, _COMMENT,
        )  # fmt: skip
        return spec, ins, outs
    shape = Geometry(GeometryKind.BOX, transform((0.0, 0.0, 0.0005)), (0.001, 0.001, 0.001))
    conns, ins, _ = _connectors(el, "body", "output", np.eye(4))
    tcp = ConnectorSpec(TOOL_CONNECTOR, "output", TOOL_CONNECTOR_TYPE, "", Gender.MALE, Role.OUTPUT)
    spec = ModuleSpec(
        name,
        ModuleKind.TOOL,
        "HEBI HRDF Custom end effector",
        (_body(el.inertial, shape), LinkSpec("output")),
        (JointSpec("output_joint", JointType.FIXED, "body", "output", out_pose),),
        (*conns, tcp),
        _COMMENT,
    )
    return spec, ins, {}
