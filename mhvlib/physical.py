"""Whether edited bodies behave like bodies: the measures animation papers report.

* **foot skating** (:func:`foot_skate`): a foot within 5 cm of the floor that
  slides more than 2.5 cm between two frames skates; the ratio is the share
  of frames where some foot does, as in the motion-generation literature;
* **acceleration jumps at segment boundaries** (:func:`boundary_jerk`): how
  much the interest point's and the root's acceleration change across a
  boundary, against the largest change inside the segments;
* **contact area** (:func:`contact_area`): the surface of each body within
  2 mm of the other;
* **penetrating fraction** (:func:`penetrating_fraction`): the share of a
  body's vertices inside the other (with :func:`mhvlib.metrics.penetration_depth`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib._checks import float_array
from mhvlib._kernels import faces_touching
from mhvlib.errors import ParameterError
from mhvlib.naming import find_joint
from mhvlib.queries import QueryCache
from mhvlib.skeleton import Skeleton
from mhvlib.video import Frame, Video3D

__all__ = ["FootSkate", "acceleration_change", "boundary_jerk", "contact_area",
           "contact_normal_angle", "foot_joints", "foot_skate", "penetrating_fraction",
           "penetration", "planted_feet", "surface_normal", "video_foot_skate"]

FLOOR_BAND = 0.05
"""Metres above the floor within which a foot is planted."""
SLIDE = 0.025
"""Metres a planted foot may move between two frames before it skates."""


def foot_joints(skeleton: Skeleton) -> np.ndarray:
    """The feet of a skeleton, found by name (ankle or foot joint of each side), ``(k,) int64``.

    The lowest joint below each foot (its toe or end site) stands in for it,
    since that is what touches the floor; without named feet, the two lowest
    leaves of the rest pose.
    """
    out = []
    for side in ("right", "left"):
        j = find_joint(skeleton.names, "foot", side)
        if j is not None:
            out.append(j)
    if not out:
        P = skeleton.joint_positions(np.zeros(3), np.zeros((skeleton.n_joints, 3)))
        leaves = [j for j in range(skeleton.n_joints) if not len(skeleton.children(j))]
        out = sorted(leaves, key=lambda j: P[j, 2])[:2]
    return np.array(out, dtype=np.int64)


@dataclass(frozen=True)
class FootSkate:
    """Foot skating of one video.

    Attributes
    ----------
    ratio : float
        Share of frame steps in which a planted foot slides more than 2.5 cm.
    max_slide : float
        Largest horizontal step of a planted foot, metres.
    floor : float
        The floor height used (the lowest foot over the take), metres.
    below : float
        How far the lowest foot goes under that floor, metres (0 when none does; always 0
        when the floor is the take's own lowest foot).
    """

    ratio: float
    max_slide: float
    floor: float
    below: float = 0.0


def planted_feet(positions: np.ndarray, floor: float | None = None,
                 band: float = FLOOR_BAND) -> tuple[np.ndarray, float]:
    """Which feet are planted in which frames: within ``band`` of the floor.

    Parameters
    ----------
    positions : (F, k, 3) float
        World positions of the ``k`` feet per frame, z up.
    floor : float, optional
        Default: the lowest foot height over the take.
    band : float, default: 0.05

    Returns
    -------
    planted : (F, k) bool
    floor : float
        The floor used, metres.
    """
    P = np.asarray(positions, dtype=np.float64)
    if P.ndim != 3 or P.shape[2] != 3 or P.shape[0] < 1:
        raise ParameterError(f"foot positions must be (F, k, 3), got {P.shape}")
    ground = float(P[..., 2].min()) if floor is None else float(floor)
    return P[..., 2] <= ground + band, ground


def foot_skate(positions: np.ndarray, floor: float | None = None,
               band: float = FLOOR_BAND, slide: float = SLIDE) -> FootSkate:
    """Foot skating from foot positions over a take.

    Parameters
    ----------
    positions : (F, k, 3) float
        World positions of the ``k`` feet per frame, z up.
    floor : float, optional
        Default: the lowest foot height over the take.
    band, slide : float
        Metres: a foot is planted within ``band`` of the floor in both frames
        of a step; it skates when it moves more than ``slide`` in x, y.

    Examples
    --------
    >>> P = np.zeros((4, 1, 3)); P[2:, 0, 0] = 0.03  # a planted foot slides 3 cm once
    >>> s = foot_skate(P)
    >>> round(s.ratio, 4), round(s.max_slide, 3)
    (0.3333, 0.03)
    """
    P = np.asarray(positions, dtype=np.float64)
    if P.ndim != 3 or P.shape[2] != 3 or P.shape[0] < 2:
        raise ParameterError(f"foot positions must be (F >= 2, k, 3), got {P.shape}")
    planted, ground = planted_feet(P, floor, band)
    both = planted[1:] & planted[:-1]
    step = np.linalg.norm(np.diff(P[..., :2], axis=0), axis=2)
    moved = np.where(both, step, 0.0)
    skating = (moved > slide).any(axis=1)
    below = max(0.0, ground - float(P[..., 2].min()))
    return FootSkate(float(skating.mean()), float(moved.max()), ground, below)


def acceleration_change(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """How much a trajectory's acceleration changes around each frame.

    .. math::  j_k = \\lVert a_{k+1} - a_{k-1} \\rVert,\\quad a_k = p_{k+1} - 2 p_k + p_{k-1}

    Parameters
    ----------
    points : (F, 3) float

    Returns
    -------
    frames : (F - 4,) int64
        The frames ``2 .. F - 3`` where it is defined (empty for fewer than 5 frames).
    change : (F - 4,) float64
        ``j_k``, metres per frame².
    """
    P = float_array(points, (None, 3), "points")
    if len(P) < 5:
        return np.zeros(0, dtype=np.int64), np.zeros(0)
    a = P[2:] - 2 * P[1:-1] + P[:-2]  # a[i] is the acceleration at frame i + 1
    return np.arange(2, len(P) - 2), np.linalg.norm(a[2:] - a[:-2], axis=1)


def boundary_jerk(points: np.ndarray, boundaries: Sequence[int]) -> tuple[float, float]:
    """The largest acceleration change at the boundaries and inside the segments.

    Parameters
    ----------
    points : (F, 3) float
        A trajectory (an interest point or the root) per frame.
    boundaries : sequence of int
        Frames shared by consecutive segments.

    Returns
    -------
    at_boundaries, inside : float
        ``max |a(k+1) − a(k−1)|`` over the boundary frames ``k``, and over every
        other interior frame, with ``a`` the second difference per frame
        (metres per frame²).  A ratio above 1 means the edit jerks where
        segments meet more than the motion does anywhere else.

    Examples
    --------
    >>> t = np.arange(9.0)
    >>> P = np.stack([np.where(t < 4, t**2, 16 + 8 * (t - 4)), 0 * t, 0 * t], axis=1)
    >>> [round(x, 3) for x in boundary_jerk(P, [4])]  # accelerate, then coast from frame 4
    [2.0, 1.0]
    """
    frames, change = acceleration_change(points)
    if not len(frames):
        return 0.0, 0.0
    at = np.isin(frames, np.asarray(boundaries, dtype=np.int64))
    jumps = change[at]
    rest = change[~at]
    return (float(jumps.max()) if len(jumps) else 0.0,
            float(rest.max()) if len(rest) else 0.0)


def _vertex_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    tri = np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1) / 2
    area = np.zeros(len(V))
    for k in range(3):
        np.add.at(area, F[:, k], tri / 3.0)
    return area


def contact_area(a: Frame, b: Frame, within: float = 0.002,
                 cache: QueryCache | None = None) -> float:
    """Surface of each mesh within ``within`` metres of the other, summed, m².

    A vertex counts with a third of its faces' area when its distance to the
    other surface (outside or inside) is at most ``within``.  ``cache``: the
    frames' search trees, kept across measures (:class:`~mhvlib.queries.QueryCache`).
    """
    cache = cache or QueryCache()
    total = 0.0
    for p, q in ((a, b), (b, a)):
        query = cache(q)
        V = p.vertices  # read once (a lazy frame makes them)
        near = query.near_box(V, within)
        if not near.any():
            continue
        d, _, _ = query.squared_distance(V[near])
        close = np.zeros(p.n_vertices, dtype=bool)
        close[np.flatnonzero(near)[np.sqrt(d) <= within]] = True
        if close.any():  # the faces around the close vertices only, in their order: the same sums
            F = p.faces[faces_touching(p.faces, close)]
            total += float(_vertex_areas(V, F)[close].sum())
    return total


ON_SURFACE = 0.002
"""Metres from a mesh within which :func:`surface_normal` first searches only the triangles
near the point (a contact point lies on its surface): a tree of a few dozen triangles
instead of a hand's 2k."""


def surface_normal(V: np.ndarray, F: np.ndarray, point: np.ndarray, radius: float = 0.015,
                   reach: float = 0.05) -> np.ndarray:
    """Outward unit normal of a closed mesh around ``point``, ``(3,)``.

    The area-weighted mean of the normals of the triangles with a corner within
    ``radius`` of the point's nearest surface point (the nearest triangle alone if
    none): one facet of a coarse mesh would tilt the normal by its own angle.  Only
    the triangles whose bounding box comes within ``radius + r`` of ``point`` are
    searched (a compiled pass; a whole body's search tree costs more than the answer),
    first with ``r =`` :data:`ON_SURFACE` (a contact point lies on its surface), then
    ``r = reach``, each enough when the nearest of them is within ``r`` (a triangle with
    a corner within ``radius`` of the nearest point is then among them, however large),
    and all of them otherwise.  Choosing them by their corners, as before, left out a
    coarse mesh's large triangle under the point when another part's corners were near,
    and took that part's normal (a box's top face, 5 cm under a small box, read as
    facing down).
    """
    import igl

    from mhvlib._kernels import faces_near_point

    point = np.asarray(point, dtype=np.float64)
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    sel = F
    for r in (ON_SURFACE, reach):  # a point on the surface first: a few triangles' tree
        near_faces = faces_near_point(V, F, point, float(radius + r))
        if not near_faces.any():
            continue
        d2, i, c = igl.point_mesh_squared_distance(point[None], V, F[near_faces])
        if float(d2[0]) <= r ** 2:  # every triangle with a corner within radius of c is in
            sel = F[near_faces]
            break
    if sel is F:  # farther than reach from the triangles near it: the whole mesh
        _, i, c = igl.point_mesh_squared_distance(point[None], V, sel)
    T = V[sel]
    n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])  # length: twice the area
    near = np.any(np.linalg.norm(T - c[0], axis=2) <= radius, axis=1)
    near[int(i[0])] = True
    m = n[near].sum(axis=0)
    return m / np.linalg.norm(m)


