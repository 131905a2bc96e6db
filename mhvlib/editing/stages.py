"""The stages of the edit of one segment, as functions (docs/method.md §5, figure 8).

Each takes what it depends on and returns a small frozen record; the
:class:`~mhvlib.editing.pipeline.Editor` calls them and caches their results
under keys of exactly those dependencies.  Every list in them has one entry
per contact end (the first end is A, the performer position editing moves).

* :func:`place`: position editing (§5.1) and the placed videos and MHVs;
* :func:`posture_stage`: contact tracks, posture editing (§5.2), the edited
  start and end contact points, the surface sources;
* :func:`boundary_stage`: the segment's last disc (IK and mesh), which does
  not depend on ``N_i``;
* :func:`motion_stage`: disc positions and the other discs' IK (§5.3);
* :func:`surface_stage`: a mesh for every disc (§5.4).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from mhvlib.contact import Command
from mhvlib.editing.clearance import clear_frames, closest_approach, movable_vertices, walked
from mhvlib.editing.hold import Hold, held_frames, hold_pose, holds_for
from mhvlib.editing.motion import (
    REACH_RETRY_M,
    DiscPose,
    DiscResult,
    contact_targets,
    disc_poses,
    disc_starts,
    optimise_discs,
    reachable_disc,
    smooth_path,
    solve_disc,
    time_discs,
    timed_targets,
    with_delta,
)
from mhvlib.editing.position import PositionResult, edit_position, unmoved
from mhvlib.editing.posture import PostureResult, edit_posture, make_side, skip_posture
from mhvlib.editing.result import EditParams
from mhvlib.editing.scene import Part, Performer
from mhvlib.editing.surface import SurfaceFrame, SurfaceSources
from mhvlib.editing.track import (
    FACING_ELIGIBLE_DEG,
    ContactTrack,
    attached_normal,
    attached_point,
    closing_shares,
    contact_track,
    facing_directions,
    facing_mismatch,
    meeting_points,
    pair_normal,
    reattach,
)
from mhvlib.errors import ParameterError, VideoError
from mhvlib.ik import frame_points
from mhvlib.meshing import closest_point
from mhvlib.mhv import MHV
from mhvlib.skeleton import Pose
from mhvlib.transforms import T_apply_inverse
from mhvlib.video import Video3D

__all__ = [
    "ROLES",
    "ROLE_PAIRS",
    "End",
    "Placement",
    "PostureStage",
    "Stage",
    "boundary_stage",
    "kept_frame",
    "motion_stage",
    "place",
    "posture_stage",
    "resolve_ends",
    "surface_stage",
    "timed_holds",
]

Say = Callable[[str], None]

NEIGHBOURS_S = 0.5
"""Seconds of the take on either side of a segment (at least its own length) whose frames
surface generation may borrow when all of the segment's are over the distortion threshold."""


@dataclass(frozen=True, eq=False)
class End:
    """One contact end, resolved: its performer's index, the performer and the part."""

    performer: int
    who: Performer
    part: Part


@dataclass(frozen=True, eq=False)
class Placement:
    """Position editing's outcome (docs/method.md §5.1): the scene every later stage works in.

    Attributes
    ----------
    result : PositionResult
        The planar motion of the moved performer and its ICP.
    videos : tuple of Video3D
        Per performer, placed (the moved one transformed, the others as captured).
    mhvs : tuple of tuple of MHV
        Per contact end, its segments' MHVs, placed.
    seconds : float
    laterals : tuple
        Per end, its lateral direction, placed (a vector turns with its performer).
    """

    result: PositionResult
    videos: tuple[Video3D, ...]
    mhvs: tuple[tuple[MHV, ...], ...]
    seconds: float
    laterals: tuple[object, ...] = ()


