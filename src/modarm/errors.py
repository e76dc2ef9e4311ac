"""The modarm exception hierarchy.

Every error raised on purpose by modarm derives from :class:`ModarmError`. Each
subclass also derives from the builtin category it belongs to (``ValueError``,
``LookupError``, ``RuntimeError``), so callers may catch either. Errors carry
the offending values as attributes and their messages name the file, module
instance, connector or joint involved and list the valid alternatives.
"""

from __future__ import annotations

from collections.abc import Iterable


def _alternatives(valid: Iterable[object], *, empty: str) -> str:
    """``a, b, c`` of ``valid``; ``empty`` (what to do instead) when there is nothing to
    list: a refusal never offers an empty list."""
    items = sorted({str(v) for v in valid})
    return ", ".join(items) if items else empty


class ModarmError(Exception):
    """Root of all modarm errors.

    Args:
        message: human-readable description.
        source: file the problem was found in, if any.
    """

    def __init__(self, message: str, *, source: str | None = None) -> None:
        self.source = source
        full = f"{source}: {message}" if source else message
        super().__init__(full)

    def __str__(self) -> str:
        # the message, always: an OSError subclass (MissingMeshError is a FileNotFoundError)
        # would otherwise print "[Errno None] None: 'file'" once a ``filename`` is set
        return str(self.args[0]) if self.args else ""


# --- module library -------------------------------------------------------------------------


class ModuleLibraryError(ModarmError):
    """A problem with the module library (``modules/``)."""


class ModuleFormatError(ModuleLibraryError, ValueError):
    """A module file is not well-formed URDF or lacks a required element.

    Attributes:
        line: line number reported by the parser, if known.
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        line: int | None = None,
        module: str | None = None,
    ):
        self.line = line
        self.module = module
        self.detail = message
        if module is not None:
            message = f"module '{module}': {message}"
        if line is not None:
            message = f"line {line}: {message}"
        super().__init__(message, source=source)


class UnknownModuleError(ModuleLibraryError, LookupError):
    """An assembly names a module the library does not have.

    Attributes:
        name: the name asked for. valid: every module name of the library.
        close: the closest valid names (difflib), best first.
        looked_in: the library's folders as ``"path (origin)"`` texts, in search order.
    """

    def __init__(
        self,
        name: str,
        valid: Iterable[str],
        *,
        source: str | None = None,
        instance: str | None = None,
        looked_in: Iterable[str] = (),
        hint: str = "",
    ):
        import difflib

        self.name = name
        self.valid = sorted(valid)
        self.close = difflib.get_close_matches(str(name), self.valid, n=3, cutoff=0.6)
        self.looked_in = tuple(looked_in)
        where = f"instance '{instance}': " if instance else ""
        guess = f" (did you mean {' or '.join(repr(c) for c in self.close)}?)" if self.close else ""
        looked = (
            f". Looked in: {'; '.join(self.looked_in)}. A module is a <name>.urdf file in one of "
            "these folders or their sub-folders; add a folder with --modules DIR "
            "(repeatable), a 'library:' list in the assembly file, or MODARM_MODULES=DIR1:DIR2"
            if self.looked_in
            else ""
        )
        super().__init__(
            f"{where}unknown module '{name}'{guess}{looked}{'; ' + hint if hint else ''}; "
            "valid modules: "
            + _alternatives(
                self.valid, empty="none, the library holds no module (check its folder)"
            ),
            source=source,
        )


class NonPhysicalInertiaError(ModuleLibraryError, ValueError):
    """A link's mass or inertia tensor is not physically realisable."""

    def __init__(self, message: str, *, module: str, link: str, source: str | None = None):
        self.module = module
        self.link = link
        super().__init__(f"module '{module}', link '{link}': {message}", source=source)


class MeshPathError(ModuleLibraryError, ValueError):
    """A mesh filename points outside the module's set folder (or uses a remote scheme)."""

    def __init__(self, filename: str, *, module: str, library: str, source: str | None = None):
        self.filename = filename
        self.module = module
        super().__init__(
            f"module '{module}': mesh '{filename}' escapes the module set folder '{library}'; "
            "mesh paths must be relative to the module file's folder and stay inside it",
            source=source,
        )


