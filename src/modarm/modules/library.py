"""The module library: URDF snippets with declared connectors.

A module file ``modules/<name>.urdf`` is an ordinary URDF ``<robot>`` (links with
inertials, visual and collision geometry; joints) plus modarm elements that
other URDF parsers ignore and that modarm strips when it composes a robot:

``<module kind="joint|link|tool|adapter" description="..."/>``
    what the module is (:class:`ModuleKind`).
``<connector name= link= type= size= gender= role= twists=><origin xyz= rpy=/></connector>``
    a mating interface: a frame on ``link`` whose z axis is the outward normal
    of the mating face. ``type`` and ``size`` must be equal for two connectors
    to mate, genders must mate (:meth:`Gender.mates`), ``twists`` lists the
    discrete mounting angles about the connector axis [deg], ``role`` says
    whether it can face the parent (``input``), a child (``output``) or either
    (``both``, allowed on the module's root link only).
``<actuator joint= rotor_inertia=/>``
    reflected rotor inertia [kg.m^2] added to M's diagonal (Pinocchio
    ``model.armature``). Viscous and Coulomb friction use the standard URDF
    ``<dynamics damping= friction=/>`` tag.

Compatibility is decided by these data alone (:func:`check_mate`).
"""

from __future__ import annotations

import copy
import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np
from lxml import etree

from modarm.errors import (
    ConnectorMismatchError,
    DuplicateModuleError,
    MeshPathError,
    MissingMeshError,
    ModuleFormatError,
    NonPhysicalInertiaError,
    TwistNotAllowedError,
    UnknownModuleError,
)
from modarm.util import paths
from modarm.util.geometry import transform
from modarm.util.xml_safe import parse_xml_file

MODARM_TAGS = ("module", "connector", "actuator")
ACTUATED_TYPES = ("revolute", "continuous", "prismatic")
_TWIST_TOL_DEG = 1e-6


class Gender(enum.Enum):
    """Connector gender. MALE mates FEMALE; NEUTRAL (hermaphroditic: CoBRA "h") mates NEUTRAL."""

    MALE = "male"
    FEMALE = "female"
    NEUTRAL = "neutral"

    def mates(self, other: Gender) -> bool:
        """True if a connector of this gender can mate one of ``other``."""
        if self is Gender.NEUTRAL or other is Gender.NEUTRAL:
            return self is other
        return self is not other


class Role(enum.Enum):
    """Which side of the chain a connector can face."""

    INPUT = "input"
    OUTPUT = "output"
    BOTH = "both"


class ModuleKind(enum.Enum):
    """What a module is."""

    JOINT = "joint"
    LINK = "link"
    TOOL = "tool"
    ADAPTER = "adapter"


@dataclass(frozen=True)
class Connector:
    """A mating interface of a module.

    Attributes:
        name: connector name, unique in its module.
        link: module link carrying the connector frame.
        type: interface family (must be equal to mate).
        size: interface size (must be equal to mate).
        gender: see :class:`Gender`.
        role: see :class:`Role`.
        twists_deg: allowed mounting angles about the connector z axis [deg].
        xyz: frame origin in the link frame [m], shape (3,).
        rpy: frame orientation in the link frame (URDF rpy) [rad], shape (3,).
        on_root: True if ``link`` is the module's root link.
    """

    name: str
    link: str
    type: str
    size: str
    gender: Gender
    role: Role
    twists_deg: tuple[float, ...]
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    on_root: bool = False

    @property
    def is_input(self) -> bool:
        """True if the connector can face the parent (it is then on the root link)."""
        return self.role in (Role.INPUT, Role.BOTH)

    @property
    def is_output(self) -> bool:
        """True if the connector can carry a child module."""
        return self.role in (Role.OUTPUT, Role.BOTH)

    @property
    def placement(self) -> np.ndarray:
        """Connector frame in its link frame, (4, 4)."""
        return transform(self.xyz, self.rpy)

    def describe(self) -> str:
        """One-line summary, e.g. ``output: flange/M male, out, twists 0/90/180/270``."""
        tw = "/".join(f"{t:g}" for t in self.twists_deg)
        return f"{self.name}: {self.type}/{self.size} {self.gender.value} {self.role.value} [{tw}]"