@dataclass(frozen=True, eq=False)
class PostureStage:
    """Segment i after posture editing (docs/method.md §5.2): what motion editing of any
    ``N_i`` starts from.

    Attributes
    ----------
    tracks : tuple of ContactTrack
        Per end, the contact point of every original disc, attached to its bone.
    normal : (3,) float64
        The pair's contact normal, from the first end towards the second.
    posture : PostureResult
        The edited start and end postures, the objective per iteration, the gaps.
    deltas : tuple of ((3,), (J, 3)) float64
        Per end, the ``l_sub`` change applied to every frame of the segment.
    starts, ends : tuple of (3,) float64
        Per end, the edited contact points at the segment's start and end.
    gens : tuple of SurfaceSources
        Per end, the source frames surface generation may deform.
    originals : tuple of list of Pose
        Per end, the segment's captured poses, placed.
    first : bool
        Segment 1 (the only one whose start posture is free).
    seconds : float
    sides : tuple of PostureSide
        Per end, what posture editing varied (for :func:`~mhvlib.editing.posture.posture_terms`).
    facing : bool
        The touching surfaces are turned to face each other in this segment (§5.6): facing
        is on (``posture.facing > 0``) and the captured normals are off facing by at most
        :data:`~mhvlib.editing.track.FACING_ELIGIBLE_DEG`.
    mismatch : float or None
        Degrees: the captured contact normals' median miss of facing over the touching
        discs (:func:`~mhvlib.editing.track.facing_mismatch`).
    shares : (float, float)
        Each end's part of closing the contact (:func:`~mhvlib.editing.track.closing_shares`):
        half each, or all of it by the end that moves when the other's part stays.
    roles : tuple of str
        Per end, what the edit may change (:data:`ROLES`).
    slides : bool
        A continuous contact here slides: its ends close their gap along ``normal`` only
        (:func:`~mhvlib.editing.track.meeting_points`).
    holds : tuple of tuple of Hold
        Per end, its performer's earlier parts kept in place (a ``"timed"`` end whose
        torso may lean, :func:`timed_holds`); every disc is given back their frames.
    """

    tracks: tuple[ContactTrack, ...]
    normal: np.ndarray
    posture: PostureResult
    deltas: tuple[tuple[np.ndarray, np.ndarray], ...]
    starts: tuple[np.ndarray, ...]
    ends: tuple[np.ndarray, ...]
    gens: tuple[SurfaceSources, ...]
    originals: tuple[list[Pose], ...]
    first: bool
    seconds: float
    sides: tuple = ()
    facing: bool = False
    mismatch: float | None = None
    shares: tuple[float, float] = (0.5, 0.5)
    roles: tuple[str, ...] = ("edit", "edit")
    slides: bool = False
    holds: tuple[tuple[Hold, ...], ...] = ()

    def held(self, k: int, skeleton, pose: Pose, source: int, tol: float = 1e-7,
             max_iter: int = 200) -> Pose:
        """End ``k``'s ``pose`` with its holds' bones put back where they are in its original
        disc ``source`` (:func:`~mhvlib.editing.hold.hold_pose`); ``pose`` without holds."""
        holds = self.holds[k] if self.holds else ()
        if not holds:
            return pose
        frames = held_frames(skeleton, self.originals[k][int(source)], holds)
        return hold_pose(skeleton, pose, holds, frames, tol, max_iter)[0]


@dataclass(frozen=True, eq=False)
class Stage:
    """Motion (discs, targets, poses) or surface (frames, residuals) of one segment, per end.

    Attributes
    ----------
    discs : tuple of DiscResult
        Motion editing: the new disc positions (docs/method.md §5.3, eq. 14-19).
    targets : tuple of (N_i, 3) float64
        Motion editing: the contact target of every new disc.
    poses : tuple of list of DiscPose
        Motion editing: every new disc's pose by IK, and the captured frame IK started from.
    frames : tuple of list of SurfaceFrame
        Surface generation: every new disc's mesh, its source frame and distortion (§5.4).
    residuals : tuple of (N_i,) float64
        Surface generation: the IK residual of every disc's contact point, metres.
    seconds : float
    """

    discs: tuple[DiscResult, ...] = ()
    targets: tuple[np.ndarray, ...] = ()
    poses: tuple[list[DiscPose], ...] = ()
    frames: tuple[list[SurfaceFrame], ...] = ()
    residuals: tuple[np.ndarray, ...] = ()
    seconds: float = 0.0


ROLES = ("edit", "kept", "timed")
"""What an edit may do to a contact end (docs/method.md §5.7): ``"edit"`` everything (the
paper's), ``"kept"`` nothing (the end's performer is given as the output: a partner edited
before, or one the user keeps), ``"timed"`` its own part's chain and its torso, with its
performer's other parts (the earlier contacts) held where they are (:func:`timed_holds`), but
not its place or its timing (its performer was placed and timed by an earlier contact: a
second hand)."""


def timed_holds(end: End) -> tuple[Hold, ...] | None:
    """The holds of a ``"timed"`` end: its performer's other parts (the ones earlier contacts
    used, :func:`~mhvlib.editing.group.edit_group` gives them), kept in place while the
    torso leans (:func:`~mhvlib.editing.hold.holds_for`).  None when one of them cannot be
    held apart from this part (one chain carries the other): the torso then stays."""
    sk = end.who.video.skeleton
    return holds_for(sk, end.part.main, [(q.interest, q.main) for q in end.who.parts
                                         if q is not end.part])


