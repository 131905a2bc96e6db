"""The whole edit of METHOD.md §5 (figure 8): :func:`edit_pair`.

position editing once on all of A → for every segment, posture editing then
motion editing, each segment starting from the previous one's result →
surface generation.  The result holds the two edited videos of equal length
(``Σ N_i`` minus the shared boundary frames) and what every stage did.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from mhvlib.contact import Command
from mhvlib.editing.motion import (
    DiscPose,
    DiscResult,
    check_disc_count,
    contact_targets,
    disc_poses,
    optimise_discs,
)
from mhvlib.editing.position import PositionResult, edit_position
from mhvlib.editing.posture import (
    PostureResult,
    PostureWeights,
    edit_posture,
    make_side,
    skip_posture,
)
from mhvlib.editing.surface import DEFAULT_THRESHOLD, SurfaceFrame, SurfaceSources
from mhvlib.editing.track import (
    ContactTrack,
    attached_point,
    contact_track,
    pair_normal,
    reattach,
)
from mhvlib.errors import ParameterError, VideoError
from mhvlib.ik import solve_ik
from mhvlib.interest import Interest
from mhvlib.mhv import MHV, build_mhvs
from mhvlib.segmentation import Segment, segment_video, segments_from_boundaries
from mhvlib.skeleton import Pose
from mhvlib.video import Video3D

__all__ = ["EditParams", "EditResult", "SegmentEdit", "edit_pair", "output_segments"]


@dataclass(frozen=True)
class EditParams:
    """Every tunable of :func:`edit_pair`, with the defaults used to reproduce the paper.

    Attributes
    ----------
    posture : PostureWeights
        Weights of eq. 6-12.
    skip_posture : bool, default: False
        Skip posture editing (the paper did for the high five).
    motion_lambda : float, default: 0.01
        ``λ`` of eq. 14-19 (second-difference term).
    motion_weights : (2,) float, default: (1, 1)
        Weights of A's and B's originals in continuous motion editing.
    distortion_threshold : float, default: 0.02
        Surface generation (METHOD.md §5.4).
    envelope_spacing : float, default: 0.006
        Grid cell of the MHV envelopes used by position editing, metres.
    rotate : {"facing", "icp", "none"}, default: "facing"
        How position editing may turn A (see :func:`mhvlib.editing.position.edit_position`).
    ik_tol : float, default: 1e-7
        Metres.
    ik_iter : int, default: 200
    """

    posture: PostureWeights = field(default_factory=PostureWeights)
    skip_posture: bool = False
    motion_lambda: float = 0.01
    motion_weights: tuple[float, float] = (1.0, 1.0)
    distortion_threshold: float = DEFAULT_THRESHOLD
    envelope_spacing: float = 0.006
    rotate: str = "facing"
    ik_tol: float = 1e-7
    ik_iter: int = 200


@dataclass(frozen=True, eq=False)
class SegmentEdit:
    """What posture editing, motion editing and surface generation did to one segment.

    Attributes
    ----------
    command : Command
    n_frames : int
        ``N_i``.
    n_a, n_b : int
        The originals' disc counts ``N^A_i``, ``N^B_i``.
    tracks : (ContactTrack, ContactTrack)
        A's and B's original contact points (A in its edited placement).
    normal : (3,) float64
        The pair's contact normal, A towards B (:func:`~mhvlib.editing.track.pair_normal`).
    posture : PostureResult
    discs_a, discs_b : DiscResult
        New disc positions (the same object for continuous contact).
    targets_a, targets_b : (N, 3) float64
        Contact point target per new disc.
    ik_residual_a, ik_residual_b : (N,) float64
    sources_a, sources_b : (N,) int64
        Video frame of the original each output frame's mesh came from.
    rejected_a, rejected_b : tuple of tuple of int
        Video frames rejected for distortion, per output frame.
    distortion_a, distortion_b : (N,) float64
    over_threshold_a, over_threshold_b : (N,) bool
    points_a, points_b : (N, 3) float64
        Contact points carried by the output meshes.
    runtime_s : dict
    """

    command: Command
    n_frames: int
    n_a: int
    n_b: int
    tracks: tuple[ContactTrack, ContactTrack]
    normal: np.ndarray
    posture: PostureResult
    discs_a: DiscResult
    discs_b: DiscResult
    targets_a: np.ndarray
    targets_b: np.ndarray
    ik_residual_a: np.ndarray
    ik_residual_b: np.ndarray
    sources_a: np.ndarray
    sources_b: np.ndarray
    rejected_a: tuple[tuple[int, ...], ...]
    rejected_b: tuple[tuple[int, ...], ...]
    distortion_a: np.ndarray
    distortion_b: np.ndarray
    over_threshold_a: np.ndarray
    over_threshold_b: np.ndarray
    points_a: np.ndarray
    points_b: np.ndarray
    runtime_s: dict


@dataclass(frozen=True, eq=False)
class EditResult:
    """Outcome of :func:`edit_pair`.

    Attributes
    ----------
    a, b : Video3D
        The edited videos, of equal length.
    commands : tuple of Command
    n_frames : tuple of int
        ``N_i`` per segment.
    segments : tuple of Segment
        The output's segments (consecutive ones share their boundary frame).
    contact_frames : (k,) int64
        Output frames that must be in contact (METHOD.md §4).
    points_a, points_b : (F, 3) float64
        Contact points carried by the output meshes, per output frame.
    position : PositionResult
    segment_edits : tuple of SegmentEdit
    input_segments_a, input_segments_b : tuple of Segment
    mhvs_a, mhvs_b : tuple of MHV
        The inputs' MHVs (A's in its original placement).
    placed_a : Video3D
        A after position editing.
    interest_a, interest_b : Interest
    runtime_s : dict
        Seconds per stage and ``total``.
    original_a, original_b : Video3D
        The inputs as given.
    params : EditParams
    """

    a: Video3D
    b: Video3D
    commands: tuple[Command, ...]
    n_frames: tuple[int, ...]
    segments: tuple[Segment, ...]
    contact_frames: np.ndarray
    points_a: np.ndarray
    points_b: np.ndarray
    position: PositionResult
    segment_edits: tuple[SegmentEdit, ...]
    input_segments_a: tuple[Segment, ...]
    input_segments_b: tuple[Segment, ...]
    mhvs_a: tuple[MHV, ...]
    mhvs_b: tuple[MHV, ...]
    placed_a: Video3D
    interest_a: Interest
    interest_b: Interest
    runtime_s: dict
    original_a: Video3D
    original_b: Video3D
    params: EditParams

    @property
    def n_output_frames(self) -> int:
        return len(self.a)

    @property
    def contact_gap(self) -> np.ndarray:
        """Distance between the contact points on the contact frames, metres, ``(k,)``."""
        f = self.contact_frames
        return np.linalg.norm(self.points_a[f] - self.points_b[f], axis=1)


def output_segments(n_frames: Sequence[int]) -> tuple[Segment, ...]:
    """Output segments for disc counts ``N_i`` sharing boundaries: ``Σ N_i − (k − 1)`` frames.

    Examples
    --------
    >>> [(s.start, s.stop) for s in output_segments([13, 11])]
    [(0, 12), (12, 22)]
    """
    out, start = [], 0
    for n in n_frames:
        out.append(Segment(start, start + int(n) - 1))
        start += int(n) - 1
    return tuple(out)


def _segments(video: Video3D, interest: Interest,
              given: Sequence[int] | Sequence[Segment] | None) -> tuple[Segment, ...]:
    if given is None:
        return segment_video(video, interest)
    given = list(given)
    if given and all(isinstance(s, Segment) for s in given):
        segs = tuple(given)
        if segs[0].start != 0 or any(x.stop != y.start for x, y in itertools.pairwise(segs)):
            raise ParameterError("given segments must start at frame 0 and share boundaries")
        return segs
    return segments_from_boundaries([int(x) for x in given], len(video))


def _laterals(lateral: object) -> tuple[object, object]:
    if isinstance(lateral, tuple) and len(lateral) == 2:
        return lateral
    return lateral, lateral


def _parse_commands(commands: Sequence[str | Command] | str) -> tuple[Command, ...]:
    if isinstance(commands, str):
        commands = [c for c in commands.replace(";", " ").split() if c]
    cmds = tuple(Command.parse(c) for c in commands)
    if not cmds:
        raise ParameterError("give one editing command per segment, e.g. ['C0,0', 'C0,0']")
    return cmds


def _with_delta(pose: Pose, delta: tuple[np.ndarray, np.ndarray]) -> Pose:
    return Pose(pose.root_translation + delta[0], pose.rotations + delta[1])


def _surface(gen: SurfaceSources, track: ContactTrack, skeleton, main, dp: DiscPose,
             target: np.ndarray, params: EditParams) -> tuple[SurfaceFrame, float]:
    """The mesh of one disc; if another source than IK's is used, re-aim its contact point."""
    sf = gen.deform(dp.pose, first=dp.source)
    residual = dp.residual
    if sf.source != dp.source:
        res = solve_ik(skeleton, dp.pose, int(track.bones[sf.source]), target, main,
                       tol=params.ik_tol, max_iter=params.ik_iter,
                       local_point=track.local[sf.source])
        sf = gen.deform(res.pose, first=sf.source)
        residual = res.residual
    return sf, residual