class MissingMeshError(ModuleLibraryError, FileNotFoundError):
    """A mesh file named by a module does not exist.

    Attributes:
        filename: the mesh path as written. module: the module. line: its line in the file.
    """

    def __init__(
        self,
        filename: str,
        *,
        module: str,
        folder: str,
        source: str | None = None,
        line: int | None = None,
    ):
        self.filename = filename
        self.module = module
        self.line = line
        at = f"line {line}: " if line is not None else ""
        super().__init__(
            f"{at}module '{module}': mesh '{filename}' not found in the module set folder "
            f"'{folder}'; put the file there (mesh paths are relative to the module file's "
            "folder) or remove the <mesh> (a <box>, <cylinder> or <sphere> needs no file)",
            source=source,
        )


class DuplicateModuleError(ModuleLibraryError, ValueError):
    """Two module files of one library (or of two folders of its search path) define the
    same module name."""

    def __init__(self, name: str, first: str, second: str, *, folders: Iterable[str] = ()):
        self.name = name
        self.files = (first, second)
        self.folders = tuple(folders)
        across = f" (folders {' and '.join(self.folders)})" if self.folders else ""
        super().__init__(
            f"module name '{name}' is defined twice: '{first}' and '{second}'{across}; "
            "module names must be unique across the library and every folder of its search "
            "path (rename one file and its <robot name>, or leave one folder off the path)"
        )


class LibraryFolderError(ModuleLibraryError, ValueError):
    """A folder of the module search path does not exist, is not a folder, or holds no module.

    Attributes:
        folder: the folder.
        origin: where it came from (``--modules``, ``MODARM_MODULES``, an assembly's or
            inventory's ``library:``, the shipped library).
    """

    def __init__(self, folder: str, message: str, *, origin: str = ""):
        self.folder = folder
        self.origin = origin
        by = f" (from {origin})" if origin else ""
        super().__init__(f"module library folder{by}: {message}", source=folder)


class MissingInertialError(ModuleLibraryError, ValueError):
    """A link with visual or collision geometry has no ``<inertial>`` (it would be massless)."""

    def __init__(self, *, module: str, link: str, source: str | None = None, line: int | None):
        self.module = module
        self.link = link
        self.line = line
        at = f"line {line}: " if line is not None else ""
        super().__init__(
            f"{at}module '{module}', link '{link}' has geometry but no <inertial>, so it "
            "would be massless; give it <inertial> with <origin> (the COM [m]), <mass> [kg] "
            "and <inertia> about the COM [kg.m^2], or, if it is massless on purpose (its mass "
            f'lumped into another link), declare it with <massless link="{link}"/>',
            source=source,
        )


class ZeroMassModuleError(ModuleLibraryError, ValueError):
    """A joint or link module has no mass at all (no ``<inertial>``, nothing declared
    massless); adapters and tools may be bare frames."""

    def __init__(self, *, module: str, links: Iterable[str], source: str | None = None):
        self.module = module
        self.links = tuple(links)
        super().__init__(
            f"module '{module}' (a joint or link module) has zero total mass: none of its links "
            f"({', '.join(self.links)}) has an <inertial>; give the link(s) that carry the "
            "mass an <inertial> (COM, mass [kg], inertia [kg.m^2]), or declare each link "
            '<massless link="..."/> if the module is massless on purpose',
            source=source,
        )


# --- assemblies ------------------------------------------------------------------------------


class AssemblyError(ModarmError):
    """A problem with an assembly file (``assemblies/``)."""


class AssemblyFormatError(AssemblyError, ValueError):
    """An assembly file is not valid YAML or does not follow the assembly schema."""

    def __init__(self, message: str, *, source: str | None = None, line: int | None = None):
        self.line = line
        if line is not None:
            message = f"line {line}: {message}"
        super().__init__(message, source=source)


class DuplicateInstanceError(AssemblyError, ValueError):
    """Two module instances share a name."""

    def __init__(self, instance: str, *, source: str | None = None):
        self.instance = instance
        super().__init__(f"duplicate instance name '{instance}'", source=source)


