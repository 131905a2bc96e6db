"""What the paper's figures show, as numbers (docs/method.md §6).

For a pair of played videos (the edited result, or a baseline made of the
original frames) and the frames that must touch:

* **contact gap**: distance between A's and B's contact points (the points
  of the hand that should touch, carried by each mesh);
* **surface gap**: closest distance between A's and B's interest volumes
  (``0`` when they touch or overlap), from the meshes alone;
* **penetration**: how deep either body's vertices are inside the other
  body (``igl.signed_distance`` with winding-number sign, negative inside);
* for the edit: joint-angle change from the source frames, the
  second-difference (kinematics) error of eq. 16, the edge-length
  distortion, whether the joint limits hold, the runtime per stage.

The two baselines of docs/method.md §6 are the originals as captured (A not
moved): **simultaneous** playback (frame ``k`` of each, the shorter holding
its last frame) and **duration-matched** playback (each original stretched
uniformly to the output's length).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib._arrays import row_norms
from mhvlib.editing.result import EditResult
from mhvlib.editing.scene import laterals
from mhvlib.editing.track import contact_track
from mhvlib.errors import ParameterError
from mhvlib.interest import Interest
from mhvlib.meshing import submesh
from mhvlib.physical import penetration
from mhvlib.queries import QueryCache
from mhvlib.skinning import edges
from mhvlib.transforms import rotation_angles_deg
from mhvlib.video import Frame, Video3D

__all__ = [
    "PairMetrics",
    "baseline_frames",
    "contact_gaps",
    "contact_normal_angles",
    "edit_report",
    "interpolated_original",
    "joint_change_deg",
    "motion_report",
    "original_contact_points",
    "oscillation_period",
    "pair_metrics",
    "penetration_depth",
    "physical_report",
    "played_frames",
    "rotation_angles_deg",
    "surface_gap",
    "touched_bones",
]

PLAYBACK = ("simultaneous", "duration_matched")


def played_frames(n_source: int, n_out: int, mode: str) -> np.ndarray:
    """Which source frame plays at each of ``n_out`` output frames, ``(n_out,) int64``.

    ``"simultaneous"``: frame ``k`` (the last frame held when the source is
    shorter); ``"duration_matched"``: the source stretched uniformly to
    ``n_out`` frames (nearest frame).

    Examples
    --------
    >>> played_frames(3, 5, "simultaneous").tolist()
    [0, 1, 2, 2, 2]
    >>> played_frames(3, 5, "duration_matched").tolist()
    [0, 0, 1, 1, 2]
    """
    k = np.arange(int(n_out))
    if mode == "simultaneous":
        return np.minimum(k, int(n_source) - 1)
    if mode == "duration_matched":
        if n_out < 2:
            return np.zeros(int(n_out), dtype=np.int64)
        return np.rint(k * (n_source - 1) / (n_out - 1) - 1e-9).astype(np.int64)
    raise ParameterError(f"playback mode must be one of {PLAYBACK}, got {mode!r}")


def baseline_frames(result: EditResult, mode: str) -> tuple[np.ndarray, np.ndarray]:
    """The input frames each baseline plays at every output frame, for A and B.

    Over the part of each take that was edited (its first segment's start to
    its last segment's end; the whole take unless segments said otherwise).
    """
    out = []
    for _, part in result.end_parts():
        start, stop = part.segments[0].start, part.segments[-1].stop
        out.append(start + played_frames(stop - start + 1, result.n_output_frames, mode))
    return out[0], out[1]


def penetration_depth(a: Frame, b: Frame, cache: QueryCache | None = None) -> float:
    """Deepest vertex of either mesh inside the other, metres (0 when apart);
    see :func:`mhvlib.physical.penetration`."""
    return penetration(a, b, cache)[0]


def surface_gap(a: Frame, b: Frame, mask_a: np.ndarray, mask_b: np.ndarray,
                cache: QueryCache | None = None) -> float:
    """Closest distance between two interest volumes' surfaces, metres (0 when touching).

    Triangle to triangle, exactly: between two triangles that do not cross, the closest
    points are a vertex and the other's triangle, or two edges; so the result is the
    least of every vertex against the other surface's triangles and of the edges near
    the other surface against each other (:func:`segment_distances`).  Vertices alone
    would measure two surfaces touching inside their triangles as the distance from a
    vertex to the other, centimetres on coarse meshes.  Zero when a vertex of A's
    volume is inside B (``cache``: the frames' queries, shared with
    :func:`~mhvlib.physical.penetration`).
    """
    import igl

    Va, Fa = submesh(a.vertices, a.faces, mask_a)
    Vb, Fb = submesh(b.vertices, b.faces, mask_b)
    if len(Fa) == 0 or len(Fb) == 0:
        return float("nan")
    if (cache or QueryCache())(b).vertices_inside(a)[mask_a].any():
        return 0.0
    d1, _, _ = igl.point_mesh_squared_distance(Va, Vb, Fb)
    d2, _, _ = igl.point_mesh_squared_distance(Vb, Va, Fa)
    gap = float(np.sqrt(min(d1.min(), d2.min())))
    if gap == 0.0:
        return gap
    ea, eb = edges(Fa), edges(Fb)
    reach = gap + max(_longest(Va, ea), _longest(Vb, eb))
    ea = ea[(np.sqrt(d1)[ea] <= reach).any(axis=1)]  # edges that can come closer than gap
    eb = eb[(np.sqrt(d2)[eb] <= reach).any(axis=1)]
    if len(ea) and len(eb):  # segment_distances' minimum, compiled: no (n, m, 3) temporaries
        from mhvlib._kernels import min_segment_distance

        gap = min(gap, float(min_segment_distance(
            np.ascontiguousarray(Va[ea[:, 0]]), np.ascontiguousarray(Va[ea[:, 1]]),
            np.ascontiguousarray(Vb[eb[:, 0]]), np.ascontiguousarray(Vb[eb[:, 1]]))))
    return gap


def _longest(V: np.ndarray, e: np.ndarray) -> float:
    return float(row_norms(V[e[:, 0]] - V[e[:, 1]]).max())


def segment_distances(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
                      ) -> np.ndarray:
    """Closest distance between every segment ``p0 p1`` and every segment ``q0 q1``.

    Parameters
    ----------
    p0, p1 : (n, 3) float
    q0, q1 : (m, 3) float

    Returns
    -------
    (n, m) float64

    Examples
    --------
    >>> segment_distances(np.array([[-1.0, 0, 0]]), np.array([[1.0, 0, 0]]),
    ...                   np.array([[0.0, -1, 0.5]]), np.array([[0.0, 1, 0.5]])).tolist()
    [[0.5]]
    """
    d1 = (p1 - p0)[:, None, :]
    d2 = (q1 - q0)[None, :, :]
    r = p0[:, None, :] - q0[None, :, :]
    shape = r.shape[:2]
    a = np.broadcast_to(np.sum(d1 * d1, axis=2), shape)
    e = np.broadcast_to(np.sum(d2 * d2, axis=2), shape)
    f = np.sum(d2 * r, axis=2)
    c = np.sum(d1 * r, axis=2)
    b = np.sum(d1 * d2, axis=2)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 1e-18, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        s = np.where((e <= 1e-18) & (a > 1e-18), np.clip(-c / a, 0.0, 1.0), s)  # q a point
        t = np.where(e > 1e-18, (b * s + f) / e, 0.0)
        s = np.where(t < 0, np.where(a > 1e-18, np.clip(-c / a, 0, 1), 0.0), s)
        s = np.where(t > 1, np.where(a > 1e-18, np.clip((b - c) / a, 0, 1), 0.0), s)
    t = np.clip(t, 0.0, 1.0)
    diff = r + s[..., None] * d1 - t[..., None] * d2
    return np.linalg.norm(diff, axis=2)


@dataclass(frozen=True, eq=False)
class PairMetrics:
    """Contact measures of one played pair on its contact frames.

    Attributes
    ----------
    frames : (k,) int64
        The output frames measured.
    contact_gap, surface_gap, penetration : (k,) float64
        Metres.
    penetrating : (k,) float64
        Share of both bodies' vertices inside the other.
    """

    frames: np.ndarray
    contact_gap: np.ndarray
    surface_gap: np.ndarray
    penetration: np.ndarray
    penetrating: np.ndarray

    def as_dict(self) -> dict:
        mm = 1000.0
        return {
            "frames": self.frames.tolist(),
            "contact_gap_mm": (self.contact_gap * mm).round(3).tolist(),
            "max_contact_gap_mm": round(float(self.contact_gap.max() * mm), 3),
            "surface_gap_mm": (self.surface_gap * mm).round(3).tolist(),
            "max_surface_gap_mm": round(float(np.nanmax(self.surface_gap) * mm), 3),
            "penetration_mm": (self.penetration * mm).round(3).tolist(),
            "max_penetration_mm": round(float(self.penetration.max() * mm), 3),
            "penetrating_fraction": self.penetrating.round(6).tolist(),
        }


def pair_metrics(frames_a: list[Frame], frames_b: list[Frame], points_a: np.ndarray,
                 points_b: np.ndarray, contact_frames: np.ndarray, interest_a: Interest,
                 interest_b: Interest, video_a: Video3D, video_b: Video3D,
                 cache: QueryCache | None = None) -> PairMetrics:
    """Contact gap, surface gap and penetration on the contact frames of a played pair.

    Parameters
    ----------
    frames_a, frames_b : list of Frame, length F
        The played frames.
    points_a, points_b : (F, 3) float
        Their contact points.
    contact_frames : (k,) int
    interest_a, interest_b : Interest
    video_a, video_b : Video3D
        For the skeletons.
    cache : QueryCache, optional
        The frames' search trees, kept across calls that meet the same frames.
    """
    cf = np.asarray(contact_frames, dtype=np.int64)
    gap = np.linalg.norm(points_a[cf] - points_b[cf], axis=1)
    cache = cache or QueryCache()
    sg, pen, frac = [], [], []
    for k in cf:
        fa, fb = frames_a[k], frames_b[k]
        sg.append(surface_gap(fa, fb, interest_a.vertex_mask(fa, video_a.skeleton),
                              interest_b.vertex_mask(fb, video_b.skeleton), cache))
        depth, share = penetration(fa, fb, cache=cache)
        pen.append(depth)
        frac.append(share)
    return PairMetrics(cf, gap, np.array(sg), np.array(pen), np.array(frac))


def original_contact_points(result: EditResult, lateral: object | None = None
                            ) -> tuple[np.ndarray, np.ndarray]:
    """Contact point of every original frame of A and B (as captured), ``(F_A, 3), (F_B, 3)``.

    Each frame takes the contact face of its segment's command (a boundary
    frame: of the earlier segment), with the same contact-point rule as the
    edit (the pair's contact normal turned back into each capture's frame).

    Parameters
    ----------
    result : EditResult
    lateral : "palm", (3,) array, or a pair of them, optional
        Default: the laterals the edit used.
    """
    ends = result.end_parts()
    lat = (tuple(part.lateral for _, part in ends) if lateral is None
           else laterals(lateral, len(ends)))
    out = []
    for c, (perf, part) in enumerate(ends):
        src = result.performers[perf].video
        pts = np.zeros((len(src), 3))
        for i in reversed(range(len(part.segments))):  # earlier segments overwrite boundaries
            cmd = result.commands[i]
            seg = part.segments[i]
            n = result.segment_edits[i].normal
            n = result.position.transform[:3, :3].T @ n if c == 0 else -n  # as captured
            tr = contact_track(src.skeleton, [src.frames[f].pose for f in seg.frames],
                               part.mhvs[i], (cmd.a, cmd.b)[c], lat[c], cmd.contact_reference, n)
            pts[seg.start:seg.stop + 1] = tr.points
        out.append(pts)
    return out[0], out[1]


def oscillation_period(signal: np.ndarray, fps: float, shortest: float = 0.3,
                       longest: float = 1.2, steps: int = 451) -> float:
    """The period of a back-and-forth motion in a signal, seconds (a rub's, a wave's).

    The straight-line trend is removed and the period of most power is taken from the
    Lomb-Scargle periodogram (:func:`scipy.signal.lombscargle`) over ``steps`` periods
    from ``shortest`` to ``longest`` seconds: a least-squares sine fit per period, which
    holds on the two or three cycles a take has, where the autocorrelation's peaks are
    not yet sharp.

    Parameters
    ----------
    signal : (F,) float
        E.g. a hand's height over the frames of the motion.
    fps : float
    shortest, longest : float, default: 0.3, 1.2
        Seconds.
    steps : int, default: 451

    Examples
    --------
    >>> t = np.arange(40) / 20.0
    >>> round(oscillation_period(0.02 * np.sin(2 * np.pi * t / 0.58) + 0.1 * t, 20.0), 2)
    0.58
    """
    from scipy.signal import lombscargle

    x = np.asarray(signal, dtype=np.float64)
    if x.ndim != 1 or len(x) < 4 or not np.isfinite(x).all():
        raise ParameterError(f"a period needs a finite 1-D signal of 4 samples or more, got "
                             f"shape {x.shape}")
    if not (fps > 0 and 0 < shortest < longest):
        raise ParameterError(f"give fps > 0 and 0 < shortest < longest, got {fps}, "
                             f"{shortest}, {longest}")
    t = np.arange(len(x)) / float(fps)
    x = x - np.polyval(np.polyfit(t, x, 1), t)
    periods = np.linspace(shortest, longest, int(steps))
    power = lombscargle(t, x - x.mean(), 2 * np.pi / periods)
    return float(periods[int(np.argmax(power))])


def touched_bones(frames_a: Sequence[Frame], masks_a: Sequence[np.ndarray],
                  frames_b: Sequence[Frame], names: Sequence[str], radius: float = 0.01
                  ) -> dict[str, float]:
    """Where a part of A touches B: the share of B's vertices within ``radius`` of the
    part's, by B's dominant bone, over the frames given (largest first).

    The surface gap reads a part touching the partner anywhere as on (a vertex inside the
    body is 0); this says where: on the shoulder rub, a hand on B's ``RightShoulder`` and
    ``RightArm`` (the top of the shoulder) or on ``Spine`` (the upper back beside it).

    Parameters
    ----------
    frames_a, frames_b : sequence of Frame
        A's and B's frames at the same instants.
    masks_a : sequence of (n_i,) bool
        Per frame of A, the part's vertices.
    names : sequence of str
        B's joint names.
    radius : float, default: 0.01
        Metres.

    Returns
    -------
    dict
        Bone name to share (summing to 1); empty when nothing is within ``radius``.
    """
    from scipy.spatial import cKDTree

    counts = np.zeros(len(names))
    for fa, mask, fb in zip(frames_a, masks_a, frames_b):
        P = fa.vertices[np.asarray(mask, bool)]
        if not len(P):
            continue
        near = cKDTree(P).query(fb.vertices, distance_upper_bound=radius)[0] <= radius
        counts += np.bincount(fb.bone_labels()[near], minlength=len(names))
    total = counts.sum()
    order = np.argsort(-counts, kind="stable")
    return {} if total == 0 else {str(names[j]): round(float(counts[j] / total), 4)
                                  for j in order if counts[j] > 0}


def interpolated_original(rotations: np.ndarray, s_old: np.ndarray, s_new: np.ndarray
                          ) -> np.ndarray:
    """An original's joint rotations at new disc positions, linearly between its discs.

    Parameters
    ----------
    rotations : (N_c, J, 3) float
        The original segment's rotation vectors per disc.
    s_old : (N_c,) float
        Its normalised disc positions (non-decreasing).
    s_new : (N,) float

    Returns
    -------
    (N, J, 3) float64
    """
    j = np.clip(np.searchsorted(s_old, s_new, side="right") - 1, 0, len(s_old) - 2)
    span = np.maximum(s_old[j + 1] - s_old[j], 1e-12)
    w = np.clip((s_new - s_old[j]) / span, 0.0, 1.0)[:, None, None]
    return (1 - w) * rotations[j] + w * rotations[j + 1]


def joint_change_deg(result: EditResult) -> float:
    """Largest joint-angle change from the original at the same place along the axis, degrees.

    Output frame ``k`` of a segment sits at disc position ``s(k)``; the
    original's pose there is interpolated between its two discs around
    ``s(k)`` (:func:`interpolated_original`), so a retimed but otherwise
    unchanged motion measures 0; discs that follow the original's own time
    (:func:`~mhvlib.editing.motion.time_discs`) are compared with the frame they start from.
    Every joint but the root (which position editing turns) counts
    (:func:`rotation_angles_deg`).
    """
    worst = 0.0
    for c, (perf, part) in enumerate(result.end_parts()):
        video, source = result.videos[perf], result.placed[perf]
        start = 0
        for e, seg in zip(result.segment_edits, part.segments):
            d = e.ends[c].discs
            s_new = d.s
            rot = source.rotations[seg.start:seg.stop + 1]
            if d.frames is None:
                ref = interpolated_original(rot, e.ends[c].track.s, s_new)
            else:  # discs in the original's own time (a kept, timed or sliding end): the
                # frame each started from (between two frames a captured flip of an
                # unedited joint, a thumb through 180°, would read as a change)
                ref = rot[np.rint(d.frames).astype(np.int64)]
            out = video.rotations[start:start + len(s_new)]
            worst = max(worst, float(rotation_angles_deg(ref[:, 1:], out[:, 1:]).max()))
            start += len(s_new) - 1
    return worst


def _limits_hold(video: Video3D, tol: float = 1e-9) -> bool:
    r = video.rotations
    sk = video.skeleton
    return bool(np.all(r >= sk.lower - tol) and np.all(r <= sk.upper + tol))


def _second_difference_error(result: EditResult) -> float:
    """RMS of eq. 16's term: new minus original accelerations per unit time, at correspondences."""
    errs = []
    for e in result.segment_edits:
        for disc, track in ((end.discs, end.track) for end in e.ends):
            n = len(disc.s)
            if n < 3 or track.n_discs < 3:
                continue
            a_new = np.diff(disc.s, 2) * (n - 1) ** 2
            a_old = np.diff(track.s, 2) * (track.n_discs - 1) ** 2
            m = np.argmin(np.abs(disc.s[1:-1, None] - track.s[None, :]), axis=1)
            errs.append(a_new - a_old[np.clip(m - 1, 0, len(a_old) - 1)])
    return float(np.sqrt(np.mean(np.concatenate(errs) ** 2))) if errs else 0.0


