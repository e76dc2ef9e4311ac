"""``modarm sweep`` end to end (real LocalCluster, real controllers) and its input errors.

The sweep is a suite of the benchmark engine; its cells against the former sweep's runs
are tests/test_sweep_suite.py."""

from __future__ import annotations

import re
import sqlite3

import pytest
from net_util import free_port

from modarm.cli import main

TINY = """\
name: tiny
modules: {joint_m: 2, link_m_200: 1}
dof: [2, 2]
twists_deg: [0]
"""


@pytest.fixture
def tiny(tmp_path):
    f = tmp_path / "tiny.yaml"
    f.write_text(TINY)
    return f


def test_sweep_runs_records_skips_and_reports(tmp_path, tiny, capsys):
    db = tmp_path / "out" / "s.sqlite"
    args = [
        "sweep",
        "--inventory",
        str(tiny),
        "--count",
        "3",
        "--seed",
        "1",
        "--db",
        str(db),
        "--duration",
        "0.2",
        "--settle",
        "0.1",
        "--baselines",
        "--workers",
        "2",
    ]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "3 assemblies (2 to 2 DOF)" in out and "9 runs: 0 already" in out
    con = sqlite3.connect(db)
    rows = con.execute(
        "select controller, count(*), sum(status = 'done') from runs "
        "group by controller order by controller"
    ).fetchall()
    con.close()
    assert rows == [("ct", 3, 3), ("fuzzy", 3, 3), ("pd", 3, 3)]  # the suite's names
    assert main([*args, "--report"]) == 0
    out = capsys.readouterr().out
    assert "9 runs: 9 already" in out and "0 recorded" in out
    assert "| fuzzy | 2 | 3 | 0 | 0 |" in out
    assert (tmp_path / "out" / "s_errors.png").is_file()
    # report only, from the database
    assert main(["sweep", "--db", str(db), "--report", "--plot", str(tmp_path / "h.png")]) == 0
    assert "| pd | 2 | 3 |" in capsys.readouterr().out
    assert (tmp_path / "h.png").is_file()


@pytest.mark.parametrize(
    ("inventory", "extra", "match"),
    [
        (
            "name: m\nmodules: {joint_l: 1, joint_m: 1}\ndof: [2, 2]\n",
            [],
            "can make no valid serial assembly",
        ),
        (
            "name: d\nmodules: {joint_m: 2, link_m_200: 1}\ndof: [3, 4]\n",
            [],
            "DOF range \\[3, 4\\] is impossible",
        ),
        (TINY, ["--duration", "-1"], "duration"),
        (TINY, ["--scheduler", "tcp://127.0.0.1:{port}", "--connect-timeout", "1"], "unreachable"),
    ],
)
def test_bad_sweep_input_fails_before_any_work(tmp_path, capsys, inventory, extra, match):
    f = tmp_path / "inv.yaml"
    f.write_text(inventory)
    db = tmp_path / "never.sqlite"
    extra = [a.format(port=free_port(23600)) for a in extra]
    code = main(["sweep", "--inventory", str(f), "--count", "2", "--db", str(db), *extra])
    err = capsys.readouterr().err
    assert code == 2
    assert re.search(match, err), err
    assert not db.exists()  # nothing was started, not even the database
