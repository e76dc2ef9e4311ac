"""The compiled driver, specialised per controller kernel set, cached on disk by content.

The driver (:func:`modarm.sim.driver.run_chunk`) is compiled once per controller kernel
set (the class's kernels, :meth:`~modarm.control.kernel.KernelController.kernels`): the
controller's kernels are compiled (inlined) into it, so a user's controller runs as fast
as a built-in one. Route: for each kernel set a small Python module is generated
(:func:`driver_module`) in the kernel cache (:func:`cache_dir`)::

    <cache>/kernels/modarm_kernel_<stamp>.py    # imports the kernels, defines
        class Handle(NamedTuple): tab           # the controller's handle in the core
        BINDING = bind(Handle, kernels)          # modarm.sim.dispatch: what the core calls
        run_chunk = njit(cache=True, ...)(...)   # the driver, specialised by Handle's type

``<stamp>`` is the SHA-256 of everything the compiled code is made of: the driver's own
sources (:data:`CORE_MODULES`), the source files of the kernels and of every function
they reach by name (:func:`kernel_sources`, the user's files included), and the numba,
numpy and Python versions. numba's own on-disk cache (``cache=True``, public behaviour)
then stores the machine code beside the generated file and checks it against that
file, which is never rewritten: an edit of any of those sources gives another stamp,
another module, a fresh compile; a stale kernel can never load.

Compiled on first use (announced by :mod:`modarm.sim.loop`; the built-in controllers
ahead by ``scripts/install.sh``); ``nogil`` so that the runs of a batch can share threads.
"""

from __future__ import annotations

import ast
import contextlib
import fcntl
import functools
import hashlib
import importlib
import importlib.util
import os
import sys
import tempfile
import types as pytypes
from collections.abc import Callable
from pathlib import Path

import numba
import numpy as np

from modarm.control.kernel import is_kernel
from modarm.errors import ControllerKernelError
from modarm.plant import aba as A
from modarm.sim import dispatch

CORE_MODULES = (
    "modarm.control.law",
    "modarm.control.model",
    "modarm.control.trajectories",
    "modarm.control.closed_form",
    "modarm.control.kernel",
    "modarm.plant.friction",
    "modarm.control.ppoly_kernel",
    "modarm.fuzzy.kernels",
    "modarm.sim.core",
    "modarm.sim.dispatch",
    "modarm.sim.divergence",
    "modarm.sim.driver",
    "modarm.sim.integrators",
    "modarm.sim.layout",
    "modarm.sim.stiff",
    "modarm.sim.plant_eval",
    "modarm.sim.recording",
    "modarm.sim.compiled",
    "modarm.plant.aba",
    "modarm.actuation.hooks",
    "modarm.actuation.laws",
    "modarm.actuation.layout",
)
"""Every module whose code the driver compiles in, ``modarm.control.kernel`` included (its
:func:`~modarm.control.kernel.kernel` decorator sets the compile options of every kernel).
tests/test_compiled_cache.py checks that the driver reaches no other file by name;
tests/test_compiled_stamp.py that these modules import nothing compiled code could read
(a number, an array, a compiled function) from a module outside the list."""
CORE_SOURCES = tuple(Path(importlib.import_module(m).__file__).resolve() for m in CORE_MODULES)

CACHE_ENV = "MODARM_CACHE_DIR"
"""Environment variable: the root of modarm's caches (default ``$XDG_CACHE_HOME/modarm``,
else ``~/.cache/modarm``); the generated driver modules live in its ``kernels/``."""

KEEP_MODULES = 64
"""Generated modules kept in the cache (the least recently created beyond are removed)."""

JIT_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy", "_nrt": False}
"""The driver's compile options. ``_nrt=False``: the driver allocates nothing, and with
reference counting every call of a kernel pays an atomic increment / decrement pair per
array argument (4x the cost of the membership grades). A compiled call passes a
NamedTuple argument flattened, word by word, so the small kernels called inside F(t, x)
are ``register_jitable(forceinline=True)`` (LLVM inlines them)."""

SKIP_PACKAGES = frozenset({"numpy", "numba", "llvmlite", "pinocchio", "scipy"})
"""Packages whose sources are not hashed (their versions are)."""