class UnknownInstanceError(AssemblyError, LookupError):
    """A mate refers to a parent instance that does not exist (or comes later)."""

    def __init__(
        self, instance: str, parent: str, valid: Iterable[str], *, source: str | None = None
    ):
        self.instance = instance
        self.parent = parent
        self.valid = sorted(valid)
        super().__init__(
            f"instance '{instance}': parent '{parent}' is not an earlier instance; "
            "valid parents: "
            + _alternatives(
                self.valid,
                empty="none, no instance comes before it (the first instance mounts on the "
                "base: give it no parent)",
            ),
            source=source,
        )


class ConnectorNotFoundError(AssemblyError, LookupError):
    """A mate names a connector the module does not declare (or cannot use that way)."""

    def __init__(
        self,
        instance: str,
        module: str,
        connector: str,
        valid: Iterable[str],
        *,
        source: str | None = None,
        role: str = "connector",
    ):
        self.instance = instance
        self.module = module
        self.connector = connector
        self.valid = sorted(valid)
        super().__init__(
            f"instance '{instance}' (module '{module}'): no {role} '{connector}'; valid: "
            + _alternatives(
                self.valid,
                empty=f"none, module '{module}' has no {role} (mount it elsewhere in the chain)",
            ),
            source=source,
        )


class ConnectorMismatchError(AssemblyError, ValueError):
    """Two mated connectors differ in type or size, or their genders do not mate."""

    def __init__(
        self,
        message: str,
        *,
        parent: str,
        child: str,
        source: str | None = None,
        hint: str = "",
    ):
        self.parent = parent
        self.child = child
        self.hint = hint
        super().__init__(
            f"cannot mate '{child}' to '{parent}': {message}" + (f"; {hint}" if hint else ""),
            source=source,
        )


class ConnectorReusedError(AssemblyError, ValueError):
    """A connector is mated more than once."""

    def __init__(self, connector: str, first: str, second: str, *, source: str | None = None):
        self.connector = connector
        super().__init__(
            f"connector '{connector}' is used twice (by '{first}' and by '{second}')",
            source=source,
        )


class TwistNotAllowedError(AssemblyError, ValueError):
    """A mounting twist is not one of the discrete orientations the interface allows."""

    def __init__(
        self,
        twist_deg: float,
        allowed_deg: Iterable[float],
        *,
        instance: str,
        connector: str,
        source: str | None = None,
    ):
        self.twist_deg = twist_deg
        self.allowed_deg = sorted(allowed_deg)
        super().__init__(
            f"instance '{instance}', connector '{connector}': twist {twist_deg:g} deg is not "
            f"allowed; allowed twists [deg]: {', '.join(f'{a:g}' for a in self.allowed_deg)}",
            source=source,
        )


class DanglingModuleError(AssemblyError, ValueError):
    """A module instance is not connected to the chain."""

    def __init__(self, instance: str, *, source: str | None = None, hint: str = ""):
        self.instance = instance
        super().__init__(
            f"instance '{instance}' is dangling: it is not mated to any earlier instance"
            + (f"; {hint}" if hint else ""),
            source=source,
        )


class NoActuatedJointError(AssemblyError, ValueError):
    """An assembly has no actuated (revolute or prismatic) joint."""


# --- numerics and runtime --------------------------------------------------------------------


class DimensionError(ModarmError, ValueError):
    """An array argument has the wrong shape."""

    def __init__(self, name: str, expected: tuple[int, ...] | str, got: tuple[int, ...]):
        self.name = name
        self.expected = expected
        self.got = got
        super().__init__(f"'{name}' has shape {got}, expected {expected}")


class ControllerConfigError(ModarmError, ValueError):
    """Controller parameters are inconsistent (e.g. r_i > 2 rho^2 in eq. 30)."""


class TrajectoryError(ModarmError, ValueError):
    """A reference trajectory is ill-defined for an assembly."""


class SimulationError(ModarmError, RuntimeError):
    """Base class for closed-loop simulation failures."""


