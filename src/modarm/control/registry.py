"""The one set of controller names: the built-ins, installed plugins and the user's files.

A controller is named on the command line (``modarm simulate --controller NAME``), in
the studies, the sweep and the studio by one of:

* a built-in name, :data:`BUILTIN`: ``fuzzy`` (the paper's law), ``pd``, ``pid``, ``ct``;
* the name of an installed plugin: an entry point of the group :data:`ENTRY_POINT_GROUP`
  (``modarm.controllers``) in a package's metadata, e.g. in its ``pyproject.toml``::

      [project.entry-points."modarm.controllers"]
      my_pid = "my_package.laws:DecentralizedPID"

* ``path/to/file.py:ClassName``: a class in a Python file (imported from that file);
* ``package.module:ClassName``: a class in an importable module.

Each resolves to a :class:`ControllerSource` (the class and where it came from) or
fails with :class:`~modarm.errors.UnknownControllerError` saying what was looked for,
where, and the valid names. :func:`build` constructs the controller from a reference,
the plant and keyword parameters (``--param kp=300,200``: :func:`parse_params`),
passing the plant to a constructor that takes one (``plant``: a model-based law's model)
and the run's actuator profile to one that takes ``drive`` (a law designed for the drive it
runs on, e.g. ``fuzzy_sampled``); neither is a ``--param``.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.metadata
import importlib.util
import inspect
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from modarm.control.base import Controller
from modarm.control.baselines import ComputedTorqueController, PDController, PIDController
from modarm.control.decentralized import DecentralizedController
from modarm.errors import ControllerConfigError, UnknownControllerError

ENTRY_POINT_GROUP = "modarm.controllers"
"""The entry-point group of installed controller plugins."""

BUILTIN: dict[str, type] = {
    "fuzzy": DecentralizedController,
    "pd": PDController,
    "pid": PIDController,
    "ct": ComputedTorqueController,
}
"""The built-in controllers by name (the values of :class:`~modarm.control.ControllerKind`)."""

FILE_MODULE_PREFIX = "modarm_user_controllers"
"""Python files named by path are imported as ``<prefix>.<stem>_<hash of the path>``, the
same name in every process (the compiled driver's cache refers to their classes by it)."""


@dataclass(frozen=True)
class ControllerSource:
    """A resolved controller name.

    Attributes:
        spec: the name as given. cls: the controller class. origin: where it was found
            ("built-in", "entry point ...", "file ...", "module ...").
    """

    spec: str
    cls: type
    origin: str

    @property
    def name(self) -> str:
        """The controller's own name (its class's ``name``)."""
        return str(getattr(self.cls, "name", self.cls.__name__))


def installed() -> dict[str, importlib.metadata.EntryPoint]:
    """The entry points of :data:`ENTRY_POINT_GROUP` by name."""
    return {ep.name: ep for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)}


def controller_names() -> list[str]:
    """The built-in names, then the installed plugins' (sorted)."""
    return [*BUILTIN, *sorted(n for n in installed() if n not in BUILTIN)]


def _checked_class(obj: object, spec: str, looked: str) -> type:
    if not (inspect.isclass(obj) and issubclass(obj, Controller)):
        raise UnknownControllerError(
            f"found {obj!r}, which is not a modarm.control.Controller subclass",
            spec=spec,
            looked=looked,
        )
    return obj


def load_file(path: Path, spec: str) -> object:
    """Import the Python file ``path`` (once per process, under :data:`FILE_MODULE_PREFIX`)."""
    path = path.resolve()
    digest = hashlib.sha256(str(path).encode()).hexdigest()[:12]
    stem = "".join(c if c.isalnum() else "_" for c in path.stem)
    name = f"{FILE_MODULE_PREFIX}.{stem}_{digest}"
    mod = sys.modules.get(name)
    if mod is not None:
        return mod
    if FILE_MODULE_PREFIX not in sys.modules:
        pkg = importlib.util.module_from_spec(
            importlib.machinery.ModuleSpec(FILE_MODULE_PREFIX, None)
        )
        pkg.__path__ = []
        sys.modules[FILE_MODULE_PREFIX] = pkg
    mspec = importlib.util.spec_from_file_location(name, path)
    if mspec is None or mspec.loader is None:
        raise UnknownControllerError("not a Python file", spec=spec, looked=f"file {path}")
    mod = importlib.util.module_from_spec(mspec)
    sys.modules[name] = mod
    try:
        mspec.loader.exec_module(mod)
    except Exception as err:
        sys.modules.pop(name, None)
        raise UnknownControllerError(
            f"importing the file failed: {type(err).__name__}: {err}",
            spec=spec,
            looked=f"file {path}",
        ) from err
    return mod


