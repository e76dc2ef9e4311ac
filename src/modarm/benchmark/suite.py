"""The suite file of ``modarm benchmark SUITE.yaml``: what to run, as written.

A suite names assemblies, controllers (with parameters and parameter grids), actuator
profiles and tasks; every combination is one *cell* (:mod:`modarm.benchmark.cells`), one
``modarm simulate`` run. This module reads the file into frozen dataclasses and checks
its form (keys, types, ranges), naming the entry and its line; names are resolved, and
every cell is composed, by :mod:`modarm.benchmark.prepare` before anything runs.

Format (every key but ``suite`` and ``assemblies`` optional)::

    suite: my-suite                 # name (letters, digits, - _ .)
    description: one paragraph
    duration: 10                    # [s] per run (default 10)
    settle: default                 # errors after t_s [s]; default: the settling rule
                                    # t_s = min(5 s, T / 4) (modarm.results.result)
    modules: [my_modules]           # module folders searched first (assembly files)
    assemblies:
      - paper_a                     # a shipped assembly
      - "improv_*"                  # a glob over the shipped names
      - example:ur5                 # an example-robot-data arm; "example:*" = all
      - robots/arm.urdf             # a URDF, xacro or assembly file (relative to the suite)
      - {file: arm.urdf.xacro, name: left, xacro_args: {prefix: l_}, package_dirs: {p: dir}}
      - {family: default, count: 20, seed: 1}   # generated from an inventory
      - {family: small.yaml, enumerate: true}    # every assembly of a small inventory
    controllers:
      - fuzzy                       # a built-in with its defaults
      - {name: fuzzy_robust, controller: fuzzy, params: {robust: true}}
      - {name: pd, controller: pd, gains: fair}
      - {name: fuzzy_rho, controller: fuzzy, grid: {rho: [0.02, 0.05, 0.1]}}
      - {name: design_ct, controller: fuzzy_sampled, params: {profile: hebi}, profiles: [ideal]}
    profiles: [ideal, module, hebi, {name: hebi_2ms, profile: hebi, control_period: 2e-3}]
    tasks:
      - default                     # modarm simulate's reference (the paper's on paper_a/b)
      - {name: p2p, reference: quintic}
      - {name: on_ref, q0: reference}   # start at rest on the reference (default: off it)
      - {name: payload, events: ["payload:t=5,mass=0.5"], assemblies: ["paper_*"]}
    options: {step: auto, integrator: auto, seed: 0, backend: fast, max_error: 6.283}
    rank: max_abs_e                 # the metric the report ranks controllers by
    measures: [l2_gain]             # more per-cell measures (modarm.benchmark.measures)

Errors are :class:`~modarm.errors.SuiteError` with the entry (``controllers[2].grid``) and
its line; a check of a whole suite collects every problem it finds.
"""

from __future__ import annotations

import enum
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

from modarm.benchmark.yaml_doc import Document, load_document
from modarm.errors import SuiteError

_Member = TypeVar("_Member", bound=enum.Enum)

DEFAULT_DURATION = 10.0
"""[s] of every run of a suite without ``duration``."""

TOP_KEYS = (
    "suite",
    "description",
    "duration",
    "settle",
    "modules",
    "assemblies",
    "controllers",
    "profiles",
    "tasks",
    "options",
    "rank",
    "measures",
)
ASSEMBLY_KEYS = (
    "file",
    "name",
    "xacro_args",
    "package_dirs",
    "family",
    "count",
    "enumerate",
    "seed",
)
CONTROLLER_KEYS = ("name", "controller", "gains", "params", "grid", "profiles")
PROFILE_KEYS = ("name", "profile")
TASK_KEYS = (
    "name",
    "reference",
    "q0",
    "events",
    "allow_overload",
    "assemblies",
    "trajectory",
    "task",
    "interpolation",
)
OPTION_KEYS = ("step", "integrator", "seed", "backend", "max_error", "record_rate")
_NAME = re.compile(r"^[A-Za-z0-9_.+%\-\[\]=,]+$")


