"""Linear blend skinning between two poses, and edge-length distortion (docs/method.md §5.4).

Surface generation deforms a *captured* frame's mesh from its own pose to a
new pose: every vertex moves with the blend of its bones' relative motions

``v' = sum_j w_ij  G_j(new) G_j(own)^-1  v``

where ``G_j`` is joint ``j``'s world transform.  The blend is one compiled
pass over the vertices (:func:`mhvlib._kernels.skin_csr`, on all cores): read
a vertex and its few weights, blend the ``3 x 4`` affine rows, write one
position.  numpy and scipy alone stopped at 7x the memory floor (an
``(n, 12)`` intermediate, then a batched product).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from mhvlib._checks import float_array, index_range, int_array
from mhvlib._kernels import edge_lengths as _edge_lengths
from mhvlib._kernels import skin_csr, skin_dense
from mhvlib.errors import GeometryError
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.transforms import T_inv

__all__ = [
    "edge_distortion",
    "edge_length_change",
    "edge_lengths",
    "edges",
    "length_distortion",
    "relative_edge_distortion",
    "relative_transforms",
    "skin",
    "skin_between",
]


def relative_transforms(skeleton: Skeleton, source: Pose, target: Pose) -> np.ndarray:
    """Per-joint transforms that carry the source pose onto the target pose.

    Returns
    -------
    M : (J, 4, 4) float64
        ``G_j(target) @ inverse(G_j(source))``.
    """
    return skeleton.fk_pose(target) @ T_inv(skeleton.fk_pose(source))


def skin(
    vertices: np.ndarray, weights: np.ndarray | sp.spmatrix, transforms: np.ndarray
) -> np.ndarray:
    """Linear blend skinning of vertices by per-joint transforms.

    Parameters
    ----------
    vertices : (n, 3) float
    weights : (n, J) float or scipy sparse matrix
        Rows sum to 1.
    transforms : (J, 4, 4) float
        Relative transforms (e.g. from :func:`relative_transforms`).

    Returns
    -------
    deformed : (n, 3) float64
    """
    V = float_array(vertices, (None, 3), "vertices", GeometryError)
    M = float_array(transforms, (None, 4, 4), "transforms")
    J = M.shape[0]
    if weights.shape != (V.shape[0], J):
        raise GeometryError(
            f"weights must have shape ({V.shape[0]}, {J}) for {V.shape[0]} vertices and "
            f"{J} transforms, got {weights.shape}")
    rows = np.ascontiguousarray(M[:, :3, :].reshape(J, 12))
    V = np.ascontiguousarray(V)
    if sp.issparse(weights):
        W = sp.csr_array(weights)
        return skin_csr(W.indptr, W.indices, W.data.astype(np.float64, copy=False), rows, V)
    return skin_dense(np.ascontiguousarray(weights, dtype=np.float64), rows, V)


def skin_between(
    skeleton: Skeleton, vertices: np.ndarray, weights: np.ndarray, source: Pose, target: Pose
) -> np.ndarray:
    """Deform a mesh skinned in pose ``source`` to pose ``target``.

    Parameters
    ----------
    skeleton : Skeleton
    vertices : (n, 3) float
        Positions in the source pose.
    weights : (n, J) float
    source, target : Pose

    Returns
    -------
    deformed : (n, 3) float64
        Equal to ``vertices`` (to rounding) when ``target == source``.
    """
    return skin(vertices, weights, relative_transforms(skeleton, source, target))


def edges(faces: np.ndarray) -> np.ndarray:
    """Unique undirected edges of a triangle mesh, ``(E, 2) int64``, ``e[:, 0] < e[:, 1]``."""
    F = int_array(faces, (None, 3), "faces", GeometryError)
    if len(F) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    a, b = F.ravel(), F[:, [1, 2, 0]].ravel()
    n = int(F.max()) + 1
    # one int64 per edge, sorted, and the repeats dropped: a 1-D sort, not a row sort, and not
    # np.unique, which in numpy 2.4 hashes first (8.3 ms against 0.8 ms for a 39k-face body)
    key = np.sort(np.minimum(a, b) * n + np.maximum(a, b))
    key = key[np.concatenate([[True], key[1:] != key[:-1]])]
    return np.stack([key // n, key % n], axis=1)


def edge_lengths(vertices: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Length of every edge, ``(E,) float64``, for ``vertices (n, 3)`` and ``edges (E, 2)``
    (compiled: :func:`mhvlib._kernels.edge_lengths`)."""
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    e = np.ascontiguousarray(edges, dtype=np.int64)
    if e.ndim != 2 or e.shape[1] != 2 or V.ndim != 2 or V.shape[1] != 3:
        raise GeometryError(f"edge lengths need (n, 3) vertices and (E, 2) edges, got "
                            f"{V.shape} and {e.shape}")
    index_range(e, len(V), "edges")
    return _edge_lengths(V, e)


def length_distortion(before: np.ndarray, after: np.ndarray) -> tuple[float, float]:
    """The surface rule's distortion from edge lengths before and after (docs/method.md §5.4).

    Parameters
    ----------
    before, after : (E,) float
        Lengths of the same edges in the source mesh and the deformed one.

    Returns
    -------
    ratio : float
        ``Σ_e |l'_e − l_e| / Σ_e l_e``: the paper's sum made resolution-free
        (``0.02`` = edges changed by 2 % of their length on average); 0 for no edges.
    total : float
        The paper's sum ``Σ_e |l'_e − l_e|``, metres.

    Examples
    --------
    >>> [round(x, 9) for x in length_distortion(np.array([1.0, 1.0]), np.array([1.1, 0.9]))]
    [0.1, 0.2]
    """
    l0 = np.asarray(before, dtype=np.float64)
    change = np.abs(np.asarray(after, dtype=np.float64) - l0)
    total = float(change.sum())
    ratio = float(change.sum() / l0.sum()) if len(l0) and l0.sum() > 0 else 0.0
    return ratio, total


def edge_length_change(before: np.ndarray, after: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Absolute change of every edge length between two meshes of one topology.

    Parameters
    ----------
    before, after : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    change : (E,) float64, metres, in the order of :func:`edges`
    """
    V0 = float_array(before, (None, 3), "before", GeometryError)
    V1 = float_array(after, (V0.shape[0], 3), "after", GeometryError)
    e = edges(faces)  # edge_lengths checks their indices
    return np.abs(edge_lengths(V1, e) - edge_lengths(V0, e))


def edge_distortion(before: np.ndarray, after: np.ndarray, faces: np.ndarray) -> float:
    """The paper's distortion: the sum over edges of the change of edge length, metres.

    ``Σ_e |l'_e − l_e|`` over the edges of ``faces`` (docs/method.md §5.4).
    """
    return float(edge_length_change(before, after, faces).sum())


def relative_edge_distortion(before: np.ndarray, after: np.ndarray, faces: np.ndarray) -> float:
    """Distortion divided by the total edge length of ``before``: a resolution-free ratio.

    The paper's sum grows with the vertex count, so a threshold on it depends
    on the mesh resolution; this ratio does not (0.01 = edges changed by 1 %
    of their length on average).
    """
    V0 = float_array(before, (None, 3), "before", GeometryError)
    e = edges(faces)
    total = np.linalg.norm(V0[e[:, 0]] - V0[e[:, 1]], axis=1).sum()
    if total <= 0:
        raise GeometryError("the mesh has no edge of positive length")
    return edge_distortion(before, after, faces) / float(total)
