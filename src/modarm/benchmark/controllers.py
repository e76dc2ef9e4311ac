"""The controllers of a suite: every ``controllers:`` entry, its grid expanded.

Each :class:`~modarm.benchmark.suite.ControllerEntry` gives one :class:`SuiteController`
per combination of its grid (the cartesian product, in the file's order), named
``NAME[k1=v1 k2=v2]`` when it has a grid. A suite controller is the set of
``modarm simulate`` options (:class:`~modarm.sim.composition.RunOptions` fields) that
select and parametrise it:

* ``fuzzy``: the paper's law; parameters ``rho`` (attenuation level of eq. 30), ``k``
  (K_i = [k1, k2] of eq. 30), ``robust`` (the named robust modification, on/off);
* the built-in baselines ``pd``, ``pid`` and ``ct``: the gain set ``gains`` (paper or fair;
  the suite default is ``fair``, the fuzzy law's linear part, :data:`DEFAULT_GAINS`) and
  their constructors' parameters (``kp``, ``kd``, ``ki``, ``u_max``, ``t_track``,
  ``mass_scale``: ``modarm simulate --param``);
* any other controller by name (:mod:`modarm.control.registry`: an installed entry point,
  ``FILE.py:Class`` relative to the suite, ``module:Class``) with its constructor's
  parameters; a file's content is part of its cells' keys.

Every name and parameter is checked here, before anything runs; a wrong one is a
:class:`SuiteError` at its entry listing what is valid.
"""

from __future__ import annotations

import hashlib
import inspect
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

from modarm.benchmark.suite import ControllerEntry, Suite
from modarm.control import ControllerKind, GainSet
from modarm.errors import ModarmError, SuiteError

DEFAULT_GAINS = GainSet.FAIR
"""The baselines' gain set of a suite entry without ``gains``: the fair gains (the fuzzy
law's linear part, :meth:`~modarm.control.ControllerParams.fair_gains`), so a baseline is
not handicapped by the paper's K = [4, 10]."""

FUZZY_PARAMS = ("rho", "k", "robust")
"""The parameters of the fuzzy controller a suite may set."""


@dataclass(frozen=True)
class SuiteController:
    """One controller of the suite, with everything that selects it.

    Attributes:
        name: the report's name (``fuzzy_rho[rho=0.1]``).
        entry: the entry it came from.
        options: :class:`~modarm.sim.composition.RunOptions` fields, (name, value) pairs.
        source: SHA-256 of a controller file's content ("" for built-ins and installed
            controllers): part of its cells' keys, so an edited file is a new run.
    """

    name: str
    entry: ControllerEntry
    options: tuple[tuple[str, object], ...]
    source: str = ""


def _text(v: object) -> str:
    if isinstance(v, tuple):
        return ",".join(_text(x) for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v).lower() if isinstance(v, bool) else str(v)


def _fuzzy_fields(suite: Suite, key: str, params: dict) -> dict:
    out: dict = {}
    for name, value in params.items():
        at = f"{key}.{name}"
        if name == "rho":
            if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
                raise suite.error(at, f"rho must be a number > 0, got {value!r}")
            out["rho"] = float(value)
        elif name == "k":
            ok = isinstance(value, tuple) and len(value) == 2
            ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
            if not ok or not all(math.isfinite(v) and v > 0 for v in value):
                raise suite.error(at, f"k must be [k1, k2], two numbers > 0, got {value!r}")
            out["k"] = (float(value[0]), float(value[1]))
        elif name == "robust":
            if not isinstance(value, bool):
                raise suite.error(at, f"robust must be true or false, got {value!r}")
            out["robust"] = value
        else:
            raise suite.error(
                at,
                f"the fuzzy controller has no parameter '{name}'",
                allowed=", ".join(FUZZY_PARAMS),
            )
    return out


BUILTIN_CLASSES = {
    ControllerKind.PD: "PDController",
    ControllerKind.PID: "PIDController",
    ControllerKind.CT: "ComputedTorqueController",
}
"""The built-in baselines' classes (their constructors' parameters are a suite's params)."""