ROLE_PAIRS = (("edit", "edit"), ("edit", "kept"), ("timed", "kept"))
"""The end roles an :class:`~mhvlib.editing.pipeline.Editor` takes: ``("edit", "edit")``,
the paper's edit; ``("edit", "kept")``, the first end's performer fitted to a partner kept as
it is (placed, posed and timed to it: each ``N_i`` is the kept end's own count);
``("timed", "kept")``, only the first end's own chain edited, its performer placed and timed
by an earlier contact (a second hand)."""


def resolve_ends(performers: Sequence[Performer], contact, roles: Sequence[str],
                 others: Sequence[Video3D] = ()) -> tuple[End, ...]:
    """A contact's ends as :class:`End` records, checked: they name parts of two performers at
    one frame rate with as many segments, ``roles`` is one of :data:`ROLE_PAIRS`, third
    bodies come only with a kept end, and a timed end shares the kept end's timeline."""
    roles = tuple(roles)
    if roles not in ROLE_PAIRS:
        raise ParameterError(f"contact end roles {roles} are not one of {ROLE_PAIRS}: the end "
                             "that is kept is the second, and only an end fitted to a kept "
                             "one may be timed already")
    if others and roles[1] != "kept":
        raise ParameterError("third bodies (others) are cleared against only when the "
                             "second end is kept: they must be on its timeline")
    rates = {p.video.fps for p in performers}
    if len(rates) > 1:
        raise VideoError(f"the performers run at {sorted(rates)} fps; resample them to one "
                         "rate first (mhvlib.resample.resample_video)")
    ends = []
    for e in contact.ends:
        if not (0 <= e.performer < len(performers)
                and 0 <= e.part < len(performers[e.performer].parts)):
            raise ParameterError(f"contact end {e} names no part of the "
                                 f"{len(performers)} performers")
        who = performers[e.performer]
        ends.append(End(e.performer, who, who.parts[e.part]))
    if {e.performer for e in ends} != set(range(len(performers))):
        raise ParameterError("every performer must be an end of the contact")
    counts = [len(e.part.segments) for e in ends]
    if len(set(counts)) > 1:
        raise ParameterError(
            f"A has {counts[0]} motion segments and B {counts[1]}; the method pairs "
            "segments one to one (docs/method.md §5): give segment boundaries "
            "(segments_a / segments_b) so that both have the same number")
    if roles[0] == "timed" and ends[0].part.disc_counts != ends[1].part.disc_counts:
        raise ParameterError(
            f"a timed end has segments of {list(ends[0].part.disc_counts)} frames and the "
            f"kept end {list(ends[1].part.disc_counts)}: both are on one timeline, so give "
            "both the same segments (the earlier edit's output segments)")
    return tuple(ends)


def place(ends: Sequence[End], performers: Sequence[Performer], cmd: Command, p: EditParams,
          say: Say, roles: Sequence[str] = ("edit", "edit"),
          given: PositionResult | None = None) -> Placement:
    """Position editing on the first segments (§5.1): the first end's performer is moved,
    and a lateral vector of its parts turns with it (it was given in its capture's frame).

    A first end that is ``"timed"`` (:data:`ROLES`) is where an earlier contact put it:
    nothing is moved (:func:`~mhvlib.editing.position.unmoved`); ``given``, position
    editing done already (from several contacts,
    :func:`~mhvlib.editing.position.edit_position_contacts`), is applied as it is."""
    t = time.perf_counter()
    e0, e1 = ends
    if given is not None:
        say("position editing: from every contact with the partner")
        pos = given
    elif roles[0] == "timed":
        say("position editing: none (the performer was placed by an earlier contact)")
        pos = unmoved(e0.part.mhvs[0], e1.part.mhvs[0], cmd.a, cmd.b, e0.part.lateral,
                      e1.part.lateral)
    else:
        say("position editing (facing, then planar ICP)")
        pos = edit_position(e0.part.mhvs[0], e1.part.mhvs[0], cmd.a, cmd.b, e0.part.lateral,
                            e1.part.lateral, p.envelope_spacing, p.rotate)
    videos = tuple(w.video.transformed(pos.transform) if k == e0.performer else w.video
                   for k, w in enumerate(performers))
    mhvs = tuple(tuple(m.transformed(pos.transform) for m in e.part.mhvs)
                 if e.performer == e0.performer else e.part.mhvs for e in ends)
    lats = tuple(pos.transform[:3, :3] @ np.asarray(e.part.lateral, dtype=np.float64)
                 if e.performer == e0.performer and not isinstance(e.part.lateral, str)
                 else e.part.lateral for e in ends)
    return Placement(pos, videos, mhvs, time.perf_counter() - t, lats)


