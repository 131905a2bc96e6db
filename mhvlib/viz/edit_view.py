"""Views of an edit: before/after strips (figures 15, 17), the contact gap plot, a GIF."""

from __future__ import annotations

import io
import os
from collections.abc import Sequence

import numpy as np

from mhvlib.editing.pipeline import EditResult
from mhvlib.errors import ParameterError
from mhvlib.io.atomic import write_bytes_atomic
from mhvlib.metrics import baseline_frames
from mhvlib.video import Video3D
from mhvlib.viz._figures import figure_for
from mhvlib.viz.render import FrameRenderer, _bounds, frame_strip, kept_or_new, render_frames

__all__ = [
    "comparison_strip",
    "contact_closeups",
    "interest_masks",
    "plot_contact_gap",
    "plot_disc_positions",
    "plot_ik_disc",
    "render_animation",
    "save_gif",
    "save_mp4",
    "strip_frames",
    "surface_source_view",
]

BASELINE_STYLE = {
    "after": ("edited", "#2ca02c", "-"),
    "simultaneous": ("simultaneous playback", "#d62728", "--"),
    "duration_matched": ("durations equalised", "#ff7f0e", ":"),
}


def interest_masks(video: Video3D, interest) -> list[np.ndarray]:
    """Per frame, the interest volume's vertex mask (for highlighting)."""
    return [interest.vertex_mask(f, video.skeleton, i) for i, f in enumerate(video)]


def strip_frames(result: EditResult, n: int = 6) -> np.ndarray:
    """``n`` output frames to show, evenly spread, with every instantaneous contact among them.

    A strip that samples frames 0, 4, 8, 12 of a punch touching at frame 6
    never shows the touch: each touching frame replaces the nearest pick.

    Returns
    -------
    (k,) int64, increasing
    """
    n_out = result.n_output_frames
    picks = list(np.unique(np.linspace(0, n_out - 1, max(1, int(n))).round().astype(int)))
    must = sorted({int(seg.start + cmd.touching_disc(seg.n_frames))
                   for seg, cmd in zip(result.segments, result.commands)
                   if not cmd.is_continuous})
    for t in must:
        if t in picks:
            continue
        free = [p for p in picks if p not in must]
        if not free:
            picks.append(t)
            continue
        picks[picks.index(min(free, key=lambda p: abs(p - t)))] = t
    return np.array(sorted(set(picks)), dtype=np.int64)


def comparison_strip(result: EditResult, n: int = 6, **kwargs) -> np.ndarray:
    """Originals played simultaneously (top) against the edited pair (bottom), ``n`` columns.

    The interest volumes are highlighted; each row keeps one camera; the
    columns include every instantaneous contact frame (:func:`strip_frames`).

    Returns
    -------
    image : (2 * height, n * width, 3) uint8
    """
    picks = strip_frames(result, n)
    fa, fb = baseline_frames(result, "simultaneous")
    top = frame_strip(
        [result.originals[0], result.originals[1]], [[int(fa[k]), int(fb[k])] for k in picks],
        highlight=[interest_masks(result.originals[0], result.interests[0]),
                   interest_masks(result.originals[1], result.interests[1])],
        labels=[f"as captured, frame {k}" for k in picks], **kwargs)
    bottom = frame_strip(
        [result.a, result.b], [[int(k), int(k)] for k in picks],
        highlight=[interest_masks(result.a, result.interests[0]),
                   interest_masks(result.b, result.interests[1])],
        labels=[f"edited, frame {k}" for k in picks], **kwargs)
    return np.concatenate([top, bottom], axis=0)


