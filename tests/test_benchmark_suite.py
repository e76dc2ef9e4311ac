"""A benchmark suite is checked completely before anything runs: form, names, combinations.

Each bad entry is a SuiteError naming the entry (``controllers[1]``), its line in the file
and what is valid; a suite with several problems lists them all; the command exits 2
before any cluster is started or any store written.
"""

from __future__ import annotations

import textwrap

import pytest

from modarm.benchmark.prepare import prepare_suite
from modarm.benchmark.suite import load_suite
from modarm.cli import main
from modarm.errors import SuiteError

GOOD = """\
suite: tiny
duration: 0.5
assemblies: [paper_a, "arm3*", example:double_pendulum]
controllers:
  - fuzzy
  - {name: pd, controller: pd}
  - {name: fuzzy_rho, controller: fuzzy, grid: {rho: [0.05, 0.1]}}
profiles: [ideal, {name: hebi_2ms, profile: hebi, control_period: 0.002}]
tasks: [default, {name: p2p, reference: quintic}]
"""


def _write(tmp_path, text: str, name: str = "suite.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_a_good_suite_expands_to_every_combination(tmp_path):
    prep = prepare_suite(load_suite(_write(tmp_path, GOOD)))
    names = [a.name for a in prep.assemblies.assemblies]
    assert names == ["paper_a", "arm3_spatial", "example:double_pendulum"]
    assert [c.name for c in prep.controllers] == [
        "fuzzy",
        "pd",
        "fuzzy_rho[rho=0.05]",
        "fuzzy_rho[rho=0.1]",
    ]
    assert len(prep.cells) == 3 * 4 * 2 * 2
    assert len({c.key for c in prep.cells}) == len(prep.cells)
    # the baselines' default gain set is the fair one, and it is part of the run
    pd = next(c for c in prep.controllers if c.name == "pd")
    assert dict(pd.options)["gains"].value == "fair"
    # a cell's key does not depend on the suite's name or the report's labels
    other = GOOD.replace("suite: tiny", "suite: other").replace("name: pd,", "name: pd_fair,")
    prep2 = prepare_suite(load_suite(_write(tmp_path, other, "other.yaml")))
    assert {c.key for c in prep2.cells} == {c.key for c in prep.cells}
    # cells that differ only in the profile's limits share a plan; another period does not
    plans = {(c.assembly, c.controller, c.task, c.profile): c.plan_key for c in prep.cells}
    a = ("paper_a", "pd", "default")
    assert plans[(*a, "ideal")] != plans[(*a, "hebi_2ms")]


@pytest.mark.parametrize(
    ("old", "new", "key", "name"),
    [
        ('"arm3*"', '"arm9*"', "assemblies[1]", "arm9*"),
        ("example:double_pendulum", "example:ur99", "assemblies[2]", "example:ur99"),
        ("  - fuzzy\n", "  - fuzzzy\n", "controllers[0]", "fuzzzy"),
        (
            "{name: pd, controller: pd}",
            "{name: pd, controller: pd, gains: good}",
            "controllers[1].gains",
            "good",
        ),
        (
            "grid: {rho: [0.05, 0.1]}",
            "grid: {roh: [0.05, 0.1]}",
            "controllers[2].params.roh",
            "roh",
        ),
        (
            "{name: pd, controller: pd}",
            "{name: pd, controller: pd, params: {kq: 3}}",
            "controllers[1].params.kq",
            "kq",
        ),
        (
            "{name: pd, controller: pd}",
            "{name: pd, controller: nope.py:X}",
            "controllers[1].controller",
            "nope",
        ),
        ("profiles: [ideal,", "profiles: [idael,", "profiles[0]", "idael"),
        ("control_period: 0.002", "control_periodd: 0.002", "profiles[1]", "control_periodd"),
        ("reference: quintic", "reference: quintik", "tasks[1].reference", "quintik"),
    ],
)
def test_one_bad_name_is_named_with_its_line_and_the_valid_names(tmp_path, old, new, key, name):
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(SuiteError) as info:
        prepare_suite(load_suite(path))
    err = info.value
    assert err.key == key
    assert name in str(err)
    assert err.line is not None and f"line {err.line}:" in str(err)
    assert str(path) in str(err)
    text = GOOD.replace(old, new).splitlines()
    assert name.split("*")[0] in text[err.line - 1] or key.split("[")[0] in text[err.line - 1]


def test_every_problem_is_listed_at_once(tmp_path):
    bad = GOOD.replace("paper_a,", "paper_z,").replace("  - fuzzy\n", "  - fuzzzy\n")
    bad = bad.replace("[ideal,", "[idael,") + "colour: red\n"
    with pytest.raises(SuiteError) as info:
        prepare_suite(load_suite(_write(tmp_path, bad)))
    text = str(info.value)
    # the form is checked first (an unknown top key); fix it and the names are all listed
    assert "colour" in text and "valid:" in text
    with pytest.raises(SuiteError) as info:
        prepare_suite(load_suite(_write(tmp_path, bad.replace("colour: red\n", ""))))
    err = info.value
    assert len(err.problems) == 3
    for word in ("paper_z", "fuzzzy", "idael"):
        assert word in str(err)
    assert "nothing was run" in str(err)


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("suite: x\n", "assemblies"),
        ("suite: x y\nassemblies: [paper_a]\n", "suite"),
        ("suite: x\nduration: -1\nassemblies: [paper_a]\n", "duration"),
        ("suite: x\nduration: 2\nsettle: 3\nassemblies: [paper_a]\n", "settle"),
        ("suite: x\nassemblies: [{family: default}]\n", "assemblies[0]"),
        ("suite: x\nassemblies: [paper_a]\ncontrollers: [fuzzy, fuzzy]\n", "controllers[1]"),
        ("suite: x\nassemblies: [paper_a]\nrank: speed\n", "rank"),
        ("suite: x\nassemblies: [paper_a]\nmeasures: [l2_gain, speed]\n", "measures[1]"),
        ("suite: x\nassemblies: [paper_a]\noptions: {integrator: euler}\n", "options.integrator"),
        ("suite: x\nassemblies: [paper_a]\noptions: {backend: gpu}\n", "options.backend"),
        ("suite: x\nassemblies: [paper_a]\ncontrollers: [{name: c}]\n", "controllers[0]"),
        ("suite: x\nassemblies: [paper_a]\nprofiles: [{name: p}]\n", "profiles[0]"),
        (
            "suite: x\nassemblies: [paper_a]\ntasks: [{name: t, events: ['payload:t=1']}]\n",
            "tasks[0].events[0]",
        ),
        (
            "suite: x\nassemblies: [paper_a]\ntasks: [{name: t, assemblies: [arm*]}]\n",
            "tasks[0].assemblies",
        ),
        ("suite: [x\n", None),
    ],
)
def test_malformed_suites(tmp_path, text, key):
    with pytest.raises(SuiteError) as info:
        prepare_suite(load_suite(_write(tmp_path, text)))
    assert info.value.key == key
    assert "suite.yaml" in str(info.value)