class SimulationDivergedError(SimulationError):
    """The closed loop left the allowed region or produced a non-finite value.

    Attributes:
        time: simulated time of detection [s].
        joint: name of the offending joint.
        quantity: which quantity diverged ("q", "qd", "tau", ...).
    """

    def __init__(self, message: str, *, time: float, joint: str, quantity: str):
        self.time = time
        self.joint = joint
        self.quantity = quantity
        super().__init__(f"diverged at t = {time:.4f} s, joint '{joint}' ({quantity}): {message}")


class VerificationError(ModarmError, RuntimeError):
    """A numerical verification check failed."""


class ResultsFormatError(ModarmError, ValueError):
    """A results file (.npz / .json) is missing fields or is corrupt."""


class ViewerError(ModarmError, RuntimeError):
    """The Meshcat viewer could not be started or fed."""


class SweepConfigError(ModarmError, ValueError):
    """A sweep specification cannot produce any valid work."""


class SchedulerUnreachableError(ModarmError, ConnectionError):
    """A Dask scheduler address could not be reached."""


class SuiteError(ModarmError, ValueError):
    """A benchmark suite that cannot run as written (:mod:`modarm.benchmark`): a malformed
    entry, a name that does not resolve, a combination that cannot be planned.

    A suite is checked completely before any run: one error may hold several problems
    (``problems``, each an error of this class), and its message lists them all.

    Attributes:
        key: where in the suite (``controllers[2].params.kp``), if known.
        line: the 1-based line of that entry in the suite file, if known.
        allowed: what would have been accepted, if it can be listed.
        problems: the problems of a whole-suite check (empty for a single problem).
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        key: str | None = None,
        line: int | None = None,
        allowed: str | None = None,
        problems: tuple[SuiteError, ...] = (),
    ):
        self.key = key
        self.line = line
        self.allowed = allowed
        self.problems = tuple(problems)
        self.detail = message
        text = f"{key}: {message}" if key else message
        if allowed:
            text += f"; valid: {allowed}"
        if line is not None:
            text = f"line {line}: {text}"
        self.located = text
        super().__init__(text, source=source)

    @classmethod
    def collect(cls, problems: Iterable[SuiteError], *, source: str | None = None) -> SuiteError:
        """One error listing every problem (the first one alone when there is one)."""
        found = tuple(problems)
        if len(found) == 1:
            return found[0]
        lines = "\n".join(f"  - {p.located}" for p in found)
        head = f"{len(found)} problems, nothing was run:\n{lines}"
        return cls(head, source=source, problems=found)


class StoreError(ModarmError, ValueError):
    """A results database (:mod:`modarm.benchmark.store`) that cannot be opened or read as
    one, or a run that cannot be written to it as given.

    The message names the database file (or the run, by its key) and ends with what is
    allowed.

    Attributes:
        path: the database file (None for a run checked before it is written).
        allowed: what the store accepts.
    """

    def __init__(self, message: str, *, allowed: str, path: str | None = None):
        self.path = None if path is None else str(path)
        self.allowed = allowed
        super().__init__(f"{message}; {allowed}")


class DecompositionError(ModarmError, ValueError):
    """A plant cannot be split into the subsystems of eq. (2)-(5) (unsupported joint, bad grid).

    Attributes:
        joint: name of the offending joint, if any.
    """

    def __init__(self, message: str, *, joint: str | None = None, source: str | None = None):
        self.joint = joint
        where = f"joint '{joint}': " if joint else ""
        super().__init__(f"{where}{message}", source=source)


# --- command-line input and output -----------------------------------------------------------


class UnsupportedJointError(ModuleLibraryError, ValueError):
    """A URDF joint type the plant cannot represent (nq != nv: floating, planar).

    Attributes:
        joint: joint name. joint_type: its URDF type. allowed: the supported types.
    """

    def __init__(
        self,
        joint: str,
        joint_type: str,
        allowed: Iterable[str],
        *,
        module: str | None = None,
        source: str | None = None,
    ):
        self.joint = joint
        self.joint_type = joint_type
        self.allowed = sorted(allowed)
        where = f"module '{module}', " if module else ""
        super().__init__(
            f"{where}joint '{joint}' has type '{joint_type}', which modarm does not support "
            "(a fixed-base chain is needed); supported joint types: "
            + _alternatives(self.allowed, empty="revolute, prismatic, continuous, fixed"),
            source=source,
        )


class OptionError(ModarmError, ValueError):
    """A command-line option (or API argument) has a value that is not allowed.

    Attributes:
        option: the option, e.g. ``--duration``. value: what was given. allowed: what is.
    """

    def __init__(self, option: str, value: object, allowed: str, *, source: str | None = None):
        self.option = option
        self.value = value
        self.allowed = allowed
        super().__init__(f"{option} = {value!r} is not allowed; {allowed}", source=source)


class ResourceLimitError(OptionError):
    """A run would need more memory than the machine has (the sizes are in the message)."""


class UnknownTargetError(ModarmError, LookupError):
    """A robot argument is neither a file nor a shipped assembly nor an example robot."""

    def __init__(self, target: str, valid: Iterable[str], *, missing_file: bool = False):
        self.target = target
        self.valid = sorted(valid)
        what = "no such file" if missing_file else "not a shipped assembly or an example robot"
        close = [v for v in self.valid if v.endswith(f":{target}")]
        what += f" (did you mean '{close[0]}'?)" if close else ""
        super().__init__(
            f"'{target}': {what}; give an assembly file (.yaml), a URDF file (.urdf) or one "
            "of: " + _alternatives(self.valid, empty="example:ur5 (with example-robot-data)")
        )


class OutputWriteError(ModarmError, OSError):
    """An output file could not be written (folder missing or read-only, disk full, ...).

    Nothing is left under the target name and no temporary file stays behind.
    """

    def __init__(self, message: str, *, path: str):
        self.path = path
        super().__init__(message, source=path)


# --- importers -------------------------------------------------------------------------------


class ImportFormatError(ModarmError, ValueError):
    """An importer's input (a CoBRA module JSON, an assembly record, an HRDF kit) is invalid.

    Attributes:
        element: the module, body, joint, connector or element at fault, if any.
        allowed: what would have been accepted, if it can be listed.
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        element: str | None = None,
        allowed: Iterable[object] | None = None,
    ):
        self.element = element
        self.allowed = None if allowed is None else sorted({str(a) for a in allowed})
        where = f"{element}: " if element else ""
        tail = f"; allowed: {', '.join(self.allowed)}" if self.allowed else ""
        super().__init__(f"{where}{message}{tail}", source=source)