def contact_closeups(result: EditResult, n: int = 4, radius: float = 0.15,
                     size: tuple[int, int] = (260, 260), show: str = "interest") -> np.ndarray:
    """Close views of the hands at ``n`` contact frames, side by side: what a strip of whole
    bodies shows too small to judge.

    Each picture frames a cube of ``2 · radius`` around the midpoint of the two contact
    points, seen across the line between the performers (:func:`side_view`, the same
    camera for every picture). The frames are the instantaneous contacts and contact
    frames spread evenly over the rest.

    Parameters
    ----------
    result : EditResult
    n : int, default: 4
    radius : float, default: 0.15
        Metres.
    size : (int, int), default: (260, 260)
        Pixels per picture.
    show : {"interest", "inside"}, default: "interest"
        Highlight the interest volumes and caption the contact points' distance, or
        mark the vertices of each body inside the other (red dots: there may be too few to
        see as a colour) and caption how many and the deepest
        (:func:`mhvlib.metrics.penetration_depth`).

    Returns
    -------
    image : (height, n · width, 3) uint8
    """
    from mhvlib.metrics import penetration_depth
    from mhvlib.queries import QueryCache
    from mhvlib.viz.render import side_view

    if show not in ("interest", "inside"):
        raise ParameterError(f"show must be 'interest' or 'inside', got {show!r}")
    cf = result.contact_frames
    if not len(cf):
        raise ParameterError("this edit has no contact frame to show")
    picks = [int(k) for k in strip_frames(result, max(1, int(n))) if k in set(cf.tolist())]
    for k in cf[np.unique(np.linspace(0, len(cf) - 1, int(n)).round().astype(int))]:
        if len(picks) >= int(n):
            break
        if int(k) not in picks:
            picks.append(int(k))
    picks = sorted(picks)[:max(1, int(n))]
    masks = [interest_masks(result.a, result.interests[0]),
             interest_masks(result.b, result.interests[1])]
    view = side_view([result.a, result.b], [[k, k] for k in picks], masks)
    pictures = []
    with FrameRenderer(size) as window:  # one window: one render per picture
        for k in picks:
            mid = 0.5 * (result.points[0][k] + result.points[1][k])
            fa, fb = result.a.frames[k], result.b.frames[k]
            lit, marks = [m[k] for m in masks], None
            if show == "inside":
                cache = QueryCache()  # the dots and the depth: one inside test each way
                ia, ib = cache(fb).vertices_inside(fa), cache(fa).vertices_inside(fb)
                lit, marks = None, np.concatenate([fa.vertices[ia], fb.vertices[ib]])
                title = (f"frame {k}: {len(marks)} vertices inside, "
                         f"{penetration_depth(fa, fb, cache) * 1000:.1f} mm deep")
            else:
                gap = float(np.linalg.norm(result.points[0][k] - result.points[1][k])) * 1000
                title = f"frame {k}: points {gap:.1f} mm apart"
            pictures.append(window.render([result.a, result.b], [k, k], highlight=lit,
                                          bounds=np.stack([mid - radius, mid + radius]), view=view,
                                          title=title, marks=marks))
    return np.concatenate(pictures, axis=1)


def surface_source_view(video: Video3D, made, interest, margin: float = 0.1,
                        size: tuple[int, int] = (300, 340)) -> np.ndarray:
    """A generated surface beside the captured frame it was deformed from (docs/method.md
    §5.4), both framed on the interest volume with one camera.

    Parameters
    ----------
    video : Video3D
        The performer's video in the edit's placement (``Editor.position(...).videos[k]``):
        ``made.source_frame`` indexes it.
    made : SurfaceFrame
        One generated mesh (``Editor.surface(...).frames[k][j]``).
    interest : Interest
        Highlighted in both pictures.
    margin : float, default: 0.1
        Metres around the two interest volumes.

    Returns
    -------
    image : (height, 2 · width, 3) uint8
    """
    if made.source_frame is None:
        raise ParameterError("this generated frame does not know its source frame")
    src = video.frames[int(made.source_frame)]
    pair = [video.with_frames([src]), video.with_frames([made.frame])]
    masks = [interest.vertex_mask(f, video.skeleton) for f in (src, made.frame)]
    pts = np.concatenate([f.vertices[m] for f, m in zip((src, made.frame), masks)])
    bounds = np.stack([pts.min(axis=0) - margin, pts.max(axis=0) + margin])
    titles = (f"captured frame {made.source_frame}",
              f"generated: edges {made.distortion * 100:.2f} % changed"
              + (" (over the threshold)" if made.over_threshold else ""))
    return np.concatenate([render_frames([v], [0], highlight=[m], bounds=bounds, size=size,
                                         title=t) for v, m, t in zip(pair, masks, titles)],
                          axis=1)