def edit_pair(
    a: Video3D,
    b: Video3D,
    commands: Sequence[str | Command] | str,
    n_frames: Sequence[int],
    interest_a: Interest,
    interest_b: Interest,
    lateral: object = "palm",
    segments_a: Sequence[int] | Sequence[Segment] | None = None,
    segments_b: Sequence[int] | Sequence[Segment] | None = None,
    params: EditParams | None = None,
    progress: Callable[[str], None] | None = None,
) -> EditResult:
    """Edit two separately captured videos into one consistent contact (METHOD.md §5).

    Parameters
    ----------
    a, b : Video3D
        The two performers; B stays where it was captured, A is moved.
    commands : sequence of str or Command, or one string
        One editing command per segment pair, e.g. ``["C0,0", "C0,0"]`` or ``"C0,0;C0,0"``.
    n_frames : sequence of int
        The common disc count ``N_i`` per segment, each within the originals'.
    interest_a, interest_b : Interest
        The interest volumes (e.g. ``performer.hand("r")``).
    lateral : "palm", (3,) array, or a pair of them, default: "palm"
        Which side of a ``0`` contact face touches (per performer as a pair).
    segments_a, segments_b : boundaries or Segments, optional
        Motion segments; default: automatic (:func:`mhvlib.segmentation.segment_video`).
    params : EditParams, optional
    progress : callable, optional
        Called with a short message at every stage.

    Returns
    -------
    EditResult

    Raises
    ------
    ParameterError
        Commands and segments disagree in number, or an ``N_i`` is outside its range.
    """
    p = EditParams() if params is None else params
    say = progress or (lambda _msg: None)
    t_all = time.perf_counter()
    cmds = _parse_commands(commands)
    ns = [int(n) for n in n_frames]
    if len(ns) != len(cmds):
        raise ParameterError(f"{len(cmds)} commands but {len(ns)} disc counts; give one N_i "
                             "per segment")
    if a.fps != b.fps:
        raise VideoError(f"A runs at {a.fps} fps and B at {b.fps} fps; resample one first")
    lat_a, lat_b = _laterals(lateral)
    rt: dict[str, float] = {}

    t = time.perf_counter()
    segs_a, segs_b = _segments(a, interest_a, segments_a), _segments(b, interest_b, segments_b)
    if len(segs_a) != len(cmds) or len(segs_b) != len(cmds):
        raise ParameterError(
            f"A has {len(segs_a)} motion segments and B {len(segs_b)}, but {len(cmds)} commands "
            "were given; the method pairs segments one to one (METHOD.md §5): give segment "
            "boundaries (segments_a / segments_b) or one command per segment")
    for i, (sa, sb, n) in enumerate(zip(segs_a, segs_b, ns)):
        check_disc_count(n, sa.n_frames, sb.n_frames, i)
    say(f"segments: A {[s.n_frames for s in segs_a]}, B {[s.n_frames for s in segs_b]} frames")
    mhvs_a, mhvs_b = build_mhvs(a, interest_a, segs_a), build_mhvs(b, interest_b, segs_b)
    rt["mhv"] = time.perf_counter() - t

    t = time.perf_counter()
    say("position editing (planar ICP)")
    pos = edit_position(mhvs_a[0], mhvs_b[0], cmds[0].a, cmds[0].b, lat_a, lat_b,
                        p.envelope_spacing, p.rotate)
    A = a.transformed(pos.transform)
    placed = tuple(m.transformed(pos.transform) for m in mhvs_a)
    rt["position"] = time.perf_counter() - t

    ska, skb = a.skeleton, b.skeleton
    main_a, main_b = interest_a.main_indices(ska), interest_b.main_indices(skb)
    out_a: list = []
    out_b: list = []
    pts_a: list = []
    pts_b: list = []
    edits = []
    delta_a = (np.zeros(3), np.zeros((ska.n_joints, 3)))
    delta_b = (np.zeros(3), np.zeros((skb.n_joints, 3)))
    prev: tuple[Pose, Pose] | None = None
    rt["posture"] = rt["motion"] = rt["surface"] = 0.0
    for i, (cmd, n, sa, sb) in enumerate(zip(cmds, ns, segs_a, segs_b)):
        seg_rt: dict[str, float] = {}
        t = time.perf_counter()
        poses_a = [A.frames[f].pose for f in sa.frames]
        poses_b = [b.frames[f].pose for f in sb.frames]
        ref = "median" if cmd.is_continuous else (-1 if cmd.contact_frames(2)[0] else 0)
        n_ab = pair_normal(placed[i], mhvs_b[i], cmd.a, cmd.b, lat_a, lat_b)
        ta = contact_track(ska, poses_a, placed[i], cmd.a, lat_a, ref, n_ab)
        tb = contact_track(skb, poses_b, mhvs_b[i], cmd.b, lat_b, ref, -n_ab)
        if edits and edits[-1].command.a is cmd.a:  # the same part of the hand keeps touching
            old = edits[-1].tracks[0]
            ta = reattach(ta, ska, poses_a, placed[i], old.bones[0], old.local[-1])
        if edits and edits[-1].command.b is cmd.b:
            old = edits[-1].tracks[1]
            tb = reattach(tb, skb, poses_b, mhvs_b[i], old.bones[0], old.local[-1])
        first = prev is None
        st_a = poses_a[0] if first else prev[0]
        st_b = poses_b[0] if first else prev[1]
        side_a = make_side(ska, st_a, _with_delta(poses_a[-1], delta_a), ta, main_a, p.posture,
                           first and cmd.uses_start, cmd.uses_end, first)
        side_b = make_side(skb, st_b, _with_delta(poses_b[-1], delta_b), tb, main_b, p.posture,
                           first and cmd.uses_start, cmd.uses_end, first)
        say(f"segment {i + 1} ({cmd}): posture editing"
            + (" skipped" if p.skip_posture else " (conjugate gradients)"))
        post = skip_posture(side_a, side_b) if p.skip_posture else edit_posture(
            side_a, side_b, cmd, p.posture)
        if first:
            delta_a = (np.array(post.sub_delta_a[0]), np.array(post.sub_delta_a[1]))
            delta_b = (np.array(post.sub_delta_b[0]), np.array(post.sub_delta_b[1]))
        seg_rt["posture"] = time.perf_counter() - t

        t = time.perf_counter()
        say(f"segment {i + 1}: motion editing, N = {n} (originals {sa.n_frames}, {sb.n_frames})")
        ends = {
            "a": (attached_point(ska, post.start_a, ta.bones[0], ta.local[0]),
                  attached_point(ska, post.end_a, ta.bones[-1], ta.local[-1])),
            "b": (attached_point(skb, post.start_b, tb.bones[0], tb.local[0]),
                  attached_point(skb, post.end_b, tb.bones[-1], tb.local[-1])),
        }
        if not first:  # the start is the previous segment's output
            ends["a"] = (pts_a[-1], ends["a"][1])
            ends["b"] = (pts_b[-1], ends["b"][1])
        if cmd.is_continuous:
            da = db = optimise_discs(n, [ta.s, tb.s], p.motion_lambda, p.motion_weights)
            tg_a, tg_b = contact_targets([ta, tb], da.s, [ends["a"][0], ends["b"][0]],
                                         [ends["a"][1], ends["b"][1]], True)
        else:
            da = optimise_discs(n, [ta.s], p.motion_lambda)
            db = optimise_discs(n, [tb.s], p.motion_lambda)
            tg_a = contact_targets([ta], da.s, [ends["a"][0]], [ends["a"][1]], False)[0]
            tg_b = contact_targets([tb], db.s, [ends["b"][0]], [ends["b"][1]], False)[0]
            # the touching frame: both meet at the mean of their edited contact points
            k = int(cmd.contact_frames(n)[0])
            meet = 0.5 * (tg_a[k] + tg_b[k])
            if not (k == 0 and not first):
                tg_a[k] = tg_b[k] = meet
        dp_a = disc_poses(ska, poses_a, ta, main_a, post.start_a, post.end_a, delta_a, da.s,
                          tg_a, not first, p.ik_tol, p.ik_iter)
        dp_b = disc_poses(skb, poses_b, tb, main_b, post.start_b, post.end_b, delta_b, db.s,
                          tg_b, not first, p.ik_tol, p.ik_iter)
        seg_rt["motion"] = time.perf_counter() - t

        t = time.perf_counter()
        say(f"segment {i + 1}: surface generation ({n} frames each)")
        gen_a = SurfaceSources(ska, [A.frames[f] for f in sa.frames], interest_a.point_index(ska),
                               main_a, p.distortion_threshold, ta.points)
        gen_b = SurfaceSources(skb, [b.frames[f] for f in sb.frames], interest_b.point_index(skb),
                               main_b, p.distortion_threshold, tb.points)
        res_a = [_surface(gen_a, ta, ska, main_a, d, tg, p) for d, tg in zip(dp_a, tg_a)]
        res_b = [_surface(gen_b, tb, skb, main_b, d, tg, p) for d, tg in zip(dp_b, tg_b)]
        seg_rt["surface"] = time.perf_counter() - t
        sf_a = [r[0] for r in res_a]
        sf_b = [r[0] for r in res_b]
        skip = 0 if first else 1  # the shared boundary frame is the previous segment's
        out_a += [s.frame for s in sf_a[skip:]]
        out_b += [s.frame for s in sf_b[skip:]]
        pts_a += [s.point for s in sf_a[skip:]]
        pts_b += [s.point for s in sf_b[skip:]]
        prev = (sf_a[-1].frame.pose, sf_b[-1].frame.pose)
        edits.append(SegmentEdit(
            cmd, n, sa.n_frames, sb.n_frames, (ta, tb), n_ab, post, da, db, tg_a, tg_b,
            np.array([r[1] for r in res_a]), np.array([r[1] for r in res_b]),
            np.array([sa.start + x.source for x in sf_a]),
            np.array([sb.start + x.source for x in sf_b]),
            tuple(tuple(sa.start + r for r in x.rejected) for x in sf_a),
            tuple(tuple(sb.start + r for r in x.rejected) for x in sf_b),
            np.array([x.distortion for x in sf_a]), np.array([x.distortion for x in sf_b]),
            np.array([x.over_threshold for x in sf_a]),
            np.array([x.over_threshold for x in sf_b]),
            np.array([x.point for x in sf_a]), np.array([x.point for x in sf_b]), seg_rt))
        for k in ("posture", "motion", "surface"):
            rt[k] += seg_rt[k]

    out_segs = output_segments(ns)
    contact = np.unique(np.concatenate([s.start + c.contact_frames(s.n_frames)
                                        for s, c in zip(out_segs, cmds)]))
    rt["total"] = time.perf_counter() - t_all
    ea = a.with_frames(out_a, name=f"{a.name} (edited)")
    eb = b.with_frames(out_b, name=f"{b.name} (edited)")
    say(f"done: {len(ea)} frames in {rt['total']:.2f} s")
    return EditResult(ea, eb, cmds, tuple(ns), out_segs, contact, np.array(pts_a),
                      np.array(pts_b), pos, tuple(edits), segs_a, segs_b, mhvs_a, mhvs_b, A,
                      interest_a, interest_b, rt, a, b, p)
