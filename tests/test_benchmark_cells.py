"""A suite's cells are ``modarm simulate`` runs: the same numbers, bit for bit.

A small suite (two robots, two controllers, two profiles, a task with a payload event) runs
on a real LocalCluster (2 worker processes); each cell is then run again by the command
line, ``modarm simulate`` with the cell's arguments (:meth:`Cell.command`), in this
process. Every full-rate metric the loop measured (per joint max |e| and RMS e over the
error window, peak command and applied torque) and the step and integrator must be equal
as floats, not close; a suite combination that cannot run is refused before any run.
Slow: a LocalCluster and 12 cells (about a minute of CPU with the drivers cached).
"""

from __future__ import annotations

import json
import textwrap

import pytest

from modarm.benchmark import run_benchmark
from modarm.benchmark.engine import connect, run_suite
from modarm.benchmark.prepare import prepare_suite
from modarm.benchmark.store import ResultStore, RunStatus
from modarm.benchmark.suite import load_suite
from modarm.cli import main
from modarm.errors import SuiteError

pytestmark = pytest.mark.slow

SUITE = """\
suite: equal
duration: 0.4
assemblies: [paper_a, example:double_pendulum]
controllers: [fuzzy, {name: pd, controller: pd}]
profiles: [ideal, {name: hebi_1ms, profile: hebi, control_period: 0.001}]
tasks:
  - default
  - {name: payload, events: ["payload:t=0.2,mass=1.5"], assemblies: [paper_a]}
"""


@pytest.fixture(scope="module")
def client():
    with connect(None, workers=2) as c:
        yield c


def _suite(tmp_path, text=SUITE):
    p = tmp_path / "suite.yaml"
    p.write_text(textwrap.dedent(text))
    return prepare_suite(load_suite(p))


def test_cells_equal_single_simulate_runs_bit_for_bit(tmp_path, client, capsys):
    prep = _suite(tmp_path)
    assert len(prep.cells) == 12
    with ResultStore(tmp_path / "s.sqlite") as store:
        out = run_suite(prep, store, client)
        assert (out.recorded, out.done, out.failed) == (12, 12, 0)
        rows = {r.key: r for r in store.rows()}
        # run again: every cell is in the store, nothing is submitted or written twice
        again = run_suite(prep, store, client)
        assert (again.skipped, again.recorded, again.planned) == (12, 0, 0)
        assert store.count() == 12
    # the Python API on the same store and cluster: the same rows, nothing re-run
    api = run_benchmark(
        tmp_path / "suite.yaml", db=tmp_path / "s.sqlite", scheduler=client.scheduler.address
    )
    assert api.recorded == 0 and len(api.cells) == 12
    for c in api.cells:
        assert c["status"] == "done"
        assert c["max_abs_e"] == rows[c["key"]].metrics["max_abs_e"]
    for i, cell in enumerate(prep.cells):
        row = rows[cell.key]
        assert row.status is RunStatus.DONE
        m = row.metrics
        stem = tmp_path / f"run{i}"
        target = prep.assembly(cell.assembly).source.stem
        target = cell.assembly if cell.assembly.startswith("example:") else target
        code = main(["simulate", *cell.command(target), "-q", "-o", str(stem)])
        capsys.readouterr()
        # a diverged run is a result too (the sampled fuzzy law at 1 ms leaves, as the brief
        # measured): simulate writes it and exits 1, the engine records it as diverged
        assert code == (1 if m["diverged"] else 0), cell.label
        record = json.loads((tmp_path / f"run{i}.json").read_text())
        ref = record["metrics"]
        assert m["window"] == ref["window"], cell.label
        assert m["max_abs_e_joint"] == ref["max_abs_e"], cell.label
        assert m["rms_e_joint"] == ref["rms_e"], cell.label
        assert m["peak_tau_cmd_joint"] == ref["peak_tau"], cell.label
        assert m["peak_tau_joint"] == ref["peak_tau_applied"], cell.label
        for mine, theirs in (
            ("peak_tau_time_joint", "peak_tau_time"),
            ("peak_tau_settled_joint", "peak_tau_settled"),
            ("over_limit_time_joint", "over_limit_time"),
            ("energy_joint", "energy"),
            ("tv_joint", "tv"),
        ):
            assert m[mine] == ref[theirs], (cell.label, mine)
        assert m["step"] == record["step_plan"]["step"], cell.label
        assert m["integrator"] == record["step_plan"]["integrator"], cell.label
        assert row.step == m["step"] and row.integrator == m["integrator"]
    # the report: every cell's ranked value in its table, the best of each row in bold
    from modarm.benchmark.report import write_report
    from modarm.benchmark.table import sig

    paths = write_report(prep, list(rows.values()), tmp_path / "report")
    assert {p.suffix for p in paths} >= {".md", ".png", ".parquet", ".json"}
    md = next(p for p in paths if p.suffix == ".md").read_text()
    for cell in prep.cells:
        title = f"## task `{cell.task}`, profile `{cell.profile}`"
        table = md.split(title)[1].split("## ")[0]
        line = next(x for x in table.splitlines() if x.startswith(f"| {cell.assembly} ("))
        same = [c for c in prep.cells if (c.assembly, c.task, c.profile) == (cell.assembly,
                cell.task, cell.profile)]  # fmt: skip
        ok = [rows[c.key].metrics for c in same if not rows[c.key].metrics["diverged"]]
        value = rows[cell.key].metrics["max_abs_e"]
        if rows[cell.key].metrics["diverged"]:
            text = "div. "  # a diverged cell says when, never a number
        else:
            best = min(m["max_abs_e"] for m in ok)
            text = f"**{sig(value)}**" if value == best else f" {sig(value)} "
        assert text in line, (cell.label, line)
    assert "## Controllers per profile" in md
    # the payload really changed the runs it was in (not a no-op task)
    by = {(c.assembly, c.task, c.profile, c.controller): rows[c.key].metrics for c in prep.cells}
    a, b = by[("paper_a", "default", "ideal", "pd")], by[("paper_a", "payload", "ideal", "pd")]
    assert a["rms_e_joint"] != b["rms_e_joint"]  # (the max is at the window's start)


def test_a_combination_that_cannot_run_is_refused_before_any_run(tmp_path, client):
    # the paper's reference needs 2 joints: on a 3-joint arm the cell cannot be composed
    text = SUITE.replace("example:double_pendulum", "arm3_spatial").replace(
        "tasks:\n", "tasks:\n  - {name: paper, reference: paper_a}\n"
    )
    prep = _suite(tmp_path, text)
    db = tmp_path / "s.sqlite"
    with ResultStore(db) as store:
        with pytest.raises(SuiteError) as info:
            run_suite(prep, store, client)
        assert store.count() == 0
    err = str(info.value)
    assert "arm3_spatial / paper /" in err and "2 joints" in err
    assert "paper_a / paper /" not in err  # the cells that can run are not listed
