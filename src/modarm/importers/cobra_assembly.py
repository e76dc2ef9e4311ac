"""Timor's assembly record -> a modarm assembly.

The record (what Timor's ``ModuleAssembly`` writes; also accepted nested under a
``connections`` key) has

- ``moduleOrder``: module IDs, one per instance (an ID may repeat);
- ``moduleConnection``: rows ``[i, connector_i, j, connector_j]`` mating
  instance i's connector to instance j's (indices into ``moduleOrder``);
- ``baseConnection``: ``[[i, connector, base_index]]``, the connector that mounts on the
  world: of any type and gender, as Timor reads it (the world is no module, so no
  connector check applies; a ``base`` connector is only the usual choice). modarm enters
  every module through its root body, so the connector must be on the module's root body
  (role input or both), as for every other mate;
- ``basePose``: ``[4x4]``, the world pose of the base (default identity).

Timor's conventions give the modarm mate with twist 0: mated connector frames
differ by RotX(pi) and the base connector sits at basePose * RotX(pi), which is
exactly :func:`modarm.assembly.compose.compose_urdf`'s mate. Instances are named as Timor
names them: the module ID, and ``ID-1``, ``ID-2``, ... for repeats. The
instance order is a breadth-first walk from the base, each module entered
through the connector that mates its parent (which must be on the module's
root body).
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np

from modarm.assembly.spec import AssemblySpec, InstanceSpec, Pose
from modarm.importers.cobra import CobraConnector, CobraSet
from modarm.importers.cobra_json import Reader, load_json
from modarm.modules.connector import Role, mate_problems
from modarm.util.geometry import matrix_to_rpy

#: Timor's gravity (Pinocchio's default) [m/s^2].
TIMOR_GRAVITY = (0.0, 0.0, -9.81)


def instance_names(order: list[str]) -> list[str]:
    """Timor's instance names: the module ID, then ``ID-1``, ``ID-2``, ... for repeats."""
    seen: dict[str, int] = {}
    out = []
    for mod in order:
        n = seen.get(mod, 0)
        out.append(mod if n == 0 else f"{mod}-{n}")
        seen[mod] = n + 1
    return out


def _connector(
    rd: Reader, cset: CobraSet, order: list[str], i: object, cid: object, where: str
) -> tuple[int, CobraConnector]:
    if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(order):
        raise rd.fail(f"module index {i!r} is not in moduleOrder", where, allowed=range(len(order)))
    cons = cset.connectors[order[i]]
    if not isinstance(cid, str) or cid not in cons:
        raise rd.fail(
            f"module '{order[i]}' (index {i}) has no connector {cid!r}", where, allowed=cons
        )
    return i, cons[cid]


def _entry_connectors(cset: CobraSet, module: str) -> list[str]:
    """The connectors module ``module`` can be entered through (on its root body); never
    empty: the importer refuses a module without one."""
    return [c.name for c in cset.connectors[module].values() if c.role in (Role.INPUT, Role.BOTH)]


def read_cobra_assembly(
    path: str | Path, cset: CobraSet, *, name: str | None = None
) -> AssemblySpec:
    """Read a Timor assembly record over the module set ``cset``.

    Args:
        path: the record's JSON file.
        cset: the module set it uses.
        name: assembly name (default: the file stem).

    Raises:
        ImportFormatError: unknown module or connector, connectors that do not mate,
            a base connector off the module's root body, a module left unconnected, a loop.
    """
    path = Path(path)
    rd = Reader(str(path))
    data = rd.mapping(load_json(path), "top level")
    if "connections" in data and "moduleOrder" not in data:
        data = rd.mapping(data["connections"], "connections")
    rec = rd.mapping(data, "assembly record", ("moduleOrder", "moduleConnection", "baseConnection"))
    order = _module_order(rd, rec, cset)
    names = instance_names(order)
    b_idx, b_con = _base_connection(rd, rec, cset, order)
    poses = rec.get("basePose", [np.eye(4).tolist()])
    poses = rd.items(poses, "basePose")
    if len(poses) != 1:
        raise rd.fail("must hold one 4x4 pose", "basePose")
    base = rd.pose(poses[0], "basePose[0]")
    rows = _connections(rd, rec, cset, order, names)
    _check_used_once(rd, rows, b_idx, b_con, names)
    instances = _walk(rd, rows, cset, order, names, b_idx, b_con)
    return AssemblySpec(
        name=rd.name(name or path.stem, "assembly name (the record's file stem)"),
        instances=tuple(instances),
        gravity=TIMOR_GRAVITY,
        base=Pose(
            xyz=tuple(float(v) + 0.0 for v in base[:3, 3]),
            rpy=tuple(float(v) + 0.0 for v in matrix_to_rpy(base[:3, :3])),
        ),
        description=f"imported from the Timor assembly record {path.name} "
        f"(modules {', '.join(order)})",
        source=str(path),
    )


_End = tuple[int, CobraConnector]
"""One end of a connection: (instance index, its connector)."""


