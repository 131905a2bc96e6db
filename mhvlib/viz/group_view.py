"""Pictures of group edits (several contacts, hands or performers, docs/method.md §5.7)."""

from __future__ import annotations

import numpy as np

from mhvlib.editing.group import GroupResult
from mhvlib.viz._figures import figure_for
from mhvlib.viz.render import frame_strip

__all__ = ["group_masks", "group_strip", "plot_group_contacts", "plot_lean"]


def group_masks(result: GroupResult, videos=None) -> list[list[np.ndarray]]:
    """Per performer, per frame, the vertices of every part a contact of the group uses
    (for highlighting), on ``videos`` (default: the edited ones)."""
    videos = list(result.videos if videos is None else videos)
    parts: list[list] = [[] for _ in videos]
    for step, ends in zip(result.steps, result.step_ends):
        for (_, part), e in zip(step.end_parts(), ends):
            if all(part.interest is not p for p in parts[e.performer]):
                parts[e.performer].append(part.interest)
    out = []
    for v, its in zip(videos, parts):
        masks = []
        for i, f in enumerate(v.frames):
            m = np.zeros(f.n_vertices, dtype=bool)
            for it in its:
                m |= it.vertex_mask(f, v.skeleton, i)
            masks.append(m)
        out.append(masks)
    return out


def group_strip(result: GroupResult, n: int = 5, frames=None, **kwargs) -> np.ndarray:
    """The performers as captured, played together from their first frames (top), above
    the group edit (bottom), at ``n`` output frames (every contact's instantaneous frame
    among them); the parts in contact highlighted.

    Returns
    -------
    image : (2 * height, n * width, 3) uint8
    """
    total = result.n_output_frames
    if frames is None:
        picks = set(np.linspace(0, total - 1, max(int(n), 1)).round().astype(int).tolist())
        for step in result.steps:  # the touching instants of C+,+ and the like
            for s, c in zip(step.segments, step.commands):
                if not c.is_continuous:
                    picks.add(int(s.start + c.touching_disc(s.n_frames)))
        frames = sorted(picks)
    inputs = _inputs(result)
    k = len(result.videos)
    top = frame_strip(inputs, [[f] * k for f in frames], highlight=group_masks(result, inputs),
                      labels=[f"as captured, frame {f}" for f in frames], **kwargs)
    bottom = frame_strip(list(result.videos), [[f] * k for f in frames],
                         highlight=group_masks(result),
                         labels=[f"edited, frame {f}" for f in frames], **kwargs)
    return np.concatenate([top, bottom], axis=0)


def _inputs(result: GroupResult) -> list:
    """Per performer, its video as captured (the input of the first step that edited it)."""
    out = [None] * len(result.videos)
    for step, ends in zip(result.steps, result.step_ends):
        for (p, _), e in zip(step.end_parts(), ends):
            if out[e.performer] is None:
                out[e.performer] = step.performers[p].video
    return out


def plot_group_contacts(report: dict, threshold_mm: float = 5.0, ax=None):
    """Per contact of a group edit, its surface gap on every output frame (the approach;
    dots on its contact frames) and its penetration on the contact frames (dashed),
    millimetres, on the final videos (log scale: 0 is drawn at 0.01 mm).

    Parameters
    ----------
    report : dict
        From :func:`mhvlib.editing.group.group_report`.
    threshold_mm : float, default: 5
        Drawn as a horizontal line (the verdict's limit for both).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_for(ax, (7, 3.4))
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    floor = 0.01
    for c in report["contacts"]:
        colour = colours[(c["contact"] - 1) % len(colours)]
        f = np.asarray(c["frames"], dtype=int)
        who = " - ".join(str(p) for p in c["performers"])
        every = np.maximum(np.asarray(c["surface_gap_every_frame_mm"], dtype=float), floor)
        ax.plot(np.arange(len(every)), every, "-", color=colour, lw=1.5,
                label=f"contact {c['contact']} ({who}): surface gap, max "
                      f"{c['max_surface_gap_mm']:.1f} mm on its contact frames")
        ax.plot(f, every[f], "o", color=colour, markersize=4)
        ax.plot(f, np.maximum(np.asarray(c["penetration_mm"], dtype=float), floor), "--",
                color=colour, lw=1, marker="x", markersize=4,
                label=f"contact {c['contact']}: penetration, max {c['max_penetration_mm']:.1f} mm")
    ax.set_yscale("log")
    ax.axhline(threshold_mm, color="black", lw=0.8)
    ax.text(ax.get_xlim()[0], threshold_mm * 1.15, f" {threshold_mm:g} mm", fontsize=8,
            va="bottom")
    ax.set_xlabel("output frame")
    ax.set_ylabel("mm (log)")
    ax.set_title("every contact of the group, measured on the final videos")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_lean(lean: dict, gaps_mm=None, axes=None):
    """A second hand's edit, frame by frame (docs/method.md §5.7): how far its performer's
    torso leaned (degrees, left) and how far each bone carrying an earlier contact moved
    (millimetres, log scale, right), with the second contact's surface gap when given.

    Parameters
    ----------
    lean : dict
        From :func:`mhvlib.editing.group.step_lean`.
    gaps_mm : (F,) float, optional
        The second contact's surface gap on every output frame
        (``group_report(...)["contacts"][k]["surface_gap_every_frame_mm"]``).
    axes : two matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    else:
        fig = axes[0].figure
    left, right = axes
    frames = np.arange(len(lean["torso_deg"]))
    left.plot(frames, lean["torso_deg"], "-", color="tab:purple", lw=1.5)
    left.set(xlabel="output frame", ylabel="degrees", ylim=(0, max(1.0, 1.2 * float(
        np.max(lean["torso_deg"], initial=0.0)))), title="torso lean (largest joint change)")
    floor = 1e-6
    for k, bone in enumerate(lean["bones"]):
        right.plot(frames, np.maximum(lean["held_mm"][:, k], floor), "-", lw=1.5,
                   label=f"held {bone}: moved, max {lean['held_mm'][:, k].max():.1e} mm")
    if gaps_mm is not None:
        right.plot(frames, np.maximum(np.asarray(gaps_mm, dtype=float), floor), "--",
                   color="tab:orange", lw=1.2, label="second hand: surface gap")
    right.set_yscale("log")
    right.set(xlabel="output frame", ylabel="mm (log; 0 drawn at 1e-6)",
              title="first hand held, second closing")
    right.legend(fontsize=7)
    fig.tight_layout()
    return fig
