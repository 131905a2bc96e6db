"""Distance and inside queries against one frame's mesh, with the search tree built once.

The report measures each played frame pair three ways (surface gap,
penetration, contact area), and a baseline plays the same captured frame at
several output frames.  ``igl.signed_distance`` builds libigl's AABB tree (about
45 ms for a 20k-vertex body) and a winding-number hierarchy on every call;
here the tree and the winding-number hierarchy are built once per mesh and kept
(:class:`MeshQuery`).

Inside or outside is the **winding number** (positive inside a closed surface,
robust to the self-intersections that skinning makes where an arm passes into a
torso): counted exactly along a ray for a closed, consistently oriented mesh,
libigl's fast winding number for any other (:meth:`MeshQuery.winding_numbers`);
the angle-weighted pseudonormal, exact on clean closed meshes, was tried and
disagreed with it there (a point inside the torso whose closest surface is the
arm's).
"""

from __future__ import annotations

from collections import OrderedDict
from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree

from mhvlib._arrays import bounds
from mhvlib._checks import float_array, int_array
from mhvlib._kernels import (
    column_bins,
    faces_meeting_box,
    faces_touching,
    in_box,
    ray_winding,
    signed_volume,
)
from mhvlib.errors import GeometryError, ParameterError
from mhvlib.meshing import closed_and_oriented, longest_edge, vertex_components

__all__ = ["MeshQuery", "QueryCache", "column_grid", "orientation", "ray_winding_numbers"]


def column_grid(vertices: np.ndarray, faces: np.ndarray, lo: np.ndarray, hi: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, int, int]:
    """The faces over each cell of a square grid on the xy box ``[lo, hi]`` (``(2,)`` each),
    about four faces' boxes a cell (:func:`mhvlib._kernels.column_bins`): ``(start, faces,
    lo, cell, nx, ny)``, the arguments of :func:`mhvlib._kernels.ray_winding` after the
    mesh, for points in that box.  Only the faces whose xy box meets it are binned."""
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    F = np.ascontiguousarray(faces, dtype=np.int64)
    lo = np.asarray(lo, dtype=np.float64)
    extent = np.maximum(np.asarray(hi, dtype=np.float64) - lo, 1e-9)
    inf = np.array([np.inf])
    over = np.flatnonzero(faces_meeting_box(V, F, np.concatenate([lo, -inf]),
                                            np.concatenate([lo + extent, inf])))
    cell = float(np.sqrt(4.0 * extent[0] * extent[1] / max(len(over), 1)))
    cell = max(cell, float(extent.max()) / 4096)  # a mesh seen edge on: a few thousand
    nx, ny = (int(e / cell) + 1 for e in extent)
    start, binned = column_bins(V, F[over], lo, cell, nx, ny)
    return start, over[binned], lo, cell, nx, ny


