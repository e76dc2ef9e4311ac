"""Fuzzing the assembly loader: mutated valid files give a robot or a ModarmError, nothing else."""

from __future__ import annotations

import copy

import yaml
from conftest import ASSEMBLY_FILES
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from modarm.assembly.robot import build_robot
from modarm.assembly.spec import parse_assembly
from modarm.errors import ModarmError
from modarm.modules.library import ModuleLibrary

LIBRARY = ModuleLibrary.load()
TEXTS = [p.read_text() for p in ASSEMBLY_FILES]
DATA = [yaml.safe_load(t) for t in TEXTS]
NAMES = sorted(LIBRARY.modules) + sorted(
    {c for m in LIBRARY.modules.values() for c in m.connectors}
)

SETTINGS = settings(
    max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)

values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-1000, 1000),
    st.floats(allow_nan=True),
    st.text(max_size=12),
    st.sampled_from(NAMES),
    st.sampled_from([0, 90, 180, 270, 45, -90]),
    st.lists(st.floats(-10, 10), max_size=4),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
    st.sampled_from(["j1.output", "l1.distal_side", "c1.distal_axial", "x.y.z", "j2.input"]),
)


def outcome(text: str) -> None:
    try:
        spec = parse_assembly(text, source="fuzz.yaml")
        robot = build_robot(spec, LIBRARY)
    except ModarmError:
        return
    assert robot.model.nv >= 1


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


def _set(node, path, value):
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


def _delete(node, path):
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]


@SETTINGS
@given(st.integers(0, len(DATA) - 1), st.data())
def test_structural_mutations(which, data):
    doc = copy.deepcopy(DATA[which])
    for _ in range(data.draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        if not paths:
            break
        path = data.draw(st.sampled_from(paths))
        action = data.draw(st.sampled_from(["set", "delete", "swap"]))
        try:
            if action == "set":
                _set(doc, path, data.draw(values))
            elif action == "delete":
                _delete(doc, path)
            else:
                other = data.draw(st.sampled_from(paths))
                node = doc
                for p in other:
                    node = node[p]
                _set(doc, path, copy.deepcopy(node))
        except (KeyError, IndexError, TypeError):
            continue
    outcome(yaml.safe_dump(doc))


@SETTINGS
@given(st.integers(0, len(TEXTS) - 1), st.data())
def test_textual_mutations(which, data):
    text = TEXTS[which]
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, max(len(text) - 1, 0)))
        j = data.draw(st.integers(i, min(len(text), i + 12)))
        insert = data.draw(
            st.one_of(
                st.text(max_size=6),
                st.sampled_from(
                    [
                        "{",
                        "}",
                        "[",
                        "]",
                        ":",
                        "- ",
                        "\n",
                        "\t",
                        "&a",
                        "*a",
                        "!!python/object",
                        "90",
                        "-1e999",
                        "~",
                        "'",
                        '"',
                    ]
                ),
            )
        )
        text = text[:i] + insert + text[j:]
    outcome(text)


def test_unmutated_files_build():
    for text in TEXTS:
        spec = parse_assembly(text)
        assert build_robot(spec, LIBRARY).model.nv >= 2