@dataclass(frozen=True)
class FamilyEntry:
    """Assemblies generated from an inventory (:mod:`modarm.sweep.generator`).

    Attributes:
        inventory: an inventory file (relative to the suite) or a shipped inventory's name.
        count: how many random assemblies (None with ``enumerate``).
        enumerate: every valid assembly of the inventory instead.
        seed: the generator's seed.
    """

    inventory: str
    count: int | None
    enumerate: bool = False
    seed: int = 0


@dataclass(frozen=True)
class AssemblyEntry:
    """One entry of ``assemblies:`` (resolved by :mod:`modarm.benchmark.assemblies`).

    Attributes:
        text: the name, pattern or path as written (for a family: its inventory).
        key: where it is in the suite (``assemblies[3]``).
        name: the name the report gives it (None: the resolved robot's own).
        xacro_args, package_dirs: how a URDF / xacro file is read ((name, value) pairs).
        family: set for a generated family.
    """

    text: str
    key: str
    name: str | None = None
    xacro_args: tuple[tuple[str, str], ...] = ()
    package_dirs: tuple[tuple[str, str], ...] = ()
    family: FamilyEntry | None = None


@dataclass(frozen=True)
class ControllerEntry:
    """One entry of ``controllers:``; a grid makes one controller per combination.

    Attributes:
        name: the report's name (default: the controller's).
        controller: a built-in name (``fuzzy``, ``pd``, ``ct``, ...) or a plugin spec.
        gains: the built-in baselines' gain set name (None: the default, ``fair``).
        params: fixed parameters, (name, value) pairs in the file's order.
        grid: parameters to vary, (name, values) pairs; the cartesian product runs.
        key: where it is in the suite.
        profiles: patterns of the profiles (their suite names) it runs under (empty: all).
    """

    name: str
    controller: str
    key: str
    gains: str | None = None
    params: tuple[tuple[str, object], ...] = ()
    grid: tuple[tuple[str, tuple[object, ...]], ...] = ()
    profiles: tuple[str, ...] = ()


@dataclass(frozen=True)
class ProfileEntry:
    """One entry of ``profiles:``: a named actuator profile with field overrides.

    Attributes:
        name: the report's name. profile: the base profile (ideal, module, hebi, industrial).
        overrides: :class:`~modarm.actuation.profile.ActuatorProfile` fields, (name, value).
    """

    name: str
    profile: str
    key: str
    overrides: tuple[tuple[str, object], ...] = ()


@dataclass(frozen=True)
class TaskEntry:
    """One entry of ``tasks:``: the reference, the start and the events of a run.

    Attributes:
        name: the report's name.
        reference: a named reference (``modarm simulate --trajectory``: paper_a, paper_b,
            default, quintic) or None (``default``: simulate's choice, the paper's on the
            paper assemblies and the default sum of sines elsewhere).
        trajectory: a joint reference file (.csv / .npz), relative to the suite.
        task: a task-space reference (``modarm simulate --task`` spec).
        interpolation: how a reference file is interpolated (cubic, quintic).
        q0: the start [rad], or ``reference``: at rest on the reference's start (None:
            the case's own start; on the default reference, 0.1 rad off it).
        events: run events as ``modarm simulate --event`` specs.
        allow_overload: run a payload above the arm's rating.
        assemblies: patterns of the assemblies the task applies to (empty: all).
    """

    name: str
    key: str
    reference: str | None = None
    trajectory: str | None = None
    task: str | None = None
    interpolation: str = "cubic"
    q0: tuple[float, ...] | str | None = None
    events: tuple[str, ...] = ()
    allow_overload: bool = False
    assemblies: tuple[str, ...] = ()


