"""What the paper's figures show, as numbers (METHOD.md §6).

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

The two baselines of METHOD.md §6 are the originals as captured (A not
moved): **simultaneous** playback (frame ``k`` of each, the shorter holding
its last frame) and **duration-matched** playback (each original stretched
uniformly to the output's length).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mhvlib.editing.pipeline import EditResult
from mhvlib.editing.track import contact_track
from mhvlib.errors import ParameterError
from mhvlib.interest import Interest
from mhvlib.transforms import r_to_R
from mhvlib.video import Frame, Video3D

__all__ = [
    "PairMetrics",
    "baseline_frames",
    "contact_gaps",
    "edit_report",
    "original_contact_points",
    "pair_metrics",
    "penetration_depth",
    "played_frames",
    "surface_gap",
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
    for segs in (result.input_segments_a, result.input_segments_b):
        start, stop = segs[0].start, segs[-1].stop
        out.append(start + played_frames(stop - start + 1, result.n_output_frames, mode))
    return out[0], out[1]


def penetration_depth(a: Frame, b: Frame, margin: float = 0.01) -> float:
    """Deepest vertex of either mesh inside the other, metres (0 when apart).

    Only vertices within ``margin`` of the other mesh's bounding box are
    tested (the rest cannot be inside).
    """
    import igl

    depth = 0.0
    for p, q in ((a, b), (b, a)):
        lo, hi = q.vertices.min(0) - margin, q.vertices.max(0) + margin
        near = np.all((p.vertices >= lo) & (p.vertices <= hi), axis=1)
        if not near.any():
            continue
        d, _, _, _ = igl.signed_distance(p.vertices[near], q.vertices, q.faces,
                                         igl.SIGNED_DISTANCE_TYPE_FAST_WINDING_NUMBER)
        depth = max(depth, float(-d.min()))
    return max(depth, 0.0)


def _submesh(frame: Frame, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    keep = mask[frame.faces].all(axis=1)
    remap = -np.ones(frame.n_vertices, dtype=np.int64)
    remap[mask] = np.arange(int(mask.sum()))
    return frame.vertices[mask], remap[frame.faces[keep]]


def surface_gap(a: Frame, b: Frame, mask_a: np.ndarray, mask_b: np.ndarray) -> float:
    """Closest distance between two interest volumes' surfaces, metres (0 when touching)."""
    import igl

    Va, Fa = _submesh(a, mask_a)
    Vb, Fb = _submesh(b, mask_b)
    if len(Fa) == 0 or len(Fb) == 0:
        return float("nan")
    d1, _, _ = igl.point_mesh_squared_distance(Va, Vb, Fb)
    d2, _, _ = igl.point_mesh_squared_distance(Vb, Va, Fa)
    gap = float(np.sqrt(min(d1.min(), d2.min())))
    s1, _, _, _ = igl.signed_distance(Va, b.vertices, b.faces,
                                      igl.SIGNED_DISTANCE_TYPE_FAST_WINDING_NUMBER)
    return 0.0 if s1.min() < 0 else gap


@dataclass(frozen=True, eq=False)
class PairMetrics:
    """Contact measures of one played pair on its contact frames.

    Attributes
    ----------
    frames : (k,) int64
        The output frames measured.
    contact_gap, surface_gap, penetration : (k,) float64
        Metres.
    """

    frames: np.ndarray
    contact_gap: np.ndarray
    surface_gap: np.ndarray
    penetration: np.ndarray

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
        }