def ray_winding_numbers(vertices: np.ndarray, faces: np.ndarray, points: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """The signed counts of a mesh's faces crossed by the rays up and down the z axis from
    every point, ``(k,) int64`` each (:func:`mhvlib._kernels.ray_winding`): both the
    winding number, exactly, for a closed, consistently oriented mesh; where they differ,
    the mesh has a hole on one of the two rays.  Only the faces over the points' xy box
    are read (a compiled pass picks them; for one set of points, cheaper than a search
    tree of the whole mesh)."""
    P = np.ascontiguousarray(float_array(points, (None, 3), "points"))
    if not len(P):
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    F = np.ascontiguousarray(faces, dtype=np.int64)
    lo, hi = bounds(P[:, :2])
    start, binned, lo, cell, nx, ny = column_grid(V, F, lo, hi)
    return ray_winding(V, F, start, binned, lo, cell, nx, ny, P)


def orientation(vertices: np.ndarray, faces: np.ndarray) -> float:
    """+1 for a mesh whose faces point outwards (positive enclosed volume), else -1."""
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    F = np.ascontiguousarray(faces, dtype=np.int64)
    return 1.0 if signed_volume(V, F) >= 0 else -1.0


class MeshQuery:
    """A triangle mesh with its AABB tree, built on first use.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        Consistently oriented, outwards or inwards (found from the enclosed volume).
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        self.vertices = np.ascontiguousarray(float_array(vertices, (None, 3), "vertices",
                                                         GeometryError))
        self.faces = np.ascontiguousarray(int_array(faces, (None, 3), "faces", GeometryError))
        if not len(self.faces):
            raise GeometryError("a mesh query needs at least one face")

    @classmethod
    def of(cls, frame) -> MeshQuery:
        """The query of a :class:`~mhvlib.video.Frame`'s mesh."""
        return cls(frame.vertices, frame.faces)

    @cached_property
    def tree(self):
        """libigl's AABB tree of the mesh."""
        import igl

        t = igl.AABB()
        t.init(self.vertices, self.faces)
        return t

    @cached_property
    def orientation(self) -> float:
        """+1 when the faces point outwards (positive enclosed volume), else -1."""
        return orientation(self.vertices, self.faces)

    @cached_property
    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """The mesh's bounding box corners ``(3,), (3,)``."""
        return bounds(self.vertices)

    def near_box(self, points: np.ndarray, margin: float) -> np.ndarray:
        """``(k,) bool``: points within ``margin`` of the bounding box (the rest cannot touch)."""
        lo, hi = self.box
        return in_box(np.ascontiguousarray(points, dtype=np.float64), lo - margin, hi + margin)

    @cached_property
    def vertex_tree(self) -> cKDTree:
        """A KD-tree of the vertices (scipy's), built on first use."""
        return cKDTree(self.vertices)

    @cached_property
    def longest_edge(self) -> float:
        """The longest edge of the mesh, metres (:func:`mhvlib.meshing.longest_edge`)."""
        return longest_edge(self.vertices, self.faces)

    def squared_distance(self, points: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Closest squared distance, face and point of every point: ``(k,), (k,), (k, 3)``.

        A few points (fewer than a tenth of the vertices: a body's vertices inside another)
        are measured against the faces near them only, unless the AABB tree is built
        already: exact, since a point's nearest surface point is no further than its
        nearest vertex, at ``r``, and the face holding it has every vertex within
        ``r`` + the longest edge (one frame's penetration depth: the 40 ms tree of a 20k
        vertex body not built).
        """
        import igl

        P = np.ascontiguousarray(float_array(points, (None, 3), "points"))
        if not len(P):
            return np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros((0, 3))
        if "tree" in self.__dict__ or 10 * len(P) > len(self.vertices):
            return self.tree.squared_distance(self.vertices, self.faces, P)
        r = float(self.vertex_tree.query(P)[0].max()) + self.longest_edge
        lo, hi = bounds(P)
        close = in_box(self.vertices, lo - r, hi + r)
        sel = np.flatnonzero(faces_touching(self.faces, close))
        d2, i, c = igl.point_mesh_squared_distance(P, self.vertices, self.faces[sel])
        return d2, sel[i], c

    @cached_property
    def _twins(self) -> tuple[bool, bool]:
        return closed_and_oriented(self.faces)

    @property
    def closed(self) -> bool:
        """Every edge a side of exactly two faces (:func:`mhvlib.meshing.is_closed`)."""
        return self._twins[0]

    @property
    def oriented_closed(self) -> bool:
        """Closed and consistently oriented (:func:`mhvlib.meshing.is_oriented_closed`): its
        winding numbers are then counted along rays (:meth:`winding_numbers`)."""
        return self._twins[1]

    @cached_property
    def winding(self):
        """libigl's fast-winding-number hierarchy of the mesh (``igl.FastWindingNumberBVH``),
        built on first use and kept (about 30 ms for a 20k-vertex body), for a mesh that
        is not closed (:meth:`winding_numbers`)."""
        import igl

        h = igl.FastWindingNumberBVH()
        h.init(self.vertices, self.faces)
        return h

    @cached_property
    def columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, int, int]:
        """The mesh's faces binned in columns over its xy box (:func:`column_bins`), built on
        first use and kept: ``(start, faces, lo, cell, nx, ny)``."""
        lo, hi = self.box
        return column_grid(self.vertices, self.faces, lo[:2], hi[:2])

    def winding_numbers(self, points: np.ndarray) -> np.ndarray:
        """The winding number of the surface around every point, ``(k,) float64`` (positive
        inside an outward-facing closed surface).

        A closed, consistently oriented mesh (every captured or generated body) has an
        integer winding number, whatever its self-intersections: the signed number of its
        faces crossed by the ray from the point up the z axis, counted exactly over the
        faces of the point's column (:meth:`columns`, :func:`mhvlib._kernels.ray_winding`;
        a ray through an edge or a vertex is counted once): about a millisecond to bin a
        20k-vertex body and a microsecond a point, where libigl's fast-winding-number
        hierarchy took 30 ms to build.  Any other mesh: libigl's fast winding number
        (:attr:`winding`), which degrades gracefully across holes.  The two agree to the
        rounding of the fast winding number away from the surface
        (``tests/test_queries.py``); a point on the surface is either side.
        """
        P = np.ascontiguousarray(float_array(points, (None, 3), "points"))
        if not len(P):
            return np.zeros(0)
        if self.oriented_closed:
            start, faces, lo, cell, nx, ny = self.columns
            return ray_winding(self.vertices, self.faces, start, faces, lo, cell, nx, ny,
                               P)[0].astype(np.float64)
        return np.asarray(self.winding.winding_number(P), dtype=np.float64)

    def inside(self, points: np.ndarray) -> np.ndarray:
        """``(k,) bool``: the points the surface winds around (winding number above 1/2,
        :meth:`winding_numbers`)."""
        return self.winding_numbers(points) * self.orientation > 0.5

    def vertices_inside(self, frame) -> np.ndarray:
        """``(n,) bool``: which of another frame's vertices are inside this mesh (kept).

        Only the vertices in this mesh's bounding box are tested (a closed surface's
        inside is in its box); the answer is kept per frame object, so the surface gap
        and the penetration of one frame pair share one winding-number evaluation.

        Two bodies apart are answered without the winding numbers, exactly, when this
        mesh is closed (:meth:`apart`): the hierarchy, most of the report's time, is then
        built only for the frames that come close.
        """
        cache = self.__dict__.setdefault("_inside", {})
        key = id(frame)
        hit = cache.get(key)
        if hit is None or hit[0] is not frame:
            V = frame.vertices  # read once (a lazy frame makes them)
            out = np.zeros(len(V), dtype=bool)
            near = self.near_box(V, 0.0)
            if near.any() and self.closed:
                near = self.apart(frame, near, V)
            if near.any():
                out[near] = self.inside(V[near])
            hit = (frame, out)
            cache[key] = hit
        return hit[1]

    def apart(self, frame, near: np.ndarray, vertices: np.ndarray | None = None
              ) -> np.ndarray:
        """Of a frame's vertices ``near`` (in this closed mesh's box, ``(n,) bool``), those
        whose side of the surface the winding number must still decide, ``(n,) bool``.

        When no vertex of the frame is within ``e_frame + e_this`` (the two longest edges)
        of a vertex of this mesh, none of the frame's edges crosses this surface (a point
        of an edge that crosses is within ``e_frame`` of both its ends and within
        ``e_this`` of the crossed face's corners), so the winding number, an integer that
        changes only across the surface, is the same at every vertex of a connected part
        of the frame; a part with a vertex outside the box is outside, 0.  Only the parts
        wholly in the box are left to test.  Otherwise, all of ``near``.  ``vertices``:
        the frame's, when the caller has read them (a lazy frame makes them on each read).
        """
        other = np.ascontiguousarray(frame.vertices if vertices is None else vertices,
                                     dtype=np.float64)
        reach = (self.longest_edge + longest_edge(other, frame.faces)) * (1 + 1e-9)
        mine = self.vertices[in_box(self.vertices, *(b + s * reach for b, s in
                                                     zip(bounds(other[near]), (-1, 1))))]
        if len(mine):  # the closest pair of the two vertex sets (a tree on the fewer)
            few, many = sorted((mine, other[near]), key=len)
            if np.isfinite(cKDTree(few).query(many, distance_upper_bound=reach)[0]).any():
                return near
        part = vertex_components(frame.faces, len(other))
        return near & ~np.isin(part, part[~near])

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of every point to the surface, negative inside, ``(k,) float64``."""
        d = np.sqrt(self.squared_distance(points)[0])
        return np.where(self.inside(points), -d, d) if len(d) else d


class QueryCache:
    """One :class:`MeshQuery` per frame object, for measures that meet a frame many times.

    At most ``capacity`` frames' queries are kept, the least recently met dropped first
    (a body's search trees are a few MB: a report of 1100 frames at 120 fps kept 4 GB);
    a query made again answers the same.  The default holds a paper experiment's every
    frame (the handshake's report meets 72), so its frames are searched once.
    """

    def __init__(self, capacity: int = 128) -> None:
        if int(capacity) < 1:
            raise ParameterError(f"capacity must be at least 1 frame, got {capacity}")
        self.capacity = int(capacity)
        self._queries: OrderedDict[int, tuple[object, MeshQuery]] = OrderedDict()

    def __len__(self) -> int:
        return len(self._queries)

    def __call__(self, frame) -> MeshQuery:
        key = id(frame)
        hit = self._queries.get(key)
        if hit is None or hit[0] is not frame:  # keep the frame: its id stays its own
            hit = (frame, MeshQuery.of(frame))
            self._queries[key] = hit
            while len(self._queries) > self.capacity:
                self._queries.popitem(last=False)
        self._queries.move_to_end(key)
        return hit[1]
