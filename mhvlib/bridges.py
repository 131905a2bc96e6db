"""Fused bridges: captured surface joining body parts the skeleton keeps apart (method §5.4).

A captured surface is one closed mesh per frame.  Where a hand was held
against the hip, the reconstruction (a visual hull, or the marching cubes of
``data_synth``) joins them with a strip of triangles: skin that does not exist.
When surface generation deforms such a frame to a pose in which the hand has
moved away, linear blend skinning stretches that strip into a web, and the
web's stretch dominates the distortion of the whole region.

A **bridge face** (:func:`bridge_faces`) is a triangle whose vertices are
skinned, with a significant weight, both by joints of the deformed region
(the ``l_main`` chain and what it carries) and by joints outside it, every
one of the first at least ``hops`` bones from every one of the second in the
skeleton's tree (a hand and a thigh: far; at an armpit the clavicle and the
chest are close, so the armpit is not a bridge).  Bridge faces are measured
apart from the skin; when skinning stretches them (their edges change length
by more than the distortion threshold on average) the parts have come apart,
and :func:`cut_bridges` removes them and closes each opening with a fan
around its centroid, so both parts stay closed surfaces (their inside tests
still hold).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import shortest_path

from mhvlib._kernels import bridge_mask
from mhvlib.skeleton import Skeleton

__all__ = ["HOPS", "SIGNIFICANT", "bridge_faces", "cut_bridges", "tree_hops"]

HOPS = 3
"""Bones apart in the skeleton's tree from which two joints' shared faces are a bridge."""
SIGNIFICANT = 0.1
"""A joint skins a vertex when its weight is at least this."""


def tree_hops(skeleton: Skeleton) -> np.ndarray:
    """Bones between every two joints along the skeleton's tree, ``(J, J) int64``.

    Examples
    --------
    >>> import numpy as np
    >>> from mhvlib.skeleton import Skeleton
    >>> sk = Skeleton(("root", "a", "b", "c"), np.array([-1, 0, 1, 0]), np.zeros((4, 3)))
    >>> int(tree_hops(sk)[2, 3])
    3
    """
    J = skeleton.n_joints
    kids = np.flatnonzero(skeleton.parents >= 0)
    A = sp.csr_array((np.ones(len(kids)), (kids, skeleton.parents[kids])), shape=(J, J))
    return shortest_path(A, directed=False, unweighted=True).astype(np.int64)


def bridge_faces(faces: np.ndarray, weights: sp.csr_array, skeleton: Skeleton,
                 region: np.ndarray, hops: int = HOPS,
                 significant: float = SIGNIFICANT,
                 tree: np.ndarray | None = None) -> np.ndarray:
    """The faces joining the deformed region to a part of the body far from it.

    Parameters
    ----------
    faces : (m, 3) int
    weights : (n, J) sparse or dense float
        Skinning weights of the mesh's vertices.
    skeleton : Skeleton
    region : (k,) int
        The joints the edit deforms (:func:`mhvlib.editing.surface.region_joints`).
    hops : int, default: 3
        A face is a bridge when every region joint skinning it is at least this many bones
        from every other joint skinning it.
    significant : float, default: 0.1
        Weights below this do not count.
    tree : (J, J) int, optional
        :func:`tree_hops` of ``skeleton``, when the caller keeps it (it depends on the
        skeleton alone: surface generation asks for every source frame).

    Returns
    -------
    (b,) int64
        Indices into ``faces``, ascending.
    """
    F = np.ascontiguousarray(faces, dtype=np.int64)
    W = sp.csr_array(weights)
    if not W.has_canonical_format:  # one entry per vertex and joint, as the kernel reads
        W = W.copy()
        W.sum_duplicates()
    J = W.shape[1]
    inside = np.zeros(J, dtype=bool)
    inside[np.asarray(region, dtype=np.int64)] = True
    # a face is a bridge when *every* region joint skinning it is far from *every* other joint
    # skinning it: near the region's root (an armpit: the upper arm, the clavicle and the chest)
    # some pair is always close
    tree = tree_hops(skeleton) if tree is None else np.asarray(tree)
    near = np.ascontiguousarray(tree < hops)
    # the index arrays as they are (scipy's int32, mostly: the kernel is compiled for them,
    # where a conversion copied both on every call)
    mask = bridge_mask(F, W.indptr, W.indices, W.data.astype(np.float64, copy=False), inside,
                       near, float(significant))
    return np.flatnonzero(mask).astype(np.int64)


def _boundary_loops(F: np.ndarray) -> list[np.ndarray]:
    """Boundary loops of a triangle mesh, each ``(L,)`` in the faces' own edge direction."""
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    key = e[:, 0] * (int(F.max()) + 1) + e[:, 1]
    back = e[:, 1] * (int(F.max()) + 1) + e[:, 0]
    open_ = e[~np.isin(key, back)]  # directed edges with no twin
    nxt: dict[int, list[int]] = {}
    for a, b in open_:
        nxt.setdefault(int(a), []).append(int(b))
    loops = []
    while nxt:
        start = next(iter(nxt))
        loop, v = [start], start
        while True:
            b = nxt[v].pop()
            if not nxt[v]:
                del nxt[v]
            if b == start or b not in nxt:
                break
            loop.append(b)
            v = b
        loops.append(np.asarray(loop, dtype=np.int64))
    return loops


def cut_bridges(vertices: np.ndarray, faces: np.ndarray, weights: sp.csr_array,
                cut: np.ndarray) -> tuple[np.ndarray, np.ndarray, sp.csr_array]:
    """A mesh with faces removed and every opening they leave closed by a centroid fan.

    Vertices no face uses any more are dropped.  Each opening's new vertex is at
    the centroid of its boundary, skinned by the mean of the boundary's weights;
    the fan's triangles run against the boundary edges, so the orientation is kept.
    Openings the mesh had before are left as they were.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    weights : (n, J) sparse or dense float
    cut : (c,) int
        Faces to remove.

    Returns
    -------
    vertices : (n', 3) float64
    faces : (m', 3) int64
    weights : (n', J) scipy.sparse.csr_array
    """
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(faces, dtype=np.int64)
    W = sp.csr_array(weights)
    keep = np.ones(len(F), dtype=bool)
    keep[np.asarray(cut, dtype=np.int64)] = False
    touched = np.zeros(len(V), dtype=bool)
    touched[F[~keep].ravel()] = True
    F2 = F[keep]
    used = np.zeros(len(V), dtype=bool)
    used[F2.ravel()] = True
    index = np.cumsum(used) - 1
    V2, F2, W2, touched = V[used], index[F2], W[used], touched[used]
    new_v, new_w, new_f = [], [], []
    for loop in _boundary_loops(F2) if len(F2) else []:
        if len(loop) < 3 or not touched[loop].any():
            continue
        c = len(V2) + len(new_v)
        new_v.append(V2[loop].mean(axis=0))
        new_w.append(np.asarray(W2[loop].mean(axis=0)).ravel())
        nxt = np.roll(loop, -1)
        new_f.append(np.column_stack([nxt, loop, np.full(len(loop), c)]))
    if new_v:
        V2 = np.concatenate([V2, np.asarray(new_v)])
        Wn = np.asarray(new_w)
        W2 = sp.vstack([W2, sp.csr_array(Wn / Wn.sum(axis=1, keepdims=True))], format="csr")
        F2 = np.concatenate([F2, *new_f])
    return V2, F2, sp.csr_array(W2)
