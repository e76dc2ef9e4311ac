"""The compiled batch basis (modarm.fuzzy.batch) equals the plain one, bit for bit.

``FuzzyBasis.xi_batch`` runs the kernels of modarm.fuzzy.kernels compiled over the
batch; ``FuzzyBasis.xi`` runs the same kernels as plain Python per point. The oracle is
the plain path; the comparison is on the bits (signed zeros included), over every branch
of the kernels: uniform Gaussian sets (one-exponential recurrence), non-uniform sets
(one exponential per set), triangular sets with shoulders and with no rule firing, PAIRED
and GRID rules, and inputs so far out that every product underflows (log-domain softmax).
"""

from __future__ import annotations

import numpy as np
import pytest

from modarm.fuzzy import (
    FuzzyBasis,
    MembershipKind,
    MembershipSets,
    RuleBase,
    default_q_sets,
    default_qd_sets,
    default_s_sets,
)

RNG = np.random.default_rng(20261225)


def _points(n_inputs: int) -> np.ndarray:
    """Inside the grids, on centres and set boundaries, and far beyond (underflow)."""
    inside = RNG.uniform(-4.0, 4.0, size=(400, n_inputs))
    on_grid = np.repeat(np.arange(-3.0, 3.5, 0.5)[:, None], n_inputs, axis=1)
    far = RNG.choice([-1.0, 1.0], size=(60, n_inputs)) * RNG.uniform(30.0, 1e4, (60, n_inputs))
    mixed = np.column_stack([RNG.uniform(-3, 3, 40)] + [RNG.uniform(50, 500, 40)] * (n_inputs - 1))
    return np.vstack([inside, on_grid, far, mixed, np.zeros((1, n_inputs))])


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def _check(basis: FuzzyBasis) -> None:
    x = _points(basis.n_inputs)
    plain = np.array([basis.xi(*row) for row in x])
    batch = basis.xi_batch(x)
    assert _same_bits(batch, plain)


@pytest.mark.parametrize("kind", list(MembershipKind))
@pytest.mark.parametrize("width", [0.5, 1.0, 2.0])
@pytest.mark.parametrize("rules", list(RuleBase))
def test_two_input_batch_equals_plain(kind, width, rules):
    q = MembershipSets.uniform(-3.0, 3.0, kind=kind, width_factor=width, name="q")
    qd = MembershipSets.uniform(-3.0, 3.0, kind=kind, width_factor=width, name="qd")
    _check(FuzzyBasis((q, qd), rules))


@pytest.mark.parametrize("kind", list(MembershipKind))
def test_one_input_batch_equals_plain(kind):
    for sets in (default_q_sets(kind), default_s_sets(kind)):
        _check(FuzzyBasis((sets,)))


@pytest.mark.parametrize("kind", list(MembershipKind))
def test_non_uniform_sets_batch_equals_plain(kind):
    c = np.array([-3.0, -1.5, -0.2, 0.0, 0.7, 2.0, 3.5])
    w = np.array([0.8, 0.5, 0.3, 0.2, 0.6, 1.0, 0.4])
    sets = MembershipSets(c, w, kind, "q")
    _check(FuzzyBasis((sets,)))
    _check(FuzzyBasis((sets, default_qd_sets(kind)), RuleBase.PAIRED))


def test_the_branches_are_reached():
    """The comparison covers an all-underflow point (softmax) and a no-rule point (zeros)."""
    g = FuzzyBasis((default_q_sets(), default_qd_sets()))
    xi = g.xi_batch(np.array([[1e4, -1e4]]))
    assert xi.sum() == pytest.approx(1.0) and np.count_nonzero(xi) >= 1
    t = MembershipKind.TRIANGULAR
    q = MembershipSets.uniform(-3.0, 3.0, kind=t, width_factor=0.5, name="q")
    qd = MembershipSets.uniform(-3.0, 3.0, kind=t, width_factor=0.5, name="qd")
    assert not FuzzyBasis((q, qd), RuleBase.PAIRED).xi_batch(np.array([[-3.0, 3.0]])).any()


def test_empty_batch_and_bad_shape():
    basis = FuzzyBasis((default_q_sets(), default_qd_sets()))
    assert basis.xi_batch(np.empty((0, 2))).shape == (0, basis.size)
    with pytest.raises(Exception, match="x"):
        basis.xi_batch(np.zeros((3, 3)))


def test_the_cache_key_covers_the_kernels_source():
    """numba keys a cached function by its bytecode and its closure cells (and checks it
    against its own file only): both functions close over the SHA-256 of the kernels' file
    and of their own, so an edited kernel can never load stale machine code."""
    import hashlib
    from pathlib import Path

    from modarm.fuzzy import batch, kernels

    digest = hashlib.sha256(
        Path(kernels.__file__).read_bytes() + b"\0" + Path(batch.__file__).read_bytes()
    ).hexdigest()
    assert digest == batch.SOURCES_DIGEST
    for fn in (batch.xi_batch_1d, batch.xi_batch_2d):
        assert [c.cell_contents for c in fn.py_func.__closure__] == [digest]
