"""User controllers by name (issue 20): ``--controller FILE.py:Class`` and installed plugins.

The entry-point route uses a real distribution on sys.path (a ``.dist-info`` folder with an
``entry_points.txt``, what ``pip install`` writes), read by importlib.metadata; both routes
reach the same class and fail with named errors that say what was looked for.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

from modarm.cli import main as cli_main
from modarm.control import registry
from modarm.errors import ControllerConfigError, UnknownControllerError
from modarm.results.result import SimulationResult

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "controllers" / "decentralized_pid.py"
SPEC = f"{EXAMPLE}:DecentralizedPID"


@pytest.fixture
def installed_plugin(tmp_path, monkeypatch):
    """A distribution 'modarm-test-plugin' whose entry point 'test_pid' is the example."""
    shutil.copy(EXAMPLE, tmp_path / "modarm_test_plugin_laws.py")
    info = tmp_path / "modarm_test_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: modarm-test-plugin\nVersion: 0.1\n"
    )
    (info / "entry_points.txt").write_text(
        "[modarm.controllers]\ntest_pid = modarm_test_plugin_laws:DecentralizedPID\n"
        "broken = modarm_test_plugin_laws:NoSuchClass\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "test_pid"
    sys.modules.pop("modarm_test_plugin_laws", None)


def test_entry_point_and_file_routes(installed_plugin):
    assert "test_pid" in registry.controller_names()
    by_ep = registry.resolve(installed_plugin)
    assert by_ep.cls.__name__ == "DecentralizedPID" and "entry point 'test_pid'" in by_ep.origin
    by_file = registry.resolve(SPEC)
    assert by_file.cls.__name__ == "DecentralizedPID" and str(EXAMPLE) in by_file.origin
    assert registry.resolve(SPEC).cls is by_file.cls  # imported once per process
    with pytest.raises(UnknownControllerError, match="loading it failed") as info:
        registry.resolve("broken")
    assert "modarm_test_plugin_laws:NoSuchClass" in str(info.value)


def test_cli_runs_a_controller_from_a_file_with_per_joint_gains(tmp_path, capsys):
    stem = tmp_path / "run"
    rc = cli_main(
        [
            "simulate", "paper_a", "--controller", SPEC,
            "--param", "kp=300,200", "--param", "kd=40,30", "--param", "ki=900,500",
            "--duration", "0.05", "--step", "1e-4", "-q", "-o", str(stem),
        ]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "decentralized_pid" in out
    rec = SimulationResult.load(stem).record["controller"]
    assert rec["kp"] == [300.0, 200.0] and rec["kd"] == [40.0, 30.0] and rec["u_max"] == [None] * 2
    assert rec["class"].endswith("DecentralizedPID")


@pytest.mark.slow  # a fresh copy of the example per session: one driver compile (~40 s CPU)
def test_cli_runs_an_installed_plugin(installed_plugin, tmp_path):
    rc = cli_main(
        [
            "simulate", "paper_a", "--controller", installed_plugin,
            "--param", "kp=300", "--param", "kd=40", "--param", "ki=0",
            "--duration", "0.02", "--step", "1e-4", "-q", "-o", str(tmp_path / "run"),
        ]
    )  # fmt: skip
    assert rc == 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--controller", "my_laws.py:DecentralizedPID"], "the file does not exist"),
        (["--controller", "nonesuch"], "valid names: ct, fuzzy, fuzzy_sampled, pd, pid"),
        (["--controller", SPEC, "--param", "kp=1", "--param", "kd=1"], "needs ki"),
        (["--controller", SPEC, "--param", "kq=1"], "its parameters: kp, ki, kd, u_max"),
        (["--controller", "pd", "--param", "kp"], "expected NAME=VALUE"),
        (["--controller", "fuzzy", "--param", "kp=1"], "fuzzy controller takes no --param"),
    ],
)
def test_cli_names_what_it_looked_for(argv, message, capsys, tmp_path):
    rc = cli_main(["simulate", "paper_a", "--duration", "0.01", "-o", str(tmp_path / "r"), *argv])
    assert rc == 2
    assert message in capsys.readouterr().err


def test_params_parse_numbers_and_per_joint_values():
    assert registry.parse_params(["kp=300,200", "u_max=inf", "label=a"]) == {
        "kp": (300.0, 200.0),
        "u_max": float("inf"),
        "label": "a",
    }
    with pytest.raises(ControllerConfigError, match="given twice"):
        registry.parse_params(["kp=1", "kp=2"])


def test_the_guide_controller_runs_as_written(tmp_path, capsys):
    """The user guide's "Bring your own controller" block (docs/guide/controllers.md), saved
    as my_laws.py, is a controller whose evaluate is its kernel; it runs from its file by name
    (plain path: no compile)."""
    guide = (Path(__file__).resolve().parents[1] / "docs/guide/controllers.md").read_text()
    section = guide[guide.index("# Bring your own controller") :]
    code = section[section.index("```python") + len("```python") : section.index("```\n\n")]
    (tmp_path / "my_laws.py").write_text(code)
    cls = registry.resolve(f"{tmp_path / 'my_laws.py'}:MyPD").cls
    rc = cli_main(
        [
            "simulate", "paper_a", "--controller", f"{tmp_path / 'my_laws.py'}:MyPD",
            "--param", "kp=300,200", "--param", "kd=40,30", "--backend", "reference",
            "--duration", "0.01", "--step", "1e-4", "-q", "-o", str(tmp_path / "run"),
        ]
    )  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    assert cls.__name__ == "MyPD"
