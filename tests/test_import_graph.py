"""No import cycle in src/modarm: the graph of module imports (read with ast) is acyclic.

Nodes are the modules of the package (``modarm.sim.loop``, packages by their
``__init__``). ``import a.b`` adds an edge to ``a.b``; ``from a.b import c`` to
``a.b.c`` when that is a module, else to ``a.b``; imports inside functions count too (a lazy import
that closes a cycle still ties the modules together). Relative imports are resolved.
"""

from __future__ import annotations

import ast
from pathlib import Path

import modarm

ROOT = Path(modarm.__file__).resolve().parent

KNOWN_CYCLES: set[frozenset[str]] = set()


def _modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    is_pkg = path.name == "__init__.py"
    pkg = name if is_pkg else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = pkg.split(".")
                anchor = anchor[: len(anchor) - (node.level - 1)]
                base = ".".join([*anchor, base] if base else anchor)
            subs = [f"{base}.{a.name}" for a in node.names]
            # ``from pkg import submodule`` imports the submodule; other names come from pkg
            targets = [t for t in subs if t in modules]
            if len(targets) < len(subs):
                targets.append(base)
        else:
            continue
        out.update(t for t in targets if t in modules and t != name)
    return out


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(v: str) -> list[str] | None:
        state[v] = 1
        stack.append(v)
        for w in sorted(graph[v]):
            if state.get(w) == 1:
                return stack[stack.index(w) :] + [w]
            if w not in state:
                found = visit(w)
                if found:
                    return found
        stack.pop()
        state[v] = 2
        return None

    for v in sorted(graph):
        if v not in state:
            found = visit(v)
            if found:
                return found
    return None


def test_graph_finds_a_planted_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_the_core_is_followed_by_imports():
    """simulate() reaches the compiled driver, the law and the plant by plain imports."""
    modules = _modules()
    graph = {m: _imports(m, p, modules) for m, p in modules.items()}
    assert "modarm.sim.loop" in graph["modarm.sim.simulate"]
    assert "modarm.sim.compiled" in graph["modarm.sim.loop"]
    # the compiled driver is generated per controller (modarm.sim.compiled) from the driver
    assert "modarm.sim.driver" in graph["modarm.sim.loop"]
    assert "modarm.sim.dispatch" in graph["modarm.sim.compiled"]
    # the core reaches a law through its controller's kernels (modarm.sim.dispatch), never by name
    assert "modarm.sim.dispatch" in graph["modarm.sim.core"]
    assert "modarm.control.law" not in graph["modarm.sim.core"]
    assert "modarm.control.law" in graph["modarm.control.decentralized"]
    assert "modarm.plant.aba" in graph["modarm.sim.plant_eval"]


def test_no_import_cycle_in_modarm():
    modules = _modules()
    assert len(modules) > 50
    graph = {m: _imports(m, p, modules) for m, p in modules.items()}
    for known in KNOWN_CYCLES:
        a, b = sorted(known)
        if a in graph and b in graph[a] and a in graph.get(b, set()):
            graph[b] = graph[b] - {a}  # cut the known back-edge, any other cycle still fails
    cycle = _cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)
