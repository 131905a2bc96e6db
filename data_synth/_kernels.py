"""Compiled inner loops (numba) of the procedural body: primitive distances and weights.

Capturing a synthetic take evaluates every primitive's signed distance on the grid points
near it for every frame (a narrow band of a million-point grid) and the distance of every
vertex to every primitive for its skinning weights; in numpy each is a dozen passes over
``(n, 3)`` temporaries.  These loops read a point once and write one number; the body's
grid is blended in place, each primitive on its block, without the block's point positions
(:func:`smooth_union_block`: a body meshed in 30 instead of 39 ms, the same mesh to the
bit).  They are the
only implementations (:func:`data_synth.body.primitive_distances`,
:func:`data_synth.body.mesh_body` and :func:`data_synth.body.skin_weights` call them);
``tests/synth/test_body_kernels.py`` checks them against the numpy expressions they replaced.
Compilations are cached on disk as :mod:`mhvlib._kernels`'s are.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["BOX", "CAPSULE", "ELLIPSOID", "primitive_distance", "smooth_union_block",
           "vertex_weights"]

_jit = numba.njit(cache=True, nogil=True, fastmath=False)

CAPSULE, ELLIPSOID, BOX = 0, 1, 2
"""The kinds of primitive (:class:`data_synth.body.Primitive`)."""


@numba.njit(cache=True, nogil=True, inline="always")
def _sdf(kind, a, b, radius, R, x, y, z):  # pragma: no cover - compiled
    """Signed distance of the point ``(x, y, z)``, in the primitive's joint frame."""
    if kind == CAPSULE:
        bax, bay, baz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        qx, qy, qz = x - a[0], y - a[1], z - a[2]
        h = (qx * bax + qy * bay + qz * baz) / max(bax * bax + bay * bay + baz * baz, 1e-18)
        h = min(max(h, 0.0), 1.0)
        dx, dy, dz = qx - h * bax, qy - h * bay, qz - h * baz
        return math.sqrt(dx * dx + dy * dy + dz * dz) - radius
    if kind == ELLIPSOID:
        px, py, pz = x - a[0], y - a[1], z - a[2]
        ux, uy, uz = px / b[0], py / b[1], pz / b[2]
        k0 = math.sqrt(ux * ux + uy * uy + uz * uz)
        vx, vy, vz = px / (b[0] * b[0]), py / (b[1] * b[1]), pz / (b[2] * b[2])
        k1 = max(math.sqrt(vx * vx + vy * vy + vz * vz), 1e-12)
        return k0 * (k0 - 1.0) / k1
    qx, qy, qz = x - a[0], y - a[1], z - a[2]
    out2 = 0.0
    inner = -math.inf
    for k in range(3):
        p = abs(qx * R[0, k] + qy * R[1, k] + qz * R[2, k]) - b[k]
        inner = max(inner, p)
        if p > 0.0:
            out2 += p * p
    return math.sqrt(out2) + min(inner, 0.0) - radius


@numba.njit(cache=True, nogil=True, parallel=True)
def primitive_distance(kind, a, b, radius, R, G, points, far):  # pragma: no cover - compiled
    """The signed distance of world ``points (n, 3)`` to one primitive (``kind``, ``a``,
    ``b``, ``radius``, rotation ``R (3, 3)``, in the frame of its joint, whose world
    transform is ``G (4, 4)``), capped at ``far``: ``(n,) float64``."""
    n = points.shape[0]
    out = np.empty(n)
    for i in numba.prange(n):
        dx, dy, dz = points[i, 0] - G[0, 3], points[i, 1] - G[1, 3], points[i, 2] - G[2, 3]
        x = dx * G[0, 0] + dy * G[1, 0] + dz * G[2, 0]  # (p - t) @ G[:3, :3]
        y = dx * G[0, 1] + dy * G[1, 1] + dz * G[2, 1]
        z = dx * G[0, 2] + dy * G[1, 2] + dz * G[2, 2]
        out[i] = min(_sdf(kind, a, b, radius, R, x, y, z), far)
    return out