def _module_order(rd: Reader, rec: dict, cset: CobraSet) -> list[str]:
    """``moduleOrder``: the module ID of each instance, each one of ``cset``, not empty."""
    known = sorted(cset.connectors)
    order = []
    for k, mod in enumerate(rd.items(rec["moduleOrder"], "moduleOrder")):
        mod = str(mod)
        if mod not in cset.connectors:
            raise rd.fail(f"unknown module {mod!r}", f"moduleOrder[{k}]", allowed=known)
        order.append(mod)
    if not order:
        raise rd.fail("is empty", "moduleOrder")
    return order


def _base_connection(rd: Reader, rec: dict, cset: CobraSet, order: list[str]) -> _End:
    """``baseConnection``: the one instance and connector mounted on the base, a connector
    on the module's root body."""
    bases = rd.items(rec["baseConnection"], "baseConnection")
    if len(bases) != 1 or not isinstance(bases[0], list) or len(bases[0]) < 2:
        raise rd.fail("must be one row [module index, connector, base index]", "baseConnection")
    b_idx, b_con = _connector(rd, cset, order, bases[0][0], bases[0][1], "baseConnection[0]")
    if b_con.role not in (Role.INPUT, Role.BOTH):
        raise rd.fail(
            f"connector '{b_con.name}' of module '{order[b_idx]}' is on body '{b_con.body}', "
            "not on the module's root body (an inverted module); modarm mounts a module on "
            "the base through its root body",
            "baseConnection[0]",
            allowed=_entry_connectors(cset, order[b_idx]),
        )
    return b_idx, b_con


def _connections(
    rd: Reader, rec: dict, cset: CobraSet, order: list[str], names: list[str]
) -> list[tuple[str, _End, _End]]:
    """``moduleConnection``: (where, one end, the other) of each row, the two connectors
    checked to mate."""
    rows = []
    for k, row in enumerate(rd.items(rec["moduleConnection"], "moduleConnection")):
        w = f"moduleConnection[{k}]"
        if not isinstance(row, list) or len(row) != 4:
            raise rd.fail(f"must be [i, connector_i, j, connector_j], got {row!r}", w)
        a = _connector(rd, cset, order, row[0], row[1], w)
        b = _connector(rd, cset, order, row[2], row[3], w)
        problems = mate_problems(a[1], b[1])
        if problems:
            raise rd.fail(
                f"'{names[a[0]]}.{a[1].name}' and '{names[b[0]]}.{b[1].name}' do not mate: "
                + "; ".join(problems),
                w,
                allowed=["equal type and size, genders m-f or h-h"],
            )
        rows.append((w, a, b))
    return rows


def _check_used_once(
    rd: Reader,
    rows: list[tuple[str, _End, _End]],
    b_idx: int,
    b_con: CobraConnector,
    names: list[str],
) -> None:
    """No connector appears twice among the base connection and the rows."""
    used = {(b_idx, b_con.name): "baseConnection[0]"}
    for w, a, b in rows:
        for end in (a, b):
            key = (end[0], end[1].name)
            if key in used:
                raise rd.fail(
                    f"connector '{names[end[0]]}.{end[1].name}' is used twice "
                    f"(also in {used[key]})",
                    w,
                )
            used[key] = w


def _walk(
    rd: Reader,
    rows: list[tuple[str, _End, _End]],
    cset: CobraSet,
    order: list[str],
    names: list[str],
    b_idx: int,
    b_con: CobraConnector,
) -> list[InstanceSpec]:
    """The instances breadth first from the base instance ``b_idx``, each entered through
    the connector that mates its parent (on its root body); the rows must make a tree that
    reaches every instance."""
    instances: dict[int, InstanceSpec] = {
        b_idx: InstanceSpec(name=names[b_idx], module=order[b_idx], connector=b_con.name)
    }
    queue, pending = deque([b_idx]), list(rows)
    while queue:
        cur = queue.popleft()
        for item in list(pending):
            w, a, b = item
            if cur not in (a[0], b[0]):
                continue
            pending.remove(item)
            parent, child = (a, b) if a[0] == cur else (b, a)
            if child[0] in instances:
                raise rd.fail("closes a loop; assemblies must be trees", w)
            if child[1].role not in (Role.INPUT, Role.BOTH):
                raise rd.fail(
                    f"module '{names[child[0]]}' would be entered through connector "
                    f"'{child[1].name}' on body '{child[1].body}', which is not its root "
                    "body (an inverted module); modarm enters a module through its root body",
                    w,
                    allowed=_entry_connectors(cset, order[child[0]]),
                )
            instances[child[0]] = InstanceSpec(
                name=names[child[0]],
                module=order[child[0]],
                connector=child[1].name,
                parent=names[parent[0]],
                parent_connector=parent[1].name,
            )
            queue.append(child[0])
    missing = [names[i] for i in range(len(order)) if i not in instances]
    if missing:
        raise rd.fail(f"instance(s) {missing} are not connected to the base", "moduleConnection")
    return list(instances.values())