def retimed_input(result: EditResult, end: int, placed: bool = False) -> Video3D:
    """The captured frames each output frame of contact end ``end`` was made from, in
    output order: the input as the edit retimed it, with the captured poses.

    Foot skating is measured per frame step, so a take played faster slides its swing
    foot further per step without any edit; this is what to compare.  With ``placed``,
    the frames are taken where position editing put the performer (to draw beside the
    edit); otherwise as captured.
    """
    perf, _ = result.end_parts()[end]
    original = result.placed[perf] if placed else result.originals[perf]
    frames = []
    for i, e in enumerate(result.segment_edits):
        src = e.ends[end].sources.tolist()
        frames += src if i == 0 else src[1:]  # the shared frame once
    return original.with_frames([original.frames[int(f)] for f in frames],
                                name=f"{original.name} (retimed)")


def motion_report(result: EditResult) -> dict:
    """Foot skating and boundary jerk of an edit, per performer, against its input.

    Both are measured on the edit and on the input over the edited frames
    (what the capture itself does) (:mod:`mhvlib.physical`); foot skating also on
    the input as the edit retimed it (:func:`retimed_input`); no surface
    queries, so cheap enough for an interactive view.
    """
    from mhvlib.physical import boundary_jerk, video_foot_skate
    from mhvlib.segmentation import interest_trajectory

    skate, jerk = [], []
    for k, (video, original, interest) in enumerate(zip(result.edited, result.originals,
                                                        result.interests)):
        segs = result.input_segments[k]
        used = original[segs[0].start:segs[-1].stop + 1]
        captured = video_foot_skate(used)
        edited = video_foot_skate(video, captured.floor)
        retimed = video_foot_skate(retimed_input(result, k), captured.floor)
        skate.append({"performer": original.name, "edited_ratio": round(edited.ratio, 4),
                      "edited_max_slide_mm": round(edited.max_slide * 1e3, 3),
                      "edited_below_floor_mm": round(edited.below * 1e3, 3),
                      "input_ratio": round(captured.ratio, 4),
                      "input_max_slide_mm": round(captured.max_slide * 1e3, 3),
                      "retimed_input_ratio": round(retimed.ratio, 4)})
        out_b = [s.start for s in result.segments[1:]]
        in_b = [s.start - segs[0].start for s in segs[1:]]
        entry = {"performer": original.name}
        for name, traj, traj_in in (
                ("interest", interest_trajectory(video, interest),
                 interest_trajectory(used, interest)),
                ("root", video.joint_positions()[:, 0], used.joint_positions()[:, 0])):
            at, inside = boundary_jerk(traj, out_b)
            at_in, inside_in = boundary_jerk(traj_in, in_b)
            entry[name] = {"at_boundaries_mm": round(at * 1e3, 4),
                           "inside_mm": round(inside * 1e3, 4),
                           "input_at_boundaries_mm": round(at_in * 1e3, 4),
                           "input_inside_mm": round(inside_in * 1e3, 4)}
        jerk.append(entry)
    return {"foot_skate": skate, "boundary_jerk_mm_per_frame2": jerk}


