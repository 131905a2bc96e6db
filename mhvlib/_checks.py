"""Validation helpers used at the public boundary (raise, never assert)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mhvlib.errors import GeometryError, MHVError, ParameterError


def frozen(a: np.ndarray) -> np.ndarray:
    """Return ``a`` marked read-only (containers hold immutable arrays)."""
    a.flags.writeable = False
    return a


def float_array(
    x: object,
    shape: Sequence[int | None],
    name: str,
    error: type[MHVError] = ParameterError,
    finite: bool = True,
    copy: bool = False,
) -> np.ndarray:
    """Coerce ``x`` to float64 and check its shape; ``None`` in ``shape`` is any size.

    Raises ``error`` naming the array, the expected and the actual shape, and
    the first non-finite entry when ``finite``.
    """
    try:
        a = np.array(x, dtype=np.float64, copy=True) if copy else np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise error(f"{name} must be an array of numbers: {exc}") from None
    _check_shape(a, shape, name, error)
    if finite and not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise error(
            f"{name} has a non-finite value at index {tuple(int(i) for i in bad)}; "
            "remove or repair NaN/inf entries first"
        )
    return a


def int_array(
    x: object,
    shape: Sequence[int | None],
    name: str,
    error: type[MHVError] = ParameterError,
    copy: bool = False,
) -> np.ndarray:
    """Coerce ``x`` to int64 (rejecting non-integral values) and check its shape."""
    try:
        raw = np.asarray(x)
        if raw.dtype.kind == "f":
            if not np.all(np.isfinite(raw)) or np.any(raw != np.round(raw)):
                raise error(f"{name} must hold integers, got non-integral values")
        a = np.array(raw, dtype=np.int64, copy=True) if copy else raw.astype(np.int64, copy=False)
    except (TypeError, ValueError, OverflowError) as exc:
        raise error(f"{name} must be an array of integers: {exc}") from None
    _check_shape(a, shape, name, error)
    return a


def _check_shape(
    a: np.ndarray, shape: Sequence[int | None], name: str, error: type[MHVError]
) -> None:
    ok = a.ndim == len(shape) and all(s is None or s == d for s, d in zip(shape, a.shape))
    if not ok:
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise error(f"{name} must have shape {want}, got {a.shape}")


def positive(x: float, name: str) -> float:
    """Check a strictly positive finite scalar."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {x!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise ParameterError(f"{name} must be positive and finite, got {x!r}")
    return v


def index_range(index: np.ndarray, n: int, name: str) -> None:
    """Raise a :class:`~mhvlib.errors.GeometryError` when ``index`` (faces or edges) holds
    an index outside ``[0, n)`` of the ``n`` vertices."""
    if index.size and (index.min() < 0 or index.max() >= n):
        raise GeometryError(f"{name} index vertices {index.min()}..{index.max()}, outside "
                            f"[0, {n})")
