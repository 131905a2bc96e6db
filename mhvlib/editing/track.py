"""Contact points tied to the skeleton: ``v_c(l)`` of docs/method.md §5.2.

Posture and motion editing need the contact point of a disc as a function of
the pose.  A :class:`ContactTrack` gives it for every disc of one performer's
segment: the point found on the MHV's contact face (:func:`mhvlib.mhv.contact_points`)
is attached to the bone that carries the nearest interest-volume vertex, in
that bone's frame, so ``v_c(l) = G_b(l) q`` moves with the skeleton exactly as
the mesh near it does.  The track also holds the contact points' positions
along the axis normalised to ``[0, 1]`` (docs/method.md §5.3).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib._checks import frozen
from mhvlib.contact import Face
from mhvlib.errors import GeometryError, ParameterError
from mhvlib.mhv import MHV, contact_points
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.transforms import T_apply_inverse

__all__ = ["FACING_ELIGIBLE_DEG", "FACING_TURN_DEG", "ContactTrack", "attached_normal",
           "attached_point", "closing_shares", "contact_track", "facing_directions",
           "facing_mismatch", "meeting_points", "pair_normal", "reattach"]


@dataclass(frozen=True, eq=False)
class ContactTrack:
    """One performer's contact points over one segment.

    Attributes
    ----------
    face : Face
    points : (N, 3) float64
        Contact point of each disc, world.
    s : (N,) float64
        Normalised disc positions (the MHV's ``p_int`` along the axis, ``0``
        at the first disc and ``1`` at the last, made non-decreasing).
    bones : (N,) int64
        The bone the contact point is attached to (one bone, see
        :func:`contact_track`).
    local : (N, 3) float64
        The point in its bone's frame (one point, repeated per disc).
    frames : (N,) int64
        Video frame of each disc.
    directions : (N, 3) float64
        Outward direction of the face at each disc (see :class:`~mhvlib.mhv.ContactPoints`).
    normals : (N, 3) float64 or None
        The surface's outward unit normal at each disc's contact point, in the bone's
        frame (:func:`mhvlib.physical.surface_normal` of that frame's interest volume):
        what facing contact turns towards the partner's (docs/method.md §5.6).
    """

    face: Face
    points: np.ndarray
    s: np.ndarray
    bones: np.ndarray
    local: np.ndarray
    frames: np.ndarray
    directions: np.ndarray
    normals: np.ndarray | None = None

    @property
    def n_discs(self) -> int:
        return len(self.s)

    def curve(self, s: np.ndarray) -> np.ndarray:
        """The contact-point curve at normalised positions ``s (k,)``: ``(k, 3)``.

        Piecewise linear through :attr:`points` over :attr:`s` (the recorded
        path, not just its straight axis).
        """
        s = np.asarray(s, dtype=np.float64)
        return np.stack([np.interp(s, self.s, self.points[:, d]) for d in range(3)], axis=-1)

    def normal_at(self, disc: int) -> np.ndarray | None:
        """The bone-frame surface normal at ``disc``'s contact point, ``(3,)``, or None where
        the track has none (no :attr:`normals`, or a frame without surface there)."""
        if self.normals is None or not np.all(np.isfinite(self.normals[disc])):
            return None
        return self.normals[disc]

    def nearest_disc(self, s: float) -> int:
        """The disc whose normalised position is nearest ``s``."""
        return int(np.argmin(np.abs(self.s - float(s))))


def attached_point(skeleton: Skeleton, pose: Pose, bone: int, local: np.ndarray) -> np.ndarray:
    """World position ``G_bone(pose) @ local`` of a point fixed to a bone, ``(3,)``."""
    G = skeleton.fk_pose(pose)[int(bone)]
    return G[:3, :3] @ np.asarray(local, dtype=np.float64) + G[:3, 3]


def attached_normal(skeleton: Skeleton, pose: Pose, track: ContactTrack, disc: int
                    ) -> np.ndarray | None:
    """World direction of the track's surface normal at ``disc`` in ``pose``, ``(3,)``;
    None when the track has none there (:attr:`ContactTrack.normals`)."""
    n = track.normal_at(disc)
    if n is None:
        return None
    return skeleton.fk_pose(pose)[int(track.bones[disc]), :3, :3] @ n


FACING_TURN_DEG = 10.0
"""Degrees each contact normal may turn at most to face the other's (docs/method.md §5.6), so
a pair closes up to twice this.  Measured on the blind CMU handshakes: with 20 the edit's
joint change went from 10-13 to 27-29 degrees (over the verdict's 25) and wrists turned
against their source frames distorted 1-10 frames."""


def facing_directions(normals: Sequence[np.ndarray | None],
                      max_turn: float = FACING_TURN_DEG,
                      shares: Sequence[float] = (0.5, 0.5)) -> list[np.ndarray | None]:
    """The directions two surface normals turn to so that they face each other, ``(3,)`` each.

    Each turns half way, A towards ``t = normalise(n_A − n_B)`` and B towards ``−t``
    (docs/method.md §5.6), as the two contact points meet half way; but by
    ``max_turn`` degrees at most, along the great circle.  With ``shares`` where
    one end does all the closing (:func:`closing_shares`: the other's part stays),
    the staying end keeps its normal (None) and the moving one turns towards the
    reverse of it.  Nones (no normal on either side), or normals pointing the same
    way, give Nones: nothing to face.

    Examples
    --------
    >>> a, b = facing_directions([np.array([1.0, 0, 0]), np.array([0.0, -1, 0])], 90)
    >>> (np.round(a, 3) + 0.0).tolist(), (np.round(b, 3) + 0.0).tolist()
    ([0.707, 0.707, 0.0], [-0.707, -0.707, 0.0])
    """
    if any(n is None for n in normals):
        return [None] * len(normals)
    na, nb = (np.asarray(n, dtype=np.float64) / np.linalg.norm(n) for n in normals)
    d = na - nb
    norm = float(np.linalg.norm(d))
    if norm < 1e-6:
        return [None, None]
    t = d / norm
    if shares[1] == 0:  # B stays: A faces B's normal
        t = -nb
    elif shares[0] == 0:  # A stays: B faces A's
        t = na
    out = []
    for n, goal, share in ((na, t, shares[0]), (nb, -t, shares[1])):
        if share == 0:
            out.append(None)
            continue
        angle = float(np.arccos(np.clip(n @ goal, -1.0, 1.0)))
        limit = np.radians(max_turn)
        if angle <= limit or angle < 1e-12:
            out.append(goal)
            continue
        # slerp from n towards goal by `limit`
        ortho = goal - (n @ goal) * n
        ortho /= np.linalg.norm(ortho)
        out.append(np.cos(limit) * n + np.sin(limit) * ortho)
    return out


FACING_ELIGIBLE_DEG = 45.0
"""Facing contact (docs/method.md §5.6) straightens a segment whose captured contact normals
are off facing by at most this, in the median over its touching discs; a contact met edge on
in the takes (the blind CMU handshakes: 50-56 degrees) is left as captured."""


def facing_mismatch(skeletons: Sequence[Skeleton], poses: Sequence[Sequence[Pose]],
                    tracks: Sequence[ContactTrack], command) -> float | None:
    """Median angle, degrees, by which the two ends' contact normals miss facing each other
    over the discs where the command touches (every disc of a continuous contact, paired on
    the normalised axis; the first and/or last otherwise), in the given poses; None when a
    track has no normals.

    ``0`` is palm flat against palm; ``90`` a hand's edge against the other's palm.
    """
    from mhvlib.contact import Command

    cmd = Command.parse(command)
    if any(tr.normals is None for tr in tracks):
        return None
    ta, tb = tracks
    if cmd.is_continuous:
        pairs = [(j, tb.nearest_disc(ta.s[j])) for j in range(ta.n_discs)]
    else:
        pairs = ([(0, 0)] if cmd.uses_start else []) + (
            [(ta.n_discs - 1, tb.n_discs - 1)] if cmd.uses_end else [])
    angles = []
    for ja, jb in pairs:
        na = attached_normal(skeletons[0], poses[0][ja], ta, ja)
        nb = attached_normal(skeletons[1], poses[1][jb], tb, jb)
        if na is not None and nb is not None:
            angles.append(float(np.degrees(np.arccos(np.clip(-na @ nb, -1.0, 1.0)))))
    return float(np.median(angles)) if angles else None


def _normalised(params: np.ndarray) -> np.ndarray:
    from mhvlib.mhv import MIN_AXIS_LENGTH

    span = float(params[-1] - params[0])
    if span < MIN_AXIS_LENGTH:  # a part that stays: evenly in time (MHV.normalized_params)
        return np.linspace(0.0, 1.0, len(params))
    s = np.maximum.accumulate(np.clip((params - params[0]) / span, 0.0, 1.0))
    s[0], s[-1] = 0.0, 1.0
    return s


def pair_normal(mhv_a: MHV, mhv_b: MHV, face_a: Face | str, face_b: Face | str,
                lateral_a: str | np.ndarray | None = None,
                lateral_b: str | np.ndarray | None = None) -> np.ndarray:
    """The contact normal of a pair of faces, from A towards B, ``(3,)``.

    Each face has its own outward direction (the axis for ``+``, minus the
    axis for ``−``, the lateral direction for ``0``); two faces touch where
    A's surface is extreme along ``n`` and B's along ``−n``, with
    ``n = normalise(d_A − d_B)``.  Taking each face's support point in its
    own direction instead makes two leading faces that both move upwards (a
    high five) meet at their tops, side by side and interpenetrating.
    **Decision**: the contact points of a pair are the support points along
    this shared normal (in the same scene, i.e. after position editing).
    """
    da = contact_points(mhv_a, face_a, lateral_a).directions.mean(axis=0)
    db = contact_points(mhv_b, face_b, lateral_b).directions.mean(axis=0)
    n = da - db
    norm = float(np.linalg.norm(n))
    if norm < 1e-6:
        raise GeometryError(
            f"A's {Face.parse(face_a)} face and B's {Face.parse(face_b)} face both point "
            f"{np.round(da / np.linalg.norm(da), 2).tolist()}: faces that point the same way "
            "cannot touch; choose other faces (e.g. one leading, one trailing) or lateral "
            "directions")
    return n / norm


def closing_shares(mhvs: Sequence[MHV]) -> tuple[float, float]:
    """How much of closing a contact each end does, summing to 1 (docs/method.md §5.2).

    Half each, as the paper's contact points meet half way; but a part that stays
    (:attr:`MHV.still`: a shoulder being touched) stays, and the end that moves does
    all of it — a hand laid on a shoulder, not a shoulder raised to meet the hand.
    Both still: half each again.
    """
    still = [bool(m.still) for m in mhvs]
    if still[0] == still[1]:
        return 0.5, 0.5
    return (0.0, 1.0) if still[0] else (1.0, 0.0)


def meeting_points(points: Sequence[np.ndarray], shares: Sequence[float] = (0.5, 0.5),
                   normal: np.ndarray | None = None) -> list[np.ndarray]:
    """Where the two ends' contact points go to touch, ``(3,)`` or ``(N, 3)`` each (§5.2, §5.7).

    Without ``normal`` they meet at one point, ``q = share_1 p_0 + share_0 p_1`` (the
    paper's half way; the one that stays when a share is 0).  A *sliding* contact
    (``normal``, the pair's unit contact normal from end 0 towards end 1) closes the gap
    along the normal only, each end by its share:
    ``q_0 = p_0 + share_0 ((p_1 − p_0)·n) n``, ``q_1 = p_1 − share_1 ((p_1 − p_0)·n) n``,
    so what one end does along the other's surface (a hand rubbing a back) is kept.

    Parameters
    ----------
    points : ((3,) or (N, 3), same) float
        Each end's contact point(s).
    shares : (float, float), default: (0.5, 0.5)
        :func:`closing_shares`.
    normal : (3,) float, optional
    """
    p0, p1 = (np.asarray(x, dtype=np.float64) for x in points)
    if normal is None:
        q = shares[1] * p0 + shares[0] * p1
        return [q, q.copy()]
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    gn = np.multiply.outer((p1 - p0) @ n, n)
    return [p0 + shares[0] * gn, p1 - shares[1] * gn]


def contact_track(skeleton: Skeleton, poses: Sequence[Pose], mhv: MHV, face: Face | str,
                  lateral: str | np.ndarray | None = None,
                  reference: str | int = "median",
                  direction: np.ndarray | None = None) -> ContactTrack:
    """Contact points of an MHV's face, attached to the skeleton.

    The contact point of every disc is found on the face
    (:func:`mhvlib.mhv.contact_points`) and expressed in the frame of the bone
    that carries the nearest interest-volume vertex.  On a flat face (a palm
    seen along its normal) any point of the face is a support point, so these
    per-disc points wander over the face from one frame to the next though
    the hand moves smoothly.  **Decision**: one point of the body is the
    contact point of the whole segment, ``reference``: the median of the
    per-disc points in the bone frame (``"median"``, for continuous contact,
    where the same part of the hand touches throughout) or the point of one
    disc (an index, for instantaneous contact: the touching frame's point).
    Its world position in every disc follows the bone, snapped onto that
    frame's surface (frames are meshed independently; see ``_on_surface``).

    Parameters
    ----------
    skeleton : Skeleton
    poses : sequence of Pose, length N
        The pose of every disc (the segment's frames, in the MHV's placement).
    mhv : MHV
    face : Face or str
    lateral : "palm" or array, optional
        For ``0`` faces; see :func:`mhvlib.mhv.contact_points`.
    reference : "median" or int, default: "median"
    direction : (3,) float, optional
        Take the support points in this direction (e.g. :func:`pair_normal`)
        instead of the face's own.

    Raises
    ------
    GeometryError
        The MHV does not know its vertices' bones (it was not made by
        :func:`mhvlib.mhv.build_mhv`).
    """
    if not mhv.volume_bones:
        raise GeometryError("this MHV has no per-vertex bones; build it with build_mhv")
    if len(poses) != mhv.n_discs:
        raise ParameterError(f"{len(poses)} poses for an MHV of {mhv.n_discs} discs")
    cp = contact_points(mhv, face, lateral, direction=direction)
    G = skeleton.fk(np.stack([p.root_translation for p in poses]),
                    np.stack([p.rotations for p in poses]))
    bones = np.empty(mhv.n_discs, dtype=np.int64)
    local = np.empty((mhv.n_discs, 3))
    for k, (p, V) in enumerate(zip(cp.points, mhv.volumes)):
        b = int(mhv.volume_bones[k][int(np.argmin(np.sum((V - p) ** 2, axis=1)))])
        bones[k] = b
        local[k] = T_apply_inverse(G[k, b], p)
    if isinstance(reference, str):
        if reference != "median":
            raise ParameterError(f"reference must be 'median' or a disc index, got {reference!r}")
        values, counts = np.unique(bones, return_counts=True)
        b = int(values[np.argmax(counts)])
        q = np.median(local[bones == b], axis=0)
    else:
        k = int(reference)
        if not -mhv.n_discs <= k < mhv.n_discs:
            raise ParameterError(f"reference disc {reference} outside 0..{mhv.n_discs - 1}")
        b, q = int(bones[k]), local[k]
    points, local, normals = _on_surface(mhv, G, b, q)
    return ContactTrack(cp.face, frozen(points), frozen(_normalised(mhv.params)),
                        frozen(np.full(mhv.n_discs, b)), frozen(local), mhv.frames,
                        cp.directions, frozen(normals))


def _on_surface(mhv: MHV, G: np.ndarray, bone: int, q: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The body point ``q`` of ``bone`` in every disc, snapped onto that frame's surface.

    Every frame is meshed on its own, so a point fixed in the bone frame sits
    a little in or out of the captured surface from frame to frame; snapping
    it to the nearest surface point keeps the contact point *on* the mesh
    that is later deformed (a gap between two contact points is then a gap
    between two surfaces).  Returns world points, bone-frame points and the surface's
    unit normals there in the bone frame (a frame without surface: NaN), ``(N, 3)`` each.
    """
    from mhvlib.meshing import closest_point
    from mhvlib.physical import surface_normal

    points = G[:, bone, :3, :3] @ q + G[:, bone, :3, 3]
    local = np.tile(q, (len(points), 1))
    normals = np.full((len(points), 3), np.nan)
    for k, (V, F) in enumerate(zip(mhv.volumes, mhv.volume_faces)):
        if len(F) == 0:
            continue
        c = closest_point(V, F, points[k])[2]
        points[k] = c
        local[k] = T_apply_inverse(G[k, bone], c)
        normals[k] = G[k, bone, :3, :3].T @ surface_normal(V, F, c)
    return points, local, normals


def reattach(track: ContactTrack, skeleton: Skeleton, poses: Sequence[Pose], mhv: MHV,
             bone: int, local: np.ndarray) -> ContactTrack:
    """The same track with its contact point moved to ``local`` on ``bone``.

    Used when consecutive segments touch with the same face: the point of the
    body that touches stays the same across the shared boundary frame.
    """
    G = skeleton.fk(np.stack([p.root_translation for p in poses]),
                    np.stack([p.rotations for p in poses]))
    points, loc, normals = _on_surface(mhv, G, int(bone), np.asarray(local, dtype=np.float64))
    return ContactTrack(track.face, frozen(points), track.s,
                        frozen(np.full(track.n_discs, int(bone))), frozen(loc), track.frames,
                        track.directions, frozen(normals))