def contact_normal_angles(result: EditResult) -> np.ndarray:
    """Per contact frame of the edit, degrees by which the surface normals at its contact
    points miss facing each other (:func:`mhvlib.physical.contact_normal_angle`; 0: palm flat
    on palm), ``(len(result.contact_frames),) float64``."""
    from mhvlib.physical import contact_normal_angle

    ea, eb = result.edited
    return np.array([contact_normal_angle(ea.frames[k], eb.frames[k], result.points[0][k],
                                          result.points[1][k]) for k in result.contact_frames],
                    dtype=np.float64)


def physical_report(result: EditResult, after: PairMetrics | None = None,
                    cache: QueryCache | None = None) -> dict:
    """:func:`motion_report`, plus contact area, penetrating fraction and the angle between
    the contact normals per contact frame.

    Contact area: cm², both surfaces within 2 mm of the other; the
    penetrating vertex fraction is taken from ``after``, the edit's
    :func:`pair_metrics`, when given; the normal angle: 0° when the surfaces face
    each other squarely at the contact points (:mod:`mhvlib.physical`).
    """
    from mhvlib.physical import contact_area, penetrating_fraction

    ea, eb = result.edited
    cf = result.contact_frames
    cache = cache or QueryCache()
    return {
        **motion_report(result),
        "contact_area_cm2": [round(contact_area(ea.frames[k], eb.frames[k], cache=cache) * 1e4,
                                   3) for k in cf],
        "penetrating_fraction": (after.penetrating.round(6).tolist() if after is not None else
                                 [round(penetrating_fraction(ea.frames[k], eb.frames[k], cache),
                                        6) for k in cf]),
        "contact_normal_angle_deg": contact_normal_angles(result).round(2).tolist(),
    }


