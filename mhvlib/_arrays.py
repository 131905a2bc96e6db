"""Reductions over the short axis of point arrays, column by column.

numpy 2.4 reduces an ``(n, 3)`` array over a length-3 axis (or over the long axis of
three columns) one tiny inner loop at a time: on this project's machines a 20k-point
array's ``min(axis=0)`` takes 650 µs and ``np.linalg.norm(X, axis=1)`` 370 µs, where
the same numbers computed a column at a time take 33 µs and 90 µs.  These helpers give
exactly numpy's numbers, bit for bit (``tests/test_arrays.py``), faster; they are used
where a profile found the reductions (the synthetic bodies' distance fields, the MHV
envelope's blocks, clearance's and the queries' boxes, the renderer's bounds).
"""

from __future__ import annotations

import numpy as np

__all__ = ["bounds", "row_norms", "row_sums"]


def bounds(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The bounding box of ``points (n, d)``: ``(lo, hi)``, each ``(d,) float64``.

    Equal to ``(points.min(axis=0), points.max(axis=0))``; like them, refuses an empty
    array (``ValueError``).
    """
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2:
        raise ValueError(f"bounds needs an (n, d) array, got shape {P.shape}")
    return (np.array([P[:, d].min() for d in range(P.shape[1])]),
            np.array([P[:, d].max() for d in range(P.shape[1])]))


def row_sums(values: np.ndarray) -> np.ndarray:
    """The sum of every row of ``values (n, d)``, ``(n,) float64``.

    Bit for bit ``values.sum(axis=1)`` for rows shorter than 8 (numpy sums those left to
    right; longer rows it sums pairwise, and they are handed to it).
    """
    X = np.asarray(values, dtype=np.float64)
    if X.ndim != 2:
        raise ValueError(f"row sums need an (n, d) array, got shape {X.shape}")
    if X.shape[1] == 0 or X.shape[1] >= 8:
        return X.sum(axis=1)
    s = X[:, 0].copy()
    for d in range(1, X.shape[1]):
        s += X[:, d]
    return s


def row_norms(vectors: np.ndarray) -> np.ndarray:
    """The Euclidean length of every row of ``vectors (n, d)``, ``(n,) float64``.

    Bit for bit ``np.linalg.norm(vectors, axis=1)`` (the squares summed as
    :func:`row_sums` sums).
    """
    X = np.asarray(vectors, dtype=np.float64)
    if X.ndim != 2:
        raise ValueError(f"row norms need an (n, d) array, got shape {X.shape}")
    return np.sqrt(row_sums(X * X))
