"""Results out (:mod:`modarm.results.export`, ``modarm export``): CSV, Parquet and MATLAB
``.mat`` files read back, by the libraries' own readers, to the arrays of the run bit for
bit; the sweep's table likewise; a failed export leaves no file."""

from __future__ import annotations

import json
import os

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from scipy.io import loadmat

from modarm.actuation.profile import get_profile
from modarm.cli import main
from modarm.errors import OutputWriteError
from modarm.results.export import (
    RECORD_METADATA_KEY,
    TRACE_ARRAYS,
    ExportFormat,
    column_name,
    export_result,
    state_frame,
)
from modarm.results.result import SimulationResult
from modarm.sim import SimulationConfig
from modarm.sim.experiments import ControllerChoice, ControllerKind, paper_case, run_case


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A short paper_a run with an encoder and a torque lag (tau_cmd, q_sensed differ from
    tau, q), saved and loaded back."""
    case = paper_case("paper_a")
    profile = get_profile("ideal", torque_lag=2e-4, encoder_counts=2**12, control_period=1e-4)
    cfg = SimulationConfig(duration=0.05, progress=False, record_rate=None)
    res, err = run_case(case, ControllerChoice(ControllerKind.FUZZY), cfg, actuation=profile)
    assert err is None
    assert not np.array_equal(res.q_sensed, res.q)
    stem = tmp_path_factory.mktemp("export") / "run"
    res.save(stem)
    return SimulationResult.load(stem), stem


def _names(res):
    return res.record["joint_names"]


def test_dataframe_columns_hold_the_arrays(run):
    res, _ = run
    df = res.to_dataframe()
    assert list(df.columns[:1]) == ["t"]
    assert df.shape == (res.t.size, 1 + len(TRACE_ARRAYS) * res.n)
    for a in TRACE_ARRAYS:
        for j, name in enumerate(_names(res)):
            np.testing.assert_array_equal(
                df[column_name(a, name)].to_numpy(), getattr(res, a)[:, j]
            )
    z = state_frame(res)
    np.testing.assert_array_equal(z.to_numpy()[:, 1:], res.z)
    np.testing.assert_array_equal(z["t_z"].to_numpy(), res.t_z)


def test_csv_reads_back_bit_for_bit(run, tmp_path):
    res, stem = run
    assert main(["export", str(stem) + ".npz", "--to", "csv", "-o", str(tmp_path / "out")]) == 0
    df = pd.read_csv(tmp_path / "out.csv")
    np.testing.assert_array_equal(df["t"].to_numpy(), res.t)
    for a in TRACE_ARRAYS:
        cols = [column_name(a, j) for j in _names(res)]
        np.testing.assert_array_equal(df[cols].to_numpy(), getattr(res, a))
    z = pd.read_csv(tmp_path / "out_z.csv")
    np.testing.assert_array_equal(z["t_z"].to_numpy(), res.t_z)
    np.testing.assert_array_equal(z.drop(columns="t_z").to_numpy(), res.z)


def test_parquet_reads_back_with_the_record(run, tmp_path):
    res, stem = run
    files = export_result(res, ExportFormat.PARQUET, tmp_path / "out")
    assert [f.name for f in files] == ["out.parquet", "out_z.parquet"]
    table = pq.read_table(files[0])
    df = table.to_pandas()
    for a in TRACE_ARRAYS:
        cols = [column_name(a, j) for j in _names(res)]
        np.testing.assert_array_equal(df[cols].to_numpy(), getattr(res, a))
    assert all(str(table.schema.field(c).type) == "double" for c in table.column_names)
    record = json.loads(table.schema.metadata[RECORD_METADATA_KEY])
    assert record["run_id"] == res.record["run_id"]
    assert record["controller"] == res.record["controller"]
    # the record is stored once, not also inside pandas' metadata
    assert b"run_id" not in table.schema.metadata[b"pandas"]
    z = pq.read_table(files[1]).to_pandas()
    np.testing.assert_array_equal(z.drop(columns="t_z").to_numpy(), res.z)


def test_mat_reads_back(run, tmp_path):
    res, stem = run
    assert main(["export", str(stem) + ".npz", "--to", "mat", "-o", str(tmp_path / "m.mat")]) == 0
    m = loadmat(tmp_path / "m.mat")
    np.testing.assert_array_equal(m["t"].ravel(), res.t)
    np.testing.assert_array_equal(m["t_z"].ravel(), res.t_z)
    np.testing.assert_array_equal(m["z"], res.z)
    for a in TRACE_ARRAYS:
        np.testing.assert_array_equal(m[a], getattr(res, a))
    assert [str(v[0]) for v in m["joint_names"].ravel()] == _names(res)
    assert json.loads(str(m["record_json"][0]))["run_id"] == res.record["run_id"]


def test_sweep_table_reads_back(tmp_path):
    from test_benchmark_store import row  # the store's own rows

    from modarm.benchmark.store import ResultStore, RunStatus, read_runs

    db = tmp_path / "sweep.sqlite"
    with ResultStore(db) as store:
        for name, err in (("a", False), ("b", True), ("c", False)):
            failed = RunStatus.FAILED if err else RunStatus.DONE
            store.write(row(name, status=failed, max_error=0.1 + len(name)))
        frame = store.to_dataframe()
    assert len(frame) == 3
    ro = read_runs(db)
    pd.testing.assert_frame_equal(ro, frame)
    for fmt in ExportFormat:
        assert main(["export", str(db), "--to", fmt.value, "-o", str(tmp_path / "t")]) == 0
    back = pd.read_csv(tmp_path / "t.csv")
    np.testing.assert_array_equal(back["max_error"].to_numpy(), frame["max_error"].to_numpy())
    assert back["key"].tolist() == frame["key"].tolist()
    pq_back = pq.read_table(tmp_path / "t.parquet").to_pandas()
    np.testing.assert_array_equal(pq_back["rms_error"].to_numpy(), frame["rms_error"].to_numpy())
    m = loadmat(tmp_path / "t.mat")
    np.testing.assert_array_equal(m["wall_time"].ravel(), frame["wall_time"].to_numpy())
    assert [str(v[0]) for v in m["key"].ravel()] == frame["key"].tolist()


def test_missing_database_is_named_and_nothing_is_created(tmp_path, capsys):
    db = tmp_path / "none.sqlite"
    assert main(["export", str(db), "--to", "csv"]) == 2
    err = capsys.readouterr().err
    assert f"no results database '{db}'" in err and "'runs' table has the columns key," in err
    assert sorted(os.listdir(tmp_path)) == []


def test_failed_export_leaves_no_file(run, tmp_path, monkeypatch):
    """The second file's writer fails: the first (already written to its temporary) is not
    renamed into place, no temporary remains."""
    res, _ = run
    import modarm.results.export as ex

    real = ex._csv_writer
    calls = []

    def failing(frame):
        calls.append(1)
        if len(calls) == 2:

            def boom(fh):
                raise OSError(28, "No space left on device")

            return boom
        return real(frame)

    monkeypatch.setattr(ex, "_csv_writer", failing)
    with pytest.raises(OutputWriteError, match="disk is full"):
        export_result(res, ExportFormat.CSV, tmp_path / "out")
    assert os.listdir(tmp_path) == []


def test_not_a_result_file_is_refused(tmp_path):
    bad = tmp_path / "x.txt"
    bad.write_text("x")
    assert main(["export", str(bad), "--to", "csv"]) == 2
    assert os.listdir(tmp_path) == ["x.txt"]
