"""Reading an HRDF kit: ``<robot>`` and its chain of elements, validated, as data.

:func:`read_kit` turns a file into a :class:`Kit` (no modarm modules yet; see
:mod:`modarm.importers.hrdf.parts`). It follows HRDF 1.x (HEBI's FORMAT.md) for the syntax
and HEBI's URDF generator (hebi_description) for the meaning, including two of the
generator's rules: a link directly followed by the end effector gets ``output="None"``,
and every rotation it derives from an HRDF rotation is rounded to 4 decimals per rpy angle.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree
from scipy.spatial.transform import Rotation

from modarm.errors import ModarmError
from modarm.importers.hrdf import catalogue as cat
from modarm.importers.hrdf.errors import (
    HrdfAttributeError,
    HrdfConnectionError,
    HrdfSyntaxError,
    HrdfValueError,
    HrdfVersionError,
    UnknownHrdfElementError,
    UnknownHrdfTypeError,
)
from modarm.importers.hrdf.values import parse_formula, parse_rotation, parse_translation
from modarm.util.xml_safe import parse_xml

VERSIONS = ("1.0.0", "1.1.0", "1.2.0", "1.3.0", "1.4.0", "1.5.0", "1.6.0")
"""HRDF versions read (FORMAT.md 1.6.0 lists these; a missing version means 1.0.0)."""

SUPPORTED_ELEMENTS = ("actuator", "link", "bracket", "rigid-body", "end-effector")
UNSUPPORTED_ELEMENTS = {
    "joint": "a massless HRDF joint has no HEBI hardware counterpart in hebi_description",
    "include": "included HRDF files are not read; paste the elements in",
    "output": "trees (<output> children) are not imported; write the chain without <output>",
}
_INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
_ATTRS = {
    "actuator": ("type", "tag"),
    "link": ("type", "extension", "twist", "input", "output", "tag"),
    "bracket": ("type", "tag"),
    "rigid-body": (
        "mass",
        "com_rot",
        "com_trans",
        "output_rot",
        "output_trans",
        *_INERTIA_KEYS,
        "tag",
    ),
    "end-effector": (
        "type",
        "mass",
        "com_rot",
        "com_trans",
        "output_rot",
        "output_trans",
        *_INERTIA_KEYS,
        "tag",
    ),
}
_ROBOT_ATTRS = ("version", "rot", "trans", "description")
_END_EFFECTOR_TYPES = ("Custom",)
_UNSUPPORTED_END_EFFECTORS = ("X5Parallel", "R8Parallel")


@dataclass(frozen=True)
class Actuator:
    """``<actuator type=...>``."""

    where: str
    type: cat.ActuatorType


@dataclass(frozen=True)
class Link:
    """``<link type="X5" extension= twist= input= output=>``: e [m], t [rad]."""

    where: str
    extension: float
    twist: float
    input: cat.LinkEnd
    output: cat.LinkEnd


@dataclass(frozen=True)
class Bracket:
    """``<bracket type=...>``."""

    where: str
    type: cat.BracketType


@dataclass(frozen=True)
class Body:
    """``<rigid-body>`` or ``<end-effector type="Custom">``: an inertial and an output frame
    (xyz [m], rpy [rad]) in the input frame."""

    where: str
    inertial: cat.Inertial
    output_xyz: tuple[float, float, float]
    output_rpy: tuple[float, float, float]
    end_effector: bool


Element = Actuator | Link | Bracket | Body


@dataclass(frozen=True)
class Kit:
    """An HRDF file read and checked.

    Attributes:
        name: the file stem.
        source: the file.
        version: the HRDF version.
        base_xyz, base_rpy: the ``<robot trans rot>`` base frame [m], [rad].
        elements: the chain, proximal first.
        description: ``<robot description>``.
    """

    name: str
    source: Path
    version: str
    base_xyz: tuple[float, float, float]
    base_rpy: tuple[float, float, float]
    elements: tuple[Element, ...]
    description: str = ""


def input_ports(el: Element) -> tuple[cat.Port, ...]:
    """The HRDF ports an element offers its parent (FORMAT.md, "Interface types")."""
    if isinstance(el, Actuator):
        return (cat.ACTUATOR_INPUT,)
    if isinstance(el, Link | Bracket):
        return (cat.PASSIVE_INPUT,)
    return cat.ANY_PORTS


def output_ports(el: Element) -> tuple[cat.Port, ...]:
    """The HRDF ports an element offers its child (none for an end effector)."""
    if isinstance(el, Actuator):
        return (cat.ACTUATOR_OUTPUT,)
    if isinstance(el, Link | Bracket):
        return (cat.PASSIVE_OUTPUT,)
    return () if el.end_effector else cat.ANY_PORTS


def urdf_rpy(rot: np.ndarray) -> tuple[float, float, float]:
    """URDF rpy [rad] of an HRDF rotation as HEBI's generator writes it: scipy's extrinsic
    ``as_euler('xyz')``, each angle rounded to :data:`~catalogue.ROTATION_DECIMALS`. At
    gimbal lock scipy (like the generator) sets the third angle to zero."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        angles = Rotation.from_matrix(rot).as_euler("xyz")
    return tuple(float(a) for a in np.round(angles, cat.ROTATION_DECIMALS))  # type: ignore[return-value]


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, cls: type, msg: str, where: str | None, allowed=None) -> ModarmError:
        return cls(msg, source=self.source, element=where, allowed=allowed)

    def check_attrs(self, el: etree._Element, allowed: tuple[str, ...], where: str) -> None:
        for key in el.attrib:
            if key not in allowed:
                raise self.fail(
                    HrdfAttributeError, f"attribute '{key}' is not supported", where, allowed
                )

    def formula(self, el: etree._Element, key: str, where: str, default: float | None = None):
        text = el.get(key)
        if text is None:
            if default is None:
                raise self.fail(HrdfAttributeError, f"needs attribute '{key}'", where)
            return default
        try:
            return parse_formula(text)
        except ValueError as err:
            raise self.fail(
                HrdfValueError,
                f"{key}='{text}' is not a number ({err})",
                where,
                ("a number or formula of numbers, pi, ( ) + - * /",),
            ) from err

    def translation(self, el: etree._Element, key: str, where: str) -> tuple[float, float, float]:
        text = el.get(key)
        if text is None:
            return (0.0, 0.0, 0.0)
        try:
            return tuple(float(v) for v in parse_translation(text))  # type: ignore[return-value]
        except ValueError as err:
            raise self.fail(
                HrdfValueError, f"{key}='{text}' ({err})", where, ("3 numbers x y z [m]",)
            ) from err

    def rotation(self, el: etree._Element, key: str, where: str) -> tuple[float, float, float]:
        text = el.get(key)
        if text is None:
            return (0.0, 0.0, 0.0)
        try:
            return urdf_rpy(parse_rotation(text))
        except ValueError as err:
            raise self.fail(
                HrdfValueError,
                f"{key}='{text}' ({err})",
                where,
                ("9 numbers (row major)", "a product such as Rx(pi/2)*Rz(0.1)"),
            ) from err

    def choice(self, el, key: str, options: dict, where: str, cls: type, default=None):
        text = el.get(key, default)
        if text is None:
            raise self.fail(HrdfAttributeError, f"needs attribute '{key}'", where, list(options))
        by_fold = {k.casefold(): v for k, v in options.items()}
        if text.casefold() not in by_fold:
            raise self.fail(cls, f"{key} '{text}' is not supported", where, list(options))
        return by_fold[text.casefold()]

    def element(self, el: etree._Element, index: int) -> Element:
        tag = el.tag
        where = f"<{tag}> #{index} (line {el.sourceline})"
        if tag in UNSUPPORTED_ELEMENTS:
            raise self.fail(
                UnknownHrdfElementError,
                f"not supported: {UNSUPPORTED_ELEMENTS[tag]}",
                where,
                SUPPORTED_ELEMENTS,
            )
        if tag not in SUPPORTED_ELEMENTS:
            raise self.fail(UnknownHrdfElementError, "unknown element", where, SUPPORTED_ELEMENTS)
        for child in el:
            ctag = child.tag if isinstance(child.tag, str) else "?"
            msg = UNSUPPORTED_ELEMENTS.get(ctag, f"<{tag}> cannot contain <{ctag}>")
            raise self.fail(UnknownHrdfElementError, msg, where)
        self.check_attrs(el, _ATTRS[tag], where)
        if tag == "actuator":
            return Actuator(
                where, self.choice(el, "type", cat.ACTUATORS, where, UnknownHrdfTypeError)
            )
        if tag == "bracket":
            return Bracket(
                where, self.choice(el, "type", cat.BRACKETS, where, UnknownHrdfTypeError)
            )
        if tag == "link":
            self.choice(el, "type", {t: t for t in cat.LINK_TYPES}, where, UnknownHrdfTypeError)
            ends = {e.value: e for e in (cat.LinkEnd.RIGHT_ANGLE, cat.LinkEnd.INLINE)}
            return Link(
                where,
                extension=self.formula(el, "extension", where),
                twist=self.formula(el, "twist", where),
                input=self.choice(el, "input", ends, where, HrdfValueError, "RightAngle"),
                output=self.choice(el, "output", ends, where, HrdfValueError, "RightAngle"),
            )
        return self.body(el, where, end_effector=(tag == "end-effector"))

    def body(self, el: etree._Element, where: str, *, end_effector: bool) -> Body:
        com = self.translation(el, "com_trans", where)
        if end_effector:
            kind = el.get("type", "Custom")
            if kind.casefold() not in [t.casefold() for t in _END_EFFECTOR_TYPES]:
                why = (
                    "parallel grippers (their mimic finger joints) are not imported"
                    if kind.casefold() in [t.casefold() for t in _UNSUPPORTED_END_EFFECTORS]
                    else "unknown end-effector type"
                )
                raise self.fail(
                    UnknownHrdfTypeError, f"type '{kind}': {why}", where, _END_EFFECTOR_TYPES
                )
            mass = self.formula(el, "mass", where, cat.END_EFFECTOR_MASS)
            diag = cat.end_effector_inertia(mass, com)
            defaults = (diag, diag, diag, 0.0, 0.0, 0.0)
        else:
            mass = self.formula(el, "mass", where)
            mass = cat.RIGID_BODY_ZERO_MASS if mass == 0.0 else mass
            defaults = cat.RIGID_BODY_INERTIA
        if mass <= 0.0:
            raise self.fail(HrdfValueError, f"mass {mass:g} kg must be > 0", where)
        inertia = tuple(
            self.formula(el, k, where, d) for k, d in zip(_INERTIA_KEYS, defaults, strict=True)
        )
        return Body(
            where,
            cat.Inertial(mass, com, inertia, self.rotation(el, "com_rot", where)),  # type: ignore[arg-type]
            self.translation(el, "output_trans", where),
            self.rotation(el, "output_rot", where),
            end_effector,
        )