def posture_stage(i: int, ends: Sequence[End], placement: Placement, cmds: Sequence[Command],
                  prev: PostureStage | None, last: Stage | None, p: EditParams,
                  say: Say, roles: Sequence[str] = ("edit", "edit"),
                  slides: bool = False) -> PostureStage:
    """Segment ``i``'s contact tracks, posture editing (§5.2) and edited contact points.

    ``prev`` and ``last`` are segment ``i − 1``'s posture stage and last disc
    (None for the first segment): a later segment starts where it ended.  ``roles``
    (:data:`ROLES`): a ``"kept"`` end is not varied and the other end does all the
    closing; a ``"timed"`` end varies its own chain's postures only, not ``l_sub`` (its
    torso carries contacts edited before, §5.7).  ``slides``: a continuous contact closes
    along the pair normal only (:func:`~mhvlib.editing.track.meeting_points`).
    """
    t = time.perf_counter()
    cmd, faces = cmds[i], (cmds[i].a, cmds[i].b)
    n = pair_normal(placement.mhvs[0][i], placement.mhvs[1][i], cmd.a, cmd.b,
                    placement.laterals[0], placement.laterals[1])
    shares = ((1.0, 0.0) if roles[1] == "kept"
              else closing_shares([placement.mhvs[k][i] for k in range(len(ends))]))
    tracks, originals, sides, gens, holds = [], [], [], [], []
    for k, (end, normal) in enumerate(zip(ends, (n, -n))):
        sk, seg, mhv = end.who.video.skeleton, end.part.segments[i], placement.mhvs[k][i]
        frames = [placement.videos[end.performer].frames[f] for f in seg.frames]
        poses = [f.pose for f in frames]
        tr = contact_track(sk, poses, mhv, faces[k], placement.laterals[k], cmd.contact_reference,
                           normal)
        if prev is not None and (cmds[i - 1].a, cmds[i - 1].b)[k] is faces[k]:
            old = prev.tracks[k]  # the same part keeps touching: the same point of it
            tr = reattach(tr, sk, poses, mhv, old.bones[0], old.local[-1])
        if prev is None:
            start, delta = poses[0], (np.zeros(3), np.zeros((sk.n_joints, 3)))
        else:
            start, delta = last.frames[k][0].frame.pose, prev.deltas[k]
        moves = shares[k] > 0  # a part that stays keeps its captured postures
        hk = timed_holds(end) if roles[k] == "timed" and p.posture.timed_torso else None
        holds.append(hk or ())
        leans = roles[k] == "edit" or bool(hk)  # a timed torso leans only with its holds
        side = make_side(sk, start, with_delta(poses[-1], delta), tr, end.part.main,
                         p.posture if roles[k] == "edit" else replace(p.posture, root_axes=""),
                         moves and prev is None and cmd.uses_start, moves and cmd.uses_end,
                         moves and prev is None and leans)
        if hk:
            side = replace(side, holds=hk, hold_targets=tuple(
                (frame_points(a), frame_points(b)) for a, b in
                zip(held_frames(sk, poses[0], hk), held_frames(sk, poses[-1], hk))))
        sides.append(side)
        video = placement.videos[end.performer]
        w = max(seg.n_frames, round(NEIGHBOURS_S * video.fps))
        before = range(max(0, seg.start - w), seg.start)
        after = range(seg.stop + 1, min(len(video), seg.stop + 1 + w))
        extra = [video.frames[f] for f in (*before, *after)]
        discs = [0] * len(before) + [tr.n_discs - 1] * len(after)
        on = [_on_interest(end, f, attached_point(sk, f.pose, tr.bones[d], tr.local[d]))
              for f, d in zip(extra, discs)]
        attach = [(int(tr.bones[d]), T_apply_inverse(sk.fk_pose(f.pose)[int(tr.bones[d])], q))
                  for f, d, q in zip(extra, discs, on)]
        gens.append(SurfaceSources(
            sk, frames, end.part.interest.point_index(sk), end.part.main,
            p.distortion_threshold, tr.points, extra, np.array(on).reshape(-1, 3), discs,
            [*seg.frames, *before, *after], attach, end.part.surface_cache))
        tracks.append(tr)
        originals.append(poses)
    mismatch = facing_mismatch([e.who.video.skeleton for e in ends], originals, tracks, cmd)
    faced = bool(p.posture.facing > 0 and mismatch is not None
                 and mismatch <= FACING_ELIGIBLE_DEG)
    weights = p.posture if faced else replace(p.posture, facing=0.0)
    if faced:  # each contact normal aimed half way to facing the other's, a bounded turn
        aims = [[None, None] for _ in sides]
        for w, use, pose_of, disc in ((0, cmd.uses_start and prev is None, "start", 0),
                                      (1, cmd.uses_end, "end", -1)):
            if use:
                for k, aim in enumerate(facing_directions([
                        attached_normal(s.skeleton, getattr(s, pose_of), s.track,
                                        disc % s.track.n_discs) for s in sides],
                        shares=shares)):
                    aims[k][w] = aim
        sides = [replace(s, aims=tuple(a)) for s, a in zip(sides, aims)]
    say(f"segment {i + 1} ({cmd}): posture editing"
        + (" skipped" if p.skip_posture else
           f" ({'conjugate gradients' if p.posture.minimiser == 'CG' else p.posture.minimiser})")
        + ("" if not p.posture.facing > 0 or mismatch is None else
           f"; contact normals {mismatch:.0f}° off facing: "
           + ("turned to face" if faced else "left as captured")))
    post = skip_posture(sides) if p.skip_posture else edit_posture(sides, cmd, weights)
    if prev is None:  # the l_sub change of segment 1 holds for every later segment
        deltas = tuple((np.array(d[0]), np.array(d[1])) for d in post.sub_deltas)
        starts = [attached_point(s.skeleton, pose, s.track.bones[0], s.track.local[0])
                  for s, pose in zip(sides, post.starts)]
    else:  # the previous segment's last output
        deltas, starts = prev.deltas, [f[0].point for f in last.frames]
    stops = [attached_point(s.skeleton, pose, s.track.bones[-1], s.track.local[-1])
             for s, pose in zip(sides, post.ends)]
    slide = n if (slides and cmd.is_continuous) else None  # close along the normal only
    onto = slide is not None and roles[1] == "kept"  # and onto the kept surface
    if cmd.uses_end:  # the end frame touches: the points meet, half way or at the one staying
        stops = meeting_points(stops, shares, slide)
        if onto:
            stops[0] = _onto_kept(ends[1], gens[1], stops[0], tracks[1].n_discs - 1)
    if prev is None and cmd.uses_start:
        starts = meeting_points(starts, shares, slide)
        if onto:
            starts[0] = _onto_kept(ends[1], gens[1], starts[0], 0)
    return PostureStage(tuple(tracks), n, post, deltas, tuple(starts), tuple(stops),
                        tuple(gens), tuple(originals), prev is None, time.perf_counter() - t,
                        tuple(sides), faced, mismatch, shares, tuple(roles), slide is not None,
                        tuple(holds))