def plot_contact_gap(report: dict, threshold_mm: float = 5.0, ax=None, tight: bool = True,
                     minor: bool = True):
    """Contact gap per contact frame: the edit against both baselines (log scale).

    Parameters
    ----------
    report : dict
        From :func:`mhvlib.metrics.edit_report`.
    threshold_mm : float, default: 5
        Drawn as a horizontal line (the reproduction target).
    ax : matplotlib Axes, optional
    tight : bool, default: True
        Lay the figure out again (False keeps its layout: a figure redrawn in place).
    minor : bool, default: True
        Minor ticks and grid lines between the decades (the editor panel leaves them out:
        they are half of the figure's drawing time, 106 -> 57 ms).

    Returns
    -------
    matplotlib.figure.Figure
    """

    fig, ax = figure_for(ax, (7, 3.6))
    keys = [k for k in BASELINE_STYLE if k in report]
    single = len(report[keys[0]]["frames"]) == 1
    for x, key in enumerate(keys):
        label, colour, style = BASELINE_STYLE[key]
        m = report[key]
        gap = np.maximum(np.asarray(m["contact_gap_mm"], dtype=float), 1e-3)
        text = f"{label} (max {m['max_contact_gap_mm']:.1f} mm)"
        if single:  # one contact frame (instantaneous): a bar per playback
            ax.bar(x, gap[0], color=colour, label=text)
            ax.text(x, gap[0] * 1.2, f"{m['max_contact_gap_mm']:.2f} mm", ha="center",
                    fontsize=8)
        else:  # lines only between measured frames that follow each other
            f = np.asarray(m["frames"], dtype=float)
            cut = np.flatnonzero(np.diff(f) > 1) + 1
            ax.plot(np.insert(f, cut, np.nan), np.insert(gap, cut, np.nan), style,
                    color=colour, marker="o", markersize=3, lw=2, label=text)
    ax.axhline(threshold_mm, color="black", lw=0.8)
    ax.text(ax.get_xlim()[0], threshold_mm * 1.15, f" {threshold_mm:g} mm", fontsize=8)
    ax.set_yscale("log")
    if single:
        ax.set_xticks(range(len(keys)), [BASELINE_STYLE[k][0] for k in keys], fontsize=8)
        ax.set_xlabel(f"contact frame {report[keys[0]]['frames'][0]}")
        ax.set_ylim(top=max(ax.get_ylim()[1], 3000))
    else:
        ax.set_xlabel("output frame (contact frames only)")
    ax.set_ylabel("contact gap, mm")
    ax.set_title(f"{report.get('experiment', '')} {' '.join(report['commands'])}".strip())
    if not single:
        ax.legend(fontsize=8, loc="center right")
    if minor:
        ax.grid(True, which="both", alpha=0.3)
    else:
        from matplotlib.ticker import NullLocator

        ax.yaxis.set_minor_locator(NullLocator())
        ax.grid(True, which="major", alpha=0.3)
    if tight:
        fig.tight_layout()
    return fig


def plot_disc_positions(result: EditResult, segment: int = 0, ax=None, tight: bool = True):
    """Disc positions of one segment: A's and B's originals and the edit (figure 10).

    ``tight=False`` keeps the figure's layout (a figure redrawn in place); returns the figure.
    """

    if not 0 <= segment < len(result.segment_edits):
        raise ParameterError(f"segment must be in 0..{len(result.segment_edits) - 1}")
    e = result.segment_edits[segment]
    fig, ax = figure_for(ax, (7, 2.2))
    rows = [("A original", e.tracks[0].s), ("B original", e.tracks[1].s)]
    if e.ends[0].discs is e.ends[1].discs:
        rows.append((f"edited (N = {e.disc_count})", e.ends[0].discs.s))
    else:
        rows += [(f"A edited (N = {e.disc_count})", e.ends[0].discs.s),
                 (f"B edited (N = {e.disc_count})", e.ends[1].discs.s)]
    for r, (name, s) in enumerate(rows):
        y = len(rows) - 1 - r
        ax.plot([0, 1], [y, y], color="#999999", lw=1, zorder=1)
        ax.scatter(s, np.full_like(s, y), s=50, zorder=2, edgecolor="black", linewidth=0.5,
                   c=np.arange(len(s)), cmap="viridis")
        ax.text(-0.02, y, f"{name}, {len(s)} discs", ha="right", va="center", fontsize=9)
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.6, len(rows) - 0.4)
    ax.set_yticks([])
    ax.set_xlabel("normalised axis position")
    ax.set_title(f"segment {segment + 1} ({e.command}): disc positions")
    if tight:
        fig.tight_layout()
    return fig