def cache_dir() -> Path:
    """The directory of the generated driver modules (created; a temporary one, with a
    note on stderr, when the configured one cannot be written)."""
    env = os.environ.get(CACHE_ENV)
    if env:
        root = Path(env)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        root = (Path(xdg) if xdg else Path.home() / ".cache") / "modarm"
    path = root / "kernels"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".write-test-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        return path
    except OSError as err:
        tmp = Path(tempfile.gettempdir()) / f"modarm-kernels-{os.getuid()}"
        tmp.mkdir(parents=True, exist_ok=True)
        print(
            f"modarm: note: kernel cache {path} is not writable ({err}); using {tmp} "
            f"(set {CACHE_ENV} to choose another)",
            file=sys.stderr,
        )
        return tmp


def _function(obj: object) -> pytypes.FunctionType | None:
    """The Python function behind obj (a function or a numba dispatcher), else None."""
    if isinstance(obj, pytypes.FunctionType):
        return obj
    py = getattr(obj, "py_func", None)
    return py if isinstance(py, pytypes.FunctionType) else None


def _names(code: pytypes.CodeType) -> set[str]:
    out = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, pytypes.CodeType):
            out |= _names(c)
    return out


def _skipped(module: str | None) -> bool:
    return (module or "").split(".")[0] in SKIP_PACKAGES


def _frozen(obj: object) -> bool:
    """A global numba freezes into the machine code (a number, a tuple, an array, ...)."""
    return obj is not None and not (
        isinstance(obj, pytypes.ModuleType | type) or callable(obj) or _function(obj)
    )


@functools.cache
def _imported_names(filename: str) -> dict[str, str]:
    """{name bound in the file: the module it was imported from} of ``from X import name``."""
    try:
        tree = ast.parse(Path(filename).read_text())
    except (OSError, SyntaxError, ValueError):
        return {}
    out = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and not node.level:
            for a in node.names:
                out[a.asname or a.name] = node.module
    return out


def _module_file(module: pytypes.ModuleType | None) -> Path | None:
    """The Python source of a module that is neither the standard library's (the Python
    version is in the stamp) nor compiled; else None."""
    f = getattr(module, "__file__", None)
    name = getattr(module, "__name__", "").split(".")[0]
    if not f or not f.endswith(".py") or name in sys.stdlib_module_names:
        return None
    return Path(f).resolve() if os.path.isfile(f) else None


def _constant_files(fn: pytypes.FunctionType, names: set[str]) -> set[Path]:
    """The files the frozen globals ``fn`` reads come from: ``from X import K`` and ``X.K``."""
    out = set()
    origin = _imported_names(fn.__code__.co_filename)
    for k in names:
        obj = fn.__globals__.get(k)
        if isinstance(obj, pytypes.ModuleType) and not _skipped(obj.__name__):
            if any(_frozen(getattr(obj, a, None)) for a in names):
                out.add(_module_file(obj))
        elif _frozen(obj) and k in origin and not _skipped(origin[k]):
            out.add(_module_file(sys.modules.get(origin[k])))
    return out - {None}


def kernel_sources(kernels: dict[str, Callable | None]) -> tuple[Path, ...]:
    """The source files of the kernels and of every function they reach: through global
    names, attributes of modules named in their code (``law.pd_law``) and closure cells,
    recursively, and the files of the numbers, tuples and arrays they read as globals
    (numba freezes those into the machine code); numpy, numba and the like excluded
    (their versions are in the stamp)."""
    files: set[Path] = set()
    seen: set[int] = set()
    todo = [fn for fn in kernels.values() if fn is not None]
    while todo:
        fn = _function(todo.pop())
        if fn is None or id(fn) in seen or _skipped(fn.__module__):
            continue
        seen.add(id(fn))
        if os.path.isfile(fn.__code__.co_filename):
            files.add(Path(fn.__code__.co_filename).resolve())
        names = _names(fn.__code__)
        files |= _constant_files(fn, names)
        cells = [c.cell_contents for c in (fn.__closure__ or ()) if _filled(c)]
        for obj in [fn.__globals__.get(k) for k in names] + cells:
            if isinstance(obj, pytypes.ModuleType):
                if not _skipped(obj.__name__):
                    todo.extend(getattr(obj, k, None) for k in names)
            elif obj is not None:
                todo.append(obj)
    return tuple(sorted(files))


def _filled(cell) -> bool:
    try:
        cell.cell_contents  # noqa: B018 - an empty cell raises
    except ValueError:
        return False
    return True


