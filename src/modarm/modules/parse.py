"""Parsing one module file.

A module file ``modules/<name>.urdf`` is an ordinary URDF ``<robot>`` (links with
inertials, visual and collision geometry; joints) plus modarm elements that
other URDF parsers ignore and that modarm strips when it composes a robot:

``<module kind="joint|link|tool|adapter" description="..."/>``
    what the module is (:class:`~modarm.modules.module.ModuleKind`).
``<connector name= link= type= size= gender= role= twists=><origin xyz= rpy=/></connector>``
    a mating interface: a frame on ``link`` whose z axis is the outward normal
    of the mating face. ``type`` and ``size`` must be equal for two connectors
    to mate, genders must mate (:meth:`~modarm.modules.connector.Gender.mates`), ``twists``
    lists the discrete mounting angles about the connector axis [deg], ``role`` says
    whether it can face the parent (``input``), a child (``output``) or either
    (``both``, allowed on the module's root link only).
``<actuator joint= rotor_inertia=/>``
    reflected rotor inertia [kg.m^2] added to M's diagonal (Pinocchio
    ``model.armature``). Viscous and Coulomb friction use the standard URDF
    ``<dynamics damping= friction=/>`` tag.
``<massless link=/>``
    declares a link with visual or collision geometry massless on purpose (its mass
    lumped into another link). A link with geometry and no ``<inertial>`` must be
    declared so (:class:`~modarm.errors.MissingInertialError`), and a joint or link module
    needs some mass unless every link is declared massless
    (:class:`~modarm.errors.ZeroMassModuleError`): a forgotten ``<inertial>`` is an error,
    not a silently massless body.

Compatibility is decided by these data alone (:func:`~modarm.modules.connector.check_mate`).
"""

from __future__ import annotations

import copy
import enum
from pathlib import Path
from types import MappingProxyType

import numpy as np
from lxml import etree

from modarm.errors import (
    MeshPathError,
    MissingInertialError,
    MissingMeshError,
    ModuleFormatError,
    NonPhysicalInertiaError,
    ZeroMassModuleError,
)
from modarm.modules.connector import Connector, Gender, Role
from modarm.modules.module import ACTUATED_TYPES, ModuleDef, ModuleKind
from modarm.util.xml_safe import parse_xml_file

MODARM_TAGS = ("module", "connector", "actuator", "massless")


def _floats(text: str | None, n: int, what: str, *, source: str, line: int | None) -> tuple:
    if text is None:
        return (0.0,) * n
    try:
        vals = tuple(float(v) for v in text.split())
    except ValueError as err:
        raise ModuleFormatError(
            f"{what}: '{text}' is not {n} numbers", source=source, line=line
        ) from err
    if len(vals) != n or not all(np.isfinite(vals)):
        raise ModuleFormatError(
            f"{what}: '{text}' is not {n} finite numbers", source=source, line=line
        )
    return vals


def _float(el: etree._Element, attr: str, *, source: str, default: float | None = None) -> float:
    text = el.get(attr)
    if text is None:
        if default is None:
            raise ModuleFormatError(
                f"<{el.tag}> needs attribute '{attr}'", source=source, line=el.sourceline
            )
        return default
    try:
        val = float(text)
    except ValueError as err:
        raise ModuleFormatError(
            f"<{el.tag} {attr}='{text}'> is not a number", source=source, line=el.sourceline
        ) from err
    if not np.isfinite(val):
        raise ModuleFormatError(
            f"<{el.tag} {attr}='{text}'> is not finite", source=source, line=el.sourceline
        )
    return val


def _enum(
    cls: type[enum.Enum], el: etree._Element, attr: str, *, source: str, default: str | None = None
) -> enum.Enum:
    text = el.get(attr, default)
    valid = [m.value for m in cls]
    try:
        return cls(text)
    except ValueError as err:
        raise ModuleFormatError(
            f"<{el.tag} {attr}='{text}'>: valid values are {', '.join(valid)}",
            source=source,
            line=el.sourceline,
        ) from err


