"""Meshing a sampled implicit function on a regular grid (MHV envelope, synthetic bodies)."""

from __future__ import annotations

import numpy as np

from mhvlib._checks import index_range
from mhvlib.errors import GeometryError

__all__ = ["Grid", "closed_and_oriented", "closest_point", "contour", "is_closed",
           "is_oriented_closed", "longest_edge", "submesh", "surface_samples", "vertex_components",
           "weld"]


class Grid:
    """A regular grid of ``shape`` points from ``origin`` with cell ``spacing``, values ``S``.

    ``S`` starts at ``fill`` everywhere; :meth:`block` gives the sub-box of
    points near an axis-aligned box, so callers evaluate a field only where
    it matters (a narrow band) and write it back with :meth:`combine`.
    """

    def __init__(self, lo: np.ndarray, hi: np.ndarray, spacing: float, fill: float,
                 shift: np.ndarray | None = None) -> None:
        s = np.zeros(3) if shift is None else np.asarray(shift, dtype=np.float64)
        self.spacing = float(spacing)
        self.origin = (np.floor(np.asarray(lo) / spacing) + s - 1.0) * spacing
        self.shape = np.ceil((np.asarray(hi) - self.origin) / spacing).astype(int) + 2
        self.S = np.full(tuple(self.shape), float(fill))

    def block(self, lo: np.ndarray, hi: np.ndarray) -> tuple[tuple[slice, ...], np.ndarray]:
        """Slices of the grid points within ``[lo, hi]`` and their positions ``(k, 3)``."""
        i0, i1 = self.index_box(lo, hi)
        return tuple(slice(i0[d], i1[d]) for d in range(3)), self._points(i0, i1)

    def index_box(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The grid indices ``i0 <= index < i1`` (``(3,) int64`` each) of :meth:`block`'s
        points: point ``(i, j, k)`` is at ``origin + spacing * (i, j, k)``."""
        i0 = np.maximum(np.floor((lo - self.origin) / self.spacing).astype(np.int64), 0)
        i1 = np.minimum(np.ceil((hi - self.origin) / self.spacing).astype(np.int64) + 1,
                        self.shape)
        return i0, i1

    def points(self) -> np.ndarray:
        """Every grid point's position, ``(prod(shape), 3)``, in ``S.ravel()``'s order (the
        same numbers :meth:`block` gives for them)."""
        return self._points(np.zeros(3, dtype=int), self.shape)

    def _points(self, i0: np.ndarray, i1: np.ndarray) -> np.ndarray:
        axes = [self.origin[d] + self.spacing * np.arange(i0[d], i1[d]) for d in range(3)]
        X, Y, Z = np.meshgrid(*axes, indexing="ij")
        return np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)

    def combine(self, sl: tuple[slice, ...], values: np.ndarray, op) -> None:
        """``S[sl] = op(S[sl], values)`` with ``values`` from :meth:`block`'s points."""
        shape = tuple(s.stop - s.start for s in sl)
        self.S[sl] = op(self.S[sl], np.asarray(values).reshape(shape))


def contour(grid: Grid, level: float = 0.0, orient: bool = True
            ) -> tuple[np.ndarray, np.ndarray]:
    """The ``S = level`` surface by ``igl.marching_cubes``, welded and outward-oriented.

    ``igl.marching_cubes`` already orients the faces outwards (towards ``S > level``);
    ``orient`` checks it by the enclosed volume, which a surface cut open by the grid's
    box (a part of a larger one) does not have: pass False for those.

    Only the cells the surface crosses are handed to libigl (its sparse form: their
    corners' values and positions, :func:`mhvlib._kernels.crossing_cells` and
    :func:`mhvlib._kernels.cell_corners`), in the order its dense form visits them, so
    the mesh is the dense call's, vertex for vertex and bit for bit
    (``tests/test_meshing.py``), without building the positions of every grid point
    (a body's grid has about a million, of which some 6 % are near its surface).

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    """
    import igl

    from mhvlib._kernels import cell_corners, crossing_cells, dense_order

    S = np.ascontiguousarray(grid.S, dtype=np.float64)
    if S.ndim != 3 or min(S.shape) < 2:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    nx, ny = S.shape[:2]
    base = dense_order(crossing_cells(S, float(level)), nx, ny)  # libigl's order: x fastest
    if not len(base):
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    values, GV, GI = cell_corners(base, S, float(level),
                                  np.ascontiguousarray(grid.origin, dtype=np.float64),
                                  float(grid.spacing))
    V, F, _ = igl.marching_cubes(values, GV, GI, 0.0)
    return weld(np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64), orient=orient)