@dataclass(frozen=True)
class SuiteOptions:
    """Settings every cell shares (``modarm simulate``'s options of the same names).

    Attributes:
        step: h [s], or None (auto: the step planner's, per cell).
        integrator: auto, rk4 or stiff.
        seed: the sensor noise seed.
        backend: fast (compiled) or reference (plain Python).
        max_error: the divergence bound on |e| [rad] (None: simulate's, 2 pi).
        record_rate: [Hz] of the record a cell keeps (metrics use every step regardless).
    """

    step: float | None = None
    integrator: str = "auto"
    seed: int = 0
    backend: str = "fast"
    max_error: float | None = None
    record_rate: float = 10.0


@dataclass(frozen=True)
class Suite:
    """A parsed suite (see the module docstring).

    Attributes:
        name, description: as written.
        duration: T [s] of every run. settle: t_s [s], or None for the settling rule.
        modules: module folders (absolute) searched before an assembly file's own.
        assemblies, controllers, profiles, tasks: the entries, in the file's order.
        options: the shared settings. rank: the metric that ranks controllers.
        measures: the names of :class:`~modarm.benchmark.measures.Measure` each cell adds.
        source: the suite file (None for a suite made in code). base_dir: where its
            relative paths start.
        document: the parsed file (for the line of an entry in later errors).
    """

    name: str
    assemblies: tuple[AssemblyEntry, ...]
    controllers: tuple[ControllerEntry, ...]
    profiles: tuple[ProfileEntry, ...]
    tasks: tuple[TaskEntry, ...]
    duration: float = DEFAULT_DURATION
    settle: float | None = None
    description: str = ""
    modules: tuple[str, ...] = ()
    options: SuiteOptions = SuiteOptions()
    rank: str = "max_abs_e"
    measures: tuple[str, ...] = ()
    source: str | None = None
    base_dir: Path = Path(".")
    document: Document | None = field(default=None, compare=False, repr=False)

    def error(self, key: str, message: str, *, allowed: str | None = None) -> SuiteError:
        """A :class:`SuiteError` at ``key`` of this suite (with its line when known)."""
        if self.document is not None:
            return self.document.error(key, message, allowed=allowed)
        return SuiteError(message, source=self.source, key=key, allowed=allowed)

    def member(self, kind: type[_Member], value: str, key: str, what: str) -> _Member:
        """``value`` at ``key`` as a member of the enum ``kind``.

        Raises:
            SuiteError: at ``key``, "unknown <what> '<value>'", listing the allowed values.
        """
        try:
            return kind(value)
        except ValueError:
            raise self.error(
                key, f"unknown {what} '{value}'", allowed=", ".join(m.value for m in kind)
            ) from None


# --- reading ----------------------------------------------------------------------------------


class _Reader:
    """Checks of a document's entries; every problem is kept, none stops the reading."""

    def __init__(self, doc: Document) -> None:
        self.doc = doc
        self.problems: list[SuiteError] = []

    def problem(self, key: str, message: str, *, allowed: str | None = None) -> None:
        self.problems.append(self.doc.error(key, message, allowed=allowed))

    def mapping(self, value: object, key: str, keys: tuple[str, ...]) -> dict | None:
        if not isinstance(value, dict):
            self.problem(key, f"expected a mapping, got {type(value).__name__} {value!r}")
            return None
        for k in value:
            if k not in keys:
                self.problem(
                    f"{key}.{k}" if key else str(k), f"unknown key '{k}'", allowed=", ".join(keys)
                )
        return value

    def items(self, value: object, key: str) -> list:
        if value is None:
            return []
        if not isinstance(value, list):
            self.problem(key, f"expected a list, got {type(value).__name__} {value!r}")
            return []
        return value

    def text(self, value: object, key: str, *, name: bool = False) -> str | None:
        if not isinstance(value, str) or not value.strip():
            self.problem(key, f"expected a non-empty text, got {value!r}")
            return None
        if name and not _NAME.match(value):
            self.problem(key, f"'{value}' is not a name (letters, digits and - _ . + % [ ] = ,)")
            return None
        return value

    def number(self, value: object, key: str, *, positive: bool = False) -> float | None:
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.problem(key, f"expected a number, got {value!r}")
            return None
        v = float(value)
        if not math.isfinite(v) or (positive and not v > 0.0):
            self.problem(
                key, f"expected a finite number{' > 0' if positive else ''}, got {value!r}"
            )
            return None
        return v

    def integer(self, value: object, key: str, *, low: int = 0) -> int | None:
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            self.problem(key, f"expected an integer >= {low}, got {value!r}")
            return None
        return int(value)

    def flag(self, value: object, key: str) -> bool:
        if not isinstance(value, bool):
            self.problem(key, f"expected true or false, got {value!r}")
            return False
        return value

    def pairs(self, value: object, key: str) -> tuple[tuple[str, object], ...]:
        if value is None:
            return ()
        if not isinstance(value, dict):
            self.problem(key, f"expected a mapping of names to values, got {value!r}")
            return ()
        return tuple((str(k), _frozen(v)) for k, v in value.items())