def test_the_command_fails_before_any_cluster_or_store(tmp_path, capsys):
    path = _write(tmp_path, GOOD.replace("  - fuzzy\n", "  - fuzzzy\n"))
    db = tmp_path / "store.sqlite"
    code = main(["benchmark", str(path), "--db", str(db), "--out", str(tmp_path / "rep")])
    err = capsys.readouterr().err
    assert code == 2
    assert "fuzzzy" in err and "controllers[0]" in err and "valid:" in err
    assert "Traceback" not in err
    assert not db.exists() and not (tmp_path / "rep").exists()


def test_check_lists_the_cells_without_running(tmp_path, capsys):
    path = _write(tmp_path, GOOD)
    assert main(["benchmark", str(path), "--check", "--db", str(tmp_path / "s.sqlite")]) == 0
    out = capsys.readouterr().out
    assert "48 cells" in out
    assert "example:double_pendulum / p2p / hebi_2ms / fuzzy_rho[rho=0.1]" in out
    assert not (tmp_path / "s.sqlite").exists()


def test_files_and_families_resolve_relative_to_the_suite(tmp_path):
    from modarm.util.paths import ASSEMBLIES_DIR, INVENTORIES_DIR

    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "two.yaml").write_text((ASSEMBLIES_DIR / "paper_b.yaml").read_text())
    inv = (INVENTORIES_DIR / "default.yaml").read_text()
    (tmp_path / "inv.yaml").write_text(inv)
    text = (
        "suite: files\nassemblies:\n  - robots/two.yaml\n"
        "  - {family: inv.yaml, count: 3, seed: 4, name: gen}\n  - {family: default, count: 2}\n"
    )
    prep = prepare_suite(load_suite(_write(tmp_path, text)))
    names = [a.name for a in prep.assemblies.assemblies]
    assert names[0] == "two"
    assert len([n for n in names if n.startswith("gen/")]) == 3
    assert len(names) == 6
    # the same robot through two files is the same identity: the file name is not
    from conftest import shipped_robot

    from modarm.benchmark.assemblies import robot_identity

    assert prep.assembly("two").identity == robot_identity(shipped_robot("paper_b"))