def _onto_kept(kept: End, gens: SurfaceSources, point: np.ndarray, disc: int) -> np.ndarray:
    """A sliding end's meeting point (slid along the normal) put on the kept end's interest
    surface at ``disc``, which a plane along the normal only approximates on a round
    shoulder (§5.7): the surface point nearest it.  **Decision**: the nearest point, not the
    one along the normal (which keeps a rub's motion across the normal exactly): on the CMU
    shoulder rub the line along the pair normal met the shoulder far from the hand or
    missed it, and the hands ended up to 15 cm off the shoulders, against 1 mm with the
    nearest point."""
    return _on_interest(kept, gens.sources[disc], point)


def _on_interest(end: End, frame, point: np.ndarray) -> np.ndarray:
    """``point`` snapped onto the frame's interest volume surface, as contact points are
    (:func:`mhvlib.editing.track.contact_track`)."""
    V, F = frame.submesh(end.part.interest.vertex_mask(frame, end.who.video.skeleton))
    if not len(F):
        return point
    return closest_point(V, F, point)[2]


def kept_frame(st: PostureStage, k: int, disc: int) -> tuple[SurfaceFrame, float]:
    """End ``k``'s captured frame of original disc ``disc``, as it is (a ``"kept"`` end,
    :data:`ROLES`): its own mesh, no distortion, its contact point, IK residual 0."""
    g = st.gens[k]
    vf = g.video_frames
    return SurfaceFrame(g.sources[disc], disc, 0.0, 0.0, (), False,
                        np.array(st.tracks[k].points[disc]),
                        None if vf is None else vf[disc], None if vf is None else ()), 0.0


