"""Outputs are written atomically: results are one unit, a killed or starved writer leaves
the previous file or a pair that ``load`` refuses, never a half-written file or a temporary.

The writer is killed with SIGKILL at several points of :func:`modarm.results.files.save_result`
(inside the .npz temporary, between the renames, ...); a file-size limit (RLIMIT_FSIZE in a
subprocess) stands in for a full disk.
"""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from modarm.errors import OutputWriteError, ResultsFormatError
from modarm.results.files import load_result, result_paths, save_result
from modarm.results.result import ARRAYS, SimulationResult
from modarm.util.atomic import write_atomic
from modarm.util.paths import ASSEMBLIES_DIR

PAPER_B = str(ASSEMBLIES_DIR / "paper_b.yaml")
SRC = str(Path(__file__).resolve().parents[1] / "src")
NAMES = ("t", "q")


def arrays(k: int, rows: int = 50) -> dict[str, np.ndarray]:
    """Arrays whose every entry is k, so a mixed pair is visible."""
    return {"t": np.full(rows, float(k)), "q": np.full((rows, 2), float(k))}


def temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_stem_is_used_exactly_as_given(tmp_path):
    npz, js = save_result(arrays(1), {"k": 1}, tmp_path / "run_h2.5e-3")
    assert (npz.name, js.name) == ("run_h2.5e-3.npz", "run_h2.5e-3.json")
    save_result(arrays(2), {"k": 2}, tmp_path / "run_h1.25e-3.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "run_h1.25e-3.json",
        "run_h1.25e-3.npz",
        "run_h2.5e-3.json",
        "run_h2.5e-3.npz",
    ]
    assert load_result(tmp_path / "run_h2.5e-3", NAMES)[1]["k"] == 1
    assert load_result(tmp_path / "run_h1.25e-3.json", NAMES)[1]["k"] == 2
    assert result_paths("a.b.c.npz")[0].name == "a.b.c.npz"


def test_the_record_travels_inside_the_npz(tmp_path):
    save_result(arrays(3), {"k": 3}, tmp_path / "r")
    with np.load(tmp_path / "r.npz") as data:
        inner = json.loads(str(data["record_json"]))
    assert inner == json.loads((tmp_path / "r.json").read_text())
    assert inner["k"] == 3 and len(inner["run_id"]) == 32


def test_load_refuses_a_mismatched_or_incomplete_pair(tmp_path):
    save_result(arrays(1), {"k": 1}, tmp_path / "a")
    save_result(arrays(1), {"k": 1}, tmp_path / "b")  # same content, another run
    (tmp_path / "a.json").write_text((tmp_path / "b.json").read_text())
    with pytest.raises(ResultsFormatError, match="does not belong to a.npz"):
        load_result(tmp_path / "a", NAMES)
    (tmp_path / "a.json").unlink()
    with pytest.raises(ResultsFormatError, match="a.json is missing"):
        load_result(tmp_path / "a", NAMES)
    (tmp_path / "b.npz").unlink()
    with pytest.raises(ResultsFormatError, match="only b.json exists"):
        load_result(tmp_path / "b", NAMES)
    np.savez(tmp_path / "old.npz", t=np.zeros(3), q=np.zeros((3, 2)))  # no record inside
    (tmp_path / "old.json").write_text("{}")
    with pytest.raises(ResultsFormatError, match="missing record_json"):
        load_result(tmp_path / "old", NAMES)
    (tmp_path / "cut.npz").write_bytes((tmp_path / "a.npz").read_bytes()[:100])
    (tmp_path / "cut.json").write_text("{}")
    with pytest.raises(ResultsFormatError, match="cut.npz"):
        load_result(tmp_path / "cut", NAMES)


def test_simulation_result_round_trip_keeps_the_record(tmp_path):
    n = 2
    res = SimulationResult(
        **{k: np.zeros(4) if k in ("t", "t_z") else np.ones((4, n)) for k in ARRAYS},
        record={"assembly": {"name": "x"}},
    )
    res.save(tmp_path / "x.y")
    back = SimulationResult.load(tmp_path / "x.y.npz")
    assert back.record["assembly"] == {"name": "x"} and "run_id" in back.record
    np.testing.assert_array_equal(back.q, res.q)