def _attribute(mod: object, attr: str, spec: str, looked: str) -> type:
    obj = mod
    for part in attr.split("."):
        if not hasattr(obj, part):
            names = sorted(
                k
                for k, v in vars(mod).items()
                if inspect.isclass(v) and issubclass(v, Controller) and v.__module__ == mod.__name__
            )
            raise UnknownControllerError(
                f"no attribute '{attr}'"
                + (f"; controllers there: {', '.join(names)}" if names else ""),
                spec=spec,
                looked=looked,
            )
        obj = getattr(obj, part)
    return _checked_class(obj, spec, looked)


def resolve(spec: str) -> ControllerSource:
    """The controller named ``spec`` (see the module docstring).

    Raises:
        UnknownControllerError: nothing of that name; the message says where it looked.
    """
    spec = spec.strip()
    if spec in BUILTIN:
        return ControllerSource(spec, BUILTIN[spec], "built-in")
    if ":" in spec:
        left, attr = spec.rsplit(":", 1)
        if not attr:
            raise UnknownControllerError(
                "no class name after ':'", spec=spec, looked="FILE.py:Class or module:Class"
            )
        if left.endswith(".py") or "/" in left or "\\" in left:
            path = Path(left).expanduser()
            looked = f"file {path.resolve()}"
            if not path.is_file():
                raise UnknownControllerError("the file does not exist", spec=spec, looked=looked)
            return ControllerSource(
                spec, _attribute(load_file(path, spec), attr, spec, looked), looked
            )
        looked = f"module {left} (importable from sys.path)"
        try:
            mod = importlib.import_module(left)
        except ImportError as err:
            raise UnknownControllerError(
                f"cannot import it: {err}", spec=spec, looked=looked
            ) from err
        return ControllerSource(spec, _attribute(mod, attr, spec, looked), looked)
    eps = installed()
    looked = f"the built-ins and the entry points of group '{ENTRY_POINT_GROUP}'"
    if spec not in eps:
        raise UnknownControllerError(
            "no built-in or installed controller of that name (a file: FILE.py:Class)",
            spec=spec,
            looked=looked,
            allowed=controller_names(),
        )
    ep = eps[spec]
    where = f"entry point '{spec}' = {ep.value} of group '{ENTRY_POINT_GROUP}'"
    try:
        obj = ep.load()
    except Exception as err:
        raise UnknownControllerError(
            f"loading it failed: {type(err).__name__}: {err}", spec=spec, looked=where
        ) from err
    return ControllerSource(spec, _checked_class(obj, spec, where), where)


def _number(text: str) -> float:
    t = text.strip().lower()
    if t in ("inf", "+inf", "infinity"):
        return math.inf
    if t in ("-inf", "-infinity"):
        return -math.inf
    return float(t)


def parse_params(items: list[str] | tuple[str, ...]) -> dict[str, object]:
    """``["kp=300,200", "kd=40"]`` -> {"kp": (300.0, 200.0), "kd": 40.0} (numbers, or
    comma-separated numbers for per-joint values; anything else stays text).

    Raises:
        ControllerConfigError: an item without '=' or a parameter given twice.
    """
    out: dict[str, object] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ControllerConfigError(f"--param '{item}': expected NAME=VALUE[,VALUE...]")
        if key in out:
            raise ControllerConfigError(f"--param '{key}' is given twice")
        parts = [p for p in value.split(",")]
        try:
            nums = tuple(_number(p) for p in parts)
            out[key] = nums[0] if len(nums) == 1 else nums
        except ValueError:
            out[key] = value
    return out


CORE_PASSED = ("plant", "drive")
"""Constructor parameters the core passes itself (never ``--param``): the plant and the run's
actuator profile."""


def build(cls: type, reference, plant, params: dict | None = None, drive=None) -> Controller:
    """``cls(reference, [plant=plant,] [drive=drive,] **params)``: a controller of ``cls``
    tracking ``reference``; ``plant`` is passed when the constructor has a ``plant``
    parameter, ``drive`` (the run's :class:`~modarm.actuation.profile.ActuatorProfile`, None
    when the caller has none) when it has a ``drive`` parameter.

    Raises:
        ControllerConfigError: a parameter the constructor does not take (the message lists
            those it does), or a required one missing.
    """
    params = dict(params or {})
    sig = inspect.signature(cls)
    accepted = [
        p
        for p in list(sig.parameters.values())[1:]
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
    ]
    names = [p.name for p in accepted if p.name not in CORE_PASSED]
    takes_any = any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values())
    unknown = sorted(set(params) - set(names))
    if unknown and not takes_any:
        raise ControllerConfigError(
            f"controller '{cls.__name__}' takes no parameter {', '.join(map(repr, unknown))}; "
            f"its parameters: {', '.join(names) or '(none)'}"
        )
    kwargs = dict(params)
    if "plant" in sig.parameters:
        kwargs["plant"] = plant
    if "drive" in sig.parameters:
        kwargs["drive"] = drive
    missing = [p.name for p in accepted if p.default is p.empty and p.name not in kwargs]
    if missing:
        raise ControllerConfigError(
            f"controller '{cls.__name__}' needs {', '.join(missing)} (--param NAME=VALUE)"
        )
    return cls(reference, **kwargs)