def _frozen(value: object) -> object:
    """Lists as tuples (hashable, and a per-joint value stays one value)."""
    if isinstance(value, list | tuple):
        return tuple(_frozen(v) for v in value)
    return value


def _assembly(r: _Reader, item: object, key: str) -> AssemblyEntry | None:
    if isinstance(item, str):
        return AssemblyEntry(item, key) if r.text(item, key) else None
    m = r.mapping(item, key, ASSEMBLY_KEYS)
    if m is None:
        return None
    name = r.text(m["name"], f"{key}.name", name=True) if "name" in m else None
    if "family" in m:
        extra = [k for k in ("file", "xacro_args", "package_dirs") if k in m]
        if extra:
            r.problem(f"{key}.{extra[0]}", "a family is generated from its inventory; remove it")
        inv = r.text(m["family"], f"{key}.family")
        enum_ = r.flag(m.get("enumerate", False), f"{key}.enumerate")
        count = r.integer(m["count"], f"{key}.count", low=1) if "count" in m else None
        if enum_ == (count is not None or "count" in m):
            r.problem(key, "a family needs exactly one of 'count: N' and 'enumerate: true'")
        seed = r.integer(m.get("seed", 0), f"{key}.seed") or 0
        if inv is None:
            return None
        return AssemblyEntry(inv, key, name, family=FamilyEntry(inv, count, enum_, seed))
    for k in ("count", "enumerate", "seed"):
        if k in m:
            r.problem(f"{key}.{k}", f"'{k}' belongs to a family entry ('family: INVENTORY')")
    if "file" not in m:
        r.problem(key, "an assembly mapping needs 'file' (or 'family')")
        return None
    path = r.text(m["file"], f"{key}.file")
    xa = tuple((k, str(v)) for k, v in r.pairs(m.get("xacro_args"), f"{key}.xacro_args"))
    pk = tuple((k, str(v)) for k, v in r.pairs(m.get("package_dirs"), f"{key}.package_dirs"))
    return AssemblyEntry(path, key, name, xa, pk) if path else None


def _named_base(
    r: _Reader, m: dict, key: str, field: str, what: str
) -> tuple[str | None, str | None] | None:
    """(the value of ``field``, the entry's name: ``name`` or that value) of the mapping
    ``m`` at ``key``; None, the problem kept, where ``field`` (``what``) is missing."""
    if field not in m:
        r.problem(key, f"a {field} mapping needs '{field}' ({what})")
        return None
    base = r.text(m[field], f"{key}.{field}")
    return base, (r.text(m.get("name", base), f"{key}.name", name=True) if base else None)


