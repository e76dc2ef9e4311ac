"""Results out in the formats people use: pandas tables, CSV, Parquet and MATLAB ``.mat``.

A run (:class:`~modarm.results.result.SimulationResult`) becomes two tables:

* the **trace** (:func:`trace_frame`): one row per recorded time ``t`` [s], and for every
  array of :data:`TRACE_ARRAYS` one column per joint, named ``"<array>[<joint>]"``
  (``q[j1]`` [rad], ``tau[j1]`` [N.m], ...), in joint order;
* the **controller state** (:func:`state_frame`): ``t_z`` [s] and ``z[k]``, k = 0 .. m - 1
  (recorded at its own rate, so on its own time grid).

A results database's ``runs`` table (:class:`~modarm.benchmark.store.ResultStore`) is one
table as it is.

:func:`export_result` / :func:`export_table` write them with the libraries' own writers
(``pandas.DataFrame.to_csv``, ``pyarrow.parquet``, ``scipy.io.savemat``), every file
written to a temporary beside its target first and renamed into place only when all of
them are written (:mod:`modarm.util.atomic`): a failure leaves no file behind.

Files (``STEM`` is the output stem, by default the input's):

* CSV: ``STEM.csv`` (the trace) and ``STEM_z.csv`` (the state); floats written with the
  shortest repr that reads back to the same double (``pandas.read_csv`` of pandas >= 3
  reads them back bit for bit).
* Parquet: ``STEM.parquet`` and ``STEM_z.parquet``, float64 columns; the run's JSON record
  in the file's key-value metadata under :data:`RECORD_METADATA_KEY`.
* MAT (v5, ``scipy.io.loadmat``): ``STEM.mat`` with the arrays as they are (``t`` (N, 1),
  ``q`` (N, n), ..., ``t_z``, ``z``), ``joint_names`` (a cell array) and ``record_json``
  (the record as a string). A table becomes one variable per column.
"""

from __future__ import annotations

import enum
import json
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

import numpy as np

from modarm.errors import OptionError, OutputWriteError
from modarm.util.atomic import commit, write_temporary

TRACE_ARRAYS = ("q", "qd", "tau", "tau_cmd", "q_sensed", "qd_sensed", "y", "yd", "ydd")
"""The (N, n) arrays of a run, in trace-column order after ``t``."""

RECORD_METADATA_KEY = b"modarm.record"
"""Key of the run's JSON record in a Parquet file's metadata."""

STATE_SUFFIX = "_z"
"""Appended to the stem of the controller-state table (CSV, Parquet)."""


class ExportFormat(enum.Enum):
    """Output formats of ``modarm export``."""

    CSV = "csv"
    PARQUET = "parquet"
    MAT = "mat"


def column_name(array: str, joint: str) -> str:
    """The trace column of ``array`` for ``joint``: ``"<array>[<joint>]"``."""
    return f"{array}[{joint}]"


def _joint_names(result) -> list[str]:
    names = result.record.get("joint_names") if isinstance(result.record, dict) else None
    if isinstance(names, list) and len(names) == result.n:
        return [str(v) for v in names]
    return [f"joint{j}" for j in range(result.n)]


def trace_frame(result):
    """The trace of ``result`` as a ``pandas.DataFrame`` (see the module docstring).

    Shape (N, 1 + 9 n): ``t`` then, per array of :data:`TRACE_ARRAYS`, one float64 column
    per joint. ``frame.attrs["record"]`` is the run's record.
    """
    import pandas as pd

    names = _joint_names(result)
    cols: dict[str, np.ndarray] = {"t": np.asarray(result.t, dtype=float)}
    for a in TRACE_ARRAYS:
        arr = np.asarray(getattr(result, a), dtype=float)
        for j, name in enumerate(names):
            cols[column_name(a, name)] = arr[:, j]
    frame = pd.DataFrame(cols)
    frame.attrs["record"] = result.record
    return frame


def state_frame(result):
    """The controller state of ``result``: ``t_z`` [s] and ``z[k]`` columns, (Nz, 1 + m)."""
    import pandas as pd

    z = np.asarray(result.z, dtype=float).reshape(len(result.t_z), -1)
    cols = {"t_z": np.asarray(result.t_z, dtype=float)}
    cols.update({f"z[{k}]": z[:, k] for k in range(z.shape[1])})
    return pd.DataFrame(cols)


def _csv_writer(frame) -> Callable[[BinaryIO], None]:
    def write(fh: BinaryIO) -> None:
        # float_format None: Python's repr, the shortest string that reads back exactly
        fh.write(frame.to_csv(index=False, lineterminator="\n").encode())

    return write