def disc_mesh(end: End, k: int, st: PostureStage, dp: DiscPose, target: np.ndarray,
              p: EditParams, rounds: int = 3) -> tuple[SurfaceFrame, float]:
    """The mesh of one disc of end ``k``, and the IK residual of its contact point.

    If surface generation takes another source frame than the one IK aimed (distortion),
    that frame's contact point is aimed again, until the two agree (``rounds`` at most):
    the contact point carried by the mesh is then the one IK placed on the target.  A
    ``"timed"`` end keeps the frame IK aimed (:meth:`SurfaceSources.deform` ``only``).
    """
    gens = st.gens[k]
    aimed = dp.source
    if st.roles[k] == "timed":  # its frames carry earlier contacts: each keeps its own mesh
        return gens.deform(dp.pose, first=aimed, only=True), dp.residual
    sf = gens.deform(dp.pose, first=aimed)
    for _ in range(rounds):
        if sf.source == aimed:
            break
        aimed = sf.source
        sk, tr = end.who.video.skeleton, st.tracks[k]
        dp = solve_disc(sk, dp.pose, tr, gens.disc_of(aimed), target, end.part.main, p.ik_tol,
                        p.ik_iter, gens.attachment(aimed),
                        _held(st, sk, dp.pose, tr, gens.disc_of(aimed)))
        sf = gens.deform(dp.pose, first=aimed)
    return sf, dp.residual


def _held(st: PostureStage, skeleton, pose: Pose, track: ContactTrack, disc: int):
    """In a faced segment, the direction a re-solved disc keeps its normal along (the one it
    has), so that moving its contact point does not turn the hand away (§5.6)."""
    return attached_normal(skeleton, pose, track, disc) if st.facing else None


def _facing(ends: Sequence[End], st: PostureStage, discs: Sequence[int]) -> list:
    """Per end, the direction its contact normal turns to at one original disc (§5.6): half
    way to facing the other's, by at most FACING_TURN_DEG from where the capture had it (so
    posture editing and IK together never turn a hand further than that); Nones when the
    segment is not faced."""
    if not st.facing:
        return [None] * len(ends)
    return facing_directions([
        attached_normal(e.who.video.skeleton, with_delta(st.originals[k][d], st.deltas[k]),
                        st.tracks[k], d) for k, (e, d) in enumerate(zip(ends, discs))],
        shares=st.shares)


def _others_at(st: PostureStage, others: Sequence[Video3D], disc: int) -> list:
    """The third bodies' frames at original disc ``disc`` of the kept end (second), whose
    video frames are the timeline's (§5.7); none without a kept end."""
    if not others or st.roles[1] != "kept":
        return []
    t = st.gens[1].video_frames[disc]
    return [v.frames[min(t, len(v) - 1)] for v in others]


def boundary_stage(ends: Sequence[End], st: PostureStage, cmd: Command, p: EditParams,
                   others: Sequence[Video3D] = ()) -> Stage:
    """The segment's last disc per end (IK from the edited end posture, then its mesh),
    cleared of penetration (§5.5), of the partner and of ``others`` (third bodies on the
    kept end's timeline, §5.7); where it touches, the normals turned to face (§5.6)."""
    t = time.perf_counter()
    made = []
    last = [tr.n_discs - 1 for tr in st.tracks]
    align = (_facing(ends, st, last) if cmd.uses_end
             else [None] * len(ends))
    for k, end in enumerate(ends):
        tr = st.tracks[k]
        if st.roles[k] == "kept":
            made.append(kept_frame(st, k, tr.n_discs - 1))
            continue
        sk = end.who.video.skeleton
        dp = solve_disc(sk, st.posture.ends[k], tr, tr.n_discs - 1, st.ends[k], end.part.main,
                        p.ik_tol, p.ik_iter, align=align[k])
        dp = replace(dp, pose=st.held(k, sk, dp.pose, tr.n_discs - 1, p.ik_tol, p.ik_iter))
        made.append(disc_mesh(end, k, st, dp, st.ends[k], p))
    made, _, _ = clear_disc(ends, st, made, [st.ends[k] for k in range(len(ends))], p,
                            _others_at(st, others, st.tracks[-1].n_discs - 1))
    return Stage(frames=tuple(made), seconds=time.perf_counter() - t)


def _masks(ends: Sequence[End], k: int, frame) -> tuple[np.ndarray, np.ndarray]:
    """End ``k``'s movable and interest vertices on ``frame``."""
    sk = ends[k].who.video.skeleton
    return (movable_vertices(frame, sk, ends[k].part.main),
            ends[k].part.interest.vertex_mask(frame, sk))


