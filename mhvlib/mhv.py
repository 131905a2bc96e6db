"""The Motion History Volume of one motion segment (docs/method.md §3, figures 5-7).

An :class:`MHV` holds, for the frames of one segment,

* the **axis**: the least-squares line through the interest point
  trajectory, oriented from the first frame to the last (docs/method.md §3
  Decision); ``origin`` is the projection of the first interest point on it,
  ``length`` the axis extent from the first to the last disc;
* the **discs**: per frame, the axis parameter ``t`` of ``p_int`` (and
  ``t / length`` in ``[0, 1]``), and the interest volume projected onto the
  plane perpendicular to the axis, in a fixed in-plane basis ``(u, v)``;
  disc spacing is the recorded kinematics (dense = slow);
* the interest-volume vertices of every frame, from which the **envelope**
  (:func:`envelope`), its **faces** ``+``, ``−``, ``0`` (:func:`face_labels`)
  and the per-disc **contact points** (:func:`contact_points`) are computed.

The three operations of docs/method.md §3 are :meth:`MHV.transformed` (rigid),
:meth:`MHV.scaled` (along the axis, keeping the ratios of disc spacing) and
:meth:`MHV.split` (at a disc).
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial import cKDTree

from mhvlib._arrays import bounds
from mhvlib._checks import float_array, frozen
from mhvlib._kernels import in_box
from mhvlib.errors import GeometryError, ParameterError, VideoError
from mhvlib.interest import Interest
from mhvlib.meshing import Grid, contour, surface_samples
from mhvlib.segmentation import Segment, line_fit
from mhvlib.skeleton import Skeleton
from mhvlib.video import Video3D

__all__ = [
    "MHV",
    "MINUS_SIGN",
    "ContactPoints",
    "Envelope",
    "Face",
    "build_mhv",
    "build_mhvs",
    "contact_points",
    "disc_outline",
    "envelope",
    "envelope_near",
    "face_labels",
    "still_axis",
    "towards",
]

MINUS_SIGN = "\u2212"


class Face(enum.Enum):
    """A face of an MHV envelope (docs/method.md §3, figure 7).

    ``+`` the leading face (where the envelope meets the disc at the axis end),
    ``−`` the trailing face (the disc at the axis start), ``0`` the side faces
    parallel to the axis.
    """

    PLUS = "+"
    MINUS = MINUS_SIGN
    ZERO = "0"

    @classmethod
    def parse(cls, text: str | Face) -> Face:
        """``"+"``, ``"−"`` (or ASCII ``"-"``) or ``"0"``."""
        if isinstance(text, Face):
            return text
        t = str(text).strip().replace("-", MINUS_SIGN)
        for f in cls:
            if f.value == t:
                return f
        raise ParameterError(f"unknown face {text!r}; a face is '+', '-' (or '−') or '0'")

    def __str__(self) -> str:
        return self.value


MIN_AXIS_LENGTH = 1e-3
"""Metres; a segment whose interest point moves less has no defined axis."""


def _in_plane_basis(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ref = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(ref, d)
    u /= np.linalg.norm(u)
    return u, np.cross(d, u)


@dataclass(frozen=True, eq=False)
class MHV:
    """Motion History Volume of one segment.

    Attributes
    ----------
    origin : (3,) float64
        Axis point of the first disc.
    direction : (3,) float64
        Unit axis direction, first frame to last.
    u, v : (3,) float64
        Orthonormal basis of the disc plane (``u x v = direction``).
    params : (N,) float64
        Axis parameter of each disc (``p_int`` projected), metres from ``origin``.
    interest_points : (N, 3) float64
        ``p_int`` of each frame.
    volumes : tuple of (n_k, 3) float64
        Interest-volume vertices of each frame, world coordinates.
    volume_faces : tuple of (m_k, 3) int64
        Triangles of each frame's interest volume (faces whose three vertices
        are in the volume), indexing ``volumes[k]``.
    frames : (N,) int64
        The video frame of each disc.
    palm : (N, 3) float64 or None
        World palm normal per disc, when the interest has one.
    body_centre : (3,) float64 or None
        Mean world position of the skeleton's root over the segment (where
        the performer stands; used to tell which way the partner is).
    volume_bones : tuple of (n_k,) int64
        Dominant bone of every interest-volume vertex (empty when unknown).
    palm_bone : int or None
        Index of the bone that carries the palm (with a palm normal: the ``"palm"`` lateral).
    hand_bones : tuple of int
        The interest's palm bone and the bones it carries (the fingers): where a ``0``
        (side) face's contact points are sought when the interest names its palm bone
        (empty: the whole volume).
    """

    origin: np.ndarray
    direction: np.ndarray
    u: np.ndarray
    v: np.ndarray
    params: np.ndarray
    interest_points: np.ndarray
    volumes: tuple[np.ndarray, ...]
    volume_faces: tuple[np.ndarray, ...]
    frames: np.ndarray
    palm: np.ndarray | None = None
    body_centre: np.ndarray | None = None
    volume_bones: tuple[np.ndarray, ...] = ()
    palm_bone: int | None = None
    hand_bones: tuple[int, ...] = ()
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_discs(self) -> int:
        return len(self.params)

    @property
    def length(self) -> float:
        """Axis length between the first and the last disc, metres."""
        return float(self.params[-1] - self.params[0])

    @property
    def still(self) -> bool:
        """The part stays where it is: less than :data:`MIN_AXIS_LENGTH` from first to last
        disc (its axis is the part's own direction, :func:`still_axis`)."""
        return self.length < MIN_AXIS_LENGTH

    @property
    def normalized_params(self) -> np.ndarray:
        """Disc positions along the axis normalised to ``[0, 1]``, ``(N,)``; evenly spaced in
        time for a :attr:`still` part (its motion along the axis is noise)."""
        if self.still:
            return np.linspace(0.0, 1.0, self.n_discs)
        return (self.params - self.params[0]) / self.length

    @property
    def spacing(self) -> np.ndarray:
        """Distance between consecutive discs along the axis, ``(N - 1,)``."""
        return np.diff(self.params)

    def axis_point(self, t: np.ndarray | float) -> np.ndarray:
        """World point(s) at axis parameter(s) ``t``: ``(..., 3)``."""
        t = np.asarray(t, dtype=np.float64)
        return self.origin + t[..., None] * self.direction

    @property
    def end(self) -> np.ndarray:
        """Axis point of the last disc, ``(3,)``."""
        return self.axis_point(self.params[-1])

    def discs(self) -> tuple[np.ndarray, ...]:
        """Each frame's interest volume projected on the disc plane, ``(n_k, 2)`` in ``(u, v)``."""
        return tuple(np.stack([(V - self.origin) @ self.u, (V - self.origin) @ self.v], 1)
                     for V in self.volumes)

    # ----------------------------------------------------------------- operations
    def transformed(self, T: np.ndarray) -> MHV:
        """The MHV moved by a rigid transform ``T (4, 4)`` (operation 1)."""
        T = float_array(T, (4, 4), "T")
        R, t = T[:3, :3], T[:3, 3]
        return replace(
            self, origin=R @ self.origin + t, direction=R @ self.direction, u=R @ self.u,
            v=R @ self.v, interest_points=self.interest_points @ R.T + t,
            volumes=tuple(V @ R.T + t for V in self.volumes),
            palm=None if self.palm is None else self.palm @ R.T,
            body_centre=None if self.body_centre is None else R @ self.body_centre + t,
            _cache={})

    def scaled(self, factor: float) -> MHV:
        """Scale along the axis about the first disc (operation 2).

        Every disc keeps its shape and moves along the axis so that its
        parameter becomes ``t_0 + factor * (t - t_0)``: the ratios of the disc
        spacing, the recorded kinematics, are kept exactly.
        """
        if not np.isfinite(factor) or factor <= 0:
            raise ParameterError(f"scale factor must be positive, got {factor!r}")
        t0 = self.params[0]
        new = t0 + factor * (self.params - t0)
        shift = (new - self.params)[:, None] * self.direction
        return replace(self, params=new, interest_points=self.interest_points + shift,
                       volumes=tuple(V + s for V, s in zip(self.volumes, shift)), _cache={})

    def split(self, disc: int) -> tuple[MHV, MHV]:
        """Split at disc ``disc`` into two MHVs on one axis sharing that disc (operation 3)."""
        k = int(disc)
        if not 0 < k < self.n_discs - 1:
            raise ParameterError(f"split disc must be in [1, {self.n_discs - 2}], got {disc}")
        return self.subset(range(0, k + 1)), self.subset(range(k, self.n_discs))

    def subset(self, discs: Sequence[int]) -> MHV:
        """The MHV of some discs, on the same axis (the origin moves to the first kept disc)."""
        idx = np.asarray(list(discs), dtype=np.int64)
        if len(idx) < 2:
            raise ParameterError("an MHV needs at least two discs")
        t0 = self.params[idx[0]]
        return replace(
            self, origin=self.axis_point(t0), params=self.params[idx] - t0,
            interest_points=self.interest_points[idx],
            volumes=tuple(self.volumes[i] for i in idx),
            volume_faces=tuple(self.volume_faces[i] for i in idx), frames=self.frames[idx],
            palm=None if self.palm is None else self.palm[idx],
            volume_bones=tuple(self.volume_bones[i] for i in idx) if self.volume_bones else (),
            _cache={})


def build_mhv(video: Video3D, interest: Interest, segment: Segment | None = None) -> MHV:
    """The MHV of one segment of a video.

    Parameters
    ----------
    video : Video3D
    interest : Interest
    segment : Segment, optional
        default: the whole video.

    A segment in which the interest point travels less than :data:`MIN_AXIS_LENGTH`
    along its line (a part that stays where it is: a shoulder being touched) has the
    part's own direction as axis (:func:`still_axis`): its ``+`` face is the part's
    far end, ``−`` its root side, ``0`` its sides; its discs are spaced evenly in time
    (:attr:`MHV.normalized_params`).

    Raises
    ------
    VideoError
        The segment is outside the video.
    GeometryError
        The interest volume is empty in a frame.
    """
    seg = Segment(0, len(video) - 1) if segment is None else segment
    if seg.stop >= len(video):
        raise VideoError(f"segment {seg.start}..{seg.stop} exceeds the {len(video)} frames "
                         f"of {video.name!r}")
    sk = video.skeleton
    frames = slice(seg.start, seg.stop + 1)
    T = sk.fk(video.root_translations[frames], video.rotations[frames])  # this segment only
    P = T[:, interest.point_index(sk), :3, 3]
    c, d, _ = line_fit(P)
    t = (P - c) @ d
    if t[-1] - t[0] < MIN_AXIS_LENGTH:  # a part that stays (a shoulder being touched)
        d = still_axis(sk, interest, T)
        c = P.mean(axis=0)
        t = (P - c) @ d
    u, v = _in_plane_basis(d)
    volumes, faces, bones = [], [], []
    for i in seg.frames:
        f = video.frames[i]
        mask = interest.vertex_mask(f, sk, i)
        V, F = f.submesh(mask)
        volumes.append(frozen(np.array(V)))
        faces.append(frozen(F))
        bones.append(frozen(f.bone_labels()[mask]))
    palm = palm_bone = None
    hand: tuple[int, ...] = ()
    if interest.palm_bone is not None:
        h = sk.index(interest.palm_bone)
        hand = (h, *(int(j) for j in sk.descendants(h)))
        if interest.palm_normal is not None:
            palm, palm_bone = frozen(interest.palm_direction(sk, T)), h
    origin = c + t[0] * d
    centre = frozen(T[:, 0, :3, 3].mean(axis=0))
    return MHV(frozen(origin), frozen(d), frozen(u), frozen(v), frozen(t - t[0]), frozen(P),
               tuple(volumes), tuple(faces), frozen(np.arange(seg.start, seg.stop + 1)), palm,
               centre, tuple(bones), palm_bone, hand)


def still_axis(skeleton: Skeleton, interest: Interest, transforms: np.ndarray) -> np.ndarray:
    """The axis of a part that does not move: from where it starts to its interest point.

    The mean over the frames of ``p_int − x_root``, ``x_root`` the first interest
    bone's joint (the shoulder's clavicle joint to the shoulder joint: outwards; a
    hand's elbow to its fingertip); when the interest point is that joint, from its
    parent (the chest: up the spine; a shoulder without clavicle: from the chest out to
    the shoulder joint), or for a root, to the mean of its children.  Unit ``(3,)``.

    Parameters
    ----------
    skeleton : Skeleton
    interest : Interest
    transforms : (F, J, 4, 4) float
        World transforms of the segment's frames.
    """
    root = int(interest.bone_indices(skeleton)[0])
    tip = interest.point_index(skeleton)
    X = transforms[:, :, :3, 3]
    d = (X[:, tip] - X[:, root]).mean(axis=0)
    parent = int(skeleton.parents[root])
    if np.linalg.norm(d) < 1e-3 and parent >= 0:
        d = (X[:, tip] - X[:, parent]).mean(axis=0)
    kids = skeleton.children(root)
    if np.linalg.norm(d) < 1e-3 and len(kids):
        d = (X[:, kids].mean(axis=1) - X[:, root]).mean(axis=0)
    n = float(np.linalg.norm(d))
    if n < 1e-3:
        raise GeometryError(f"the interest {interest.bones} neither moves nor has a bone "
                            "direction (its point, parent and children coincide): no MHV axis; "
                            "give it a bone of some length")
    return d / n


def build_mhvs(video: Video3D, interest: Interest, segments: Sequence[Segment]
               ) -> tuple[MHV, ...]:
    """One MHV per segment."""
    return tuple(build_mhv(video, interest, s) for s in segments)


# --------------------------------------------------------------------------- outline
def disc_outline(points2d: np.ndarray) -> np.ndarray:
    """Convex outline of one disc's projected points, ``(k, 2)`` counter-clockwise.

    The projection of a volume can be non-convex; its convex hull is the
    outline used for display and for support points (which only see the hull).
    """
    from scipy.spatial import ConvexHull, QhullError

    P = float_array(points2d, (None, 2), "points2d")
    try:
        hull = ConvexHull(P)
    except (QhullError, ValueError):
        return P[:0]
    return P[hull.vertices]


# --------------------------------------------------------------------------- contact points
@dataclass(frozen=True, eq=False)
class ContactPoints:
    """One contact point per disc on a chosen face (docs/method.md §3, figure 6).

    Attributes
    ----------
    face : Face
    points : (N, 3) float64
        World contact points ``v_c``.
    params : (N,) float64
        Axis parameter of each contact point, metres from the MHV origin.
    directions : (N, 3) float64
        The outward direction used per disc (axis for ``+``/``−``, the lateral
        direction in the disc plane for ``0``).
    """

    face: Face
    points: np.ndarray
    params: np.ndarray
    directions: np.ndarray


def _lateral(mhv: MHV, lateral: str | np.ndarray) -> np.ndarray:
    if isinstance(lateral, str):
        if lateral != "palm":
            raise ParameterError(
                f"lateral must be 'palm' or a (3,) / (N, 3) vector, got {lateral!r}")
        if mhv.palm is None:
            raise ParameterError("this MHV's interest has no palm normal; give a lateral vector")
        L = np.array(mhv.palm)
    else:
        L = np.asarray(lateral, dtype=np.float64)
        L = np.broadcast_to(L, (mhv.n_discs, 3)).copy()
    L = L - np.outer(L @ mhv.direction, mhv.direction)
    n = np.linalg.norm(L, axis=1)
    if np.any(n < 1e-9):
        k = int(np.argmin(n))
        raise ParameterError(f"the lateral direction is parallel to the MHV axis at disc {k}; "
                             "a 0 face needs a direction across the axis")
    return L / n[:, None]


def towards(mhv: MHV, other: MHV) -> np.ndarray:
    """Per-disc direction from this MHV's interest point to the partner's, ``(N, 3)``.

    The partner's interest point is taken at the same normalised time (its
    trajectory linearly interpolated), so ``contact_points(m, "0",
    lateral=towards(m, other))`` is the side of each disc that faces the
    partner: the named lateral direction "towards the partner".
    """
    s = np.linspace(0.0, 1.0, other.n_discs)
    t = np.linspace(0.0, 1.0, mhv.n_discs)
    partner = np.stack([np.interp(t, s, other.interest_points[:, d]) for d in range(3)], 1)
    d = partner - mhv.interest_points
    n = np.linalg.norm(d, axis=1, keepdims=True)
    if np.any(n < 1e-12):
        raise ParameterError("the two interest points coincide; give a lateral vector instead")
    return d / n


def contact_points(mhv: MHV, face: Face | str, lateral: str | np.ndarray | None = None,
                   band: float = 0.005, direction: np.ndarray | None = None) -> ContactPoints:
    """Representative contact point of every disc on face ``face``.

    ``+`` (``−``): the leading (trailing) extreme of the disc's interest
    volume along the axis; ``0``: the disc's support point in the lateral
    direction projected onto the disc plane.  The point is the centroid of
    the vertices within ``band`` metres of the extreme (weights falling
    linearly from 1 at the extreme to 0 at ``band``), pushed onto the extreme
    plane: stable when every frame has another mesh, and continuous under
    motion of the vertices.

    Parameters
    ----------
    mhv : MHV
    face : Face or str
    lateral : "palm" or (3,) or (N, 3) float, optional
        Required for the ``0`` face: ``"palm"`` (the palm normal) or vectors, e.g.
        towards the partner (:func:`towards`).  When the interest names its palm bone
        (``MHV.hand_bones``), a ``0`` face's point is sought on the hand's vertices (palm
        bone and fingers), so a forearm that juts out further in that direction is not
        mistaken for the hand (docs/method.md §3).
    band : float, default: 0.005
    direction : (3,) or (N, 3) float, optional
        The outward direction to take the support point in, used as given
        (not projected on the disc plane) instead of the face's own: the
        contact normal of a *pair* of faces (see
        :func:`mhvlib.editing.track.pair_normal`).  ``lateral`` still picks
        the palm bone's vertices for a ``0`` face with ``"palm"``.
    """
    face = Face.parse(face) if isinstance(face, str) else face
    if direction is not None:
        dirs = np.broadcast_to(np.asarray(direction, dtype=np.float64), (mhv.n_discs, 3)).copy()
        n = np.linalg.norm(dirs, axis=1)
        if not np.all(np.isfinite(dirs)) or np.any(n < 1e-9):
            raise ParameterError("direction must be finite and non-zero")
        dirs /= n[:, None]
    elif face is Face.ZERO:
        if lateral is None:
            raise ParameterError("a 0 contact face needs a lateral direction ('palm' or a vector)")
        dirs = _lateral(mhv, lateral)
    else:
        sign = 1.0 if face is Face.PLUS else -1.0
        dirs = np.tile(sign * mhv.direction, (mhv.n_discs, 1))
    volumes = mhv.volumes
    hand = mhv.hand_bones or (() if mhv.palm_bone is None else (mhv.palm_bone,))
    if face is Face.ZERO and hand and mhv.volume_bones:
        on = [np.isin(b, hand) for b in mhv.volume_bones]
        volumes = tuple(V[m] if m.any() else V for V, m in zip(mhv.volumes, on))
    pts = np.empty((mhv.n_discs, 3))
    for k, (V, e) in enumerate(zip(volumes, dirs)):
        h = V @ e
        top = h.max()
        w = np.clip(1.0 - (top - h) / band, 0.0, None)  # continuous in the vertices
        c = (w @ V) / w.sum()
        pts[k] = c + (top - c @ e) * e
    params = (pts - mhv.origin) @ mhv.direction
    return ContactPoints(face, frozen(pts), frozen(params),
                         frozen(dirs))


# --------------------------------------------------------------------------- envelope
@dataclass(frozen=True, eq=False)
class Envelope:
    """The closed surface that encloses all discs (docs/method.md §3).

    Attributes
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    labels : (n,) str array of "+", "−", "0"
        Face label per vertex (see :func:`face_labels`).
    """

    vertices: np.ndarray
    faces: np.ndarray
    labels: np.ndarray

    def face_points(self, face: Face | str) -> np.ndarray:
        """Envelope vertices of one face label, ``(k, 3)``."""
        face = Face.parse(face) if isinstance(face, str) else face
        return self.vertices[self.labels == face.value]


def envelope(mhv: MHV, spacing: float = 0.006, dilation: float | None = None,
             face_angle: float = 60.0) -> Envelope:
    """Mesh the swept interest volume as one watertight surface.

    The volume is the union over discs of each frame's interest volume: the
    level set ``min_k d_k(x) = dilation`` of the signed distances ``d_k`` to
    each frame's interest submesh (sign by the generalised winding number,
    which is robust for a submesh cut open at the elbow), meshed with
    ``igl.marching_cubes``.  This keeps the captured shape of every frame,
    copes with a different topology per frame, and works for any motion (not
    only rigid ones, unlike ``igl.swept_volume``).  The ``dilation`` (default
    one cell) makes every interest vertex lie strictly inside even where the
    volume is thinner than a cell (finger tips): the envelope is the swept
    volume grown by that much.

    Parameters
    ----------
    mhv : MHV
    spacing : float, default: 0.006
        Grid cell, metres.
    dilation : float, optional
        default: ``spacing``.
    face_angle : float, default: 60
        Degrees; see :func:`face_labels`.
    """

    key = ("envelope", float(spacing), dilation, float(face_angle))
    if key in mhv._cache:
        return mhv._cache[key]
    Vm, Fm = _envelope_mesh(mhv, spacing, dilation)
    env = Envelope(frozen(Vm), frozen(Fm), frozen(face_labels(mhv, Vm, Fm, face_angle)))
    mhv._cache[key] = env
    return env


def envelope_near(mhv: MHV, points: np.ndarray, radius: float, spacing: float = 0.006,
                  dilation: float | None = None, face_angle: float = 60.0) -> Envelope:
    """The part of the envelope within ``radius`` of ``points``, computed only there.

    The full :func:`envelope`'s vertices within ``radius`` of a point, with their labels
    and the faces between them, to rounding: the field is computed on the same grid
    points, only those within ``radius`` and two cells of a point, and it is the same
    there (every frame's narrow band reaches them from the same surface samples).  Not a closed
    surface.  When the whole envelope was made already, that is returned.

    Position editing needs only the envelope near the contact points
    (:func:`mhvlib.editing.position.face_point_set`): on the synthetic handshake's first
    segments this took 0.18 s instead of 0.29 s, on the high five's 0.02-0.03 s instead
    of 0.27-0.45 s.

    Parameters
    ----------
    mhv : MHV
    points : (k, 3) float
    radius : float
        Metres.
    spacing, dilation, face_angle
        As :func:`envelope`.
    """
    P = float_array(points, (None, 3), "points")
    if not len(P) or not radius >= 0:
        raise ParameterError("envelope_near needs at least one point and a radius >= 0")
    key = ("envelope near", P.tobytes(), float(radius), float(spacing), dilation,
           float(face_angle))
    if key in mhv._cache:
        return mhv._cache[key]
    full = mhv._cache.get(("envelope", float(spacing), dilation, float(face_angle)))
    if full is not None:  # already made whole: the part near the points is in it
        return full
    pad = radius + 2 * spacing  # a cell there: its corners' values, and its neighbours' normals
    Vm, Fm = _envelope_mesh(mhv, spacing, dilation, (P, pad))
    labels = face_labels(mhv, Vm, Fm, face_angle)  # the normals see the faces around
    keep = np.isfinite(cKDTree(P).query(Vm, distance_upper_bound=radius)[0])
    Fm = Fm[keep[Fm].all(axis=1)]
    index = np.cumsum(keep) - 1
    env = Envelope(frozen(Vm[keep]), frozen(index[Fm]), frozen(labels[keep]))
    mhv._cache[key] = env
    return env


_SAMPLE_STEP = 2.0
"""The narrow band's surface samples are at most this many cells apart
(:func:`mhvlib.meshing.surface_samples`)."""


def _band_reach(spacing: float, dilation: float | None) -> float:
    """The narrow band's radius in cells around the surface samples.

    Marching cubes reads the field only at the ends of the cell edges the level set
    ``d = δ`` crosses, and the field (a minimum of distances) changes by at most a cell
    along one, so those ends are within ``δ + spacing`` of a frame's surface, and so
    within ``_SAMPLE_STEP / √3`` cells more of a surface sample."""
    delta = spacing if dilation is None else float(dilation)
    return (delta + spacing) / spacing + _SAMPLE_STEP / np.sqrt(3.0)


def _envelope_mesh(mhv: MHV, spacing: float, dilation: float | None,
                   near: tuple[np.ndarray, float] | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Marching cubes of ``min_k d_k = dilation`` over the sweep's grid, or only over its
    points within ``pad`` of ``points`` for ``near = (points, pad)`` (the same grid points:
    the origin is a multiple of ``spacing``; the field elsewhere is left "outside").

    The frames are added one by one, each only where the field so far is at least
    ``δ - s`` (``s`` the spacing): marching cubes reads values only at the ends of cell
    edges the level set ``δ`` crosses, and the field (1-Lipschitz) is within ``s`` of
    ``δ`` there, so a point already below ``δ - s`` (inside an earlier frame, most of a
    frame's inside and a trailing part of its band when the hand moves slowly) is never
    read, and stays below ``δ`` whatever the later frames add: the mesh is the same to
    the bit, at fewer distance and winding-number queries.  Near points, the field is
    ``+far`` beyond ``pad`` and jumps there, so the points next to those keep every
    frame's value (``rim``)."""
    if not spacing > 0:
        raise ParameterError(f"spacing must be positive, got {spacing!r}")
    delta = spacing if dilation is None else float(dilation)
    allV = np.concatenate(mhv.volumes)
    margin = delta + 3 * spacing
    far = 4 * margin
    lo, hi = bounds(allV)
    lo, hi = lo - margin, hi + margin
    if near is not None:
        P, pad = near
        lo, hi = np.maximum(lo, P.min(axis=0) - pad), np.minimum(hi, P.max(axis=0) + pad)
    grid = Grid(lo, hi, spacing, far)
    rim = None
    if near is not None:  # the grid points near the points, once (the frames' blocks overlap)
        from scipy.ndimage import binary_erosion, generate_binary_structure

        close = np.isfinite(cKDTree(P).query(grid.points(), distance_upper_bound=pad)[0]
                            ).reshape(grid.S.shape)
        # the points next to one left outside: the field jumps to +far across that edge, so
        # marching cubes reads them whatever their value, and they keep every frame's
        rim = close & ~binary_erosion(close, generate_binary_structure(3, 1), border_value=1)
    reach = _band_reach(spacing, dilation)
    for V, F in zip(mhv.volumes, mhv.volume_faces):
        if len(F) == 0:
            continue
        vlo, vhi = bounds(V)
        if np.any(vlo - margin > hi) or np.any(vhi + margin < lo):
            continue
        sl, Q = grid.block(vlo - margin, vhi + margin)
        # a point the frames before put below δ - s stays below whatever this frame adds,
        # and marching cubes never reads it (docstring): its distance is not needed
        only = grid.S[sl].ravel() >= delta - spacing
        read = None
        if near is not None:
            read = rim[sl].ravel()
            only = (only | read) & close[sl].ravel()
        if not len(Q) or not only.any():
            continue
        d = _narrow_band_distance(Q, tuple(s.stop - s.start for s in sl),
                                  grid.origin + spacing * np.array([s.start for s in sl]),
                                  spacing, V, F, reach, far, only, delta, read)
        grid.combine(sl, d, np.minimum)
    Vm, Fm = contour(grid, level=delta, orient=near is None)
    if len(Fm) == 0 and near is None:
        raise GeometryError("the envelope is empty; is the interest volume smaller than a cell?")
    return Vm, Fm


def _narrow_band_distance(Q: np.ndarray, shape: tuple[int, ...], origin: np.ndarray,
                          spacing: float, V: np.ndarray, F: np.ndarray, reach: float,
                          far: float, only: np.ndarray | None = None,
                          level: float | None = None, read: np.ndarray | None = None
                          ) -> np.ndarray:
    """Signed distance to ``(V, F)`` near the surface, ``±far`` elsewhere, at grid points ``Q``
    (of them, only the ``only`` ones, ``(len(Q),) bool``: the others are ``+far``).

    With the ``level`` ``δ`` the envelope is contoured at, an inside point certainly
    farther than ``s - δ`` from the surface gets ``-far`` without its distance: it is below
    ``δ - s``, where marching cubes never reads the field (:func:`_envelope_mesh`), unless
    it is among the points ``read`` (``(len(Q),) bool``: next to a point left outside).

    Only the points within ``reach`` cells (Euclidean, :func:`_band_reach`) of a surface
    sample (:func:`mhvlib.meshing.surface_samples`, at most
    ``_SAMPLE_STEP`` cells apart: a coarse mesh's large triangles have no vertex near
    most of their points) need the exact (and costly) distance; for the rest the
    generalised winding number alone says inside (``-far``) or outside (``+far``).  The
    level set ``d = dilation`` is then the same as with exact distances everywhere
    (``tests/test_mhv.py``, on a box of 12 triangles), at a fraction of the cost
    (measured: 1.5 s -> 0.1 s for one 8k-triangle frame on a 276k-point block).  The
    band grew, before, from the vertices alone and a fixed number of cells: on the
    synthetic handshake at resolution 60 (edges up to 8.6 cells of 6 mm) it missed 3018
    of the grid points within two cells of a frame's surface, whose field was then
    ``±far`` and the envelope wrong there.

    The distances are exact (libigl's AABB, ``igl.point_mesh_squared_distance``)
    and the sign is one fast winding number over the points in the mesh's box
    (outside it nothing is wound around).  ``igl.signed_distance`` with the
    fast-winding-number sign, used before, returns *approximate* magnitudes
    (measured on a synthetic hand: up to 5.4 mm off for points within 6 mm of
    the surface, 0.9997 for 1 at a unit cube's face), which put envelope vertices
    up to 9.8 mm off the exact level set; this is exact and about 15 % faster.
    """
    import igl

    from mhvlib._kernels import ball_nearest

    # the band of every sample, also of those outside the block (a block cut by a box: the
    # points near its edge are in the band as they are in the whole grid)
    samples = surface_samples(V, F, _SAMPLE_STEP * spacing)
    d2 = ball_nearest(np.ascontiguousarray((samples - origin) / spacing), float(reach),
                      np.asarray(shape, dtype=np.int64)).ravel()
    band = d2 <= reach * reach
    box = in_box(Q, *bounds(V))
    if only is not None:
        box &= only
        band &= only
    inside = np.zeros(len(Q), dtype=bool)
    if box.any():
        inside[box] = igl.fast_winding_number(V, F, Q[box]) > 0.5
    d = np.where(inside, -far, far)
    # an inside point farther than s - δ from the surface is below δ - s, never read by
    # marching cubes (_envelope_mesh): -far is as good as its distance.  The nearest sample
    # is within step/√3 of the nearest surface point, so its distance bounds the point's
    # from below (in cells: sqrt(d2) - step/√3)
    if level is not None:
        deep = np.sqrt(d2) - _SAMPLE_STEP / np.sqrt(3.0) > 1.0 - level / spacing + 1e-9
        if read is not None:
            deep &= ~read
        band &= ~(inside & deep)
    if band.any():
        u = np.sqrt(igl.point_mesh_squared_distance(Q[band], V, F)[0])
        d[band] = np.clip(np.where(inside[band], -u, u), -far, far)
    return d


def face_labels(mhv: MHV, vertices: np.ndarray, faces: np.ndarray, face_angle: float = 60.0
                ) -> np.ndarray:
    """Label envelope vertices ``+``, ``−`` or ``0`` (docs/method.md §3, figure 7).

    A vertex whose outward normal is within ``face_angle`` degrees of the axis
    direction and which lies in the front half of the axis is on the ``+``
    face (where the envelope touches the last disc); within ``face_angle`` of
    the opposite direction and in the back half, the ``−`` face (the first
    disc); every other vertex is on a ``0`` face (parallel to the axis).

    Returns
    -------
    labels : (n,) array of str
    """
    import igl

    N = igl.per_vertex_normals(vertices, faces)
    c = N @ mhv.direction
    t = (vertices - mhv.origin) @ mhv.direction
    mid = 0.5 * (mhv.params[0] + mhv.params[-1])
    cos = np.cos(np.deg2rad(face_angle))
    labels = np.full(len(vertices), Face.ZERO.value, dtype=object)
    labels[(c >= cos) & (t >= mid)] = Face.PLUS.value
    labels[(c <= -cos) & (t <= mid)] = Face.MINUS.value
    return labels.astype(str)
