"""The column-by-column reductions give numpy's numbers bit for bit."""

import numpy as np
import pytest

from mhvlib._arrays import bounds, row_norms, row_sums


@pytest.mark.parametrize("d", [1, 2, 3, 4, 9])
def test_row_norms_are_numpys_bit_for_bit(d):
    rng = np.random.default_rng(d)
    # magnitudes from a micrometre to a kilometre, where a different order of the sums
    # would show in the last bit
    X = rng.normal(size=(50_000, d)) * 10.0 ** rng.uniform(-6, 3, (50_000, 1))
    np.testing.assert_array_equal(row_norms(X), np.linalg.norm(X, axis=1))
    view = np.repeat(X, 2, axis=1)[:, ::2]  # not contiguous
    np.testing.assert_array_equal(row_norms(view), np.linalg.norm(view, axis=1))
    np.testing.assert_array_equal(row_sums(X), X.sum(axis=1))
    np.testing.assert_array_equal(row_sums(view), view.sum(axis=1))


def test_row_norms_of_known_vectors_and_of_nothing():
    np.testing.assert_array_equal(row_norms([[3.0, 4.0, 0.0], [0.0, 0.0, -2.0]]), [5.0, 2.0])
    assert row_norms(np.zeros((0, 3))).shape == (0,)
    with pytest.raises(ValueError, match=r"\(n, d\)"):
        row_norms(np.zeros(3))


def test_bounds_are_the_columns_min_and_max():
    rng = np.random.default_rng(0)
    P = rng.normal(size=(10_000, 3))
    lo, hi = bounds(P)
    np.testing.assert_array_equal(lo, P.min(axis=0))
    np.testing.assert_array_equal(hi, P.max(axis=0))
    lo, hi = bounds([[1.0, -2.0, 5.0]])
    np.testing.assert_array_equal(lo, [1.0, -2.0, 5.0])
    np.testing.assert_array_equal(hi, lo)
    with pytest.raises(ValueError):
        bounds(np.zeros((0, 3)))
    with pytest.raises(ValueError, match=r"\(n, d\)"):
        bounds(np.zeros(3))
