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
    with_delta,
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

__all__ = ["EditParams", "EditResult", "Editor", "SegmentEdit", "edit_pair", "output_segments"]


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
    envelope_spacing : float, default: 0.01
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
    envelope_spacing: float = 0.01
    rotate: str = "facing"
    ik_tol: float = 1e-7
    ik_iter: int = 200

    def __post_init__(self) -> None:
        from mhvlib.editing.position import ROTATE

        if not isinstance(self.posture, PostureWeights):
            raise ParameterError("posture must be a PostureWeights")
        for name in ("distortion_threshold", "envelope_spacing", "ik_tol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ParameterError(f"{name} must be a positive number, got {v!r}")
        if not (np.isfinite(self.motion_lambda) and self.motion_lambda >= 0):
            raise ParameterError(f"motion_lambda must be >= 0, got {self.motion_lambda!r}")
        w = tuple(float(x) for x in self.motion_weights)
        if len(w) != 2 or min(w) < 0 or max(w) == 0:
            raise ParameterError(f"motion_weights must be two non-negative numbers, not both 0, "
                                 f"got {self.motion_weights!r}")
        object.__setattr__(self, "motion_weights", w)
        if self.rotate not in ROTATE:
            raise ParameterError(f"rotate must be one of {ROTATE}, got {self.rotate!r}")
        if int(self.ik_iter) < 1:
            raise ParameterError(f"ik_iter must be at least 1, got {self.ik_iter!r}")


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
        if any(x.stop != y.start for x, y in itertools.pairwise(segs)):
            raise ParameterError("given segments must follow each other, sharing boundaries")
        if segs[-1].stop >= len(video):
            raise ParameterError(f"segment {segs[-1].start}..{segs[-1].stop} exceeds the "
                                 f"{len(video)} frames of {video.name!r}")
        return segs  # they may start after frame 0: the edit then uses that part of the take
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


@dataclass(frozen=True, eq=False)
class _Posture:
    """Segment i after posture editing: what motion editing of any N_i starts from."""

    tracks: tuple[ContactTrack, ContactTrack]
    normal: np.ndarray
    posture: PostureResult
    deltas: tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
    starts: tuple[np.ndarray, np.ndarray]
    ends: tuple[np.ndarray, np.ndarray]
    gens: tuple[SurfaceSources, SurfaceSources]
    originals: tuple[list[Pose], list[Pose]]
    first: bool
    last: tuple[tuple[SurfaceFrame, float], tuple[SurfaceFrame, float]]
    """The segment's last disc (mesh, IK residual): independent of N_i."""
    seconds: float


@dataclass(frozen=True, eq=False)
class _Motion:
    discs: tuple[DiscResult, DiscResult]
    targets: tuple[np.ndarray, np.ndarray]
    poses: tuple[list[DiscPose], list[DiscPose]]
    seconds: float


@dataclass(frozen=True, eq=False)
class _Surface:
    frames: tuple[list[SurfaceFrame], list[SurfaceFrame]]
    residuals: tuple[np.ndarray, np.ndarray]
    seconds: float


class Editor:
    """An edit problem whose stages are cached: re-running only what a change invalidates.

    The inputs, their motion segments and MHVs are fixed at construction;
    :meth:`edit` takes the commands, the disc counts and the parameters.
    Every stage result is kept under a key of exactly what it depends on:

    * position editing: the first command's faces, the envelope spacing, ``rotate``;
    * posture editing of segment ``i`` (and its last disc, which does not depend
      on ``N_i``): position, the commands up to ``i``, the posture, IK and
      distortion parameters;
    * motion editing of segment ``i``: its posture key, ``N_i``, ``λ`` and the weights;
    * surface generation of segment ``i``: its motion key.

    So changing ``N_2`` re-runs motion editing and surface generation of
    segment 2 only (:attr:`ran` lists what the last call ran); this is what
    lets the notebook widgets answer while a slider moves.

    Parameters
    ----------
    a, b : Video3D
    interest_a, interest_b : Interest
    lateral : "palm", (3,) array, or a pair of them, default: "palm"
    segments_a, segments_b : boundaries or Segments, optional
    progress : callable, optional
    """

    def __init__(self, a: Video3D, b: Video3D, interest_a: Interest, interest_b: Interest,
                 lateral: object = "palm",
                 segments_a: Sequence[int] | Sequence[Segment] | None = None,
                 segments_b: Sequence[int] | Sequence[Segment] | None = None,
                 progress: Callable[[str], None] | None = None) -> None:
        if a.fps != b.fps:
            raise VideoError(f"A runs at {a.fps} fps and B at {b.fps} fps; resample one first")
        self.a, self.b = a, b
        self.interest_a, self.interest_b = interest_a, interest_b
        self.lateral = _laterals(lateral)
        self._say = progress or (lambda _msg: None)
        t = time.perf_counter()
        self.segments_a = _segments(a, interest_a, segments_a)
        self.segments_b = _segments(b, interest_b, segments_b)
        if len(self.segments_a) != len(self.segments_b):
            raise ParameterError(
                f"A has {len(self.segments_a)} motion segments and B {len(self.segments_b)}; "
                "the method pairs segments one to one (METHOD.md §5): give segment boundaries "
                "(segments_a / segments_b) so that both have the same number")
        self._say(f"segments: A {[s.n_frames for s in self.segments_a]}, "
                  f"B {[s.n_frames for s in self.segments_b]} frames")
        self.mhvs_a = build_mhvs(a, interest_a, self.segments_a)
        self.mhvs_b = build_mhvs(b, interest_b, self.segments_b)
        self.mhv_seconds = time.perf_counter() - t
        self.main_a = interest_a.main_indices(a.skeleton)
        self.main_b = interest_b.main_indices(b.skeleton)
        self._cache: dict = {}
        self._mhv_reported = False
        self.ran: list[str] = []

    @property
    def n_segments(self) -> int:
        return len(self.segments_a)

    def disc_ranges(self) -> list[tuple[int, int]]:
        """The allowed ``N_i`` per segment, ``[(lo, hi), ...]``."""
        return [(min(x.n_frames, y.n_frames), max(x.n_frames, y.n_frames))
                for x, y in zip(self.segments_a, self.segments_b)]

    def forget(self, stages: Sequence[str] = ("position", "posture", "motion", "surface"),
               segment: int | None = None) -> None:
        """Drop cached stage results (of one segment, 0-based, or all), e.g. to time a stage."""
        def hit(key: tuple) -> bool:
            if key[0] not in stages:
                return False
            if segment is None or key[0] == "position":
                return True
            i = key[1] if key[0] == "posture" else key[1][1]
            return i == segment

        self._cache = {k: v for k, v in self._cache.items() if not hit(k)}

    # ------------------------------------------------------------------ stages
    def _cached(self, key: tuple, name: str, make: Callable[[], object]) -> object:
        if key not in self._cache:
            self._cache[key] = make()
            self.ran.append(name)
        return self._cache[key]

    def _position(self, cmd: Command, p: EditParams) -> tuple:
        def make():
            t = time.perf_counter()
            self._say("position editing (facing, then planar ICP)")
            pos = edit_position(self.mhvs_a[0], self.mhvs_b[0], cmd.a, cmd.b, *self.lateral,
                                p.envelope_spacing, p.rotate)
            A = self.a.transformed(pos.transform)
            placed = tuple(m.transformed(pos.transform) for m in self.mhvs_a)
            return pos, A, placed, time.perf_counter() - t

        return self._cached(("position", cmd.a, cmd.b, p.envelope_spacing, p.rotate),
                            "position", make)

    def _posture_key(self, i: int, cmds: tuple[Command, ...], p: EditParams) -> tuple:
        return ("posture", i, cmds[0].a, cmds[0].b, cmds[:i + 1], p.envelope_spacing, p.rotate,
                p.posture, p.skip_posture, p.ik_tol, p.ik_iter, p.distortion_threshold)

    def _posture(self, i: int, cmds: tuple[Command, ...], p: EditParams) -> _Posture:
        return self._cached(self._posture_key(i, cmds, p), f"posture {i + 1}",
                            lambda: self._make_posture(i, cmds, p))

    def _make_posture(self, i: int, cmds: tuple[Command, ...], p: EditParams) -> _Posture:
        t = time.perf_counter()
        _, A, placed, _ = self._position(cmds[0], p)
        cmd = cmds[i]
        prev = self._posture(i - 1, cmds, p) if i > 0 else None
        ska, skb = self.a.skeleton, self.b.skeleton
        lat_a, lat_b = self.lateral
        sa, sb = self.segments_a[i], self.segments_b[i]
        poses_a = [A.frames[f].pose for f in sa.frames]
        poses_b = [self.b.frames[f].pose for f in sb.frames]
        ref = "median" if cmd.is_continuous else (-1 if cmd.contact_frames(2)[0] else 0)
        n_ab = pair_normal(placed[i], self.mhvs_b[i], cmd.a, cmd.b, lat_a, lat_b)
        ta = contact_track(ska, poses_a, placed[i], cmd.a, lat_a, ref, n_ab)
        tb = contact_track(skb, poses_b, self.mhvs_b[i], cmd.b, lat_b, ref, -n_ab)
        if prev is not None and cmds[i - 1].a is cmd.a:  # the same part keeps touching
            old = prev.tracks[0]
            ta = reattach(ta, ska, poses_a, placed[i], old.bones[0], old.local[-1])
        if prev is not None and cmds[i - 1].b is cmd.b:
            old = prev.tracks[1]
            tb = reattach(tb, skb, poses_b, self.mhvs_b[i], old.bones[0], old.local[-1])
        first = prev is None
        if first:
            zero_a = (np.zeros(3), np.zeros((ska.n_joints, 3)))
            zero_b = (np.zeros(3), np.zeros((skb.n_joints, 3)))
            st_a, st_b, delta_a, delta_b = poses_a[0], poses_b[0], zero_a, zero_b
        else:
            st_a, st_b = prev.last[0][0].frame.pose, prev.last[1][0].frame.pose
            delta_a, delta_b = prev.deltas
        side_a = make_side(ska, st_a, with_delta(poses_a[-1], delta_a), ta, self.main_a,
                           p.posture, first and cmd.uses_start, cmd.uses_end, first)
        side_b = make_side(skb, st_b, with_delta(poses_b[-1], delta_b), tb, self.main_b,
                           p.posture, first and cmd.uses_start, cmd.uses_end, first)
        self._say(f"segment {i + 1} ({cmd}): posture editing"
                  + (" skipped" if p.skip_posture else " (conjugate gradients)"))
        post = skip_posture(side_a, side_b) if p.skip_posture else edit_posture(
            side_a, side_b, cmd, p.posture)
        if first:  # the l_sub change of segment 1 holds for every later segment
            delta_a = (np.array(post.sub_delta_a[0]), np.array(post.sub_delta_a[1]))
            delta_b = (np.array(post.sub_delta_b[0]), np.array(post.sub_delta_b[1]))
            starts = (attached_point(ska, post.start_a, ta.bones[0], ta.local[0]),
                      attached_point(skb, post.start_b, tb.bones[0], tb.local[0]))
        else:  # the previous segment's last output
            starts = (prev.last[0][0].point, prev.last[1][0].point)
        ends = (attached_point(ska, post.end_a, ta.bones[-1], ta.local[-1]),
                attached_point(skb, post.end_b, tb.bones[-1], tb.local[-1]))
        if cmd.is_continuous or cmd.contact_frames(2)[0] == 1:  # the end frame touches
            meet = 0.5 * (ends[0] + ends[1])
            ends = (meet, meet.copy())
        if first and (cmd.is_continuous or cmd.contact_frames(2)[0] == 0):
            meet = 0.5 * (starts[0] + starts[1])
            starts = (meet, meet.copy())
        gens = (SurfaceSources(ska, [A.frames[f] for f in sa.frames],
                               self.interest_a.point_index(ska), self.main_a,
                               p.distortion_threshold, ta.points),
                SurfaceSources(skb, [self.b.frames[f] for f in sb.frames],
                               self.interest_b.point_index(skb), self.main_b,
                               p.distortion_threshold, tb.points))
        last = []
        for sk, tr, main, pose, end, gen in ((ska, ta, self.main_a, post.end_a, ends[0], gens[0]),
                                             (skb, tb, self.main_b, post.end_b, ends[1],
                                              gens[1])):
            res = solve_ik(sk, pose, int(tr.bones[-1]), end, main, tol=p.ik_tol,
                           max_iter=p.ik_iter, local_point=tr.local[-1])
            last.append(_surface(gen, tr, sk, main,
                                 DiscPose(res.pose, tr.n_discs - 1, res.residual,
                                          res.iterations), end, p))
        return _Posture((ta, tb), n_ab, post, (delta_a, delta_b), starts, ends, gens,
                        (poses_a, poses_b), first, (last[0], last[1]),
                        time.perf_counter() - t)

    def _motion(self, i: int, cmds: tuple[Command, ...], n: int, p: EditParams) -> _Motion:
        key = ("motion", self._posture_key(i, cmds, p), n, p.motion_lambda, p.motion_weights)
        return self._cached(key, f"motion {i + 1}", lambda: self._make_motion(i, cmds, n, p))

    def _make_motion(self, i: int, cmds: tuple[Command, ...], n: int, p: EditParams) -> _Motion:
        st = self._posture(i, cmds, p)
        t = time.perf_counter()
        cmd = cmds[i]
        ta, tb = st.tracks
        self._say(f"segment {i + 1}: motion editing, N = {n} "
                  f"(originals {ta.n_discs}, {tb.n_discs})")
        if cmd.is_continuous:
            da = db = optimise_discs(n, [ta.s, tb.s], p.motion_lambda, p.motion_weights)
            tg_a, tg_b = contact_targets([ta, tb], da.s, list(st.starts), list(st.ends), True)
        else:
            da = optimise_discs(n, [ta.s], p.motion_lambda)
            db = optimise_discs(n, [tb.s], p.motion_lambda)
            tg_a = contact_targets([ta], da.s, [st.starts[0]], [st.ends[0]], False)[0]
            tg_b = contact_targets([tb], db.s, [st.starts[1]], [st.ends[1]], False)[0]
        post = st.posture
        poses = []
        for sk, originals, tr, main, start, end, delta, s, tg in (
                (self.a.skeleton, st.originals[0], ta, self.main_a, post.start_a, post.end_a,
                 st.deltas[0], da.s, tg_a),
                (self.b.skeleton, st.originals[1], tb, self.main_b, post.start_b, post.end_b,
                 st.deltas[1], db.s, tg_b)):
            dp = disc_poses(sk, originals, tr, main, start, end, delta, s[:-1], tg[:-1],
                            not st.first, p.ik_tol, p.ik_iter, with_end=False)
            poses.append(dp)
        return _Motion((da, db), (tg_a, tg_b), (poses[0], poses[1]), time.perf_counter() - t)

    def _surface_stage(self, i: int, cmds: tuple[Command, ...], n: int, p: EditParams
                       ) -> _Surface:
        key = ("surface", self._posture_key(i, cmds, p), n, p.motion_lambda, p.motion_weights)
        return self._cached(key, f"surface {i + 1}",
                            lambda: self._make_surface(i, cmds, n, p))

    def _make_surface(self, i: int, cmds: tuple[Command, ...], n: int, p: EditParams
                      ) -> _Surface:
        st = self._posture(i, cmds, p)
        mo = self._motion(i, cmds, n, p)
        t = time.perf_counter()
        self._say(f"segment {i + 1}: surface generation ({n} frames each)")
        frames, residuals = [], []
        for c, (sk, tr, main) in enumerate(((self.a.skeleton, st.tracks[0], self.main_a),
                                            (self.b.skeleton, st.tracks[1], self.main_b))):
            out = []
            for k, (dp, tg) in enumerate(zip(mo.poses[c], mo.targets[c][:-1])):
                if k == 0 and not st.first:  # the previous segment's last frame
                    out.append(self._posture(i - 1, cmds, p).last[c])
                else:
                    out.append(_surface(st.gens[c], tr, sk, main, dp, tg, p))
            out.append(st.last[c])
            frames.append([o[0] for o in out])
            residuals.append(np.array([o[1] for o in out]))
        return _Surface((frames[0], frames[1]), (residuals[0], residuals[1]),
                        time.perf_counter() - t)

    # ------------------------------------------------------------------ the edit
    def edit(self, commands: Sequence[str | Command] | str, n_frames: Sequence[int],
             params: EditParams | None = None) -> EditResult:
        """Run (or reuse) every stage for these commands and disc counts.

        Raises
        ------
        ParameterError
            Commands and segments disagree in number, or an ``N_i`` is outside its range.
        """
        p = EditParams() if params is None else params
        t_all = time.perf_counter()
        self.ran = []
        cmds = _parse_commands(commands)
        try:
            ns = [int(n) for n in n_frames]
        except (TypeError, ValueError):
            raise ParameterError(f"n_frames must be integers, got {n_frames!r}") from None
        if len(cmds) != self.n_segments:
            raise ParameterError(
                f"A and B have {self.n_segments} motion segments, but {len(cmds)} commands were "
                "given; give one command per segment, or segment boundaries "
                "(segments_a / segments_b) that make as many segments as commands")
        if len(ns) != len(cmds):
            raise ParameterError(f"{len(cmds)} commands but {len(ns)} disc counts; give one N_i "
                                 "per segment")
        for i, (sa, sb, n) in enumerate(zip(self.segments_a, self.segments_b, ns)):
            check_disc_count(n, sa.n_frames, sb.n_frames, i)
        rt = {"mhv": 0.0 if self._mhv_reported else self.mhv_seconds}  # the first edit pays it
        self._mhv_reported = True
        pos, A, _, t_pos = self._position(cmds[0], p)
        rt["position"] = t_pos if "position" in self.ran else 0.0
        rt["posture"] = rt["motion"] = rt["surface"] = 0.0
        out_a: list = []
        out_b: list = []
        pts_a: list = []
        pts_b: list = []
        edits = []
        for i, (cmd, n, sa, sb) in enumerate(zip(cmds, ns, self.segments_a, self.segments_b)):
            n_ran = len(self.ran)
            st = self._posture(i, cmds, p)
            mo = self._motion(i, cmds, n, p)
            su = self._surface_stage(i, cmds, n, p)
            new = set(self.ran[n_ran:])
            seg_rt = {"posture": st.seconds if f"posture {i + 1}" in new else 0.0,
                      "motion": mo.seconds if f"motion {i + 1}" in new else 0.0,
                      "surface": su.seconds if f"surface {i + 1}" in new else 0.0}
            for k in seg_rt:
                rt[k] += seg_rt[k]
            sf_a, sf_b = su.frames
            skip = 0 if i == 0 else 1  # the shared boundary frame is the previous segment's
            out_a += [x.frame for x in sf_a[skip:]]
            out_b += [x.frame for x in sf_b[skip:]]
            pts_a += [x.point for x in sf_a[skip:]]
            pts_b += [x.point for x in sf_b[skip:]]
            da, db = mo.discs
            edits.append(SegmentEdit(
                cmd, n, sa.n_frames, sb.n_frames, st.tracks, st.normal, st.posture, da, db,
                mo.targets[0], mo.targets[1], su.residuals[0], su.residuals[1],
                np.array([sa.start + x.source for x in sf_a]),
                np.array([sb.start + x.source for x in sf_b]),
                tuple(tuple(sa.start + r for r in x.rejected) for x in sf_a),
                tuple(tuple(sb.start + r for r in x.rejected) for x in sf_b),
                np.array([x.distortion for x in sf_a]), np.array([x.distortion for x in sf_b]),
                np.array([x.over_threshold for x in sf_a]),
                np.array([x.over_threshold for x in sf_b]),
                np.array([x.point for x in sf_a]), np.array([x.point for x in sf_b]), seg_rt))
        out_segs = output_segments(ns)
        contact = np.unique(np.concatenate([s.start + c.contact_frames(s.n_frames)
                                            for s, c in zip(out_segs, cmds)]))
        rt["total"] = time.perf_counter() - t_all + rt["mhv"]
        ea = self.a.with_frames(out_a, name=f"{self.a.name} (edited)")
        eb = self.b.with_frames(out_b, name=f"{self.b.name} (edited)")
        self._say(f"done: {len(ea)} frames in {rt['total']:.2f} s")
        return EditResult(ea, eb, cmds, tuple(ns), out_segs, contact, np.array(pts_a),
                          np.array(pts_b), pos, tuple(edits), self.segments_a, self.segments_b,
                          self.mhvs_a, self.mhvs_b, A, self.interest_a, self.interest_b, rt,
                          self.a, self.b, p)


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

    Position editing once on all of A, then per segment posture editing,
    motion editing and surface generation (see :class:`Editor`, which this
    runs once).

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
        Boundary frames split the whole take; a sequence of consecutive
        :class:`~mhvlib.segmentation.Segment` may cover only part of it (the
        edit then uses those frames).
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
    ed = Editor(a, b, interest_a, interest_b, lateral, segments_a, segments_b, progress)
    return ed.edit(commands, n_frames, params)