def check_inertial(inertial: etree._Element, *, module: str, link: str, source: str) -> float:
    """Validate a URDF ``<inertial>``: mass > 0, inertia PD and obeying the triangle inequality.

    Returns:
        the mass [kg].
    """
    mass_el = inertial.find("mass")
    inertia_el = inertial.find("inertia")
    if mass_el is None or inertia_el is None:
        raise ModuleFormatError(
            f"link '{link}': <inertial> needs <mass> and <inertia>",
            source=source,
            line=inertial.sourceline,
        )
    mass = _float(mass_el, "value", source=source)
    if mass <= 0.0:
        raise NonPhysicalInertiaError(
            f"mass {mass:g} kg must be > 0", module=module, link=link, source=source
        )
    vals = {
        k: _float(inertia_el, k, source=source, default=0.0)
        for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    }
    inertia = np.array(
        [
            [vals["ixx"], vals["ixy"], vals["ixz"]],
            [vals["ixy"], vals["iyy"], vals["iyz"]],
            [vals["ixz"], vals["iyz"], vals["izz"]],
        ]
    )
    principal = np.linalg.eigvalsh(inertia)
    if principal[0] <= 0.0:
        raise NonPhysicalInertiaError(
            f"inertia tensor is not positive definite (principal moments {principal.round(9)})",
            module=module,
            link=link,
            source=source,
        )
    a, b, c = principal
    tol = 1e-9 * (a + b + c)
    if a + b < c - tol:
        raise NonPhysicalInertiaError(
            f"principal moments {principal.round(9)} violate the triangle inequality "
            "(each must be <= the sum of the other two)",
            module=module,
            link=link,
            source=source,
        )
    return mass


def _check_meshes(robot: etree._Element, *, module: str, set_dir: Path, source: str) -> None:
    """Every mesh is a relative path inside the module's set folder and exists."""
    folder = set_dir.resolve()
    for mesh in robot.iter("mesh"):
        fname = mesh.get("filename", "")
        bad = not fname or "://" in fname or fname.startswith("/") or "\\" in fname
        target = folder / fname
        if not bad:
            target = target.resolve()
            bad = folder not in target.parents
        if bad:
            raise MeshPathError(fname, module=module, library=str(set_dir), source=source)
        if not target.is_file():
            raise MissingMeshError(
                fname, module=module, folder=str(set_dir), source=source, line=mesh.sourceline
            )


def parse_module(path: Path, *, library: Path | None = None) -> ModuleDef:
    """Parse and validate one module file.

    Mesh filenames are relative to the module's *set folder*, the folder holding
    the module file, and must stay inside it (``library`` is accepted for
    compatibility and not used: a module set is self-contained).

    Raises:
        ModuleFormatError (naming the module, the file and the line), NonPhysicalInertiaError,
        MeshPathError, MissingMeshError, MissingInertialError, ZeroMassModuleError.
    """
    del library
    path = Path(path)
    try:
        return _parse(path)
    except ModuleFormatError as err:
        if err.module is not None:
            raise
        raise ModuleFormatError(
            err.detail, source=err.source, line=err.line, module=path.stem
        ) from err


def _check_mass(
    robot: etree._Element, links: list[str], name: str, kind: ModuleKind, source: str
) -> None:
    """Every link with geometry has an ``<inertial>`` or is declared ``<massless>``, and a
    joint or link module has some mass unless every link is declared massless (an adapter
    or a tool may be a bare frame: a base plate, a tool-centre point)."""
    declared: set[str] = set()
    for el in robot.findall("massless"):
        lk = el.get("link")
        if lk not in links:
            raise ModuleFormatError(
                f"<massless link='{lk}'>: unknown link; links: {', '.join(links)}",
                source=source,
                line=el.sourceline,
            )
        declared.add(lk)
    with_mass = []
    for link in robot.findall("link"):
        lk = link.get("name")
        if link.find("inertial") is not None:
            if lk in declared:
                raise ModuleFormatError(
                    f"link '{lk}' has an <inertial> and is declared <massless>; keep one",
                    source=source,
                    line=link.sourceline,
                )
            with_mass.append(lk)
            continue
        geometry = link.find("visual") is not None or link.find("collision") is not None
        if geometry and lk not in declared:
            raise MissingInertialError(module=name, link=lk, source=source, line=link.sourceline)
    moving_kinds = (ModuleKind.JOINT, ModuleKind.LINK)
    if not with_mass and kind in moving_kinds and declared != set(links):
        raise ZeroMassModuleError(module=name, links=links, source=source)


