"""The packages of src/modarm follow the data path: every import between packages points down.

module library -> assembly -> robot and plant -> decomposition | control -> results ->
actuators and sensors -> simulation -> studies; the sweep, the benchmark, the studio and the
CLI on top. :data:`LAYERS` lists the packages from the bottom; a module may import its own
package and any package of a LOWER layer, never one of its own layer or above.

The module graph comes from :mod:`test_import_graph` (``ast``, lazy imports included).
"""

from __future__ import annotations

from test_import_graph import _imports, _modules

LAYERS: tuple[frozenset[str], ...] = tuple(
    frozenset(s.split())
    for s in (
        "modarm errors",  # the package root (version) and the exception hierarchy
        "util",  # geometry, safe XML, data paths, atomic writes, worker processes
        "description",  # robot description files: mesh and package resolution, xacro
        "modules plant fuzzy",  # module library; plant (eq. 1) and its compiled ABA; fuzzy sets
        "assembly decomposition control",  # robot; eq. 2-5; laws and references
        "importers results tasks",  # module data -> a library; result type (its file recomputes
        # yd, ydd from the record's reference: results come after control on the data path);
        # real tasks: references from files and task space, run events (on control and plant)
        "viewer",  # drawing a robot / a run (reads result files)
        "actuation",  # actuators and sensors: module data -> profile -> packed arrays, laws
        "sim",  # the closed loop (compiled driver, batch, step plan, composition of a run)
        "hinf sweep",  # on runs: the H-infinity check of one run; the sweep over assemblies
        "benchmark",  # suites of runs on Dask, the results store (its one schema)
        "studies",  # reproduction, attenuation, robustness: many runs, one report (the
        # robustness study is suites of the benchmark engine; benchmark imports no study)
        "sampled",  # the sampled-data design of the law (a plugin controller, loaded by name);
        # its deployment table and guarantees read the runs of a benchmark suite
        "studio",  # the browser front-end
        "commands",  # the CLI sub-commands
        "cli",  # the entry point
    )
)


def _package(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def _rank() -> dict[str, int]:
    return {p: i for i, layer in enumerate(LAYERS) for p in layer}


def _edges() -> list[tuple[str, str]]:
    modules = _modules()
    return [
        (name, target)
        for name, path in sorted(modules.items())
        for target in sorted(_imports(name, path, modules))
    ]


def upward(edges: list[tuple[str, str]]) -> list[str]:
    """The module imports of ``edges`` between packages that do not point to a lower layer."""
    rank = _rank()
    bad = []
    for name, target in edges:
        a, b = _package(name), _package(target)
        if a == b or rank[b] < rank[a]:
            continue
        bad.append(f"{name} -> {target} (layer {rank[a]} {a} -> layer {rank[b]} {b})")
    return bad


def test_every_package_has_a_layer():
    packages = {_package(m) for m in _modules()}
    placed = set().union(*LAYERS)
    assert packages == placed, (
        f"not in LAYERS: {sorted(packages - placed)}; gone: {sorted(placed - packages)}"
    )


def test_imports_between_packages_point_down_the_data_path():
    bad = upward(_edges())
    assert not bad, "imports against the data path:\n" + "\n".join(bad)


def test_an_upward_import_is_caught():
    """Planted edges: up the path and within a layer fail; down and inside a package pass."""
    planted = [
        ("modarm.plant.plant", "modarm.sim.loop"),  # up
        ("modarm.control.law", "modarm.decomposition.verify"),  # same layer
        ("modarm.sim.loop", "modarm.plant.plant"),  # down: fine
        ("modarm.actuation.laws", "modarm.sim.core"),  # actuation below the simulation
        ("modarm.sim.core", "modarm.actuation.hooks"),  # down: fine
        ("modarm.sim.composition", "modarm.studies.run"),  # the simulation below the studies
        ("modarm.assembly.robot", "modarm.assembly.spec"),  # own package: fine
    ]
    bad = upward(planted)
    assert [b.split(" (")[0] for b in bad] == [
        "modarm.plant.plant -> modarm.sim.loop",
        "modarm.control.law -> modarm.decomposition.verify",
        "modarm.actuation.laws -> modarm.sim.core",
        "modarm.sim.composition -> modarm.studies.run",
    ]


def test_the_cli_lists_every_command_by_plain_import():
    """No discovery: every public module of modarm.commands is in cli.COMMANDS, in help
    order, and the import graph sees cli import each of them."""
    from modarm import cli

    modules = _modules()
    public = sorted(
        m.split(".")[-1]
        for m in modules
        if m.startswith("modarm.commands.") and m.count(".") == 2 and "._" not in m
    )
    assert [mod.__name__.split(".")[-1] for mod in cli.COMMANDS] == public
    imported = _imports("modarm.cli", modules["modarm.cli"], modules)
    assert imported >= {f"modarm.commands.{n}" for n in public}