def pair_metrics(frames_a: list[Frame], frames_b: list[Frame], points_a: np.ndarray,
                 points_b: np.ndarray, contact_frames: np.ndarray, interest_a: Interest,
                 interest_b: Interest, video_a: Video3D, video_b: Video3D) -> PairMetrics:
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
    """
    cf = np.asarray(contact_frames, dtype=np.int64)
    gap = np.linalg.norm(points_a[cf] - points_b[cf], axis=1)
    sg, pen = [], []
    for k in cf:
        fa, fb = frames_a[k], frames_b[k]
        sg.append(surface_gap(fa, fb, interest_a.vertex_mask(fa, video_a.skeleton),
                              interest_b.vertex_mask(fb, video_b.skeleton)))
        pen.append(penetration_depth(fa, fb))
    return PairMetrics(cf, gap, np.array(sg), np.array(pen))


def original_contact_points(result: EditResult, lateral: object = "palm"
                            ) -> tuple[np.ndarray, np.ndarray]:
    """Contact point of every original frame of A and B (as captured), ``(F_A, 3), (F_B, 3)``.

    Each frame takes the contact face of its segment's command (a boundary
    frame: of the earlier segment), with the same contact-point rule as the
    edit (the pair's contact normal turned back into each capture's frame).
    """
    lat = lateral if isinstance(lateral, tuple) and len(lateral) == 2 else (lateral, lateral)
    out = []
    for c, (src, mhvs, segs) in enumerate(
            ((result.original_a, result.mhvs_a, result.input_segments_a),
             (result.original_b, result.mhvs_b, result.input_segments_b))):
        pts = np.zeros((len(src), 3))
        for i in reversed(range(len(segs))):  # earlier segments overwrite shared boundaries
            cmd = result.commands[i]
            ref = "median" if cmd.is_continuous else (-1 if cmd.contact_frames(2)[0] else 0)
            seg = segs[i]
            n = result.segment_edits[i].normal
            n = result.position.transform[:3, :3].T @ n if c == 0 else -n  # as captured
            tr = contact_track(src.skeleton, [src.frames[f].pose for f in seg.frames], mhvs[i],
                               cmd.a if c == 0 else cmd.b, lat[c], ref, n)
            pts[seg.start:seg.stop + 1] = tr.points
        out.append(pts)
    return out[0], out[1]


def _joint_change_deg(result: EditResult) -> float:
    """Largest joint-angle change from the original at the same place along the axis, degrees.

    Output frame ``k`` of a segment sits at disc position ``s(k)``; the
    original's pose there is interpolated between its two discs around
    ``s(k)`` (rotation vectors, linearly), so a retimed but otherwise
    unchanged motion measures 0.  Every joint but the root (which position
    editing turns) counts.
    """
    worst = 0.0
    for c, (video, source, segs) in enumerate(
            ((result.a, result.placed_a, result.input_segments_a),
             (result.b, result.original_b, result.input_segments_b))):
        start = 0
        for e, seg in zip(result.segment_edits, segs):
            s_new = (e.discs_a if c == 0 else e.discs_b).s
            s_old = e.tracks[c].s
            rot = source.rotations[seg.start:seg.stop + 1]
            j = np.clip(np.searchsorted(s_old, s_new, side="right") - 1, 0, len(s_old) - 2)
            span = np.maximum(s_old[j + 1] - s_old[j], 1e-12)
            w = np.clip((s_new - s_old[j]) / span, 0.0, 1.0)[:, None, None]
            ref = (1 - w) * rot[j] + w * rot[j + 1]
            out = video.rotations[start:start + len(s_new)]
            rel = np.swapaxes(r_to_R(ref[:, 1:]), -1, -2) @ r_to_R(out[:, 1:])
            cos = np.clip((np.trace(rel, axis1=-2, axis2=-1) - 1) / 2, -1.0, 1.0)
            worst = max(worst, float(np.degrees(np.arccos(cos)).max()))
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
        for disc, track in ((e.discs_a, e.tracks[0]), (e.discs_b, e.tracks[1])):
            n = len(disc.s)
            if n < 3 or track.n_discs < 3:
                continue
            a_new = np.diff(disc.s, 2) * (n - 1) ** 2
            a_old = np.diff(track.s, 2) * (track.n_discs - 1) ** 2
            m = np.argmin(np.abs(disc.s[1:-1, None] - track.s[None, :]), axis=1)
            errs.append(a_new - a_old[np.clip(m - 1, 0, len(a_old) - 1)])
    return float(np.sqrt(np.mean(np.concatenate(errs) ** 2))) if errs else 0.0


def edit_report(result: EditResult, lateral: object = "palm") -> dict:
    """Every measure of an edit and of both baselines, as a JSON-ready dict.

    Keys: ``commands``, ``frames_per_segment``, ``total_frames``, ``after``,
    ``simultaneous``, ``duration_matched`` (each with ``contact_gap_mm`` per
    contact frame, ``max_contact_gap_mm``, ``surface_gap_mm``,
    ``max_penetration_mm`` ...), ``max_edge_distortion``,
    ``max_joint_change_deg``, ``joint_limits_hold``, ``second_difference_error``,
    per-stage details and ``runtime_s``.
    """
    ia, ib = result.interest_a, result.interest_b
    n_out = result.n_output_frames
    cf = result.contact_frames
    after = pair_metrics(list(result.a.frames), list(result.b.frames), result.points_a,
                         result.points_b, cf, ia, ib, result.a, result.b)
    cpa, cpb = original_contact_points(result, lateral)
    out = {
        "commands": [str(c) for c in result.commands],
        "frames_per_segment": list(result.n_frames),
        "total_frames": n_out,
        "contact_frames": cf.tolist(),
        "after": after.as_dict(),
    }
    for mode in PLAYBACK:
        fa, fb = baseline_frames(result, mode)
        m = pair_metrics([result.original_a.frames[f] for f in fa],
                         [result.original_b.frames[f] for f in fb], cpa[fa], cpb[fb], cf, ia, ib,
                         result.original_a, result.original_b)
        out[mode] = {**m.as_dict(), "played_a": fa.tolist(), "played_b": fb.tolist()}
    dist = np.concatenate([np.r_[e.distortion_a, e.distortion_b] for e in result.segment_edits])
    over = int(sum(int(e.over_threshold_a.sum() + e.over_threshold_b.sum())
                   for e in result.segment_edits))
    pos = result.position
    out.update({
        "max_edge_distortion": round(float(dist.max()), 5),
        "distortion_threshold": result.params.distortion_threshold,
        "frames_over_threshold": over,
        "max_joint_change_deg": round(_joint_change_deg(result), 3),
        "joint_limits_hold": _limits_hold(result.a) and _limits_hold(result.b),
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
                "n_frames": e.n_frames,
                "original_frames": [e.n_a, e.n_b],
                "posture": {
                    "skipped": e.posture.skipped,
                    "iterations": e.posture.iterations,
                    "converged": e.posture.converged,
                    "gap_start_mm": [round(e.posture.gap_start_before * 1e3, 3),
                                     round(e.posture.gap_start * 1e3, 3)],
                    "gap_end_mm": [round(e.posture.gap_end_before * 1e3, 3),
                                   round(e.posture.gap_end * 1e3, 3)],
                },
                "discs_a": e.discs_a.s.round(4).tolist(),
                "discs_b": e.discs_b.s.round(4).tolist(),
                "max_ik_residual_mm": round(float(max(e.ik_residual_a.max(),
                                                      e.ik_residual_b.max()) * 1e3), 6),
                "source_frames_a": e.sources_a.tolist(),
                "source_frames_b": e.sources_b.tolist(),
                "rejected_frames_a": [list(r) for r in e.rejected_a],
                "rejected_frames_b": [list(r) for r in e.rejected_b],
            }
            for e in result.segment_edits
        ],
        "runtime_s": {k: round(v, 3) for k, v in result.runtime_s.items()},
    })
    return out


def contact_gaps(result: EditResult, lateral: object = "palm") -> dict[str, np.ndarray]:
    """Contact gap per contact frame for the edit and both baselines, metres (fast).

    The contact points only (no surface queries): what an interactive view
    redraws on every change.  Keys: ``"after"``, ``"simultaneous"``,
    ``"duration_matched"``.
    """
    cf = result.contact_frames
    out = {"after": result.contact_gap}
    cpa, cpb = original_contact_points(result, lateral)
    for mode in PLAYBACK:
        fa, fb = baseline_frames(result, mode)
        out[mode] = np.linalg.norm(cpa[fa][cf] - cpb[fb][cf], axis=1)
    return out