def edit_report(result: EditResult, lateral: object | None = None) -> dict:
    """Every measure of an edit and of both baselines, as a JSON-ready dict.

    Keys: ``commands``, ``frames_per_segment``, ``total_frames``, ``after``,
    ``simultaneous``, ``duration_matched`` (each with ``contact_gap_mm`` per
    contact frame, ``max_contact_gap_mm``, ``surface_gap_mm``,
    ``max_penetration_mm`` ...), ``max_edge_distortion``,
    ``max_joint_change_deg``, ``joint_limits_hold``, ``second_difference_error``,
    per-stage details and ``runtime_s``.  ``lateral``: default, the edit's.
    """
    ia, ib = result.interests
    ea, eb = result.edited
    oa, ob = result.originals
    n_out = result.n_output_frames
    cf = result.contact_frames
    cache = QueryCache()  # a frame met by several measures or playbacks is searched once
    after = pair_metrics(list(ea.frames), list(eb.frames), result.points[0], result.points[1],
                         cf, ia, ib, ea, eb, cache)
    cpa, cpb = original_contact_points(result, lateral)
    out = {
        "commands": [str(c) for c in result.commands],
        "frames_per_segment": list(result.disc_counts),
        "total_frames": n_out,
        "contact_frames": cf.tolist(),
        "after": after.as_dict(),
    }
    for mode in PLAYBACK:
        fa, fb = baseline_frames(result, mode)
        m = pair_metrics([oa.frames[f] for f in fa], [ob.frames[f] for f in fb], cpa[fa],
                         cpb[fb], cf, ia, ib, oa, ob, cache)
        out[mode] = {**m.as_dict(), "played_a": fa.tolist(), "played_b": fb.tolist()}
    dist = np.concatenate([x.distortion for e in result.segment_edits for x in e.ends])
    over = int(sum(int(x.over_threshold.sum()) for e in result.segment_edits for x in e.ends))
    pos = result.position
    out.update({
        "params": {"skip_posture": result.params.skip_posture,
                   "clearance_iter": int(result.params.clearance_iter),
                   "facing": float(result.params.posture.facing)},
        "max_edge_distortion": round(float(dist.max()), 5),
        "distortion_threshold": result.params.distortion_threshold,
        "frames_over_threshold": over,
        "max_joint_change_deg": round(joint_change_deg(result), 3),
        "joint_limits_hold": all(_limits_hold(v) for v in result.videos),
        "second_difference_error": round(_second_difference_error(result), 5),
        "position": {
            "angle_deg": round(float(np.degrees(pos.icp.angle)), 3),
            "translation_m": pos.icp.translation.round(4).tolist(),
            "icp_rms_m": round(pos.icp.rms, 5),
            "icp_iterations": pos.icp.iterations,
            "first_contact_gap_before_m": round(pos.gap_before, 4),
            "first_contact_gap_after_m": round(pos.gap_after, 4),
        },
        "segments": [
            {
                "command": str(e.command),
                "disc_count": e.disc_count,
                "original_frames": list(e.original_disc_counts),
                "posture": {
                    "skipped": e.posture.skipped,
                    "iterations": e.posture.iterations,
                    "converged": e.posture.converged,
                    "gap_start_mm": [round(e.posture.gap_start_before * 1e3, 3),
                                     round(e.posture.gap_start * 1e3, 3)],
                    "gap_end_mm": [round(e.posture.gap_end_before * 1e3, 3),
                                   round(e.posture.gap_end * 1e3, 3)],
                },
                "discs": [x.discs.s.round(4).tolist() for x in e.ends],
                "max_ik_residual_mm": round(float(max(x.ik_residual.max() for x in e.ends)
                                                  * 1e3), 6),
                "source_frames": [x.sources.tolist() for x in e.ends],
                "rejected_frames": [[list(r) for r in x.rejected] for x in e.ends],
                "bridges_cut": [x.cut_faces.tolist() for x in e.ends],
            }
            for e in result.segment_edits
        ],
        "physical": physical_report(result, after, cache),
        "runtime_s": {k: round(v, 3) for k, v in result.runtime_s.items()},
    })
    return out