class ImportOutputError(ModarmError, OSError):
    """The importer's output folder cannot be written (exists and is not empty, not writable)."""


# --- tasks: references from files and from task space, events --------------------------------


class TrajectoryFileError(TrajectoryError):
    """A reference file (CSV / NPZ) is malformed or leaves the robot's limits.

    Attributes:
        path: the file. line: the line (CSV, 1-based) or sample row (NPZ, 0-based), if
            one is at fault. joint: the joint (column) at fault, if any.
    """

    def __init__(
        self, message: str, *, path: str, line: int | None = None, joint: str | None = None
    ):
        self.path = path
        self.line = line
        self.joint = joint
        where = f"joint '{joint}': " if joint else ""
        super().__init__(f"{where}{message}", source=path if line is None else f"{path}:{line}")


class TaskSpaceError(TrajectoryError):
    """A task-space path cannot be turned into a joint reference (out of reach, a joint
    limit, a singularity, a bad waypoint).

    Attributes:
        waypoint: index of the waypoint (or path sample) at fault, if any.
        joint: the joint at fault, if any. time: the path time [s], if any.
    """

    def __init__(
        self,
        message: str,
        *,
        waypoint: int | None = None,
        joint: str | None = None,
        time: float | None = None,
    ):
        self.waypoint = waypoint
        self.joint = joint
        self.time = time
        parts = []
        if waypoint is not None:
            parts.append(
                f"waypoint {waypoint}" + (f" (t = {time:g} s)" if time is not None else "")
            )
        if joint is not None:
            parts.append(f"joint '{joint}'")
        where = ", ".join(parts)
        super().__init__(f"{where}: {message}" if where else message)