def _controller(r: _Reader, item: object, key: str) -> ControllerEntry | None:
    if isinstance(item, str):
        return ControllerEntry(item, item, key) if r.text(item, key) else None
    m = r.mapping(item, key, CONTROLLER_KEYS)
    if m is None:
        return None
    named = _named_base(r, m, key, "controller", "a built-in name or a plugin")
    if named is None:
        return None
    ctrl, name = named
    gains = r.text(m["gains"], f"{key}.gains") if "gains" in m else None
    params = r.pairs(m.get("params"), f"{key}.params")
    grid = []
    for k, values in r.pairs(m.get("grid"), f"{key}.grid"):
        if not isinstance(values, tuple) or not values:
            r.problem(
                f"{key}.grid.{k}", f"a grid entry is a non-empty list of values, got {values!r}"
            )
            continue
        if k in dict(params):
            r.problem(f"{key}.grid.{k}", f"'{k}' is both a fixed parameter and a grid entry")
        grid.append((k, values))
    pats = tuple(
        p
        for i, p in enumerate(r.items(m.get("profiles"), f"{key}.profiles"))
        if r.text(p, f"{key}.profiles[{i}]")
    )
    if not (ctrl and name):
        return None
    return ControllerEntry(name, ctrl, key, gains, params, tuple(grid), pats)


def _profile(r: _Reader, item: object, key: str) -> ProfileEntry | None:
    if isinstance(item, str):
        return ProfileEntry(item, item, key) if r.text(item, key, name=True) else None
    if not isinstance(item, dict):
        r.problem(key, f"expected a profile name or a mapping, got {item!r}")
        return None
    named = _named_base(r, item, key, "profile", "the base profile")
    if named is None:
        return None
    base, name = named
    over = tuple((k, _frozen(v)) for k, v in item.items() if k not in PROFILE_KEYS)
    return ProfileEntry(name, base, key, over) if (base and name) else None


def _task(r: _Reader, item: object, key: str) -> TaskEntry | None:
    if isinstance(item, str):
        if not r.text(item, key, name=True):
            return None
        return TaskEntry(item, key, None if item == "default" else item)
    m = r.mapping(item, key, TASK_KEYS)
    if m is None:
        return None
    name = r.text(m.get("name"), f"{key}.name", name=True) if "name" in m else None
    if "name" not in m:
        r.problem(key, "a task mapping needs 'name'")
    ref = r.text(m["reference"], f"{key}.reference") if "reference" in m else None
    traj = r.text(m["trajectory"], f"{key}.trajectory") if "trajectory" in m else None
    task = r.text(m["task"], f"{key}.task") if "task" in m else None
    given = [k for k, v in (("reference", ref), ("trajectory", traj), ("task", task)) if v]
    if len(given) > 1:
        r.problem(key, f"give one reference, not {' and '.join(given)}")
    q0 = None
    if m.get("q0") == "reference":  # at rest on the reference's start
        q0 = "reference"
    elif "q0" in m:
        vals = r.items(m["q0"], f"{key}.q0")
        nums = [r.number(v, f"{key}.q0[{i}]") for i, v in enumerate(vals)]
        q0 = tuple(nums) if nums and None not in nums else None
    events = tuple(
        e
        for i, e in enumerate(r.items(m.get("events"), f"{key}.events"))
        if r.text(e, f"{key}.events[{i}]")
    )
    pats = tuple(
        p
        for i, p in enumerate(r.items(m.get("assemblies"), f"{key}.assemblies"))
        if r.text(p, f"{key}.assemblies[{i}]")
    )
    interp = r.text(m.get("interpolation", "cubic"), f"{key}.interpolation") or "cubic"
    over = r.flag(m.get("allow_overload", False), f"{key}.allow_overload")
    if name is None:
        return None
    return TaskEntry(
        name, key, None if ref == "default" else ref, traj, task, interp, q0, events, over, pats
    )


def _options(r: _Reader, value: object) -> SuiteOptions:
    if value is None:
        return SuiteOptions()
    m = r.mapping(value, "options", OPTION_KEYS)
    if m is None:
        return SuiteOptions()
    step = m.get("step", "auto")
    step = None if step in ("auto", None) else r.number(step, "options.step", positive=True)
    max_error = m.get("max_error")
    if max_error is not None:
        max_error = r.number(max_error, "options.max_error", positive=True)
    rate = r.number(m.get("record_rate", 10.0), "options.record_rate", positive=True) or 10.0
    return SuiteOptions(
        step=step,
        integrator=r.text(m.get("integrator", "auto"), "options.integrator") or "auto",
        seed=r.integer(m.get("seed", 0), "options.seed") or 0,
        backend=r.text(m.get("backend", "fast"), "options.backend") or "fast",
        max_error=max_error,
        record_rate=rate,
    )