def _parquet_writer(frame, record: dict | None) -> Callable[[BinaryIO], None]:
    import pyarrow as pa
    import pyarrow.parquet as pq

    bare = frame.copy(deep=False)
    bare.attrs = {}  # pandas would store attrs (the record) in its own metadata as well
    table = pa.Table.from_pandas(bare, preserve_index=False)
    if record is not None:
        meta = dict(table.schema.metadata or {})
        meta[RECORD_METADATA_KEY] = json.dumps(record, sort_keys=True, default=str).encode()
        table = table.replace_schema_metadata(meta)

    def write(fh: BinaryIO) -> None:
        pq.write_table(table, fh)

    return write


def _mat_writer(variables: dict) -> Callable[[BinaryIO], None]:
    from scipy.io import savemat

    def write(fh: BinaryIO) -> None:
        savemat(fh, variables, do_compression=True, oned_as="column")

    return write


def _write_all(files: dict[Path, Callable[[BinaryIO], None]]) -> list[Path]:
    """Write every file to a temporary, then rename them all into place (none on failure)."""
    tmps: list[tuple[Path, Path]] = []
    try:
        for path, writer in files.items():
            tmps.append((write_temporary(path, writer), path))
        for tmp, path in tmps:
            commit(tmp, path)
    except BaseException:
        for tmp, _ in tmps:
            tmp.unlink(missing_ok=True)
        raise
    return list(files)


def output_stem(source: str | Path, out: str | Path | None) -> Path:
    """The output stem: ``out`` (a trailing format suffix taken off) or ``source`` without
    its suffix.

    Raises:
        OutputWriteError: ``out`` names a folder.
    """
    if out is None:
        p = Path(source)
        return p.with_name(p.name[: -len(p.suffix)] if p.suffix else p.name)
    p = Path(out)
    if str(out).endswith("/") or p.is_dir():
        raise OutputWriteError("is a folder; give an output stem (e.g. out/run)", path=str(out))
    suffixes = {f".{f.value}" for f in ExportFormat}
    return p.with_suffix("") if p.suffix in suffixes else p


def _mat_record(result, names: list[str]) -> dict:
    out = {"t": np.asarray(result.t, dtype=float).reshape(-1, 1)}
    for a in TRACE_ARRAYS:
        out[a] = np.asarray(getattr(result, a), dtype=float)
    out["t_z"] = np.asarray(result.t_z, dtype=float).reshape(-1, 1)
    out["z"] = np.asarray(result.z, dtype=float).reshape(len(result.t_z), -1)
    out["joint_names"] = np.array(names, dtype=object)
    out["record_json"] = json.dumps(result.record, sort_keys=True, default=str)
    return out


def export_result(result, fmt: ExportFormat, stem: str | Path) -> list[Path]:
    """Write ``result`` as ``fmt`` under ``stem`` (see the module docstring); returns the files.

    Raises:
        OutputWriteError: a file cannot be written (none is left behind).
    """
    stem = Path(stem)
    state = stem.with_name(stem.name + STATE_SUFFIX)
    if fmt is ExportFormat.CSV:
        files = {
            stem.with_name(stem.name + ".csv"): _csv_writer(trace_frame(result)),
            state.with_name(state.name + ".csv"): _csv_writer(state_frame(result)),
        }
    elif fmt is ExportFormat.PARQUET:
        files = {
            stem.with_name(stem.name + ".parquet"): _parquet_writer(
                trace_frame(result), result.record
            ),
            state.with_name(state.name + ".parquet"): _parquet_writer(
                state_frame(result), result.record
            ),
        }
    elif fmt is ExportFormat.MAT:
        variables = _mat_record(result, _joint_names(result))
        files = {stem.with_name(stem.name + ".mat"): _mat_writer(variables)}
    else:  # an enum member added without its writer
        raise OptionError("--to", fmt, f"valid: {', '.join(f.value for f in ExportFormat)}")
    return _write_all(files)


def export_table(frame, fmt: ExportFormat, stem: str | Path) -> list[Path]:
    """Write one table (a ``pandas.DataFrame``, e.g. a sweep's runs) as ``fmt`` under ``stem``.

    MAT: one variable per column (numbers as float64 with NaN for missing values, text as
    a cell array of strings with '' for missing).

    Raises:
        OutputWriteError: the file cannot be written (nothing is left behind).
    """
    stem = Path(stem)
    path = stem.with_name(f"{stem.name}.{fmt.value}")
    if fmt is ExportFormat.CSV:
        writer = _csv_writer(frame)
    elif fmt is ExportFormat.PARQUET:
        writer = _parquet_writer(frame, None)
    elif fmt is ExportFormat.MAT:
        variables = {}
        for col in frame.columns:
            s = frame[col]
            if s.dtype.kind in "biuf":
                variables[col] = s.to_numpy(dtype=float, na_value=np.nan).reshape(-1, 1)
            else:
                variables[col] = np.array(
                    ["" if v is None else str(v) for v in s.tolist()], dtype=object
                )
        writer = _mat_writer(variables)
    else:
        raise OptionError("--to", fmt, f"valid: {', '.join(f.value for f in ExportFormat)}")
    return _write_all({path: writer})