class EventError(ModarmError, ValueError):
    """A run event (payload, wrench pulse, friction change) is ill-defined for a robot.

    Attributes:
        event: the event as given (its spec or kind), if any.
    """

    def __init__(self, message: str, *, event: str | None = None):
        self.event = event
        super().__init__(f"event '{event}': {message}" if event else message)


# --- robot descriptions -----------------------------------------------------------------------


class ModarmWarning(UserWarning):
    """Root of modarm's warnings: something was done differently from what the input asked,
    said by name (the CLI prints them as ``modarm COMMAND: warning: ...``)."""


class MissingMeshWarning(ModarmWarning):
    """A mesh could not be found or read; the link is drawn as a primitive of its size."""


class XacroError(ModuleFormatError):
    """A xacro file could not be expanded (or the ``xacro`` package is missing).

    Attributes:
        line: line of ``source`` at fault, if known.
    """


class StudioRequestError(ModarmError, ValueError):
    """A studio action names something the studio does not have (an instance, a free
    connector, a file, a run) or a value it cannot take; lists the valid ones.

    Attributes:
        what: what was asked for.
        valid: the valid alternatives (may be empty).
    """

    def __init__(self, message: str, *, what: str = "", valid: Iterable[object] = ()):
        self.what = what
        self.valid = [str(v) for v in valid]
        tail = f"; valid: {_alternatives(self.valid, empty='')}" if self.valid else ""
        super().__init__(f"{message}{tail}")


class FileExistsRefusedError(StudioRequestError):
    """A studio save or export would overwrite an existing file without confirmation."""


# --- controllers as plugins ----------------------------------------------------------------------


class ControllerKernelError(ControllerConfigError):
    """A controller does not declare a compiled form the core can run (no kernel, tables
    that are not a NamedTuple of numbers and arrays, a kernel the compiler rejects).

    Attributes:
        controller: the controller's class name.
    """

    def __init__(self, message: str, *, controller: str):
        self.controller = controller
        super().__init__(f"controller '{controller}': {message}")


class ControllerContractError(SimulationError):
    """A controller's compiled kernel and its ``evaluate`` disagree (the run is refused).

    Attributes:
        controller: the controller's class name.
        output: ``"tau"`` or ``"zdot"``. index: the entry that differs.
        kernel_value, evaluate_value: the two values. state: the seeded state's number.
    """

    def __init__(
        self,
        message: str,
        *,
        controller: str,
        output: str,
        index: int,
        kernel_value: float,
        evaluate_value: float,
        state: int,
    ):
        self.controller = controller
        self.output = output
        self.index = index
        self.kernel_value = kernel_value
        self.evaluate_value = evaluate_value
        self.state = state
        super().__init__(message)


class ControllerCallbackError(SimulationError):
    """A controller's ``evaluate`` raised while the core called it (the Python-callback path).

    Attributes:
        controller: the controller's class name. time: the simulated time [s].
    """

    def __init__(self, message: str, *, controller: str, time: float):
        self.controller = controller
        self.time = time
        super().__init__(f"controller '{controller}' at t = {time:.6g} s: {message}")


class UnknownControllerError(ControllerConfigError, LookupError):
    """A controller name or spec that resolves to nothing.

    Attributes:
        spec: what was asked. looked: where it was looked for. allowed: the valid names.
    """

    def __init__(self, message: str, *, spec: str, looked: str, allowed: Iterable[object] = ()):
        self.spec = spec
        self.looked = looked
        self.allowed = sorted({str(a) for a in allowed})
        names = _alternatives(self.allowed, empty="")
        tail = f"; valid names: {names}" if names else ""
        super().__init__(f"controller '{spec}': {message} (looked in {looked}){tail}")


# --- the command line -----------------------------------------------------------------------


class OptionNeedsError(OptionError):
    """An option was given that would have no effect without another one.

    Attributes:
        option: the option given, e.g. ``--control-period``. value: its value.
        needs: what makes it take effect, e.g. ``--mode sampled``.
    """

    def __init__(self, option: str, value: object, needs: str):
        self.needs = needs
        super().__init__(option, value, f"it has no effect without {needs}")