def clear_disc(ends: Sequence[End], st: PostureStage, made: list[tuple[SurfaceFrame, float]],
               targets: Sequence[np.ndarray], p: EditParams, others: Sequence = (),
               start: Sequence[np.ndarray] | None = None
               ) -> tuple[list[tuple[SurfaceFrame, float]], list[np.ndarray], float]:
    """One disc's frames of both ends, their contact targets moved until neither passes into
    the other nor into ``others`` (third bodies' frames at this instant,
    :func:`mhvlib.editing.clearance.clear_frames`): the frames, their targets, the depth
    left.  With ``start``, the frames are made for those targets first and cleared from
    there (a disc walked off, :func:`retry_walked`)."""
    base = list(made)

    def redo(k: int, target: np.ndarray) -> tuple[SurfaceFrame, float]:
        end, sf = ends[k], base[k][0]
        sk, disc = end.who.video.skeleton, st.gens[k].disc_of(sf.source)
        dp = solve_disc(sk, sf.frame.pose, st.tracks[k], disc, target, end.part.main, p.ik_tol,
                        p.ik_iter, st.gens[k].attachment(sf.source),
                        _held(st, sk, sf.frame.pose, st.tracks[k], disc))
        return disc_mesh(end, k, st, dp, target, p)

    if start is not None:
        made = [redo(k, start[k]) if not np.allclose(start[k], targets[k]) else made[k]
                for k in range(len(made))]
        targets = start
    return clear_frames(made, targets, lambda k, f: _masks(ends, k, f), redo, p.clearance,
                        p.clearance_iter, normal=st.normal, shares=st.shares, others=others,
                        touch=st.slides)


def retry_walked(ends: Sequence[End], st: PostureStage, given: Sequence[Sequence[np.ndarray]],
                 cleared: list[tuple], p: EditParams, others: Callable[[int], Sequence]
                 ) -> list[tuple]:
    """A sliding contact's discs whose clearance walked the ends off each other, cleared again
    from the segment's median move (:func:`mhvlib.editing.clearance.walked`, §5.5).

    ``given[j]`` are disc ``j``'s targets before clearance, ``cleared[j]`` what
    :func:`clear_disc` made of them; ``others(j)``, the third bodies at disc ``j``.  A retry
    is kept when it clears as deep as the first or less, leaves the interest surfaces
    closer (:func:`mhvlib.editing.clearance.closest_approach`) and puts no frame over the
    distortion threshold that the first did not.
    """
    moving = [k for k in range(len(ends)) if st.shares[k] > 0 and st.roles[k] != "kept"]
    if not st.slides or len(cleared) < 3 or not moving or p.clearance_iter <= 0:
        return cleared
    found = {k: walked([c[1][k] - g[k] for c, g in zip(cleared, given)]) for k in moving}

    def apart(c: tuple) -> float:
        frames = [m[0].frame for m in c[0]]
        return closest_approach(frames, [_masks(ends, k, f)[1] for k, f in enumerate(frames)])[0]

    out = list(cleared)
    for j in np.flatnonzero(np.any([found[k][0] for k in moving], axis=0)):
        start = [given[j][k] + found[k][1] if k in moving else cleared[j][1][k]
                 for k in range(len(ends))]
        again = clear_disc(ends, st, list(cleared[j][0]), list(given[j]), p, others(int(j)),
                           start=start)
        distorts = any(m[0].over_threshold and not c[0].over_threshold
                       for m, c in zip(again[0], cleared[j][0]))
        if (again[2] <= max(p.clearance, cleared[j][2]) and not distorts
                and apart(again) < apart(cleared[j])):
            out[j] = again
    return out