PLUGINS = """\
suite: plugins
duration: 0.5
assemblies: [paper_a]
controllers:
  - {name: pid, controller: pid, params: {kp: [300, 200]}}
  - {name: ct_wrong, controller: ct, grid: {mass_scale: [0.8, 1.2]}}
  - {name: mine, controller: "laws/decentralized_pid.py:DecentralizedPID",
     params: {kp: 300, ki: 50, kd: 40}}
"""


def test_baseline_and_plugin_parameters_are_checked_and_become_the_command(tmp_path):
    import shutil

    from modarm.control import ControllerKind
    from modarm.util.paths import REPO_ROOT

    (tmp_path / "laws").mkdir()
    law = tmp_path / "laws" / "decentralized_pid.py"
    shutil.copy(REPO_ROOT / "examples" / "controllers" / "decentralized_pid.py", law)
    prep = prepare_suite(load_suite(_write(tmp_path, PLUGINS)))
    by = {c.name: c for c in prep.controllers}
    assert list(by) == ["pid", "ct_wrong[mass_scale=0.8]", "ct_wrong[mass_scale=1.2]", "mine"]
    o = dict(by["pid"].options)
    assert o["controller"] is ControllerKind.PID and o["controller_params"] == (
        ("kp", (300.0, 200.0)),
    )
    assert dict(by["ct_wrong[mass_scale=1.2]"].options)["controller_params"] == (
        ("mass_scale", 1.2),
    )
    mine = dict(by["mine"].options)
    assert mine["controller"] == f"{law.resolve()}:DecentralizedPID"  # relative to the suite
    assert "gains" not in mine and by["mine"].source
    cells = {c.controller: c for c in prep.cells}
    cmd = cells["pid"].command("paper_a")
    assert cmd[cmd.index("--param") + 1] == "kp=300.0,200.0"
    cmd = cells["mine"].command("paper_a")
    assert [cmd[i + 1] for i, a in enumerate(cmd) if a == "--param"] == [
        "kp=300.0",
        "ki=50.0",
        "kd=40.0",
    ]
    assert "--gains" not in cmd
    # the file's content is part of the key: an edited law is a new run
    law.write_text(law.read_text() + "\n# edited\n")
    again = {c.controller: c for c in prepare_suite(load_suite(tmp_path / "suite.yaml")).cells}
    assert again["mine"].key != cells["mine"].key and again["pid"].key == cells["pid"].key
    # a parameter the constructor does not take is named with what it does take
    bad = PLUGINS.replace("ki: 50", "kj: 50")
    with pytest.raises(SuiteError) as info:
        prepare_suite(load_suite(_write(tmp_path, bad)))
    assert info.value.key == "controllers[2].params.kj" and "u_max" in str(info.value)
    # the fuzzy controller takes no gain set, a plugin neither
    bad = PLUGINS.replace("params: {kp: 300,", "gains: fair, params: {kp: 300,")
    with pytest.raises(SuiteError) as info:
        prepare_suite(load_suite(_write(tmp_path, bad)))
    assert info.value.key == "controllers[2].gains"
