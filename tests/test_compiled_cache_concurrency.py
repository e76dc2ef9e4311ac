"""Two processes saving compiled code of one function at once (two pytest-xdist workers,
two ``modarm reproduce`` workers) must leave numba's on-disk cache whole.

numba saves a new signature by reading the function's cache index, taking the first free
data-file number and writing the index back. Two processes doing that at once both read
the same index: without a lock one entry is lost and the other's number may point at the
wrong signature's machine code. :func:`modarm.sim.compiled.best_effort_cache` serialises
the saves with a file lock. Here the race is made certain, not likely: each child process
sleeps DELAY after every index read, so the two read-modify-write windows overlap; a
fresh process must then find BOTH signatures in the cache (hits, no compile) with the
right values. Without the lock the second index written drops the first signature.
"""

from __future__ import annotations

import json
import subprocess
import sys

DELAY = 1.5
"""Seconds each child sleeps after reading the index (longer than a compile's spread)."""

KERNEL = """
from numba import njit


@njit(cache=True)
def f(x):
    return x * 2 + 1
"""

SAVER = """
import importlib, sys, time
from pathlib import Path

import numba.core.caching as caching

folder, kind, delay = Path(sys.argv[1]), sys.argv[2], float(sys.argv[3])
read = caching.IndexDataCacheFile._load_index


def slow_read(self):
    index = read(self)
    time.sleep(delay)
    return index


caching.IndexDataCacheFile._load_index = slow_read
sys.path.insert(0, str(folder))
mod = importlib.import_module("race_kernel")
from modarm.sim import compiled

compiled.best_effort_cache(mod.f)
(folder / f"ready-{kind}").touch()  # both imported: start together
while len(list(folder.glob("ready-*"))) < 2:
    time.sleep(0.01)
print(mod.f(3 if kind == "int" else 1.25))
"""

CHECK = """
import importlib, json, sys

sys.path.insert(0, sys.argv[1])
mod = importlib.import_module("race_kernel")
values = [mod.f(3), mod.f(1.25)]
stats = mod.f.stats
print(json.dumps({"values": values, "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
"""


def test_concurrent_saves_of_two_signatures_keep_both(tmp_path):
    (tmp_path / "race_kernel.py").write_text(KERNEL)
    children = [
        subprocess.Popen(
            [sys.executable, "-c", SAVER, str(tmp_path), kind, repr(DELAY)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for kind in ("int", "float")
    ]
    outs = [c.communicate(timeout=120) for c in children]
    for child, (_out, err) in zip(children, outs, strict=True):
        assert child.returncode == 0, err
    assert [o.strip() for o, _ in outs] == ["7", "3.5"]
    check = subprocess.run(
        [sys.executable, "-c", CHECK, str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    got = json.loads(check.stdout)
    assert got["values"] == [7, 3.5]
    assert (got["hits"], got["misses"]) == (2, 0), got