def read_kit(path: str | Path) -> Kit:
    """Read and check an HRDF file (see the module docstring).

    Raises:
        HrdfError subclasses naming the file, the element and what is allowed.
    """
    path = Path(path)
    source = str(path)
    reader = _Reader(source)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise HrdfSyntaxError(f"cannot read: {err.strerror}", source=source) from err
    try:
        root = parse_xml(data, source=source)
    except ModarmError as err:
        raise HrdfSyntaxError(str(err).removeprefix(f"{source}: "), source=source) from err
    if root.tag != "robot":
        raise HrdfSyntaxError(f"root element is <{root.tag}>, expected <robot>", source=source)
    reader.check_attrs(root, _ROBOT_ATTRS, "<robot>")
    version = root.get("version", "1.0.0").strip()
    if version not in VERSIONS:
        raise HrdfVersionError(
            f"HRDF version '{version}' is not supported",
            source=source,
            element="<robot>",
            allowed=VERSIONS,
        )
    elements: list[Element] = []
    for index, el in enumerate((e for e in root if isinstance(e.tag, str)), start=1):
        elements.append(reader.element(el, index))
    if not elements:
        raise HrdfSyntaxError("<robot> has no elements", source=source)
    for k, el in enumerate(elements):
        if isinstance(el, Body) and el.end_effector and k != len(elements) - 1:
            raise HrdfConnectionError(
                "an end effector has no output: it must be the last element",
                source=source,
                element=el.where,
            )
        if isinstance(el, Link) and k + 1 < len(elements):
            nxt = elements[k + 1]
            if isinstance(nxt, Body) and nxt.end_effector:
                elements[k] = Link(el.where, el.extension, el.twist, el.input, cat.LinkEnd.NONE)
    for parent, child in zip(elements[:-1], elements[1:], strict=True):
        outs, ins = output_ports(parent), input_ports(child)
        if not any(o.mates(i) for o in outs for i in ins):
            raise HrdfConnectionError(
                f"its input ({', '.join(p.label for p in ins)}) cannot mate the output of "
                f"{parent.where} ({', '.join(p.label for p in outs)})",
                source=source,
                element=child.where,
            )
    return Kit(
        name=path.stem,
        source=path,
        version=version,
        base_xyz=reader.translation(root, "trans", "<robot>"),
        base_rpy=reader.rotation(root, "rot", "<robot>"),
        elements=tuple(elements),
        description=root.get("description", ""),
    )