def contact_gaps(result: EditResult, lateral: object | None = None,
                 originals: dict | None = None) -> dict[str, np.ndarray]:
    """Contact gap per contact frame for the edit and both baselines, metres (fast).

    The contact points only (no surface queries): what an interactive view
    redraws on every change.  Keys: ``"after"``, ``"simultaneous"``,
    ``"duration_matched"``.  ``originals`` keeps :func:`original_contact_points` across
    calls: they depend on the placement, the commands and the contact normals, not on the
    disc counts, so a view redrawn after an ``N_i`` change finds them there.
    """
    cf = result.contact_frames
    out = {"after": result.contact_gap}
    if originals is None or lateral is not None:
        cpa, cpb = original_contact_points(result, lateral)
    else:
        key = (tuple(str(c) for c in result.commands), result.position.transform.tobytes(),
               tuple(e.normal.tobytes() for e in result.segment_edits),
               tuple(id(p) for p in result.performers))
        if key not in originals:
            if len(originals) >= 16:  # a panel's recent choices, not its whole history
                originals.clear()
            originals[key] = original_contact_points(result)
        cpa, cpb = originals[key]
    for mode in PLAYBACK:
        fa, fb = baseline_frames(result, mode)
        out[mode] = np.linalg.norm(cpa[fa][cf] - cpb[fb][cf], axis=1)
    return out
