"""A cell is composed once: the plan task's checked composition runs to the fresh one's numbers.

The worker tasks of :mod:`modarm.benchmark.work` in this process (the suite's context
installed here, as the worker plugin does): every plan task checks its cells and keeps
their compositions; each cell is then run from its kept composition and again composed
afresh, and the two metric dicts must be equal bit for bit (compared as JSON text, floats
by ``repr``, so NaN equals NaN). The suite covers every built-in controller (the first
cell of each plan is the composition whose controller the step planner evaluated), a
continuous and a sampled profile, and a payload event. A cell the check rejects is named
by its plan task and never kept. Slow: about 30 short runs (seconds with the drivers
cached).
"""

from __future__ import annotations

import dataclasses
import json
import textwrap

import pytest

from modarm.benchmark import work
from modarm.benchmark.context import install
from modarm.benchmark.prepare import prepare_suite
from modarm.benchmark.suite import load_suite
from modarm.util.jsontext import json_default

pytestmark = pytest.mark.slow

SUITE = """\
suite: once
duration: 0.3
assemblies: [paper_a, arm3_spatial]
controllers:
  - fuzzy
  - {{name: fuzzy_robust, controller: fuzzy, params: {{robust: true}}}}
  - pd
  - pid
  - ct
profiles: [ideal, {{name: hebi_1ms, profile: hebi, control_period: 0.001}}]
tasks:
  - default
  - {{name: payload, events: ["payload:t={t},mass=1.5"], assemblies: [paper_a]}}
"""


def _prepared(tmp_path, event_time=0.2):
    p = tmp_path / "suite.yaml"
    p.write_text(textwrap.dedent(SUITE.format(t=event_time)))
    prep = prepare_suite(load_suite(p))
    install(prep.context)
    return prep


def _groups(cells):
    groups: dict[str, list] = {}
    for c in cells:
        groups.setdefault(c.plan_key, []).append(c)
    return list(groups.values())


def _text(metrics: dict) -> str:
    return json.dumps(metrics, sort_keys=True, default=json_default)


@pytest.fixture(autouse=True)
def _empty_cache():
    work._CHECKED.clear()
    yield
    work._CHECKED.clear()


def test_a_checked_composition_runs_to_the_metrics_of_a_fresh_one(tmp_path):
    prep = _prepared(tmp_path)
    digest = prep.context.digest
    groups = _groups(prep.cells)
    assert len(prep.cells) == 30 and any(len(g) > 1 for g in groups)
    plans = {}
    for g in groups:
        out = work.plan_task(digest, g[0], tuple(g[1:]))
        assert out.ok and out.value.problems == (), out.error
        plans[g[0].plan_key] = out.value.plan
    assert work.checked_keys() == [(digest, c.key) for g in groups for c in g]
    for cell in prep.cells:
        plan = plans[cell.plan_key]
        kept = work.run_task(digest, cell, plan)
        assert (digest, cell.key) not in work.checked_keys()  # taken, run once
        fresh = work.run_task(digest, cell, plan)  # nothing kept now: composed afresh
        assert kept.ok and fresh.ok, (cell.label, kept.error, fresh.error)
        assert _text(kept.value) == _text(fresh.value), cell.label
    assert work.checked_keys() == []
    # the runs are not all alike (the comparison can fail): the four laws differ
    by = {c.controller: c for c in prep.cells if (c.assembly, c.task, c.profile) == (
        "paper_a", "default", "ideal") and c.controller != "fuzzy_robust"}  # fmt: skip
    values = {work.run_task(digest, c, plans[c.plan_key]).value["rms_e"] for c in by.values()}
    assert len(values) == len(by) == 4


def test_a_composition_of_another_step_is_not_taken_and_the_cache_is_bounded(tmp_path, monkeypatch):
    prep = _prepared(tmp_path)
    digest = prep.context.digest
    g = _groups(prep.cells)[0]
    out = work.plan_task(digest, g[0], tuple(g[1:]))
    plan = out.value.plan
    other = dataclasses.replace(plan, step=plan.step / 2)
    assert work.take_checked(digest, g[0].key, other) is None
    assert (digest, g[0].key) not in work.checked_keys()  # dropped, not kept for later
    assert work.take_checked(digest, g[1].key, plan).plan.step == plan.step
    monkeypatch.setattr(work, "CHECKED_CAPACITY", 2)
    for k in ("a", "b", "c"):
        work.keep_checked(digest, k, object())
    assert work.checked_keys() == [(digest, "b"), (digest, "c")]  # the oldest dropped


def test_a_cell_the_check_rejects_is_named_and_not_kept(tmp_path):
    # the payload at t = 0.5 s is after the run's end (0.3 s): those cells cannot run; they
    # share their plans with the default task's cells, which can
    prep = _prepared(tmp_path, event_time=0.5)
    digest = prep.context.digest
    bad = {c.key for c in prep.cells if c.task == "payload"}
    assert len(bad) == 10
    rejected = []
    for g in _groups(prep.cells):
        assert any(c.task == "default" for c in g)
        out = work.plan_task(digest, g[0], tuple(g[1:]))
        assert out.ok, out.error
        rejected += [(k, text) for k, text in out.value.problems]
    assert {k for k, _ in rejected} == bad
    assert all("run's end" in text for _, text in rejected)
    kept = {k for _, k in work.checked_keys()}
    assert kept == {c.key for c in prep.cells} - bad