@dataclass(frozen=True)
class ModuleDef:
    """One module of the library, parsed and validated.

    Attributes:
        name: module name (the file stem and the ``<robot name>``).
        kind: see :class:`ModuleKind`.
        description: one line of text.
        source: the module file.
        element: the module's parsed ``<robot>`` with modarm elements removed (read-only:
            the assembly copies its links and joints; :attr:`urdf` is its text).
        root_link: the link that mates to the parent.
        links: link names in file order.
        actuated_joints: names of revolute/continuous/prismatic joints.
        mass: total mass [kg].
        rotor_inertia: reflected rotor inertia per actuated joint [kg.m^2].
        connectors: connectors by name.
    """

    name: str
    kind: ModuleKind
    description: str
    source: Path
    element: etree._Element = field(compare=False, repr=False)
    root_link: str
    links: tuple[str, ...]
    actuated_joints: tuple[str, ...]
    mass: float
    rotor_inertia: Mapping[str, float] = field(default_factory=dict)
    connectors: Mapping[str, Connector] = field(default_factory=dict)

    @property
    def dof(self) -> int:
        """Number of actuated joints."""
        return len(self.actuated_joints)

    @property
    def urdf(self) -> str:
        """The module's URDF text with modarm elements removed."""
        return etree.tostring(self.element, encoding="unicode")

    def inputs(self) -> list[Connector]:
        """Connectors that can face the parent."""
        return [c for c in self.connectors.values() if c.is_input]

    def outputs(self) -> list[Connector]:
        """Connectors that can carry a child."""
        return [c for c in self.connectors.values() if c.is_output]


def mate_problems(a: Connector, b: Connector) -> list[str]:
    """Why ``a`` cannot mate ``b`` (empty if it can): type and size must be equal and the
    genders mate. Works on any objects with ``type``, ``size`` and ``gender``."""
    problems = []
    if a.type != b.type:
        problems.append(f"type '{a.type}' != '{b.type}'")
    if a.size != b.size:
        problems.append(f"size '{a.size}' != '{b.size}'")
    if not a.gender.mates(b.gender):
        problems.append(f"gender {a.gender.value} cannot mate {b.gender.value}")
    return problems


def check_mate(
    parent: Connector,
    child: Connector,
    twist_deg: float,
    *,
    parent_label: str,
    child_label: str,
    source: str | None = None,
) -> None:
    """Check that ``child`` can mate ``parent`` at ``twist_deg``.

    The allowed twists are those both connectors declare.

    Raises:
        ConnectorMismatchError: type, size or gender do not match.
        TwistNotAllowedError: ``twist_deg`` is not a common allowed twist.
    """
    problems = mate_problems(child, parent)
    if problems:
        raise ConnectorMismatchError(
            "; ".join(problems) + f" (parent {parent.describe()}; child {child.describe()})",
            parent=parent_label,
            child=child_label,
            source=source,
        )
    allowed = common_twists(parent, child)
    if not any(abs(_wrap_deg(twist_deg - a)) < _TWIST_TOL_DEG for a in allowed):
        raise TwistNotAllowedError(
            twist_deg,
            allowed,
            instance=child_label.split(".")[0],
            connector=child.name,
            source=source,
        )


def common_twists(a: Connector, b: Connector) -> tuple[float, ...]:
    """Twists [deg] allowed by both connectors."""
    return tuple(
        t for t in a.twists_deg if any(abs(_wrap_deg(t - u)) < _TWIST_TOL_DEG for u in b.twists_deg)
    )


def _wrap_deg(x: float) -> float:
    return (x + 180.0) % 360.0 - 180.0


# --- parsing ---------------------------------------------------------------------------------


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
            raise MissingMeshError(fname, module=module, folder=str(set_dir), source=source)