def _importable(fn: Callable, role: str, owner: str) -> tuple[str, str]:
    """(module, qualname) by which the generated module imports ``fn``."""
    qual = getattr(fn, "__qualname__", "")
    mod = getattr(fn, "__module__", None)
    if not mod or "<locals>" in qual or "<lambda>" in qual:
        raise ControllerKernelError(
            f"{role} '{qual or fn!r}' must be a module-level function or a class attribute "
            "(the compiled driver imports it by name)",
            controller=owner,
        )
    return mod, qual


def kernel_stamp(shape: str, kernels: dict[str, Callable | None], owner: str) -> str:
    """The SHA-256 (hex) of a kernel set's compiled code (see the module docstring)."""
    h = hashlib.sha256()
    h.update(f"modarm-driver 1|{shape}|numba {numba.__version__}|numpy {np.__version__}|".encode())
    h.update(f"python {sys.version_info[:3]}|{sys.implementation.cache_tag}|".encode())
    for role in sorted(kernels):
        fn = kernels[role]
        ident = "-" if fn is None else ":".join(_importable(fn, role, owner))
        h.update(f"{role}={ident}|".encode())
    for path in sorted(set(CORE_SOURCES) | set(kernel_sources(kernels))):
        h.update(str(path).encode() + b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


TEMPLATE = '''"""Generated by modarm.sim.compiled for controller {owner}: do not edit.

The compiled simulation driver with the kernels
{listing}
compiled in (shape: {shape}). Stamp {stamp}: the SHA-256 of these kernels' sources, of
everything they call, of the driver's sources and of the numba / numpy / Python versions;
numba caches the machine code beside this file (__pycache__).
"""

from typing import NamedTuple

from numba import njit

from modarm.sim import compiled as _compiled
from modarm.sim import dispatch as _dispatch
from modarm.sim import driver as _driver

KERNELS = {{
{imports}
}}


class Handle(NamedTuple):
    """The controller's handle in the core: its tables."""

    tab: object


BINDING = _compiled.bind(Handle, {shape!r}, KERNELS, {owner!r})


@njit(**_compiled.JIT_OPTIONS)
def run_chunk(plant, ct, w, R, rt, k0, m, opt, rec, met):
    return _driver.run_chunk(plant, ct, w, R, rt, k0, m, opt, rec, met)


@njit(**_compiled.JIT_OPTIONS)
def probe(ct, lay, t, ref, meas, y, u, dy):
    _dispatch.controller_command(ct, lay, t, ref, meas, y, u, dy)


_compiled.best_effort_cache(run_chunk)
_compiled.best_effort_cache(probe)
'''


def bind(handle: type, shape: str, kernels: dict, owner: str) -> dispatch.Binding:
    """Register the :class:`~modarm.sim.dispatch.Binding` of a generated handle class."""
    if shape == "joint":
        command = dispatch.joint_command(kernels["joint_kernel"])
        stiff = dispatch.joint_stiff(kernels.get("stiff_kernel"))
    elif shape == "vector":
        command = dispatch.vector_command(kernels["vector_kernel"])
        stiff = dispatch.no_stiff
    else:
        raise ControllerKernelError(
            f"unknown kernel shape '{shape}'; valid: joint, vector", controller=owner
        )
    b = dispatch.Binding(command, stiff, dict(kernels), owner)
    dispatch.BINDINGS[handle] = b
    return b


def kernel_import(module: str, qualname: str) -> Callable:
    """The function ``module.qualname`` (the generated modules import kernels with it)."""
    obj: object = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


_MODULES: dict[str, pytypes.ModuleType] = {}


def kernel_shape(controller_class: type) -> tuple[str, dict[str, Callable | None]]:
    """("joint" | "vector", kernels) of a controller class.

    Raises:
        ControllerKernelError: not a :class:`~modarm.control.kernel.KernelController`.
    """
    from modarm.control.kernel import CentralizedLaw, DecentralizedLaw

    if issubclass(controller_class, DecentralizedLaw):
        return "joint", controller_class.kernels()
    if issubclass(controller_class, CentralizedLaw):
        return "vector", controller_class.kernels()
    raise ControllerKernelError(
        "has no compiled form (neither a DecentralizedLaw nor a CentralizedLaw)",
        controller=controller_class.__name__,
    )


def driver_module(controller_class: type) -> pytypes.ModuleType:
    """The generated module of ``controller_class``'s kernel set (written once, imported
    once per process); see the module docstring.

    Raises:
        ControllerKernelError: no compiled form, or a kernel that cannot be imported by name.
    """
    shape, kernels = kernel_shape(controller_class)
    owner = f"{controller_class.__module__}.{controller_class.__qualname__}"
    for role, fn in kernels.items():
        if fn is not None and not is_kernel(fn):  # pragma: no cover - kernels() marks them
            raise ControllerKernelError(f"{role} is not a kernel", controller=owner)
    stamp = kernel_stamp(shape, kernels, owner)
    name = f"modarm_kernel_{stamp[:32]}"
    mod = _MODULES.get(name)
    if mod is not None:
        return mod
    folder = cache_dir()
    path = folder / f"{name}.py"
    if not path.exists():
        listing = "\n".join(
            f"    {role}: {'none' if fn is None else '.'.join(_importable(fn, role, owner))}"
            for role, fn in kernels.items()
        )
        imports = "\n".join(
            f"    {role!r}: None,"
            if fn is None
            else f"    {role!r}: _compiled.kernel_import{_importable(fn, role, owner)!r},"
            for role, fn in kernels.items()
        )
        text = TEMPLATE.format(
            owner=owner, listing=listing, shape=shape, stamp=stamp, imports=imports
        )
        _write_once(path, text)
        _prune(folder, keep=path)
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod  # before exec: numba's cache index pickles Handle by reference
    try:
        spec.loader.exec_module(mod)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    _MODULES[name] = mod
    return mod


def _write_once(path: Path, text: str) -> None:
    """Write ``path`` atomically unless it exists (never rewritten: numba checks the cached
    machine code against the file's modification time)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".gen-", suffix=".py")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        with contextlib.suppress(FileExistsError):
            os.link(tmp, path)
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


def _prune(folder: Path, keep: Path) -> None:
    """Remove the oldest generated modules (and their machine code) beyond KEEP_MODULES."""
    mods = sorted(folder.glob("modarm_kernel_*.py"), key=lambda p: p.stat().st_mtime)
    for old in mods[: max(0, len(mods) - KEEP_MODULES)]:
        if old == keep:
            continue
        for f in [old, *(folder / "__pycache__").glob(f"{old.stem}.*")]:
            with contextlib.suppress(OSError):
                f.unlink()


@contextlib.contextmanager
def _index_lock(index_path: str | None):
    """Hold an exclusive lock on ``<index_path>.lock`` (none when the path is unknown).

    numba saves a new signature by reading the index, choosing the first free data-file
    number and writing the index back: two processes saving different signatures of one
    function at once (two test workers, two ``reproduce`` workers) would both take number 1
    and one index would map its signature to the other's machine code. Under this lock the
    read-modify-write is whole; readers need none (index and data files are each replaced
    atomically, and a data file number names one signature for the index's lifetime)."""
    if index_path is None:  # pragma: no cover - numba internals
        yield
        return
    os.makedirs(os.path.dirname(index_path), exist_ok=True)
    with open(f"{index_path}.lock", "ab") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        yield  # closing the file releases the lock


def best_effort_cache(dispatcher) -> None:
    """A cache that cannot be written (full disk, file-size limit, read-only tree) or read
    (an index pickled with classes that have since moved) is not an error: the kernel is
    compiled (again) and the index rewritten. Saves from concurrent processes are
    serialised (:func:`_index_lock`)."""
    cache = getattr(dispatcher, "_cache", None)
    save = getattr(cache, "save_overload", None)
    index_file = getattr(cache, "_cache_file", None)
    load_index = getattr(index_file, "_load_index", None)
    if save is None or load_index is None:  # pragma: no cover - numba internals
        return
    index_path = getattr(index_file, "_index_path", None)

    def save_overload(sig, data):
        with contextlib.suppress(OSError), _index_lock(index_path):
            save(sig, data)

    def robust_load_index():
        try:
            return load_index()
        except (AttributeError, ImportError, EOFError, ValueError, TypeError):
            return {}  # unreadable index: as if empty

    cache.save_overload = save_overload
    index_file._load_index = robust_load_index  # noqa: SLF001


def is_cached(module: pytypes.ModuleType) -> bool:
    """The module's driver is compiled in this process or has machine code on disk."""
    disp = module.run_chunk
    if disp.signatures:
        return True
    try:
        index = Path(disp._cache._cache_file._index_path)  # noqa: SLF001 - numba internals
    except AttributeError:
        return False
    return index.exists()


for _d in (A.aba, A.rnea):
    best_effort_cache(_d)
