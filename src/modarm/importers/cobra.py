"""CoBRA/Timor module JSON -> modarm modules.

The JSON (``{"modules": [...]}``, the format timor-python reads) holds modules of
bodies, connectors and joints. Conventions are Timor's, so one module set and one
assembly record give the same robot in both tools:

- a body has ``mass`` [kg], ``r_com`` (COM in the body frame [m]) and ``inertia``
  about the COM in body axes [kg.m^2];
- a connector ``pose`` is the connector frame in its body frame, z out of the
  mating face; two connectors mate iff type and size are equal and the genders
  are m/f or h/h (``h`` is :attr:`~modarm.modules.connector.Gender.NEUTRAL`);
- a joint moves about +z of its joint frame: parent body -> joint is
  ``poseParent``, joint -> child body is ``poseChild``, so
  T_parent_child(q) = poseParent Rz(q) poseChild (prismatic: Tz(q)); q = 0 is the
  pose as written;
- ``peakTorque`` is the effort limit, ``velocity`` the velocity limit,
  ``gearRatio`` and ``motorInertia`` give the reflected rotor inertia
  gearRatio^2 * motorInertia (Pinocchio's armature), ``frictionViscous`` and
  ``frictionCoulomb`` the joint friction (modarm applies sgn(qd); Timor a smooth
  sign, sin(atan(100 qd))).

In the module file each body is one link. A joint's child link frame is the
joint frame (URDF), so the child body's inertia, shapes and connectors are
re-expressed through ``poseChild``. The body that is no joint's child is the root
link; connectors on it can face the parent (role ``both``), the others face
children (``output``); a connector of type ``base`` is an input, one of type
``eef`` is an output (the tool frame).

Meshes are paths relative to the JSON's folder; they must stay inside it and
exist, and are copied to the same relative path in the output folder. Collision
meshes in formats the engines here cannot read (VRML ``.wrl``, the convex
decompositions of IMPROV) are replaced by the body's visual shapes; a body
without visual shapes is drawn with its collision shapes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

import numpy as np

from modarm.importers.cobra_json import Reader, load_json
from modarm.importers.module_writer import (
    ConnectorSpec,
    Geometry,
    GeometryKind,
    JointSpec,
    JointType,
    LinkSpec,
    ModuleSpec,
    size_text,
)
from modarm.modules.connector import Gender, Role
from modarm.modules.module import ModuleKind

#: CoBRA gender letters.
GENDERS = {"m": Gender.MALE, "f": Gender.FEMALE, "h": Gender.NEUTRAL}
#: CoBRA joint types and what they become (Timor: revolute and continuous are RZ).
JOINT_TYPES = {
    "revolute": JointType.REVOLUTE,
    "continuous": JointType.REVOLUTE,
    "prismatic": JointType.PRISMATIC,
    "fixed": JointType.FIXED,
}
#: Connector types with a fixed meaning.
BASE_TYPE = "base"
EEF_TYPE = "eef"
#: Mesh formats Pinocchio (assimp) and MuJoCo both read.
MESH_FORMATS = (".stl", ".obj", ".dae")
_GEOMETRY_KEYS = {"box": ("x", "y", "z"), "cylinder": ("r", "z"), "sphere": ("r",), "mesh": ()}


@dataclass(frozen=True)
class CobraConnector:
    """A connector as the assembly reader needs it (module-level facts)."""

    name: str
    body: str
    type: str
    size: str
    gender: Gender
    role: Role


@dataclass(frozen=True)
class CobraSet:
    """A read module set.

    Attributes:
        source: the JSON file.
        modules: module specs in file order.
        connectors: per module name, its connectors by ID.
        meshes: output path -> source mesh file, for every mesh used.
        repairs: inertia repairs made (with ``repair_inertia``), one line each.
    """

    source: Path
    modules: tuple[ModuleSpec, ...]
    connectors: Mapping[str, Mapping[str, CobraConnector]]
    meshes: Mapping[str, Path] = field(default_factory=dict)
    repairs: tuple[str, ...] = ()

    def module(self, name: str) -> ModuleSpec:
        """The module ``name`` (KeyError if absent)."""
        return next(m for m in self.modules if m.name == name)


def _geometries(
    rd: Reader, items: object, where: str, set_dir: Path, meshes: dict[str, Path]
) -> tuple[list[Geometry], list[str]]:
    """Shapes of one body list; also returns the unreadable-format mesh files skipped."""
    out, skipped = [], []
    for k, g in enumerate(rd.items(items or [], where)):
        w = f"{where}[{k}]"
        g = rd.mapping(g, w, ("type",))
        kind = g["type"]
        if kind not in _GEOMETRY_KEYS:
            raise rd.fail(f"geometry type {kind!r} not supported", w, allowed=_GEOMETRY_KEYS)
        pose = rd.pose(g.get("pose", np.eye(4).tolist()), w)
        params = rd.mapping(g.get("parameters", {}), f"{w}.parameters", _GEOMETRY_KEYS[kind])
        if kind == "mesh":
            fname = params.get("file")
            rel = _mesh_path(rd, fname, w, set_dir)
            if PurePosixPath(rel).suffix.lower() not in MESH_FORMATS:
                skipped.append(rel)
                continue
            meshes[rel] = set_dir / rel
            scale = params.get("scale", [1.0, 1.0, 1.0])
            if isinstance(scale, int | float) and not isinstance(scale, bool):
                scale = [scale] * 3
            out.append(
                Geometry(
                    GeometryKind.MESH,
                    pose,
                    mesh=rel,
                    scale=tuple(rd.vector(scale, 3, f"{w}.scale")),
                )
            )
            continue
        size = tuple(
            rd.number(params[key], f"{w}.parameters.{key}", lo=0.0) for key in _GEOMETRY_KEYS[kind]
        )
        out.append(Geometry(GeometryKind(kind), pose, size=size))
    return out, skipped


def _mesh_path(rd: Reader, fname: object, where: str, set_dir: Path) -> str:
    if not isinstance(fname, str) or not fname:
        raise rd.fail("mesh needs a 'file' (a path relative to the JSON's folder)", where)
    p = PurePosixPath(fname.replace("\\", "/"))
    folder = set_dir.resolve()
    target = (folder / p).resolve()
    if p.is_absolute() or "://" in fname or folder not in target.parents:
        raise rd.fail(
            f"mesh '{fname}' leaves the module set folder '{set_dir}'",
            where,
            allowed=["paths relative to the JSON's folder, inside it"],
        )
    if not target.is_file():
        raise rd.fail(f"mesh file '{fname}' not found in '{set_dir}'", where)
    return target.relative_to(folder).as_posix()


def _body_tree(rd: Reader, mod_id: str, bodies: list[str], joints: list[dict]) -> str:
    """Check the joints form a tree over the bodies; return the root body."""
    children: dict[str, str] = {}
    for j in joints:
        w = f"module '{mod_id}', joint '{j['ID']}'"
        for end in ("parent", "child"):
            if j[end] not in bodies:
                raise rd.fail(f"{end} body {j[end]!r} does not exist", w, allowed=bodies)
        if j["child"] in children:
            raise rd.fail(
                f"body '{j['child']}' is the child of two joints ('{children[j['child']]}', "
                f"'{j['ID']}')",
                w,
            )
        children[j["child"]] = j["ID"]
    roots = [b for b in bodies if b not in children]
    if len(roots) != 1:
        raise rd.fail(
            f"the joints must form a tree with one root body; roots: {roots}",
            f"module '{mod_id}'",
        )
    parent_of = {j["child"]: j["parent"] for j in joints}
    for b in bodies:
        seen, cur = set(), b
        while cur in parent_of:
            if cur in seen:
                raise rd.fail("the joints form a loop", f"module '{mod_id}'")
            seen.add(cur)
            cur = parent_of[cur]
    return roots[0]


def repair_triangle(inertia: np.ndarray) -> np.ndarray:
    """The nearest-in-kind physical tensor: the two smaller principal moments a <= b are
    raised by the same amount d = (c - a - b) / 2 so that a + b = c (axes kept), (3, 3)."""
    moments, axes = np.linalg.eigh(inertia)
    a, b, c = moments
    d = 0.5 * (c - a - b)
    fixed = np.array([a + d, b + d, c])
    return axes @ np.diag(fixed) @ axes.T


def _inertia(
    rd: Reader, body: dict, where: str, repairs: list[str] | None
) -> tuple[float, np.ndarray, np.ndarray]:
    mass = rd.number(body.get("mass", 0.0), f"{where}.mass", lo=0.0)
    com = rd.vector(body.get("r_com", [0.0, 0.0, 0.0]), 3, f"{where}.r_com")
    inertia = rd.matrix3(body.get("inertia", np.zeros((3, 3)).tolist()), f"{where}.inertia")
    if mass == 0.0 and np.abs(inertia).max() > 0.0:
        raise rd.fail("a massless body must have a zero inertia tensor", where)
    if mass > 0.0:
        principal = np.linalg.eigvalsh(inertia)
        a, b, c = principal
        if a <= 0.0:
            raise rd.fail(
                f"inertia about the COM is not positive definite (principal moments {principal})",
                where,
            )
        if a + b < c - 1e-9 * (a + b + c):
            if repairs is None:
                raise rd.fail(
                    f"inertia about the COM violates the triangle inequality (principal "
                    f"moments {principal}: {a:g} + {b:g} < {c:g}); no rigid body has it",
                    where,
                    allowed=[
                        "a physical tensor",
                        "--repair-inertia (raises the two smaller moments to a + b = c)",
                    ],
                )
            inertia = repair_triangle(inertia)
            repairs.append(
                f"{where}: principal moments {np.round(principal, 9).tolist()} -> "
                f"{np.round(np.linalg.eigvalsh(inertia), 9).tolist()} (triangle inequality)"
            )
    return mass, com, inertia


def _link_frames(
    rd: Reader, wm: str, root: str, joints: list[dict]
) -> tuple[dict[str, np.ndarray], list[str]]:
    """Each body's pose in its URDF link frame, T_link_body (4, 4), and the bodies from the
    root outwards. The link frame is the body frame for the root and for fixed children,
    and the joint frame for actuated children (body = joint * poseChild)."""
    t_link_body = {root: np.eye(4)}
    order = [root]
    while len(order) < len(joints) + 1:
        for j in joints:
            if j["parent"] in t_link_body and j["child"] not in t_link_body:
                order.append(j["child"])
                wj = f"{wm}, joint '{j['ID']}'"
                pose_child = rd.pose(j.get("poseChild", np.eye(4).tolist()), f"{wj}.poseChild")
                t_link_body[j["child"]] = (
                    np.eye(4) if JOINT_TYPES.get(j["type"]) is JointType.FIXED else pose_child
                )
    return t_link_body, order


def _link(
    rd: Reader,
    body: dict,
    bid: str,
    wb: str,
    t: np.ndarray,
    set_dir: Path,
    meshes: dict[str, Path],
    repairs: list[str] | None,
) -> LinkSpec:
    """One body as a link; ``t`` = T_link_body re-expresses inertia and shapes."""
    mass, com, inertia = _inertia(rd, body, wb, repairs)
    visuals, _ = _geometries(rd, body.get("visual"), f"{wb}.visual", set_dir, meshes)
    collisions, skipped = _geometries(rd, body.get("collision"), f"{wb}.collision", set_dir, meshes)
    if skipped:
        collisions = collisions + [g for g in visuals if g not in collisions]
    if not visuals:
        visuals = collisions
    rot = t[:3, :3]
    return LinkSpec(
        name=bid,
        mass=mass,
        com=tuple(rot @ com + t[:3, 3]),
        inertia=rot @ inertia @ rot.T,
        visuals=tuple(Geometry(g.kind, t @ g.pose, g.size, g.mesh, g.scale) for g in visuals),
        collisions=tuple(Geometry(g.kind, t @ g.pose, g.size, g.mesh, g.scale) for g in collisions),
    )


def _connector(
    rd: Reader, c: object, where: str, wm: str, bid: str, root: str, t: np.ndarray
) -> tuple[CobraConnector, ConnectorSpec]:
    """One connector of body ``bid``: its facts and its spec (pose re-expressed by ``t``)."""
    c = rd.mapping(c, where, ("ID", "pose", "gender", "type"))
    cid = rd.name(c["ID"], f"{where}.ID")
    wc = f"{wm}, connector '{cid}'"
    if c["gender"] not in GENDERS:
        raise rd.fail(f"gender {c['gender']!r} unknown", wc, allowed=GENDERS)
    ctype = c["type"]
    if not isinstance(ctype, str) or not ctype:
        raise rd.fail(f"type {ctype!r} must be a non-empty text", wc)
    size = c.get("size", [])
    size = [size] if isinstance(size, int | float) and not isinstance(size, bool) else size
    size = size_text([rd.number(v, f"{wc}.size") for v in rd.items(size, f"{wc}.size")])
    if ctype == BASE_TYPE:
        if bid != root:
            raise rd.fail(f"a '{BASE_TYPE}' connector must be on the root body '{root}'", wc)
        role = Role.INPUT
    elif ctype == EEF_TYPE or bid != root:
        role = Role.OUTPUT
    else:
        role = Role.BOTH
    gender = GENDERS[c["gender"]]
    pose = t @ rd.pose(c["pose"], f"{wc}.pose")
    return (
        CobraConnector(cid, bid, ctype, size, gender, role),
        ConnectorSpec(cid, bid, ctype, size, gender, role, pose),
    )


def _read_module(
    rd: Reader,
    m: object,
    k: int,
    set_dir: Path,
    meshes: dict[str, Path],
    repairs: list[str] | None,
):
    m = rd.mapping(m, f"modules[{k}]", ("header", "bodies"))
    header = rd.mapping(m["header"], f"modules[{k}].header", ("ID",))
    mod_id = rd.name(header["ID"], f"modules[{k}].header.ID")
    wm = f"module '{mod_id}'"
    raw_bodies = [rd.mapping(b, f"{wm}, bodies[{i}]", ("ID",)) for i, b in enumerate(m["bodies"])]
    if not raw_bodies:
        raise rd.fail("has no body", wm)
    body_ids: list[str] = []
    for b in raw_bodies:
        bid = rd.name(b["ID"], f"{wm}, body ID")
        if bid in body_ids:
            raise rd.fail(f"two bodies with ID '{bid}'", wm)
        body_ids.append(bid)
    joints = [
        rd.mapping(j, f"{wm}, joints[{i}]", ("ID", "parent", "child", "type"))
        for i, j in enumerate(rd.items(m.get("joints", []), f"{wm}.joints"))
    ]
    joint_ids: list[str] = []
    for j in joints:
        jid = rd.name(j["ID"], f"{wm}, joint ID")
        if jid in joint_ids or jid in body_ids:
            raise rd.fail(f"ID '{jid}' is used twice (joint and body IDs share one namespace)", wm)
        joint_ids.append(jid)
    root = _body_tree(rd, mod_id, body_ids, joints)

    t_link_body, order = _link_frames(rd, wm, root, joints)
    by_child = {j["child"]: j for j in joints}

    links, connectors, cobra_cons = [], [], {}
    for b, bid in zip(raw_bodies, body_ids, strict=True):
        wb = f"{wm}, body '{bid}'"
        t = t_link_body[bid]
        links.append(_link(rd, b, bid, wb, t, set_dir, meshes, repairs))
        for i, c in enumerate(rd.items(b.get("connectors", []), f"{wb}.connectors")):
            con, spec = _connector(rd, c, f"{wb}, connectors[{i}]", wm, bid, root, t)
            if con.name in cobra_cons:
                raise rd.fail(
                    f"two connectors with ID '{con.name}' (bodies '{cobra_cons[con.name].body}' "
                    f"and '{bid}')",
                    wm,
                )
            cobra_cons[con.name] = con
            connectors.append(spec)
    if not any(c.role in (Role.INPUT, Role.BOTH) for c in cobra_cons.values()):
        raise rd.fail(
            f"no connector on the root body '{root}' (a module is entered through its root body)",
            wm,
        )

    joint_specs = [_joint(rd, by_child[b], wm, t_link_body) for b in order[1:]]
    types = {c.type for c in cobra_cons.values()}
    if any(j.type is not JointType.FIXED for j in joint_specs):
        kind = ModuleKind.JOINT
    elif EEF_TYPE in types:
        kind = ModuleKind.TOOL
    elif BASE_TYPE in types:
        kind = ModuleKind.ADAPTER
    else:
        kind = ModuleKind.LINK
    authors = header.get("author", [])
    authors = ", ".join(authors) if isinstance(authors, list) else str(authors)
    spec = ModuleSpec(
        name=mod_id,
        kind=kind,
        description=str(header.get("name", mod_id)),
        links=tuple(links),
        joints=tuple(joint_specs),
        connectors=tuple(connectors),
        comment=f"CoBRA module '{mod_id}' ({header.get('name', '')}) by {authors}, "
        f"imported by modarm import cobra",
    )
    return spec, cobra_cons


def _joint(rd: Reader, j: dict, wm: str, t_link_body: dict) -> JointSpec:
    wj = f"{wm}, joint '{j['ID']}'"
    jtype = j["type"]
    if j.get("passive", False):
        raise rd.fail("passive joints are not supported", wj, allowed=["passive: false"])
    if jtype not in JOINT_TYPES:
        raise rd.fail(f"joint type {jtype!r} not supported", wj, allowed=JOINT_TYPES)
    kind = JOINT_TYPES[jtype]
    pose_parent = rd.pose(j.get("poseParent", np.eye(4).tolist()), f"{wj}.poseParent")
    origin = t_link_body[j["parent"]] @ pose_parent
    if kind is JointType.FIXED:
        pose_child = rd.pose(j.get("poseChild", np.eye(4).tolist()), f"{wj}.poseChild")
        return JointSpec(j["ID"], kind, j["parent"], j["child"], origin=origin @ pose_child)
    lim = rd.mapping(j.get("limits", {}), f"{wj}.limits")
    lower = rd.number(lim.get("positionLower", -math.inf), f"{wj}.positionLower", allow_inf=True)
    upper = rd.number(lim.get("positionUpper", math.inf), f"{wj}.positionUpper", allow_inf=True)
    if not lower < upper:
        raise rd.fail(f"positionLower {lower} must be < positionUpper {upper}", wj)
    gear = rd.number(j.get("gearRatio", 1.0), f"{wj}.gearRatio")
    motor = rd.number(j.get("motorInertia", 0.0), f"{wj}.motorInertia", lo=0.0)
    return JointSpec(
        name=j["ID"],
        type=kind,
        parent=j["parent"],
        child=j["child"],
        origin=origin,
        lower=lower,
        upper=upper,
        effort=rd.number(
            lim.get("peakTorque", math.inf), f"{wj}.peakTorque", lo=0.0, allow_inf=True
        ),
        velocity=rd.number(lim.get("velocity", math.inf), f"{wj}.velocity", lo=0.0, allow_inf=True),
        damping=rd.number(j.get("frictionViscous", 0.0), f"{wj}.frictionViscous", lo=0.0),
        coulomb=rd.number(j.get("frictionCoulomb", 0.0), f"{wj}.frictionCoulomb", lo=0.0),
        rotor_inertia=gear**2 * motor,
    )


def read_cobra_set(path: str | Path, *, repair_inertia: bool = False) -> CobraSet:
    """Read and check a CoBRA/Timor module JSON file.

    Args:
        path: the JSON file.
        repair_inertia: repair inertia tensors that violate the triangle inequality
            (:func:`repair_triangle`) instead of raising; the repairs are listed in
            :attr:`CobraSet.repairs`.

    Raises:
        ImportFormatError: naming the file, the module/body/joint/connector and what is allowed.
    """
    path = Path(path)
    rd = Reader(str(path))
    data = load_json(path)
    if isinstance(data, dict):
        data = rd.mapping(data, "top level", ("modules",))["modules"]
    items = rd.items(data, "modules")
    if not items:
        raise rd.fail("holds no module", "modules")
    meshes: dict[str, Path] = {}
    repairs: list[str] | None = [] if repair_inertia else None
    modules, connectors = [], {}
    for k, m in enumerate(items):
        spec, cons = _read_module(rd, m, k, path.parent, meshes, repairs)
        if spec.name in connectors:
            raise rd.fail(f"two modules with ID '{spec.name}'", f"modules[{k}]")
        modules.append(spec)
        connectors[spec.name] = cons
    return CobraSet(
        source=path,
        modules=tuple(modules),
        connectors=connectors,
        meshes=meshes,
        repairs=tuple(repairs or ()),
    )