def parse_module(path: Path, *, library: Path | None = None) -> ModuleDef:
    """Parse and validate one module file.

    Mesh filenames are relative to the module's *set folder*, the folder holding
    the module file, and must stay inside it (``library`` is accepted for
    compatibility and not used: a module set is self-contained).

    Raises:
        ModuleFormatError, NonPhysicalInertiaError, MeshPathError, MissingMeshError.
    """
    del library
    path = Path(path)
    source = str(path)
    robot = parse_xml_file(path)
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
    kind = _enum(ModuleKind, meta, "kind", source=source)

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
            axis = joint.find("axis")
            xyz = _floats(
                axis.get("xyz") if axis is not None else "1 0 0",
                3,
                "axis",
                source=source,
                line=joint.sourceline,
            )
            if np.linalg.norm(xyz) < 1e-9:
                raise ModuleFormatError(
                    f"joint '{jname}': zero axis", source=source, line=joint.sourceline
                )
            if jtype != "continuous":
                lim = joint.find("limit")
                if lim is None:
                    raise ModuleFormatError(
                        f"joint '{jname}' ({jtype}) needs <limit>",
                        source=source,
                        line=joint.sourceline,
                    )
                lo = _float(lim, "lower", source=source)
                hi = _float(lim, "upper", source=source)
                if not lo < hi:
                    raise ModuleFormatError(
                        f"joint '{jname}': lower {lo} >= upper {hi}",
                        source=source,
                        line=lim.sourceline,
                    )
    roots = [lk for lk in links if lk not in children]
    if len(roots) != 1:
        raise ModuleFormatError(
            f"module must be a tree with one root link; roots: {roots}", source=source
        )
    root = roots[0]
    _check_meshes(robot, module=name, set_dir=path.parent, source=source)

    rotor: dict[str, float] = {}
    for act in robot.findall("actuator"):
        jn = act.get("joint")
        if jn not in actuated:
            raise ModuleFormatError(
                f"<actuator joint='{jn}'>: not an actuated joint; valid: {', '.join(actuated)}",
                source=source,
                line=act.sourceline,
            )
        val = _float(act, "rotor_inertia", source=source, default=0.0)
        if val < 0:
            raise NonPhysicalInertiaError(
                f"rotor inertia {val:g} < 0", module=name, link=jn, source=source
            )
        rotor[jn] = val

    connectors: dict[str, Connector] = {}
    for el in robot.findall("connector"):
        cname = el.get("name")
        if not cname or cname in connectors:
            raise ModuleFormatError(
                f"connector needs a unique name (got '{cname}')", source=source, line=el.sourceline
            )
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
        xyz = _floats(
            origin.get("xyz") if origin is not None else None,
            3,
            "origin xyz",
            source=source,
            line=el.sourceline,
        )
        rpy = _floats(
            origin.get("rpy") if origin is not None else None,
            3,
            "origin rpy",
            source=source,
            line=el.sourceline,
        )
        connectors[cname] = Connector(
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


def module_files(directory: Path) -> list[Path]:
    """The module files of a library: ``directory/**/*.urdf``, sorted, skipping folders
    whose name starts with ``.`` or ``_``. Each sub-folder is a module set."""
    files = []
    for f in sorted(directory.rglob("*.urdf")):
        rel = f.relative_to(directory).parts[:-1]
        if not any(part.startswith((".", "_")) for part in rel):
            files.append(f)
    return files


@dataclass(frozen=True)
class ModuleLibrary:
    """All modules of a library folder and its module-set sub-folders, by name."""

    directory: Path
    modules: Mapping[str, ModuleDef]

    @classmethod
    def load(cls, directory: str | Path | None = None) -> ModuleLibrary:
        """Parse every module file under ``directory``.

        Default :data:`modarm.util.paths.MODULES_DIR`.

        Raises:
            DuplicateModuleError: two files define one module name.
        """
        directory = Path(directory) if directory is not None else paths.MODULES_DIR
        if not directory.is_dir():
            raise ModuleFormatError("module library folder not found", source=str(directory))
        mods: dict[str, ModuleDef] = {}
        for f in module_files(directory):
            m = parse_module(f)
            if m.name in mods:
                raise DuplicateModuleError(m.name, str(mods[m.name].source), str(f))
            mods[m.name] = m
        return cls(directory=directory, modules=MappingProxyType(mods))

    def __getitem__(self, name: str) -> ModuleDef:
        return self.get(name)

    def get(
        self, name: str, *, source: str | None = None, instance: str | None = None
    ) -> ModuleDef:
        """The module ``name``, or :class:`UnknownModuleError` naming the instance and file."""
        if name not in self.modules:
            raise UnknownModuleError(str(name), self.modules, source=source, instance=instance)
        return self.modules[name]

    def input_connectors(self, name: str) -> list[Connector]:
        """Connectors of module ``name`` that can face a parent."""
        return self[name].inputs()

    def output_connectors(self, name: str) -> list[Connector]:
        """Connectors of module ``name`` that can carry a child."""
        return self[name].outputs()
