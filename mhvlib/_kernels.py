"""Compiled inner loops (numba): skinning, the chain point Jacobian, damped-least-squares IK.

Where numpy's per-call overhead dominates (3 x 3 products along a joint
chain, a 12-number blend per vertex), plain loops compiled by numba run at the
speed of the arithmetic.  Each kernel here is the *only* implementation of its
computation (the public functions in :mod:`mhvlib.skinning`,
:mod:`mhvlib.skeleton` and :mod:`mhvlib.ik` validate their inputs and call it);
``tests/test_kernels.py`` checks every kernel against an independent numpy
expression.

Compilations are cached on disk (``cache=True``, numba's ``__pycache__`` next to
this file, or ``NUMBA_CACHE_DIR``), so only the first process on a machine pays
them (a few seconds; ``benchmarks/`` reports the figure).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["ball_nearest", "box_mean", "bridge_mask", "cell_corners", "chain_point_jacobian",
           "column_bins", "crossing_cells", "dense_order", "edge_lengths", "faces_meeting_box",
           "faces_near_point", "faces_touching", "fk_one", "ik_dls", "in_box", "kept_faces",
           "longest_edge_squared", "longest_sides", "min_segment_distance", "ray_winding",
           "rotvec_matrix", "row_argmax", "signed_volume", "skin_csr", "skin_dense"]

_jit = numba.njit(cache=True, nogil=True, fastmath=False)


@numba.njit(cache=True, nogil=True, inline="always")
def _add_row(a, w, r):  # pragma: no cover - compiled
    """``a + w r`` for a 12-tuple ``a`` and a row ``r`` of 12 (kept in registers)."""
    return (a[0] + w * r[0], a[1] + w * r[1], a[2] + w * r[2], a[3] + w * r[3],
            a[4] + w * r[4], a[5] + w * r[5], a[6] + w * r[6], a[7] + w * r[7],
            a[8] + w * r[8], a[9] + w * r[9], a[10] + w * r[10], a[11] + w * r[11])


@numba.njit(cache=True, nogil=True, inline="always")
def _apply(a, V, i, out):  # pragma: no cover - compiled
    """``out_i = A v_i + t`` for the blended 3 x 4 affine rows ``a`` (a 12-tuple)."""
    x, y, z = V[i, 0], V[i, 1], V[i, 2]
    out[i, 0] = a[0] * x + a[1] * y + a[2] * z + a[3]
    out[i, 1] = a[4] * x + a[5] * y + a[6] * z + a[7]
    out[i, 2] = a[8] * x + a[9] * y + a[10] * z + a[11]


_ZERO12 = (0.0,) * 12


@numba.njit(cache=True, nogil=True, parallel=True)
def skin_csr(indptr, indices, data, rows, V):  # pragma: no cover - compiled
    """``out_i = A_i[:, :3] v_i + A_i[:, 3]`` with ``A_i = Σ_k w_ik rows_k`` (CSR weights).

    ``indptr (n+1,) int``, ``indices (nnz,) int``, ``data (nnz,) float``,
    ``rows (J, 12) float`` (the 3 x 4 affine rows of each joint's transform),
    ``V (n, 3) float``; returns ``(n, 3) float64``.  One pass over the vertices,
    on all cores, reading each vertex's few weights once.
    """
    n = V.shape[0]
    out = np.empty((n, 3))
    for i in numba.prange(n):
        a = _ZERO12
        for p in range(indptr[i], indptr[i + 1]):
            a = _add_row(a, data[p], rows[indices[p]])
        _apply(a, V, i, out)
    return out


@numba.njit(cache=True, nogil=True, parallel=True)
def skin_dense(W, rows, V):  # pragma: no cover - compiled
    """:func:`skin_csr` for dense ``W (n, J)`` weights (zero weights skipped)."""
    n, J = W.shape
    out = np.empty((n, 3))
    for i in numba.prange(n):
        a = _ZERO12
        for k in range(J):
            if W[i, k] != 0.0:
                a = _add_row(a, W[i, k], rows[k])
        _apply(a, V, i, out)
    return out


@_jit
def row_argmax(indptr, indices, data):  # pragma: no cover - compiled
    """Column of each CSR row's largest stored value (the first of equal ones), ``(n,) int64``.

    For rows of positive values (skinning weights) this is ``argmax`` of the
    dense row: implicit zeros never win.  An empty row gives -1.
    """
    n = indptr.shape[0] - 1
    out = np.full(n, -1, dtype=np.int64)
    for i in range(n):
        best = -np.inf
        for p in range(indptr[i], indptr[i + 1]):
            if data[p] > best:
                best = data[p]
                out[i] = indices[p]
    return out


@_jit
def _rodrigues(r, R):  # pragma: no cover - compiled
    x, y, z = r[0], r[1], r[2]
    a2 = x * x + y * y + z * z
    if a2 < 1e-8:
        s, c = 1.0 - a2 / 6.0, 0.5 - a2 / 24.0
    else:
        a = math.sqrt(a2)
        s, c = math.sin(a) / a, (1.0 - math.cos(a)) / a2
    co = 1.0 - a2 * c
    R[0, 0], R[0, 1], R[0, 2] = co + c * x * x, c * x * y - s * z, c * x * z + s * y
    R[1, 0], R[1, 1], R[1, 2] = c * x * y + s * z, co + c * y * y, c * y * z - s * x
    R[2, 0], R[2, 1], R[2, 2] = c * x * z - s * y, c * y * z + s * x, co + c * z * z


@_jit
def rotvec_matrix(r, R):  # pragma: no cover - compiled
    """``R (3, 3) = exp([r]×)`` by way of the unit quaternion, in the very operations of
    scipy's ``Rotation.from_rotvec(r).as_matrix()`` (the same bits: checked in the tests),
    so a compiled forward kinematics changes no result."""
    x, y, z = r[0], r[1], r[2]
    angle = math.sqrt(x * x + y * y + z * z)
    if angle <= 1e-3:
        a2 = angle * angle
        scale = 0.5 - a2 / 48 + a2 * a2 / 3840
    else:
        scale = math.sin(angle / 2) / angle
    qx, qy, qz, qw = x * scale, y * scale, z * scale, math.cos(angle / 2)
    x2, y2, z2, w2 = qx * qx, qy * qy, qz * qz, qw * qw
    xy, zw, xz, yw, yz, xw = qx * qy, qz * qw, qx * qz, qy * qw, qy * qz, qx * qw
    R[0, 0], R[0, 1], R[0, 2] = x2 - y2 - z2 + w2, 2 * (xy - zw), 2 * (xz + yw)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (xy + zw), -x2 + y2 - z2 + w2, 2 * (yz - xw)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (xz - yw), 2 * (yz + xw), -x2 - y2 + z2 + w2


@_jit
def fk_one(root, rots, offsets, parents):  # pragma: no cover - compiled
    """World transforms ``(J, 4, 4)`` of one pose: root translation ``(3,)``, rotation vectors
    ``(J, 3)``, joint offsets ``(J, 3)`` and parents ``(J,) int`` (each after its parent).
    Each product is numpy's (``np.dot`` of two 4 x 4), so the bits are
    :meth:`mhvlib.skeleton.Skeleton.fk`'s before it was compiled."""
    J = rots.shape[0]
    W = np.zeros((J, 4, 4))
    R = np.empty((3, 3))
    for j in range(J):
        L = np.zeros((4, 4))
        rotvec_matrix(rots[j], R)
        L[:3, :3] = R
        for a in range(3):
            L[a, 3] = offsets[j, a] + root[a] if j == 0 else offsets[j, a]
        L[3, 3] = 1.0
        if j == 0:
            W[0] = L
        else:
            W[j] = np.dot(W[parents[j]], L)
    return W


@_jit
def _left_jacobian(r, L):  # pragma: no cover - compiled
    """``J_l(r) = (1 - c2 a^2) I + c1 [r] + c2 r r^T`` (the derivative of Rodrigues)."""
    x, y, z = r[0], r[1], r[2]
    a2 = x * x + y * y + z * z
    if a2 < 1e-12:
        c1, c2 = 0.5 - a2 / 24.0, 1.0 / 6.0 - a2 / 120.0
    else:
        a = math.sqrt(a2)
        c1, c2 = (1.0 - math.cos(a)) / a2, (a - math.sin(a)) / (a2 * a)
    d = 1.0 - c2 * a2
    L[0, 0], L[0, 1], L[0, 2] = d + c2 * x * x, c2 * x * y - c1 * z, c2 * x * z + c1 * y
    L[1, 0], L[1, 1], L[1, 2] = c2 * x * y + c1 * z, d + c2 * y * y, c2 * y * z - c1 * x
    L[2, 0], L[2, 1], L[2, 2] = c2 * x * z - c1 * y, c2 * y * z + c1 * x, d + c2 * z * z


@_jit
def chain_point_jacobian(root, offsets, rots, local, cols, J):  # pragma: no cover - compiled
    """World position of a point fixed to the last joint of a chain, and its Jacobian.

    Parameters
    ----------
    root : (3,) float
        Root translation.
    offsets : (c, 3) float
        Offsets of the chain's joints, root first (the root's added to ``root``).
    rots : (c, 3) float
        Their rotation vectors.
    local : (3,) float
        The point in the last joint's frame.
    cols : (k,) int
        For each Jacobian block, the position of its joint in the chain, or -1
        (a joint off the chain: a zero block).
    J : (3, 3k + 3) float, out
        Filled with ``d p / d r`` per block, then ``d p / d root``.

    Returns
    -------
    p : (3,) float64
    """
    c = offsets.shape[0]
    Rw = np.empty((c, 3, 3))
    tw = np.empty((c, 3))
    R = np.empty((3, 3))
    for i in range(c):
        if i == 0:
            for a in range(3):
                tw[0, a] = root[a] + offsets[0, a]
        else:
            for a in range(3):
                tw[i, a] = tw[i - 1, a] + (Rw[i - 1, a, 0] * offsets[i, 0]
                                           + Rw[i - 1, a, 1] * offsets[i, 1]
                                           + Rw[i - 1, a, 2] * offsets[i, 2])
        _rodrigues(rots[i], R)
        for a in range(3):
            for b in range(3):
                if i == 0:
                    Rw[i, a, b] = R[a, b]
                else:
                    Rw[i, a, b] = (Rw[i - 1, a, 0] * R[0, b] + Rw[i - 1, a, 1] * R[1, b]
                                   + Rw[i - 1, a, 2] * R[2, b])
    p = np.empty(3)
    for a in range(3):
        p[a] = (Rw[c - 1, a, 0] * local[0] + Rw[c - 1, a, 1] * local[1]
                + Rw[c - 1, a, 2] * local[2] + tw[c - 1, a])
    J[:, :] = 0.0
    L = np.empty((3, 3))
    om = np.empty((3, 3))
    for k in range(cols.shape[0]):
        i = cols[k]
        if i < 0:
            continue
        _left_jacobian(rots[i], L)
        for a in range(3):
            for b in range(3):
                if i == 0:
                    om[a, b] = L[a, b]
                else:
                    om[a, b] = (Rw[i - 1, a, 0] * L[0, b] + Rw[i - 1, a, 1] * L[1, b]
                                + Rw[i - 1, a, 2] * L[2, b])
        ax, ay, az = p[0] - tw[i, 0], p[1] - tw[i, 1], p[2] - tw[i, 2]
        for m in range(3):
            wx, wy, wz = om[0, m], om[1, m], om[2, m]
            J[0, 3 * k + m] = wy * az - wz * ay
            J[1, 3 * k + m] = wz * ax - wx * az
            J[2, 3 * k + m] = wx * ay - wy * ax
    n = 3 * cols.shape[0]
    J[0, n] = 1.0
    J[1, n + 1] = 1.0
    J[2, n + 2] = 1.0
    return p


@_jit
def _cholesky_solve(A, b, n):  # pragma: no cover - compiled
    """Solve ``A x = b`` for the leading ``n x n`` symmetric positive definite block."""
    Lc = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = A[i, j]
            for k in range(j):
                s -= Lc[i, k] * Lc[j, k]
            if i == j:
                Lc[i, i] = math.sqrt(s)
            else:
                Lc[i, j] = s / Lc[j, j]
    y = np.empty(n)
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= Lc[i, k] * y[k]
        y[i] = s / Lc[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= Lc[k, i] * x[k]
        x[i] = s / Lc[i, i]
    return x


@_jit
def ik_dls(root, offsets, rots, local, cols, lo, hi, target, tol, max_iter, damping,
           step):  # pragma: no cover - compiled
    """Damped least squares IK on one chain, projected on box joint limits (docs §5.3 c).

    ``rots (c, 3)`` is the chain's start (changed in place to the best pose
    found); ``local (P, 3)`` points fixed to the chain's last joint are driven
    onto ``target (P, 4)``: a world position and the weight of that point's
    residual (one point: plain IK; a second point a lever's length along a
    direction of the bone: that direction aligned as well, docs §5.6).
    ``cols (k,)`` are the chain positions of the joints IK may turn (each
    ``>= 0``), ``lo``/``hi (3k,)`` their limits.  Each iteration solves
    ``(J_f^T W² J_f + λ² I) dq_f = J_f^T W² e`` over the free components (not
    pinned, not pushed against a limit), caps ``|dq|_∞`` at ``step``, clips to
    the limits.

    Returns
    -------
    residual : float
        The best weighted residual ``sqrt(Σ_p w_p² |e_p|²)`` found (one point of
        weight 1: its distance to the target).
    iterations : int
    """
    k = cols.shape[0]
    n = 3 * k
    P = local.shape[0]
    J = np.empty((P, 3, n + 3))
    best_r = np.inf
    best = rots.copy()
    e = np.empty((P, 3))
    g = np.empty(n)
    q = np.empty(n)
    free = np.empty(n, dtype=np.bool_)
    A = np.empty((n, n))
    b = np.empty(n)
    idx = np.empty(n, dtype=np.int64)
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007
        r2 = 0.0
        for i in range(P):
            p = chain_point_jacobian(root, offsets, rots, local[i], cols, J[i])
            w2 = target[i, 3] * target[i, 3]
            for a in range(3):
                e[i, a] = target[i, a] - p[a]
                r2 += w2 * e[i, a] * e[i, a]
        r = math.sqrt(r2)
        if r < best_r:
            best_r = r
            best[:, :] = rots
        if r <= tol:
            break
        m = 0
        for c in range(n):
            q[c] = rots[cols[c // 3], c % 3]
            s = 0.0
            for i in range(P):
                w2 = target[i, 3] * target[i, 3]
                s += w2 * (J[i, 0, c] * e[i, 0] + J[i, 1, c] * e[i, 1] + J[i, 2, c] * e[i, 2])
            g[c] = s
            free[c] = (hi[c] > lo[c]) and not (
                (q[c] <= lo[c] + 1e-12 and g[c] < 0) or (q[c] >= hi[c] - 1e-12 and g[c] > 0))
            if free[c]:
                idx[m] = c
                m += 1
        dq = np.zeros(n)
        if m:
            for u in range(m):
                cu = idx[u]
                b[u] = g[cu]
                for v in range(u + 1):
                    cv = idx[v]
                    s = 0.0
                    for i in range(P):
                        s += target[i, 3] * target[i, 3] * (
                            J[i, 0, cu] * J[i, 0, cv] + J[i, 1, cu] * J[i, 1, cv]
                            + J[i, 2, cu] * J[i, 2, cv])
                    if u == v:
                        s += damping * damping
                    A[u, v] = s
                    A[v, u] = s
            x = _cholesky_solve(A, b, m)
            for u in range(m):
                dq[idx[u]] = x[u]
        big = 0.0
        for c in range(n):
            if abs(dq[c]) > big:
                big = abs(dq[c])
        if big > step:
            for c in range(n):
                dq[c] *= step / big
        if big < 1e-14:
            break
        for c in range(n):
            v = q[c] + dq[c]
            rots[cols[c // 3], c % 3] = min(max(v, lo[c]), hi[c])
    r2 = 0.0
    for i in range(P):
        p = chain_point_jacobian(root, offsets, rots, local[i], cols, J[i])
        for a in range(3):
            r2 += target[i, 3] * target[i, 3] * (target[i, a] - p[a]) ** 2
    r = math.sqrt(r2)
    if r < best_r:
        best_r = r
        best[:, :] = rots
    rots[:, :] = best
    return best_r, it


@_jit
def signed_volume(V, F):  # pragma: no cover - compiled
    """Six times the volume a triangle mesh encloses, signed by its orientation:
    ``Σ_f v_0 · (v_1 × v_2)`` over the faces ``F (m, 3) int`` of ``V (n, 3) float``."""
    total = 0.0
    for f in range(F.shape[0]):
        a, b, c = F[f, 0], F[f, 1], F[f, 2]
        total += (V[a, 0] * (V[b, 1] * V[c, 2] - V[b, 2] * V[c, 1])
                  + V[a, 1] * (V[b, 2] * V[c, 0] - V[b, 0] * V[c, 2])
                  + V[a, 2] * (V[b, 0] * V[c, 1] - V[b, 1] * V[c, 0]))
    return total


@_jit
def edge_lengths(V, E):  # pragma: no cover - compiled
    """The length of every edge ``E (k, 2) int`` of ``V (n, 3)``, ``(k,)``: the squares of
    the differences summed left to right, as :func:`mhvlib._arrays.row_norms` (the same
    bits)."""
    out = np.empty(E.shape[0])
    for k in range(E.shape[0]):
        a, b = E[k, 0], E[k, 1]
        dx, dy, dz = V[a, 0] - V[b, 0], V[a, 1] - V[b, 1], V[a, 2] - V[b, 2]
        out[k] = math.sqrt(dx * dx + dy * dy + dz * dz)
    return out


@_jit
def kept_faces(F, mask):  # pragma: no cover - compiled
    """The faces of ``F (m, 3) int`` whose three vertices ``mask (n,) bool`` keeps, in their
    order, re-indexed into the kept vertices (numbered in their order), ``(p, 3) int64``."""
    remap = np.empty(mask.shape[0], dtype=np.int64)
    k = 0
    for i in range(mask.shape[0]):
        remap[i] = k if mask[i] else -1
        k += 1 if mask[i] else 0
    count = 0
    for f in range(F.shape[0]):
        if mask[F[f, 0]] and mask[F[f, 1]] and mask[F[f, 2]]:
            count += 1
    out = np.empty((count, 3), dtype=np.int64)
    count = 0
    for f in range(F.shape[0]):
        if mask[F[f, 0]] and mask[F[f, 1]] and mask[F[f, 2]]:
            out[count, 0], out[count, 1], out[count, 2] = (remap[F[f, 0]], remap[F[f, 1]],
                                                           remap[F[f, 2]])
            count += 1
    return out


@numba.njit(cache=True, nogil=True, inline="always")
def _longest_side_squared(V, F, f):  # pragma: no cover - compiled
    """The squared length of face ``f``'s longest side."""
    best = 0.0
    for k in range(3):
        a, b = F[f, k], F[f, (k + 1) % 3]
        dx, dy, dz = V[a, 0] - V[b, 0], V[a, 1] - V[b, 1], V[a, 2] - V[b, 2]
        best = max(best, dx * dx + dy * dy + dz * dz)
    return best


@_jit
def longest_edge_squared(V, F):  # pragma: no cover - compiled
    """The squared length of the longest side of the faces ``F (m, 3) int`` of ``V (n, 3)``
    (every side of every face, no edge list; 0 without faces)."""
    best = 0.0
    for f in range(F.shape[0]):
        best = max(best, _longest_side_squared(V, F, f))
    return best


@_jit
def in_box(V, lo, hi):  # pragma: no cover - compiled
    """``(n,) bool``: the points of ``V (n, 3)`` with ``lo <= v <= hi`` in every coordinate."""
    n = V.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        out[i] = (lo[0] <= V[i, 0] <= hi[0] and lo[1] <= V[i, 1] <= hi[1]
                  and lo[2] <= V[i, 2] <= hi[2])
    return out


@_jit
def faces_touching(F, mask):  # pragma: no cover - compiled
    """``(m,) bool``: the faces of ``F (m, 3)`` with at least one vertex in ``mask (n,) bool``."""
    m = F.shape[0]
    out = np.zeros(m, dtype=np.bool_)
    for f in range(m):
        out[f] = mask[F[f, 0]] or mask[F[f, 1]] or mask[F[f, 2]]
    return out


@_jit
def min_segment_distance(p0, p1, q0, q1):  # pragma: no cover - compiled
    """The least distance between any segment ``p0[i] p1[i]`` and any ``q0[j] q1[j]``
    (``(n, 3)``, ``(m, 3)`` float): :func:`mhvlib.metrics.segment_distances`' minimum, the
    same arithmetic pair by pair, without its ``(n, m, 3)`` temporaries."""
    best = np.inf
    for i in range(p0.shape[0]):
        d1x, d1y, d1z = p1[i, 0] - p0[i, 0], p1[i, 1] - p0[i, 1], p1[i, 2] - p0[i, 2]
        a = d1x * d1x + d1y * d1y + d1z * d1z
        for j in range(q0.shape[0]):
            d2x, d2y, d2z = q1[j, 0] - q0[j, 0], q1[j, 1] - q0[j, 1], q1[j, 2] - q0[j, 2]
            rx, ry, rz = p0[i, 0] - q0[j, 0], p0[i, 1] - q0[j, 1], p0[i, 2] - q0[j, 2]
            e = d2x * d2x + d2y * d2y + d2z * d2z
            f = d2x * rx + d2y * ry + d2z * rz
            c = d1x * rx + d1y * ry + d1z * rz
            b = d1x * d2x + d1y * d2y + d1z * d2z
            denom = a * e - b * b
            s = min(max((b * f - c * e) / denom, 0.0), 1.0) if denom > 1e-18 else 0.0
            if e <= 1e-18 and a > 1e-18:  # q a point
                s = min(max(-c / a, 0.0), 1.0)
            t = (b * s + f) / e if e > 1e-18 else 0.0
            if t < 0:
                s = min(max(-c / a, 0.0), 1.0) if a > 1e-18 else 0.0
            elif t > 1:
                s = min(max((b - c) / a, 0.0), 1.0) if a > 1e-18 else 0.0
            t = min(max(t, 0.0), 1.0)
            x = rx + s * d1x - t * d2x
            y = ry + s * d1y - t * d2y
            z = rz + s * d1z - t * d2z
            d = math.sqrt(x * x + y * y + z * z)
            if d < best:
                best = d
    return best


@_jit
def bridge_mask(F, indptr, indices, data, inside, near, significant):  # pragma: no cover
    """``(m,) bool``: the faces of ``F (m, 3)`` that are fused bridges
    (:func:`mhvlib.bridges.bridge_faces`): skinned, with weights ``>= significant`` of the CSR
    rows ``indptr, indices, data``, both by joints in ``inside (J,) bool`` and by joints out
    of it, and no such pair of an inside and an outside joint ``near (J, J) bool``."""
    n = indptr.shape[0] - 1
    t_in = np.zeros(n, dtype=np.bool_)
    t_out = np.zeros(n, dtype=np.bool_)
    for v in range(n):
        for p in range(indptr[v], indptr[v + 1]):
            if data[p] >= significant:
                if inside[indices[p]]:
                    t_in[v] = True
                else:
                    t_out[v] = True
    m = F.shape[0]
    out = np.zeros(m, dtype=np.bool_)
    for f in range(m):
        a, b, c = F[f, 0], F[f, 1], F[f, 2]
        if not ((t_in[a] or t_in[b] or t_in[c]) and (t_out[a] or t_out[b] or t_out[c])):
            continue
        close = False
        for i in range(3):
            x = F[f, i]
            for p in range(indptr[x], indptr[x + 1]):
                if data[p] < significant or not inside[indices[p]]:
                    continue
                for k in range(3):
                    y = F[f, k]
                    for q in range(indptr[y], indptr[y + 1]):
                        if data[q] >= significant and not inside[indices[q]] \
                                and near[indices[p], indices[q]]:
                            close = True
        out[f] = not close
    return out


@_jit
def crossing_cells(S, level):  # pragma: no cover - compiled
    """``(nx-1, ny-1, nz-1) bool``: the cells of the grid values ``S (nx, ny, nz)`` (C
    order) whose eight corners are not all on one side, ``S > level`` or not: the cells in
    which marching cubes puts triangles (libigl's cube type neither 0 nor 255)."""
    nx, ny, nz = S.shape
    out = np.empty((nx - 1, ny - 1, nz - 1), dtype=np.bool_)
    for x in range(nx - 1):
        for y in range(ny - 1):
            r0, r1, r2, r3 = S[x, y], S[x + 1, y], S[x + 1, y + 1], S[x, y + 1]
            o = out[x, y]
            for z in range(nz - 1):  # the four rows are read in memory order
                n = ((r0[z] > level) + (r1[z] > level) + (r2[z] > level) + (r3[z] > level)
                     + (r0[z + 1] > level) + (r1[z + 1] > level) + (r2[z + 1] > level)
                     + (r3[z + 1] > level))
                o[z] = (n > 0) & (n < 8)
    return out


@_jit
def cell_corners(base, S, level, origin, spacing):  # pragma: no cover - compiled
    """The sparse input of libigl's marching cubes for the cells whose first corners are
    the grid points ``base (k,) int64`` (numbered x fastest, as libigl numbers a dense
    grid; in that order, so the triangles come in the dense call's order).

    Returns ``values (m,)`` (``S - level`` at the corners the cells use, in order of first
    use), ``points (m, 3)`` (``origin + spacing * index``, the dense grid's expression)
    and ``corners (k, 8) int64`` (rows into both, in libigl's corner order: x, then y,
    then the same four one layer up in z).
    """
    nx, ny, nz = S.shape
    off = np.array([0, 1, 1 + nx, nx, nx * ny, 1 + nx * ny, 1 + nx + nx * ny, nx + nx * ny])
    mark = np.zeros(nx * ny * nz, dtype=np.int32)  # a grid point's row + 1, 0 if unused
    k = base.shape[0]
    GI = np.empty((k, 8), dtype=np.int64)
    m = 0
    for i in range(k):
        for j in range(8):
            p = base[i] + off[j]
            if mark[p] == 0:
                m += 1
                mark[p] = m
            GI[i, j] = mark[p] - 1
    GV = np.empty((m, 3))
    values = np.empty(m)
    for i in range(k):
        for j in range(8):
            p = base[i] + off[j]
            if mark[p] > 0:  # first visit: fill the row, then mark it filled
                q = mark[p] - 1
                mark[p] = -mark[p]
                x, y, z = p % nx, (p // nx) % ny, p // (nx * ny)
                GV[q, 0] = origin[0] + spacing * x
                GV[q, 1] = origin[1] + spacing * y
                GV[q, 2] = origin[2] + spacing * z
                values[q] = S[x, y, z] - level
    return values, GV, GI


@_jit
def longest_sides(V, F):  # pragma: no cover - compiled
    """The longest side of every face ``F (m, 3) int`` of ``V (n, 3)``, ``(m,) float64``."""
    out = np.empty(F.shape[0])
    for f in range(F.shape[0]):
        out[f] = math.sqrt(_longest_side_squared(V, F, f))
    return out


@_jit
def ball_nearest(centres, radius, shape):  # pragma: no cover - compiled
    """``shape (3,)`` float64 grid: at every grid point within ``radius`` (Euclidean) of one
    of ``centres (k, 3) float`` its squared distance to the nearest such centre, ``inf``
    elsewhere; all in grid cells from the grid's first point (centres may lie outside the
    grid).  ``<= radius**2`` is the ball dilation of the centres."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    out = np.full((nx, ny, nz), np.inf)
    r2 = radius * radius
    for s in range(centres.shape[0]):
        cx, cy, cz = centres[s, 0], centres[s, 1], centres[s, 2]
        x0, x1 = max(math.ceil(cx - radius), 0), min(math.floor(cx + radius), nx - 1)
        y0, y1 = max(math.ceil(cy - radius), 0), min(math.floor(cy + radius), ny - 1)
        z0, z1 = max(math.ceil(cz - radius), 0), min(math.floor(cz + radius), nz - 1)
        for x in range(x0, x1 + 1):
            dx2 = (x - cx) ** 2
            for y in range(y0, y1 + 1):
                dxy2 = dx2 + (y - cy) ** 2
                if dxy2 > r2:
                    continue
                h = math.sqrt(r2 - dxy2)  # the column of the ball at (x, y), one more
                for z in range(max(math.ceil(cz - h) - 1, z0),  # each end: sqrt's rounding
                               min(math.floor(cz + h) + 1, z1) + 1):
                    d2 = dxy2 + (z - cz) ** 2
                    if d2 <= r2 and d2 < out[x, y, z]:
                        out[x, y, z] = d2
    return out


@_jit
def faces_meeting_box(V, F, lo, hi):  # pragma: no cover - compiled
    """``(m,) bool``: the faces of ``F (m, 3) int`` whose bounding box meets the box
    ``[lo, hi]`` (vertex outcodes: a face whose three corners are beyond one side of the
    box on one axis does not), every face with a point in the box however large."""
    n, m = V.shape[0], F.shape[0]
    codes = np.empty(n, dtype=np.uint8)
    for i in range(n):
        c = 0
        for k in range(3):
            if V[i, k] > hi[k]:
                c |= 1 << k
            elif V[i, k] < lo[k]:
                c |= 8 << k
        codes[i] = c
    out = np.empty(m, dtype=np.bool_)
    for f in range(m):
        out[f] = (codes[F[f, 0]] & codes[F[f, 1]] & codes[F[f, 2]]) == 0
    return out


@_jit
def faces_near_point(V, F, point, radius):  # pragma: no cover - compiled
    """``(m,) bool``: the faces of ``F (m, 3) int`` whose bounding box comes within
    ``radius`` of ``point (3,)``: every face with a point that near, however large.

    Each vertex gets an outcode (beyond ``radius`` of the point on either side, per axis);
    a face whose three codes share a bit lies wholly beyond on that side and is not read
    further, so a body's faces cost about a vertex read each."""
    n, m = V.shape[0], F.shape[0]
    codes = np.empty(n, dtype=np.uint8)
    for i in range(n):
        c = 0
        for k in range(3):
            q = V[i, k] - point[k]
            if q > radius:
                c |= 1 << k
            elif q < -radius:
                c |= 8 << k
        codes[i] = c
    out = np.zeros(m, dtype=np.bool_)
    r2 = radius * radius
    for f in range(m):
        if codes[F[f, 0]] & codes[F[f, 1]] & codes[F[f, 2]]:
            continue
        d2 = 0.0
        for k in range(3):
            a, b, c = V[F[f, 0], k], V[F[f, 1], k], V[F[f, 2], k]
            lo, hi = min(a, b, c), max(a, b, c)
            if point[k] < lo:
                d2 += (lo - point[k]) ** 2
            elif point[k] > hi:
                d2 += (point[k] - hi) ** 2
        out[f] = d2 <= r2
    return out


@_jit
def column_bins(V, F, lo, cell, nx, ny):  # pragma: no cover - compiled
    """The faces of ``F (m, 3) int`` over each cell of an ``nx`` x ``ny`` grid of square
    ``cell`` columns from ``lo (2,)`` in the xy-plane: ``start (nx * ny + 1,) int64`` and
    ``faces (k,) int64``, the faces whose xy bounding box meets cell ``c`` being
    ``faces[start[c]:start[c + 1]]`` (cell ``c = i * ny + j``), each in increasing order."""
    m = F.shape[0]
    span = np.empty((m, 4), dtype=np.int64)
    count = np.zeros(nx * ny + 1, dtype=np.int64)
    for f in range(m):
        x0 = min(V[F[f, 0], 0], V[F[f, 1], 0], V[F[f, 2], 0])
        x1 = max(V[F[f, 0], 0], V[F[f, 1], 0], V[F[f, 2], 0])
        y0 = min(V[F[f, 0], 1], V[F[f, 1], 1], V[F[f, 2], 1])
        y1 = max(V[F[f, 0], 1], V[F[f, 1], 1], V[F[f, 2], 1])
        i0 = min(max(int((x0 - lo[0]) / cell), 0), nx - 1)
        i1 = min(max(int((x1 - lo[0]) / cell), 0), nx - 1)
        j0 = min(max(int((y0 - lo[1]) / cell), 0), ny - 1)
        j1 = min(max(int((y1 - lo[1]) / cell), 0), ny - 1)
        span[f, 0], span[f, 1], span[f, 2], span[f, 3] = i0, i1, j0, j1
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                count[i * ny + j + 1] += 1
    for c in range(nx * ny):
        count[c + 1] += count[c]
    faces = np.empty(count[nx * ny], dtype=np.int64)
    fill = count[:-1].copy()
    for f in range(m):
        for i in range(span[f, 0], span[f, 1] + 1):
            for j in range(span[f, 2], span[f, 3] + 1):
                faces[fill[i * ny + j]] = f
                fill[i * ny + j] += 1
    return count, faces


@numba.njit(cache=True, nogil=True, inline="always")
def _edge_side(V, u, v, qx, qy):  # pragma: no cover - compiled
    """Which side of the edge ``u -> v`` (projected on the xy-plane) the point ``(qx, qy)``
    is: ``(sign, value)``, +1 left.  Computed with the edge's two vertices in one order
    (the lower index first) whichever way a face runs along it, so the two faces sharing
    the edge get exactly opposite answers; a point exactly on the line is moved by
    ``(ε, ε²)`` (simulation of simplicity); 0 only for an edge seen end on."""
    flip = u > v
    if flip:
        u, v = v, u
    ux, uy = V[u, 0], V[u, 1]
    dx, dy = V[v, 0] - ux, V[v, 1] - uy
    o = dx * (qy - uy) - dy * (qx - ux)
    if o > 0.0:
        s = 1
    elif o < 0.0:
        s = -1
    elif dy != 0.0:  # d/dε of the orientation at q + (ε, ε²): -dy, then dx
        s = 1 if dy < 0.0 else -1
    elif dx != 0.0:
        s = 1 if dx > 0.0 else -1
    else:
        s = 0
    if flip:
        return -s, -o
    return s, o


@_jit
def ray_winding(V, F, start, faces, lo, cell, nx, ny, P):  # pragma: no cover - compiled
    """The signed counts of the faces of a triangle mesh that the rays from every point of
    ``P (k, 3)`` up and down the z axis cross, ``(k,) int64`` each: ``up`` (+1 for a face
    whose normal points up) and ``down`` (+1 for a face whose normal points down), over the
    faces of the point's column (:func:`column_bins`).  For a closed, consistently oriented
    mesh both are its winding number around the point, exactly, whatever its
    self-intersections, for points off the surface: each edge's side test is made the same
    way for both of its faces (:func:`_edge_side`), so a ray through an edge or a vertex is
    counted once.  Where they differ, the mesh has a hole on one of the two rays."""
    up = np.zeros(P.shape[0], dtype=np.int64)
    down = np.zeros(P.shape[0], dtype=np.int64)
    for p in range(P.shape[0]):
        qx, qy, qz = P[p, 0], P[p, 1], P[p, 2]
        fi = (qx - lo[0]) / cell
        fj = (qy - lo[1]) / cell
        if not (fi >= 0.0 and fj >= 0.0 and fi < nx and fj < ny):
            continue  # outside every face's xy box (NaN too)
        c = int(fi) * ny + int(fj)
        w_up = 0
        w_down = 0
        for k in range(start[c], start[c + 1]):
            f = faces[k]
            a, b, d = F[f, 0], F[f, 1], F[f, 2]
            s0, o0 = _edge_side(V, a, b, qx, qy)
            if s0 == 0:
                continue
            s1, o1 = _edge_side(V, b, d, qx, qy)
            if s1 != s0:
                continue
            s2, o2 = _edge_side(V, d, a, qx, qy)
            if s2 != s0:
                continue
            total = o0 + o1 + o2  # barycentric weights: the side values opposite each corner
            if total != 0.0:
                z = (o1 * V[a, 2] + o2 * V[b, 2] + o0 * V[d, 2]) / total
            else:
                z = (V[a, 2] + V[b, 2] + V[d, 2]) / 3.0
            if z > qz:
                w_up += s0
            elif z < qz:
                w_down -= s0
        up[p] = w_up
        down[p] = w_down
    return up, down


@numba.njit(cache=True, nogil=True, parallel=True)
def box_mean(image, f):  # pragma: no cover - compiled
    """The mean of every ``f`` x ``f`` block of ``image (h, w, c) uint8``, rounded half up
    in integers, ``(h // f, w // f, c) uint8``."""
    h, w, c = image.shape[0] // f, image.shape[1] // f, image.shape[2]
    out = np.empty((h, w, c), dtype=np.uint8)
    n = f * f
    for y in numba.prange(h):
        for x in range(w):
            for k in range(c):
                total = 0
                for i in range(f):
                    for j in range(f):
                        total += np.int64(image[y * f + i, x * f + j, k])
                out[y, x, k] = (total + n // 2) // n
    return out


@_jit
def dense_order(mask, nx, ny):  # pragma: no cover - compiled
    """The cells set in ``mask (cx, cy, cz) bool`` as indices ``x + nx (y + ny z)`` into a
    grid of ``nx`` x ``ny`` x ... points, ``(k,) int64``, ascending: libigl's dense
    marching-cubes order, x fastest (what ``np.nonzero`` and a sort gave, without the
    sort)."""
    cx, cy, cz = mask.shape
    k = 0
    for z in range(cz):
        for y in range(cy):
            for x in range(cx):
                if mask[x, y, z]:
                    k += 1
    out = np.empty(k, dtype=np.int64)
    k = 0
    for z in range(cz):
        for y in range(cy):
            for x in range(cx):
                if mask[x, y, z]:
                    out[k] = x + nx * (y + ny * z)
                    k += 1
    return out