def contact_normal_angle(a: Frame, b: Frame, point_a: np.ndarray, point_b: np.ndarray,
                         radius: float = 0.015) -> float:
    """Angle between A's surface normal at its contact point and B's, reversed, degrees.

    0° when the two surfaces face each other squarely (palms flat against each
    other); reported, not judged (docs/method.md §6, the measures).  Normals from
    :func:`surface_normal`.
    """
    na = surface_normal(a.vertices, a.faces, point_a, radius)
    nb = surface_normal(b.vertices, b.faces, point_b, radius)
    return float(np.degrees(np.arccos(np.clip(-na @ nb, -1.0, 1.0))))


def penetration(a: Frame, b: Frame, cache: QueryCache | None = None) -> tuple[float, float]:
    """How deep and how much two meshes pass into each other.

    Returns
    -------
    depth : float
        Deepest vertex of either mesh inside the other, metres (0 when apart).
    fraction : float
        Share of both meshes' vertices inside the other.

    Only vertices in the other mesh's bounding box are tested (the rest cannot be
    inside); inside is libigl's fast winding number over the whole other mesh, the
    depth the exact distance to it (:class:`~mhvlib.queries.MeshQuery`; ``cache``
    keeps both per frame).
    """
    cache = cache or QueryCache()
    depth, inside = 0.0, 0
    for p, q in ((a, b), (b, a)):
        query = cache(q)
        ins = query.vertices_inside(p)
        if ins.any():
            d, _, _ = query.squared_distance(p.vertices[ins])
            depth = max(depth, float(np.sqrt(d.max())))
            inside += int(ins.sum())
    return depth, inside / float(a.n_vertices + b.n_vertices)


def penetrating_fraction(a: Frame, b: Frame, cache: QueryCache | None = None) -> float:
    """Share of both meshes' vertices inside the other (:func:`penetration`)."""
    return penetration(a, b, cache=cache)[1]


def video_foot_skate(video: Video3D, floor: float | None = None) -> FootSkate:
    """:func:`foot_skate` of a video's feet (:func:`foot_joints`)."""
    feet = foot_joints(video.skeleton)
    return foot_skate(video.joint_positions()[:, feet], floor)

