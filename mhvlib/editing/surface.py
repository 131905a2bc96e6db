"""Surface generation: a captured mesh for every new pose (docs/method.md §5.4, figure 12).

For each new pose the original frame of the segment whose interest point is
nearest is deformed to the pose by linear blend skinning, which keeps that
frame's captured detail.  The edge-length distortion between the source mesh
and the deformed one is measured; a source over the threshold is rejected
for the next nearest.

**Decisions**:

* "Nearest interest point" is measured in the frame of the joint that carries
  ``l_main`` (the chest for an arm), not in the world: after position and
  posture editing the whole body has moved, and what tells which captured
  frame looks most like the new pose is the arm's configuration.
* The distortion is the paper's sum of edge-length changes over the region
  the edit deforms (vertices skinned by the ``l_main`` chain and the joints
  it carries), divided by that region's total edge length: a ratio that
  does not grow with the mesh resolution (``0.02`` = edges changed by 2 % of
  their length on average).  The paper's plain sum is reported too.
* When every source frame of the segment is over the threshold, the take's
  frames next to the segment (``extra``, beyond the paper) are tried, nearest
  first: a short segment (a shake's piece of four frames) has few poses of its
  own, and its neighbours were captured moments away.  When those fail too,
  the least distorted frame is used and flagged
  (:attr:`SurfaceFrame.over_threshold`): the limit of docs/method.md §8
  ("surface never observed").  Without over-threshold frames nothing changes.
* Fused bridges (:mod:`mhvlib.bridges`, beyond the paper): faces joining the
  deformed region to a part of the body far from it in the skeleton's tree (a
  hand captured against the hip) are not skin; they are left out of the
  distortion, and cut (the openings closed) when skinning stretches them past
  the threshold.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib._arrays import row_sums
from mhvlib._kernels import faces_touching
from mhvlib.bridges import bridge_faces, cut_bridges, tree_hops
from mhvlib.errors import ParameterError
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.skinning import edge_lengths, edges, length_distortion, relative_transforms, skin
from mhvlib.transforms import T_apply_inverse
from mhvlib.video import Frame

__all__ = ["SurfaceFrame", "SurfaceSources", "region_joints"]

DEFAULT_THRESHOLD = 0.02
"""Default distortion threshold (mean relative edge-length change in the deformed region)."""


def region_joints(skeleton: Skeleton, main: np.ndarray) -> np.ndarray:
    """The ``l_main`` joints and every joint they carry, ``(k,) int64``."""
    root = int(np.min(main))
    return np.concatenate([[root], skeleton.descendants(root)]).astype(np.int64)


def _local_interest(skeleton: Skeleton, pose: Pose, point: int, carrier: int) -> np.ndarray:
    G = skeleton.fk_pose(pose)
    return T_apply_inverse(G[carrier], G[point, :3, 3])


@dataclass(frozen=True, eq=False)
class _SourceEdges:
    """What a source frame's distortion is measured on: the deformed region's skin edges
    ``(E, 2)`` and their lengths, and apart, its fused bridges (:mod:`mhvlib.bridges`):
    their faces ``(b,)`` and the edges ``(E_b, 2)`` only they have, with lengths."""

    skin: np.ndarray
    skin_lengths: np.ndarray
    bridge_faces: np.ndarray
    bridge_edges: np.ndarray
    bridge_lengths: np.ndarray


@dataclass(frozen=True, eq=False)
class SurfaceFrame:
    """One generated mesh: the frame, its source and the distortion measured.

    ``source`` and ``rejected`` index :attr:`SurfaceSources.sources`;
    ``source_frame`` and ``rejected_frames`` are the video frames they are, when the
    sources know them (``video_frames``).  ``distortion`` is measured on the skin: the
    source's fused bridges (:mod:`mhvlib.bridges`) are measured apart, as
    ``bridge_stretch`` (the same ratio over their edges), and when that is over the
    threshold their ``cut_faces`` faces were cut and the openings closed.
    """

    frame: Frame
    source: int
    distortion: float
    distortion_sum: float
    rejected: tuple[int, ...]
    over_threshold: bool
    point: np.ndarray | None
    source_frame: int | None = None
    rejected_frames: tuple[int, ...] | None = None
    bridge_stretch: float = 0.0
    cut_faces: int = 0


class SurfaceSources:
    """The captured frames of one segment, ready to be deformed to new poses.

    Caches per source frame what does not depend on the new pose (its
    interest point in the carrier frame, the edges of the deformed region and
    their lengths), so deforming many poses, or the same poses again after a
    widget change, costs only the skinning.

    Parameters
    ----------
    skeleton : Skeleton
    sources : sequence of Frame
        The segment's original frames (in the edited placement).
    point : int
        The interest point joint.
    main : (k,) int
        ``l_main``.
    threshold : float, default: 0.02
    points : (N_c, 3) float, optional
        One world point per source frame (e.g. its contact point) carried
        along by the skinning with the weights of its nearest vertex.
    extra : sequence of Frame, optional
        Frames of the take next to the segment, tried only when every segment frame is
        over the threshold; their indices follow the segment's.
    extra_points : (len(extra), 3) float, optional
        Their points, as ``points``.
    extra_discs : sequence of int, optional
        Per extra frame, the segment disc it stands for (the end it is next to).
    extra_attachments : sequence of (int, (3,) float), optional
        Per extra frame, the bone and the bone-frame point of its own contact point (for
        IK aimed from it).
    video_frames : sequence of int, optional
        The video frame of every source, own then extra.
    shared : dict, optional
        A cache of region edges kept across source sets (a part's, over edits), keyed by
        the sources' topology.
    """

    def __init__(self, skeleton: Skeleton, sources: Sequence[Frame], point: int,
                 main: np.ndarray, threshold: float = DEFAULT_THRESHOLD,
                 points: np.ndarray | None = None, extra: Sequence[Frame] = (),
                 extra_points: np.ndarray | None = None,
                 extra_discs: Sequence[int] = (),
                 video_frames: Sequence[int] | None = None,
                 extra_attachments: Sequence[tuple[int, np.ndarray]] = (),
                 shared: dict | None = None) -> None:
        if not np.isfinite(threshold) or threshold <= 0:
            raise ParameterError(f"the distortion threshold must be positive, got {threshold!r}")
        if not sources:
            raise ParameterError("surface generation needs at least one source frame")
        if len(extra_discs) != len(extra) or len(extra_attachments) not in (0, len(extra)):
            raise ParameterError("give one segment disc (and attachment) per extra source frame")
        self._attachments = tuple(extra_attachments)
        self.skeleton = skeleton
        self.n_own = len(sources)
        self.sources = tuple(sources) + tuple(extra)
        self._discs = tuple(range(self.n_own)) + tuple(int(d) for d in extra_discs)
        if video_frames is not None and len(video_frames) != len(self.sources):
            raise ParameterError(f"{len(video_frames)} video frames for {len(self.sources)} "
                                 "sources")
        self.video_frames = None if video_frames is None else tuple(int(f) for f in video_frames)
        self.point = int(point)
        self.threshold = float(threshold)
        main = np.asarray(main, dtype=np.int64)
        self.carrier = max(int(skeleton.parents[int(np.min(main))]), 0)
        self.region = region_joints(skeleton, main)
        self.local = np.array([_local_interest(skeleton, f.pose, self.point, self.carrier)
                               for f in self.sources])
        if points is None:
            self.points = None
        else:
            more = np.zeros((0, 3)) if not len(extra) else np.asarray(extra_points, float)
            self.points = np.concatenate([np.asarray(points, dtype=np.float64), more])
        self._edges: dict[int, _SourceEdges] = {}
        self._shared = shared
        self._region_key = tuple(int(j) for j in self.region)
        self._hops: np.ndarray | None = None
        self._point_weights: dict[int, np.ndarray] = {}

    def disc_of(self, i: int) -> int:
        """The segment disc source ``i`` stands for (itself, if its own)."""
        return self._discs[int(i)]

    def attachment(self, i: int) -> tuple[int, np.ndarray] | None:
        """Bone and bone-frame contact point of an extra source (None for the segment's own:
        the contact track has them)."""
        i = int(i)
        if i < self.n_own or not self._attachments:
            return None
        return self._attachments[i - self.n_own]

    def order(self, pose: Pose) -> np.ndarray:
        """Source indices, nearest interest point (in the carrier frame) first: the
        segment's own frames, then the extra ones."""
        q = _local_interest(self.skeleton, pose, self.point, self.carrier)
        d = np.linalg.norm(self.local - q, axis=1)
        own = np.argsort(d[:self.n_own], kind="stable")
        more = self.n_own + np.argsort(d[self.n_own:], kind="stable")
        return np.concatenate([own, more]).astype(np.int64)

    def _region_edges(self, i: int) -> _SourceEdges:
        """Source ``i``'s skin edges in the region, its bridges, and their lengths (cached;
        across sources of one topology too, through ``shared``: a source moved rigidly by
        another position edit shares its frame's faces and weights, :meth:`Frame.moved`,
        and has the same edges and lengths)."""
        if i not in self._edges and self._shared is not None:
            f = self.sources[i]
            hit = self._shared.get((id(f.faces), id(f.weights), self._region_key))
            if hit is not None and hit[0] is f.faces and hit[1] is f.weights:
                self._edges[i] = hit[2]
        if i not in self._edges:
            f = self.sources[i]
            moving = f.weight_on(self.region) > 1e-9
            if self._hops is None:  # the skeleton's, once for every source
                self._hops = tree_hops(self.skeleton)
            bridge = bridge_faces(f.faces, f.weights, self.skeleton, self.region,
                                  tree=self._hops)
            skin_faces = np.ones(len(f.faces), dtype=bool)
            skin_faces[bridge] = False
            e = edges(f.faces[skin_faces & faces_touching(f.faces, moving)])  # the region's skin
            e = e[moving[e[:, 0]] | moving[e[:, 1]]]
            eb = edges(f.faces[bridge]) if len(bridge) else np.zeros((0, 2), np.int64)
            if len(eb):  # a bridge's edges that are not also the skin's
                n = f.n_vertices
                eb = eb[~np.isin(eb[:, 0] * n + eb[:, 1], e[:, 0] * n + e[:, 1])]
            V = f.vertices  # read once (a lazy frame makes them)
            self._edges[i] = _SourceEdges(e, edge_lengths(V, e), bridge, eb,
                                          edge_lengths(V, eb))
            if self._shared is not None:  # kept with its arrays, so their ids stay theirs
                self._shared[(id(f.faces), id(f.weights), self._region_key)] = (
                    f.faces, f.weights, self._edges[i])
        return self._edges[i]

    def carried_point(self, i: int, pose: Pose) -> np.ndarray | None:
        """Source ``i``'s point deformed to ``pose``, ``(3,)`` (None without points)."""
        if self.points is None:
            return None
        f = self.sources[i]
        self._note_point(i, None)
        M = relative_transforms(self.skeleton, f.pose, pose)
        return skin(self.points[i][None], self._point_weights[i], M)[0]

    def _note_point(self, i: int, vertices: np.ndarray | None) -> None:
        """Keep the weights of source ``i``'s vertex nearest its point (once; ``vertices``:
        the source's, when the caller has them, which a lazy frame would make again)."""
        if self.points is not None and i not in self._point_weights:
            f = self.sources[i]
            V = f.vertices if vertices is None else vertices
            nearest = int(np.argmin(row_sums((V - self.points[i]) ** 2)))
            self._point_weights[i] = f.weights[nearest:nearest + 1]

    def deform(self, pose: Pose, first: int | None = None, only: bool = False) -> SurfaceFrame:
        """The mesh for ``pose`` from the nearest acceptable source (``first`` tried first).

        ``only``: from ``first`` alone, over the threshold or not (flagged): a performer
        whose frames carry earlier contacts keeps each frame's own mesh, which another
        source, skinned to the pose, would change everywhere (§5.7)."""
        order = [int(i) for i in self.order(pose)]
        if first is not None:
            order.remove(int(first))
            order.insert(0, int(first))
            if only:
                order = order[:1]
        tried: list[tuple[float, float, int, np.ndarray, np.ndarray]] = []
        M: dict[int, np.ndarray] = {}
        for i in order:
            f = self.sources[i]
            M[i] = relative_transforms(self.skeleton, f.pose, pose)
            Vs = f.vertices  # read once: a lazy source makes them on every read
            V = skin(Vs, f.weights, M[i])
            skin_edges = self._region_edges(i)
            rel, total = length_distortion(skin_edges.skin_lengths,
                                           edge_lengths(V, skin_edges.skin))
            tried.append((rel, total, i, V, Vs))
            if rel <= self.threshold:
                break
        ok = tried[-1][0] <= self.threshold
        rel, total, i, V, Vs = tried[-1] if ok else min(tried, key=lambda t: t[0])
        self._note_point(i, Vs)
        rejected = tuple(t[2] for t in tried if t[2] != i)
        del tried, Vs  # the sources' vertices are not kept
        f = self.sources[i]
        F, W = f.faces, f.weights
        src = self._region_edges(i)
        stretch = (length_distortion(src.bridge_lengths, edge_lengths(V, src.bridge_edges))[0]
                   if len(src.bridge_edges) else 0.0)
        cut = 0
        if stretch > self.threshold:  # the fused parts came apart: no web between them
            V, F, W = cut_bridges(V, F, W, src.bridge_faces)
            cut = len(src.bridge_faces)
        vf = self.video_frames
        if F is not f.faces:
            made = Frame(V, F, W, pose)
        else:  # a lazy source's frame stays lazy (the same skinning, made when read)
            made = f.skinned(M[i], pose) if f.lazy else f.moved(V, pose)
        return SurfaceFrame(made, i, rel, total, rejected, not ok,
                            self.carried_point(i, pose), None if vf is None else vf[i],
                            None if vf is None else tuple(vf[r] for r in rejected),
                            stretch, cut)