def motion_stage(i: int, ends: Sequence[End], st: PostureStage, cmd: Command, n: int,
                 p: EditParams, say: Say) -> Stage:
    """Disc positions for ``N_i = n`` (eq. 14-19) and every disc's pose but the last (§5.3)."""
    t = time.perf_counter()
    tracks = st.tracks
    say(f"segment {i + 1}: motion editing, N = {n} "
        f"(originals {', '.join(str(tr.n_discs) for tr in tracks)})")
    timed = [r != "edit" for r in st.roles]  # its timing is kept (ROLES)
    if cmd.is_continuous and not st.slides:  # one set of discs for both: they move together
        if any(timed):  # on the timeline of the end whose timing is kept
            d = time_discs(tracks[timed.index(True)].s, n)
            discs = tuple(time_discs(tr.s, n) if t else d for tr, t in zip(tracks, timed))
        else:
            d = optimise_discs(n, [tr.s for tr in tracks], p.motion_lambda, p.motion_weights)
            discs = (d,) * len(tracks)
        targets = contact_targets(tracks, d.s, st.starts, st.ends, True, st.shares)
    else:  # each on its own: only N_i ties them (eq. 17-19); a sliding end in its own time
        discs = tuple(time_discs(tr.s, n) if t or st.slides
                      else optimise_discs(n, [tr.s], p.motion_lambda)
                      for tr, t in zip(tracks, timed))
        targets = [contact_targets([tr], d.s, [s0], [s1], False)[0] if d.frames is None
                   else timed_targets(tr.points, d.frames, s0, s1)
                   for tr, d, s0, s1 in zip(tracks, discs, st.starts, st.ends)]
        if cmd.is_continuous:  # sliding: the gap closed along the normal only
            targets = meeting_points(targets, st.shares, st.normal)
            if st.roles[1] == "kept":  # and onto the kept surface, disc by disc, smoothly
                def onto(path: np.ndarray) -> np.ndarray:
                    return np.array([_onto_kept(ends[1], st.gens[1], q, j)
                                     for j, q in enumerate(path)])

                targets[0] = onto(smooth_path(onto(targets[0])))
    starts = [disc_starts(end.who.video.skeleton, st.originals[k], tracks[k], end.part.main,
                          st.posture.starts[k], st.posture.ends[k], st.deltas[k],
                          discs[k].s[:-1], with_end=False,
                          sources=None if discs[k].frames is None
                          else np.rint(discs[k].frames[:-1]).astype(int))
              for k, end in enumerate(ends)]
    def touches(j: int) -> bool:
        return cmd.is_continuous or (j == 0 and st.first and cmd.uses_start)

    align = [[None] * (n - 1) for _ in ends]
    for j in range(n - 1):  # where the pair touches, its normals turn to face (§5.6)
        if touches(j):
            facing = _facing(ends, st, [s[j][1] for s in starts])
            for k in range(len(ends)):
                align[k][j] = facing[k]
    poses = tuple(
        [DiscPose(st.originals[k][j], j, 0.0, 0, st.originals[k][j]) for j in range(n - 1)]
        if st.roles[k] == "kept" else
        disc_poses(end.who.video.skeleton, st.originals[k], tracks[k], end.part.main,
                   st.posture.starts[k], st.posture.ends[k], st.deltas[k], discs[k].s[:-1],
                   targets[k][:-1], not st.first, p.ik_tol, p.ik_iter, with_end=False,
                   align=align[k], starts=starts[k])
        for k, end in enumerate(ends))

    def finish(k: int, j: int, dp: DiscPose) -> DiscPose:
        if st.roles[k] == "kept" or (j == 0 and not st.first):  # as given / the previous last
            return dp
        sk = ends[k].who.video.skeleton
        if dp.residual > REACH_RETRY_M and not touches(j):  # as far as it reaches (§5.3)
            dp = reachable_disc(sk, starts[k][j][0], tracks[k], dp, targets[k][j],
                                ends[k].part.main, p.ik_tol, p.ik_iter)
        # the earlier parts given back their frames (§5.7; the pose itself without holds)
        return replace(dp, pose=st.held(k, sk, dp.pose, dp.source, p.ik_tol, p.ik_iter))

    poses = tuple([finish(k, j, dp) for j, dp in enumerate(poses[k])] for k in range(len(ends)))
    return Stage(discs, tuple(targets), poses, seconds=time.perf_counter() - t)


def surface_stage(i: int, ends: Sequence[End], st: PostureStage, mo: Stage,
                  before: Stage | None, last: Stage, p: EditParams, say: Say,
                  others: Sequence[Video3D] = ()) -> Stage:
    """A mesh for every disc of segment ``i`` (§5.4), per end.

    ``before`` is the previous segment's last disc (its mesh is this
    segment's first frame), ``last`` this segment's; ``others``, third bodies the frames
    are cleared of (:func:`boundary_stage`).
    """
    t = time.perf_counter()
    say(f"segment {i + 1}: surface generation ({len(mo.poses[0]) + 1} frames each)")
    made = [[before.frames[k] if j == 0 and before is not None  # the shared frame
             else kept_frame(st, k, j) if st.roles[k] == "kept"
             else disc_mesh(end, k, st, dp, tg, p)
             for j, (dp, tg) in enumerate(zip(mo.poses[k], mo.targets[k][:-1]))]
            for k, end in enumerate(ends)]
    first = 1 if before is not None else 0
    given = [[mo.targets[0][j], mo.targets[1][j]] for j in range(first, len(made[0]))]
    cleared = [clear_disc(ends, st, [made[0][j], made[1][j]], g, p, _others_at(st, others, j))
               for j, g in enumerate(given, start=first)]  # clear (§5.5)
    cleared = retry_walked(ends, st, given, cleared, p,
                           lambda j: _others_at(st, others, j + first))
    for j, c in enumerate(cleared, start=first):
        made[0][j], made[1][j] = c[0]
    frames, residuals = [], []
    for k in range(len(ends)):
        out = [*made[k], last.frames[k]]
        frames.append([o[0] for o in out])
        residuals.append(np.array([o[1] for o in out]))
    return Stage(frames=tuple(frames), residuals=tuple(residuals),
                 seconds=time.perf_counter() - t)