def plot_ik_disc(skeleton, start, pose, track, disc: int, target: np.ndarray,
                 main: np.ndarray, ax=None):
    """One new disc's inverse kinematics (docs/method.md §5.3 c), seen from the side.

    The ``l_main`` chain in the pose IK started from (``start``, grey:
    :attr:`~mhvlib.editing.motion.DiscPose.start`) and in the pose it found (``pose``,
    blue), the contact point fixed to ``track``'s bone at original disc ``disc`` in both
    (squares), and its ``target`` (star): IK moves the bone's point, not the interest
    point, onto the target. Drawn in the vertical plane that holds the chain's largest
    horizontal extent.

    Returns
    -------
    matplotlib.figure.Figure
    """

    from mhvlib.editing.track import attached_point

    fig, ax = figure_for(ax, (4.5, 4))
    main = np.asarray(main, dtype=np.int64)
    chain = np.concatenate([main, [int(track.bones[disc])]])
    chain = chain[np.sort(np.unique(chain, return_index=True)[1])]  # first occurrences, in order
    poses = ((start, "#999999", "where IK started"), (pose, "#1f77b4", "after IK"))
    P = [skeleton.fk_pose(q)[chain][:, :3, 3] for q, _, _ in poses]
    pts = [attached_point(skeleton, q, track.bones[disc], track.local[disc]) for q, _, _ in poses]
    span = np.concatenate([*P, np.asarray(target, float)[None]])
    h = span[:, :2] - span[:, :2].mean(axis=0)
    u = np.linalg.svd(h, full_matrices=False)[2][0]  # the horizontal direction of most extent
    for (_, colour, label), chain_p, c in zip(poses, P, pts):
        ax.plot(chain_p[:, :2] @ u, chain_p[:, 2], "o-", color=colour, lw=2, label=label)
        ax.plot(c[:2] @ u, c[2], "s", color=colour, ms=7)
    ax.plot(np.asarray(target)[:2] @ u, target[2], "*", color="#d62728", ms=14,
            label="contact target")
    ax.plot([], [], "s", color="black", label="contact point (on its bone)")
    ax.set(aspect="equal", xlabel="horizontal, m", ylabel="height, m")
    ax.legend(fontsize=7)
    return fig


def render_animation(videos: Sequence[Video3D],
                     highlight: Sequence[Sequence[np.ndarray] | None] | None = None,
                     size: tuple[int, int] = (420, 360),
                     view: tuple[float, float, float] = (0.2, -1, 0.3),
                     window: FrameRenderer | None = None) -> list[np.ndarray]:
    """Every frame of videos played together, one camera for all, ``(h, w, 3) uint8`` each
    (in ``window`` when given, :func:`~mhvlib.viz.render.kept_or_new`)."""
    n = max(len(v) for v in videos)
    bounds = _bounds(videos, [list(range(len(v))) for v in videos])
    images = []
    with kept_or_new(window, size) as window:  # one window for every frame
        for k in range(n):
            hl = None
            if highlight is not None:
                hl = [None if h is None else h[min(k, len(h) - 1)] for h in highlight]
            images.append(window.render(videos, [k] * len(videos), highlight=hl, bounds=bounds,
                                        view=view, title=f"frame {k}"))
    return images


def save_gif(videos: Sequence[Video3D], path: str | os.PathLike,
             highlight: Sequence[Sequence[np.ndarray] | None] | None = None,
             size: tuple[int, int] = (420, 360), view: tuple[float, float, float] = (0.2, -1, 0.3),
             fps: float | None = None, images: Sequence[np.ndarray] | None = None) -> None:
    """An animated GIF of videos played together (one camera for all frames), written atomically.

    ``images``: frames already rendered by :func:`render_animation` (then
    ``highlight``, ``size`` and ``view`` are not used).
    """
    from PIL import Image

    if images is None:
        images = render_animation(videos, highlight, size, view)
    rate = float(fps if fps is not None else videos[0].fps)
    frames = [Image.fromarray(np.asarray(im)) for im in images]
    buf = io.BytesIO()
    frames[0].save(buf, format="GIF", save_all=True, append_images=frames[1:],
                   duration=round(1000 / rate), loop=0)
    write_bytes_atomic(path, buf.getvalue())


def save_mp4(images: Sequence[np.ndarray], path: str | os.PathLike, fps: float) -> None:
    """An H.264 MP4 of rendered frames (:func:`render_animation`), written atomically.

    Through imageio's ffmpeg plugin (the ``imageio-ffmpeg`` package ships the
    ffmpeg binary); frames are padded to even sizes, which H.264 needs.
    """
    import tempfile
    from pathlib import Path

    import imageio.v2 as imageio

    if not images:
        raise ParameterError("no frames to write")
    if not (np.isfinite(fps) and fps > 0):
        raise ParameterError(f"fps must be positive, got {fps!r}")
    frames = []
    for im in images:
        im = np.asarray(im, dtype=np.uint8)
        h, w = im.shape[:2]
        frames.append(np.pad(im, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge"))
    path = Path(path)
    with tempfile.TemporaryDirectory(dir=path.parent) as tmp:
        part = Path(tmp) / path.name
        writer = imageio.get_writer(part, fps=float(fps), codec="libx264", quality=7,
                                    macro_block_size=1, pixelformat="yuv420p",
                                    ffmpeg_log_level="error")
        try:
            for im in frames:
                writer.append_data(im)
        finally:
            writer.close()
        part.replace(path)