@numba.njit(cache=True, nogil=True, parallel=True)
def smooth_union_block(S, i0, i1, origin, spacing, kind, a, b, radius, R, G, far,
                       blend):  # pragma: no cover - compiled
    """Blend one primitive into the grid ``S (nx, ny, nz)`` in place over the block of grid
    points ``i0 <= index < i1`` (``(3,)`` each; point ``(i, j, k)`` at ``origin + spacing *
    (i, j, k)``): ``S = smin(S, min(d, far))`` with ``d`` the primitive's signed distance
    (:func:`primitive_distance`) and the polynomial smooth minimum of radius ``blend``,
    ``min(S, d) - h² blend / 4``, ``h = max(blend - |S - d|, 0) / blend``.  The numbers of
    the grid points' positions, the distances and the blend are those of the numpy
    expressions (the same operations in the same order)."""
    for i in numba.prange(i0[0], i1[0]):
        x = origin[0] + spacing * i
        for j in range(i0[1], i1[1]):
            y = origin[1] + spacing * j
            for k in range(i0[2], i1[2]):
                z = origin[2] + spacing * k
                dx, dy, dz = x - G[0, 3], y - G[1, 3], z - G[2, 3]
                px = dx * G[0, 0] + dy * G[1, 0] + dz * G[2, 0]
                py = dx * G[0, 1] + dy * G[1, 1] + dz * G[2, 1]
                pz = dx * G[0, 2] + dy * G[1, 2] + dz * G[2, 2]
                d = min(_sdf(kind, a, b, radius, R, px, py, pz), far)
                s = S[i, j, k]
                h = max(blend - abs(s - d), 0.0) / blend
                S[i, j, k] = min(s, d) - h * h * blend * 0.25


@numba.njit(cache=True, nogil=True, parallel=True)
def vertex_weights(kinds, A, B, radii, Rs, joints, G, points, n_joints, falloff,
                   max_influences):  # pragma: no cover - compiled
    """Skinning weights of world ``points (n, 3)`` from their distance to every primitive
    (``kinds (P,)``, ``A, B (P, 3)``, ``radii (P,)``, ``Rs (P, 3, 3)``, on ``joints (P,)``
    with world transforms ``G (J, 4, 4)``): ``w_j ∝ exp(-(d_j - d_min) / falloff)`` for
    the nearest primitive of each joint, the ``max_influences`` largest kept (and those
    equal to the last kept), normalised: ``(n, J) float64``."""
    n, P = points.shape[0], kinds.shape[0]
    m = min(max_influences, n_joints)
    W = np.zeros((n, n_joints))
    for i in numba.prange(n):
        d = np.full(n_joints, math.inf)
        for k in range(P):
            g = G[joints[k]]
            dx, dy, dz = points[i, 0] - g[0, 3], points[i, 1] - g[1, 3], points[i, 2] - g[2, 3]
            x = dx * g[0, 0] + dy * g[1, 0] + dz * g[2, 0]
            y = dx * g[0, 1] + dy * g[1, 1] + dz * g[2, 1]
            z = dx * g[0, 2] + dy * g[1, 2] + dz * g[2, 2]
            s = _sdf(kinds[k], A[k], B[k], radii[k], Rs[k], x, y, z)
            if s < d[joints[k]]:
                d[joints[k]] = s
        dmin = d.min()
        top = np.full(m, -1.0)  # the m largest weights so far, largest first
        for j in range(n_joints):
            w = math.exp(-(d[j] - dmin) / falloff)
            d[j] = w
            if w > top[m - 1]:
                q = m - 1
                while q > 0 and top[q - 1] < w:
                    top[q] = top[q - 1]
                    q -= 1
                top[q] = w
        cut = top[m - 1] if m < n_joints else 0.0
        total = 0.0
        for j in range(n_joints):
            if d[j] >= cut:
                total += d[j]
        for j in range(n_joints):
            if d[j] >= cut:
                W[i, j] = d[j] / total
    return W
