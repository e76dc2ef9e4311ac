"""URDF joint types and the plant: continuous joints as unlimited revolute joints.

The plant needs nq == nv (one coordinate per degree of freedom). Pinocchio models a
URDF ``continuous`` joint as a unit-circle joint (nq = 2, nv = 1), so before the
model is built every continuous joint is rewritten as a ``revolute`` joint with the
same axis, effort and velocity limits, and its position limits are then set to
-inf / +inf (a revolute joint without limits: the same dynamics, one angle [rad]).
``floating`` and ``planar`` joints (nq = 7 / 4 != nv) are refused with
:class:`~modarm.errors.UnsupportedJointError` naming the joint and the file.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from lxml import etree

from modarm.errors import UnsupportedJointError
from modarm.util.xml_safe import parse_xml

SUPPORTED_TYPES = ("continuous", "fixed", "prismatic", "revolute")
"""URDF joint types a modarm plant can hold (continuous as an unlimited revolute)."""

_PLACEHOLDER = "1"
"""|limit| written for a rewritten continuous joint before Pinocchio reads it [rad]."""


@dataclass(frozen=True)
class NormalisedUrdf:
    """URDF text the plant can take, and the joints that were continuous.

    Attributes:
        text: the URDF with every continuous joint rewritten as revolute.
        unlimited: names of the rewritten joints (their position limits become +-inf).
    """

    text: str
    unlimited: tuple[str, ...]


def normalise_joints(
    urdf_text: str, *, source: str | None = None, module: str | None = None
) -> NormalisedUrdf:
    """Check the joint types of ``urdf_text`` and rewrite continuous joints (module docstring).

    Raises:
        UnsupportedJointError: a floating, planar or unknown joint type.
        ModuleFormatError: malformed XML.
    """
    root = parse_xml(urdf_text.encode(), source=source or "urdf")
    unlimited = []
    for joint in root.iter("joint"):
        jtype = joint.get("type")
        if jtype is None or joint.getparent() is not root:
            continue  # e.g. <transmission><joint name=.../>, not a kinematic joint
        if jtype not in SUPPORTED_TYPES:
            raise UnsupportedJointError(
                joint.get("name", "?"), jtype, SUPPORTED_TYPES, module=module, source=source
            )
        if jtype == "continuous":
            joint.set("type", "revolute")
            lim = joint.find("limit")
            if lim is None:
                lim = etree.SubElement(joint, "limit", effort="0", velocity="0")
            lim.set("lower", f"-{_PLACEHOLDER}")
            lim.set("upper", _PLACEHOLDER)
            unlimited.append(joint.get("name"))
    if not unlimited:
        return NormalisedUrdf(urdf_text, ())
    return NormalisedUrdf(etree.tostring(root, encoding="unicode"), tuple(unlimited))


def unlimit(model: pin.Model, joints: tuple[str, ...]) -> None:
    """Set the position limits of ``joints`` to -inf / +inf (in place); a missing effort or
    velocity limit (0 from the rewrite) becomes +inf as for Pinocchio's continuous joints."""
    lower = np.array(model.lowerPositionLimit)
    upper = np.array(model.upperPositionLimit)
    effort = np.array(model.effortLimit)
    velocity = np.array(model.velocityLimit)
    for name in joints:
        if not model.existJointName(name):
            continue
        j = model.joints[model.getJointId(name)]
        lower[j.idx_q], upper[j.idx_q] = -np.inf, np.inf
        if effort[j.idx_v] == 0.0:
            effort[j.idx_v] = np.inf
        if velocity[j.idx_v] == 0.0:
            velocity[j.idx_v] = np.inf
    model.lowerPositionLimit = lower
    model.upperPositionLimit = upper
    model.effortLimit = effort
    model.velocityLimit = velocity


def build_model(urdf_text: str, *, source: str | None = None) -> tuple[pin.Model, NormalisedUrdf]:
    """A Pinocchio model with nq == nv from any fixed-base URDF text (see the module docstring).

    Raises:
        UnsupportedJointError, ModuleFormatError: see :func:`normalise_joints`; a URDF
            Pinocchio cannot read raises ModuleFormatError naming ``source``.
    """
    from modarm.errors import ModuleFormatError

    norm = normalise_joints(urdf_text, source=source)
    try:
        model = pin.buildModelFromXML(norm.text)
    except (RuntimeError, ValueError) as err:
        raise ModuleFormatError(f"Pinocchio cannot load the URDF: {err}", source=source) from err
    unlimit(model, norm.unlimited)
    return model, norm