def _parse(path: Path) -> ModuleDef:
    source = str(path)
    robot = parse_xml_file(path)
    name, meta, kind = _read_header(robot, path, source)
    links, mass = _read_links(robot, name, source)
    _check_mass(robot, links, name, kind, source)
    root, actuated = _read_joints(robot, links, source)
    _check_meshes(robot, module=name, set_dir=path.parent, source=source)
    rotor = _read_rotor(robot, actuated, name, source)
    connectors: dict[str, Connector] = {}
    for el in robot.findall("connector"):
        cname = el.get("name")
        if not cname or cname in connectors:
            raise ModuleFormatError(
                f"connector needs a unique name (got '{cname}')", source=source, line=el.sourceline
            )
        connectors[cname] = _read_connector(el, cname, links, root, source)
    if not any(c.is_input for c in connectors.values()):
        raise ModuleFormatError("module declares no input connector", source=source)

    stripped = copy.deepcopy(robot)
    for tag in MODARM_TAGS:
        for el in stripped.findall(tag):
            stripped.remove(el)
    return ModuleDef(
        name=name,
        kind=kind,
        description=meta.get("description", ""),
        source=path,
        element=stripped,
        root_link=root,
        links=tuple(links),
        actuated_joints=tuple(actuated),
        mass=mass,
        rotor_inertia=MappingProxyType(rotor),
        connectors=MappingProxyType(connectors),
    )


def _read_header(
    robot: etree._Element, path: Path, source: str
) -> tuple[str, etree._Element, ModuleKind]:
    """The module's name (the file stem), its ``<module>`` element and kind.

    Raises:
        ModuleFormatError: the root is not ``<robot>``, its name is not the file stem, or
            ``<module kind=...>`` is missing or not a :class:`ModuleKind`.
    """
    if robot.tag != "robot":
        raise ModuleFormatError(
            f"root element is <{robot.tag}>, expected <robot>", source=source, line=robot.sourceline
        )
    name = robot.get("name")
    if name != path.stem:
        raise ModuleFormatError(
            f"<robot name='{name}'> must equal the file stem '{path.stem}'",
            source=source,
            line=robot.sourceline,
        )
    meta = robot.find("module")
    if meta is None:
        raise ModuleFormatError("missing <module kind=...> element", source=source)
    return name, meta, _enum(ModuleKind, meta, "kind", source=source)


def _read_links(robot: etree._Element, name: str, source: str) -> tuple[list[str], float]:
    """The link names, in file order, and the module's mass [kg] (inertials checked).

    Raises:
        ModuleFormatError: a link without a name, twice, or none; NonPhysicalInertiaError.
    """
    links: list[str] = []
    mass = 0.0
    for link in robot.findall("link"):
        lname = link.get("name")
        if not lname:
            raise ModuleFormatError("<link> without a name", source=source, line=link.sourceline)
        if lname in links:
            raise ModuleFormatError(
                f"duplicate link '{lname}'", source=source, line=link.sourceline
            )
        links.append(lname)
        inertial = link.find("inertial")
        if inertial is not None:
            mass += check_inertial(inertial, module=name, link=lname, source=source)
    if not links:
        raise ModuleFormatError("module has no <link>", source=source)
    return links, mass


def _read_joints(robot: etree._Element, links: list[str], source: str) -> tuple[str, list[str]]:
    """The root link and the actuated joints, in file order: the joints join ``links``
    into one tree.

    Raises:
        ModuleFormatError: a joint incomplete, twice, of an unsupported type, on an unknown
            link, a second parent of a link, an actuated joint malformed, not one root.
    """
    children: set[str] = set()
    joints: list[str] = []
    actuated: list[str] = []
    for joint in robot.findall("joint"):
        jname = joint.get("name")
        jtype = joint.get("type")
        parent = joint.find("parent")
        child = joint.find("child")
        if not jname or parent is None or child is None:
            raise ModuleFormatError(
                "<joint> needs a name, <parent link> and <child link>",
                source=source,
                line=joint.sourceline,
            )
        if jname in joints:
            raise ModuleFormatError(
                f"duplicate joint '{jname}'", source=source, line=joint.sourceline
            )
        joints.append(jname)
        valid_types = (*ACTUATED_TYPES, "fixed")
        if jtype not in valid_types:
            raise ModuleFormatError(
                f"joint '{jname}': type '{jtype}' not supported; valid: {', '.join(valid_types)}",
                source=source,
                line=joint.sourceline,
            )
        for end in (parent, child):
            if end.get("link") not in links:
                raise ModuleFormatError(
                    f"joint '{jname}': unknown link '{end.get('link')}'; links: {', '.join(links)}",
                    source=source,
                    line=end.sourceline,
                )
        if child.get("link") in children:
            raise ModuleFormatError(
                f"link '{child.get('link')}' has two parent joints",
                source=source,
                line=joint.sourceline,
            )
        children.add(child.get("link"))
        if jtype in ACTUATED_TYPES:
            actuated.append(jname)
            _check_actuated(joint, jname, jtype, source)
    roots = [lk for lk in links if lk not in children]
    if len(roots) != 1:
        raise ModuleFormatError(
            f"module must be a tree with one root link; roots: {roots}", source=source
        )
    return roots[0], actuated