def _measures(r: _Reader, value: object) -> tuple[str, ...]:
    from modarm.benchmark.measures import Measure

    names = [m.value for m in Measure]
    out = []
    for i, m in enumerate(r.items(value, "measures")):
        if not r.text(m, f"measures[{i}]"):
            continue
        if m not in names:
            r.problem(f"measures[{i}]", f"unknown measure '{m}'", allowed=", ".join(names))
        elif m not in out:
            out.append(m)
    return tuple(out)


def _unique(r: _Reader, entries: list, what: str) -> None:
    seen: dict[str, str] = {}
    for e in entries:
        if e.name in seen:
            r.problem(
                e.key, f"{what} name '{e.name}' is also {seen[e.name]}'s; give each its own 'name'"
            )
        seen.setdefault(e.name, e.key)


def parse_suite(document: Document, *, base_dir: str | Path = ".") -> Suite:
    """The :class:`Suite` of a parsed document.

    Raises:
        SuiteError: every problem of form the document has, at once.
    """
    r = _Reader(document)
    top = r.mapping(document.data, "", TOP_KEYS)
    if top is None:
        raise SuiteError.collect(r.problems, source=document.source)
    name = r.text(top.get("suite"), "suite", name=True)
    duration = r.number(top.get("duration", DEFAULT_DURATION), "duration", positive=True)
    settle_v = top.get("settle", "default")
    settle = None if settle_v == "default" else r.number(settle_v, "settle")
    if settle is not None and duration is not None and not 0.0 <= settle < duration:
        r.problem(
            "settle", f"the settling time must be in [0, duration = {duration:g}) s, got {settle:g}"
        )
    base = Path(base_dir)
    modules = tuple(
        str((base / m).resolve())
        for i, m in enumerate(r.items(top.get("modules"), "modules"))
        if r.text(m, f"modules[{i}]")
    )

    def entries(key: str, read, default: list) -> list:
        raw = top.get(key, default)
        out = [read(r, item, f"{key}[{i}]") for i, item in enumerate(r.items(raw, key))]
        if not raw and key == "assemblies":
            r.problem(key, "a suite needs at least one assembly")
        return [e for e in out if e is not None]

    assemblies = entries("assemblies", _assembly, [])
    controllers = entries("controllers", _controller, ["fuzzy"])
    profiles = entries("profiles", _profile, ["ideal"])
    tasks = entries("tasks", _task, ["default"])
    for what, es in (("controller", controllers), ("profile", profiles), ("task", tasks)):
        _unique(r, es, what)
    options = _options(r, top.get("options"))
    rank = r.text(top.get("rank", "max_abs_e"), "rank") or "max_abs_e"
    measures = _measures(r, top.get("measures"))
    desc = top.get("description", "")
    if not isinstance(desc, str):
        r.problem("description", f"expected a text, got {desc!r}")
        desc = ""
    if r.problems:
        raise SuiteError.collect(r.problems, source=document.source)
    return Suite(
        name=name,
        assemblies=tuple(assemblies),
        controllers=tuple(controllers),
        profiles=tuple(profiles),
        tasks=tuple(tasks),
        duration=duration,
        settle=settle,
        description=desc.strip(),
        modules=modules,
        options=options,
        rank=rank,
        measures=measures,
        source=document.source,
        base_dir=base,
        document=document,
    )


def load_suite(path: str | Path) -> Suite:
    """Read and check the form of the suite file at ``path`` (names are resolved later).

    Raises:
        SuiteError: the file is missing, not YAML, or malformed (every problem at once).
    """
    p = Path(path)
    if not p.is_file():
        raise SuiteError("no such suite file", source=str(p))
    doc = load_document(p.read_text(encoding="utf-8"), source=str(p))
    return parse_suite(doc, base_dir=p.resolve().parent)