def weld(V: np.ndarray, F: np.ndarray, tol: float = 1e-10, orient: bool = True
         ) -> tuple[np.ndarray, np.ndarray]:
    """Merge coincident vertices, drop degenerate faces and unused vertices, orient outward.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int
    tol : float, default: 1e-10
        Vertices closer than this (per coordinate, metres) are merged.
    orient : bool, default: True
        Reverse every face when the enclosed volume is negative (a closed surface).
    """
    if len(F) == 0:
        return V[:0], F[:0]
    key = np.round(V / tol).astype(np.int64)
    # np.unique(key, axis=0, return_index=True, return_inverse=True) by a stable lexsort:
    # the same rows in the same (lexicographic) order, first occurrences, several times faster
    order = np.lexsort((key[:, 2], key[:, 1], key[:, 0]))
    k = key[order]
    start = np.ones(len(k), dtype=bool)
    start[1:] = np.any(k[1:] != k[:-1], axis=1)
    first = order[start]
    inverse = np.empty(len(k), dtype=np.int64)
    inverse[order] = np.cumsum(start) - 1
    V = V[first]
    F = inverse[F]
    F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])]
    used = np.flatnonzero(np.bincount(F.ravel(), minlength=len(V)))  # sorted, as np.unique
    remap = -np.ones(len(V), dtype=np.int64)
    remap[used] = np.arange(len(used))
    V, F = V[used], remap[F]
    if not orient:
        return V, F
    from mhvlib._kernels import signed_volume  # compiled: np.cross cost 1.8 ms a body

    volume = signed_volume(np.ascontiguousarray(V, dtype=np.float64), F)
    return (V, F) if volume >= 0 else (V, F[:, ::-1].copy())


def is_closed(faces: np.ndarray) -> bool:
    """Whether every edge of a triangle mesh is a side of exactly two of its faces.

    A closed surface's winding number is an integer that changes only across the surface,
    and 0 outside its bounding box (:meth:`mhvlib.queries.MeshQuery.vertices_inside` uses
    both).

    Examples
    --------
    >>> tetrahedron = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    >>> is_closed(tetrahedron), is_closed(tetrahedron[:3])
    (True, False)
    """
    return closed_and_oriented(faces)[0]


def closed_and_oriented(faces: np.ndarray) -> tuple[bool, bool]:
    """:func:`is_closed` and :func:`is_oriented_closed` of a mesh at once, ``(bool, bool)``:
    every edge a side of exactly two faces, and those two running along it in opposite
    directions (one sort of the directed edges, by edge then direction)."""
    F = np.asarray(faces, dtype=np.int64)
    if not len(F):
        return False, False
    a, b = F.ravel(), F[:, [1, 2, 0]].ravel()
    key = np.sort((np.minimum(a, b) * (int(F.max()) + 1) + np.maximum(a, b)) * 2 + (a > b))
    edge = key >> 1
    runs = np.diff(np.flatnonzero(np.concatenate([[True], edge[1:] != edge[:-1], [True]])))
    closed = bool((runs == 2).all())
    return closed, closed and bool((key[1:] != key[:-1]).all())


def is_oriented_closed(faces: np.ndarray) -> bool:
    """Whether a triangle mesh is closed (:func:`is_closed`) and consistently oriented: the
    two faces of every edge run along it in opposite directions.

    The winding number of such a surface, however it intersects itself, is the signed
    number of its faces that any ray from the point crosses
    (:meth:`mhvlib.queries.MeshQuery.winding_numbers`).

    Examples
    --------
    >>> tetrahedron = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    >>> one_flipped = np.array([[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    >>> is_oriented_closed(tetrahedron), is_oriented_closed(one_flipped)
    (True, False)
    """
    return closed_and_oriented(faces)[1]