def _check_actuated(joint: etree._Element, jname: str, jtype: str, source: str) -> None:
    """An actuated joint has a non-zero axis and, unless continuous, a ``<limit>`` with
    lower < upper.

    Raises:
        ModuleFormatError: it has not.
    """
    axis = joint.find("axis")
    xyz = _floats(
        axis.get("xyz") if axis is not None else "1 0 0",
        3,
        "axis",
        source=source,
        line=joint.sourceline,
    )
    if np.linalg.norm(xyz) < 1e-9:
        raise ModuleFormatError(f"joint '{jname}': zero axis", source=source, line=joint.sourceline)
    if jtype == "continuous":
        return
    lim = joint.find("limit")
    if lim is None:
        raise ModuleFormatError(
            f"joint '{jname}' ({jtype}) needs <limit>", source=source, line=joint.sourceline
        )
    lo = _float(lim, "lower", source=source)
    hi = _float(lim, "upper", source=source)
    if not lo < hi:
        raise ModuleFormatError(
            f"joint '{jname}': lower {lo} >= upper {hi}", source=source, line=lim.sourceline
        )


def _read_rotor(
    robot: etree._Element, actuated: list[str], name: str, source: str
) -> dict[str, float]:
    """The reflected rotor inertia [kg.m^2] of each ``<actuator>``, by actuated joint.

    Raises:
        ModuleFormatError: an actuator on a joint that is not actuated;
        NonPhysicalInertiaError: a negative inertia.
    """
    rotor: dict[str, float] = {}
    for act in robot.findall("actuator"):
        jn = act.get("joint")
        if jn not in actuated:
            raise ModuleFormatError(
                f"<actuator joint='{jn}'>: not an actuated joint; valid: "
                + (", ".join(actuated) or "none, the module has no actuated joint"),
                source=source,
                line=act.sourceline,
            )
        val = _float(act, "rotor_inertia", source=source, default=0.0)
        if val < 0:
            raise NonPhysicalInertiaError(
                f"rotor inertia {val:g} < 0", module=name, link=jn, source=source
            )
        rotor[jn] = val
    return rotor


def _read_connector(
    el: etree._Element, cname: str, links: list[str], root: str, source: str
) -> Connector:
    """The :class:`Connector` ``cname`` of element ``el`` (an input one on the root link).

    Raises:
        ModuleFormatError: an unknown link, no type or size, a bad role, gender, twist or
            origin, an input connector off the root link.
    """
    clink = el.get("link")
    if clink not in links:
        raise ModuleFormatError(
            f"connector '{cname}': unknown link '{clink}'; links: {', '.join(links)}",
            source=source,
            line=el.sourceline,
        )
    if not el.get("type") or el.get("size") is None:
        raise ModuleFormatError(
            f"connector '{cname}' needs 'type' and 'size' (size may be empty: no size)",
            source=source,
            line=el.sourceline,
        )
    role = _enum(Role, el, "role", source=source)
    if role in (Role.INPUT, Role.BOTH) and clink != root:
        raise ModuleFormatError(
            f"connector '{cname}' ({role.value}) must be on the root link '{root}'",
            source=source,
            line=el.sourceline,
        )
    twists = _floats(
        el.get("twists", "0"),
        len(el.get("twists", "0").split()),
        "twists",
        source=source,
        line=el.sourceline,
    )
    origin = el.find("origin")
    xyz, rpy = (
        _floats(
            origin.get(attr) if origin is not None else None,
            3,
            f"origin {attr}",
            source=source,
            line=el.sourceline,
        )
        for attr in ("xyz", "rpy")
    )
    return Connector(
        name=cname,
        link=clink,
        type=el.get("type"),
        size=el.get("size"),
        gender=_enum(Gender, el, "gender", source=source),
        role=role,
        twists_deg=tuple(twists),
        xyz=xyz,
        rpy=rpy,
        on_root=(clink == root),
    )