def _kind(suite: Suite, entry: ControllerEntry) -> tuple[ControllerKind | str, type | None, str]:
    """(kind or spec, the class whose constructor takes the params, the file digest)."""
    from modarm.control import registry

    kinds = {k.value: k for k in ControllerKind}
    at = f"{entry.key}.controller" if entry.name != entry.controller else entry.key
    if entry.controller in kinds:
        kind = kinds[entry.controller]
        if kind is ControllerKind.FUZZY:
            return kind, None, ""
        import modarm.control as control

        return kind, getattr(control, BUILTIN_CLASSES[kind]), ""
    spec = entry.controller
    path, sep, attr = spec.rpartition(":")
    file_digest = ""
    if sep and path.endswith(".py"):
        file = Path(path)
        if not file.is_absolute():
            file = (Path(suite.source).parent / file).resolve()
        spec = f"{file}:{attr}"
        if file.is_file():
            file_digest = hashlib.sha256(file.read_bytes()).hexdigest()
    try:
        source = registry.resolve(spec)
    except ModarmError as err:
        raise suite.error(
            at,
            f"unknown controller '{entry.controller}': {err}",
            allowed=", ".join(registry.controller_names()),
        ) from None
    return spec, source.cls, file_digest


def _number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _param_value(suite: Suite, at: str, value: object) -> object:
    """A constructor parameter as ``--param`` gives it: a float, a tuple of floats (per
    joint) or a text."""
    if _number(value):
        return float(value)
    if isinstance(value, tuple) and value and all(_number(v) for v in value):
        return tuple(float(v) for v in value)
    if isinstance(value, str) and value and "," not in value:
        return value
    raise suite.error(
        at, f"a controller parameter is a number, a list of numbers or a word, got {value!r}"
    )


def constructor_parameters(cls: type) -> tuple[list[str], bool]:
    """The keyword parameters ``cls(reference, ...)`` takes (``plant`` and ``drive``, which
    the core passes, and ``label`` left out) and whether it takes any (``**kwargs``)."""
    from modarm.control.registry import CORE_PASSED

    sig = inspect.signature(cls)
    params = list(sig.parameters.values())[1:]
    names = [
        p.name
        for p in params
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
        and p.name not in (*CORE_PASSED, "label")
    ]
    return names, any(p.kind is p.VAR_KEYWORD for p in params)


def _constructor_fields(suite: Suite, key: str, cls: type, params: dict, grid: list) -> dict:
    names, takes_any = constructor_parameters(cls)
    out = []
    for name, value in params.items():
        at = f"{key}.grid" if name in grid else f"{key}.params"
        if name not in names and not takes_any:
            raise suite.error(
                f"{at}.{name}",
                f"controller '{cls.__name__}' takes no parameter '{name}'",
                allowed=", ".join(names) or "(none)",
            )
        out.append((name, _param_value(suite, f"{at}.{name}", value)))
    return {"controller_params": tuple(out)} if out else {}


def expand_controller(suite: Suite, entry: ControllerEntry) -> list[SuiteController]:
    """The controllers of one entry (one per grid combination).

    Raises:
        SuiteError: an unknown controller, gain set or parameter, or a value out of range.
    """
    kind, cls, file_digest = _kind(suite, entry)
    fields: dict = {"controller": kind}
    if not isinstance(kind, ControllerKind) or kind is ControllerKind.FUZZY:
        if entry.gains is not None:
            raise suite.error(
                f"{entry.key}.gains",
                f"only the built-in baselines take a gain set (pd, pid, ct), not "
                f"'{entry.controller}'",
            )
    else:
        fields["gains"] = (
            suite.member(GainSet, entry.gains, f"{entry.key}.gains", "gain set")
            if entry.gains
            else DEFAULT_GAINS
        )
    fixed = dict(entry.params)
    names = [k for k, _ in entry.grid]
    out = []
    for values in itertools.product(*(v for _, v in entry.grid)):
        params = {**fixed, **dict(zip(names, values, strict=True))}
        if kind is ControllerKind.FUZZY:
            own = _fuzzy_fields(suite, f"{entry.key}.params", params)
        else:
            own = _constructor_fields(suite, entry.key, cls, params, names)
        label = entry.name
        if names:
            label += (
                "[" + " ".join(f"{k}={_text(v)}" for k, v in zip(names, values, strict=True)) + "]"
            )
        out.append(SuiteController(label, entry, tuple({**fields, **own}.items()), file_digest))
    return out


def resolve_controllers(suite: Suite) -> tuple[SuiteController, ...]:
    """Every controller of ``suite``.

    Raises:
        SuiteError: every problem of every entry at once.
    """
    problems: list[SuiteError] = []
    out: list[SuiteController] = []
    for entry in suite.controllers:
        try:
            out += expand_controller(suite, entry)
        except SuiteError as err:
            problems.append(err)
    names = [c.name for c in out]
    for c in out:
        if names.count(c.name) > 1:
            problems.append(suite.error(c.entry.key, f"two controllers are named '{c.name}'"))
            break
    if problems:
        raise SuiteError.collect(problems, source=suite.source)
    return tuple(out)