def vertex_components(faces: np.ndarray, n_vertices: int) -> np.ndarray:
    """The connected component of every vertex through the faces' edges, ``(n,) int``
    (a vertex no face uses is a component of its own).

    Examples
    --------
    >>> vertex_components(np.array([[0, 1, 2], [3, 4, 5]]), 7)
    array([0, 0, 0, 1, 1, 1, 2], dtype=int32)
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    F = np.asarray(faces, dtype=np.int64)
    n = int(n_vertices)
    graph = coo_matrix((np.ones(2 * len(F), dtype=np.int8),
                        (F[:, [0, 1]].ravel(), F[:, [1, 2]].ravel())), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def submesh(vertices: np.ndarray, faces: np.ndarray, mask: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """The part of a mesh on the vertices ``mask`` selects.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    mask : (n,) bool

    Returns
    -------
    vertices : (k, 3) float64
        The selected vertices, in their order.
    faces : (p, 3) int64
        The faces whose three vertices are selected, re-indexed into them.

    Examples
    --------
    >>> V = np.eye(4, 3)
    >>> submesh(V, np.array([[0, 1, 2], [1, 2, 3]]), np.array([False, True, True, True]))[1]
    array([[0, 1, 2]])
    """
    from mhvlib._kernels import kept_faces

    mask = np.ascontiguousarray(mask, dtype=bool)
    faces = np.ascontiguousarray(faces, dtype=np.int64)
    V = np.asarray(vertices)
    if mask.shape != (len(V),) or faces.ndim != 2 or faces.shape[1] != 3:
        raise GeometryError(f"submesh needs (n, 3) faces and an (n,) mask of the {len(V)} "
                         f"vertices, got faces {faces.shape} and mask {mask.shape}")
    index_range(faces, len(V), "faces")
    return V[mask], kept_faces(faces, mask)


def surface_samples(vertices: np.ndarray, faces: np.ndarray, step: float) -> np.ndarray:
    """Points on a triangle mesh, every point of its surface within ``step / √3`` of one,
    ``(k, 3) float64``.

    The vertices, and on every face with a side longer than ``step`` the corners of its
    barycentric grid of ``n = ⌈longest side / step⌉`` divisions: the grid's small
    triangles are the face scaled by ``1 / n``, with no side above ``step``, and a point
    of a triangle is within its longest side ``/ √3`` of a corner (the circumradius of an
    acute triangle, whose largest angle is at least 60°; half the longest side for the
    others).  The MHV envelope's narrow band is grown from these
    (:func:`mhvlib.mhv._narrow_band_distance`), so that a coarse mesh's large triangles
    are in it as well as its vertices.

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> len(surface_samples(V, np.array([[0, 1, 2]]), 2.0)), len(surface_samples(
    ...     V, np.array([[0, 1, 2]]), 0.5))
    (3, 10)
    """
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(faces, dtype=np.int64)
    if not step > 0:
        raise GeometryError(f"the sampling step must be positive, got {step!r}")
    from mhvlib._kernels import longest_sides

    index_range(F, len(V), "faces")
    n = np.ceil(longest_sides(np.ascontiguousarray(V), np.ascontiguousarray(F)) / step)
    out = [V]
    for k in np.unique(n[n > 1]).astype(np.int64):
        i, j = np.array([(i, j) for i in range(k + 1) for j in range(k + 1 - i)
                         if 0 < i + j and (i, j) != (k, 0) and (i, j) != (0, k)]).T
        w = np.stack([k - i - j, i, j], axis=1) / k  # the grid's corners but the face's
        out.append(np.einsum("sc,mcd->msd", w, V[F[n == k]]).reshape(-1, 3))
    return np.concatenate(out)


def longest_edge(vertices: np.ndarray, faces: np.ndarray) -> float:
    """The longest edge of a triangle mesh, metres (each side of every face; no edge list).

    Examples
    --------
    >>> longest_edge(np.array([[0.0, 0, 0], [3, 0, 0], [0, 4, 0]]), np.array([[0, 1, 2]]))
    5.0
    """
    from mhvlib._kernels import longest_edge_squared

    V = np.ascontiguousarray(vertices, dtype=np.float64)
    F = np.ascontiguousarray(faces, dtype=np.int64)
    return float(np.sqrt(longest_edge_squared(V, F)))


def closest_point(vertices: np.ndarray, faces: np.ndarray, point: np.ndarray
                  ) -> tuple[float, int, np.ndarray]:
    """The surface point of a triangle mesh nearest ``point``: squared distance, face, point.

    What ``igl.point_mesh_squared_distance`` answers for one query, without building a
    tree over the whole mesh for it: only the faces with a corner within ``d + L`` of
    ``point`` are searched, ``d`` the distance to the nearest vertex and ``L`` the
    longest edge.  That loses nothing: the nearest surface point ``c`` is no further
    than the nearest vertex, and every corner of the face holding ``c`` is within
    ``L`` of ``c``.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int, m > 0
    point : (3,) float

    Returns
    -------
    squared_distance : float
    face : int
        Index into ``faces``.
    closest : (3,) float64

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> d2, f, c = closest_point(V, np.array([[0, 1, 2]]), np.array([0.2, 0.2, 0.5]))
    >>> round(d2, 6), f, c.round(6).tolist()
    (0.25, 0, [0.2, 0.2, 0.0])
    """
    import igl

    from mhvlib._kernels import faces_touching

    V = np.asarray(vertices, dtype=np.float64)
    F = np.ascontiguousarray(faces, dtype=np.int64)
    q = np.asarray(point, dtype=np.float64)
    d2v = np.einsum("ij,ij->i", V - q, V - q)
    reach = (np.sqrt(d2v.min()) + longest_edge(V, F)) ** 2
    cand = np.flatnonzero(faces_touching(F, d2v <= reach * (1 + 1e-12) + 1e-24))
    d2, i, c = igl.point_mesh_squared_distance(q[None], V, F[cand])
    return float(d2[0]), int(cand[int(i[0])]), c[0]