@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_outputs_honour_the_umask(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        npz, js = save_result(arrays(1), {}, tmp_path / "r")
        urdf = write_atomic(tmp_path / "r.urdf", "<robot/>")
    finally:
        os.umask(old)
    for p in (npz, js, urdf):
        assert p.stat().st_mode & 0o777 == mode, p


def test_a_failing_writer_leaves_nothing(tmp_path):
    (tmp_path / "out.txt").write_text("previous")

    def writer(fh):
        fh.write(b"half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OutputWriteError, match="disk is full") as exc:
        write_atomic(tmp_path / "out.txt", writer)
    assert isinstance(exc.value, OSError)
    assert (tmp_path / "out.txt").read_text() == "previous"
    assert temporaries(tmp_path) == []


# --- SIGKILL of the writer ------------------------------------------------------------------

CHILD = textwrap.dedent(
    """
    import os, sys, time
    from pathlib import Path
    import numpy as np
    import modarm.util.atomic as ex
    from modarm.results.files import save_result

    stem, point = Path(sys.argv[1]), sys.argv[2]

    def arrays(k):
        return {"t": np.full(200_000, float(k)), "q": np.full((200_000, 2), float(k))}

    save_result(arrays(1), {"k": 1}, stem)          # the previous, complete run
    def stop(where):
        if where == point:
            print(where, flush=True)
            time.sleep(60)
    real_replace, real_unlink = ex.os.replace, Path.unlink
    def replace(src, dst):
        stop("before-rename-" + Path(dst).suffix[1:])
        real_replace(src, dst)
        stop("after-rename-" + Path(dst).suffix[1:])
    def unlink(self, missing_ok=False):
        if self.suffix == ".json" and not self.name.endswith(".tmp"):
            stop("before-unlink-json")
        real_unlink(self, missing_ok=missing_ok)
    ex.os.replace, Path.unlink = replace, unlink
    def savez(fh, **kw):
        np.savez(fh, **{k: v for k, v in kw.items() if k != "record_json"})
        stop("inside-npz-temporary")
        np.savez(fh, **kw)
    np.savez_compressed = savez
    save_result(arrays(2), {"k": 2}, stem)          # the run that is killed
    print("finished", flush=True)
    """
)

POINTS = {
    # point -> what load() must give afterwards: the previous run (1), or a refusal
    "inside-npz-temporary": 1,
    "before-unlink-json": 1,
    "before-rename-npz": "refused",
    "after-rename-npz": "refused",
    "before-rename-json": "refused",
    "after-rename-json": 2,
}


@pytest.mark.parametrize("point", list(POINTS))
def test_sigkill_of_the_writer_at_several_points(tmp_path, point):
    stem = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(stem), point],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        line = child.stdout.readline().strip()
        assert line == point, line
        child.send_signal(signal.SIGKILL)
    finally:
        child.wait(timeout=60)
    assert child.returncode == -signal.SIGKILL
    expected = POINTS[point]
    if expected == "refused":
        with pytest.raises(ResultsFormatError):
            load_result(stem, NAMES)
    else:
        got, record = load_result(stem, NAMES)
        assert record["k"] == expected and np.all(got["q"] == expected)
    # the next write removes the dead writer's temporaries and leaves a loadable pair
    save_result(arrays(3), {"k": 3}, stem)
    assert temporaries(tmp_path) == []
    assert load_result(stem, NAMES)[1]["k"] == 3


# --- a full disk: RLIMIT_FSIZE in a subprocess ----------------------------------------------


def _limit_file_size(n_bytes: int):
    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (n_bytes, n_bytes))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # EFBIG instead of a kill

    return apply


@pytest.mark.parametrize(
    ("cmd", "target"),
    [
        (
            ["simulate", PAPER_B, "--duration", "0.05", "--step", "1e-4", "--controller", "pd"],
            "run",
        ),
        (["assemble", PAPER_B], "robot.urdf"),
        (["verify", PAPER_B, "--samples", "4"], "verify.json"),
        (["view", PAPER_B, "--no-open"], "view.html"),
    ],
)
def test_full_disk_is_a_named_error_and_leaves_the_old_file(tmp_path, cmd, target):
    out = tmp_path / target
    flag = {"simulate": "-o", "assemble": "-o", "verify": "--json", "view": "--html"}[cmd[0]]
    old = {p: b"previous run" for p in ([out] if "." in target else result_paths(out))}
    for p, content in old.items():
        p.write_bytes(content)
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run(
        [sys.executable, "-m", "modarm.cli", *cmd, flag, str(out)],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        preexec_fn=_limit_file_size(1000),
        timeout=300,
    )
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "cannot write" in proc.stderr and "file-size limit" in proc.stderr
    assert out.name in proc.stderr
    for p, content in old.items():
        assert p.read_bytes() == content, p
    assert temporaries(tmp_path) == []
