"""A plan on a timeline: each take's arm raise, its phases and where it touches."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mhvlib.plan import Plan
from mhvlib.video import Video3D

__all__ = ["PHASE_COLOURS", "plot_plan"]

PHASE_COLOURS = {"approach": "#4c9be8", "hold": "#e8a24c", "leave": "#7cc47c"}
"""Shading per phase role (:func:`mhvlib.phases.phase_role`)."""


def plot_plan(videos: Sequence[Video3D], plan: Plan, axes=None):
    """One row per take: its smoothed arm raise against time, the plan's phases shaded,
    segment boundaries as ticks and the contact frames marked.

    Parameters
    ----------
    videos : sequence of Video3D
        The takes the plan was made for.
    plan : Plan
    axes : sequence of matplotlib Axes, optional
        One per take.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    from mhvlib.phases import phase_role, smoothed_raise

    if axes is None:
        fig, axes = plt.subplots(len(videos), 1, figsize=(8, 1.9 * len(videos) + 0.4),
                                 sharex=True, squeeze=False)
        axes = axes[:, 0]
    fig = axes[0].figure
    roles = {p.name: phase_role(p) for p in plan.interaction.phases}
    for k, (ax, v, it) in enumerate(zip(axes, videos, plan.interests)):
        r = smoothed_raise(v, it)
        t = np.arange(len(v)) / v.fps
        ax.plot(t, r, color="black", lw=1.4, label="arm raise (arm lengths above hanging)")
        shown = set()
        for step in plan.steps:
            seg = step.segments[k]
            role = roles.get(step.phase, "hold")
            label = step.phase if step.phase not in shown else None
            shown.add(step.phase)
            ax.axvspan(seg.start / v.fps, seg.stop / v.fps, color=PHASE_COLOURS[role],
                       alpha=0.35, lw=0, label=label)
            ax.axvline(seg.start / v.fps, color="grey", lw=0.6)
            if step.command.is_continuous:
                touch = list(seg.frames)
            else:
                touch = [seg.start + step.command.touching_disc(seg.n_frames)]
            ax.plot(np.array(touch) / v.fps, r[touch], "o", ms=3.5, color="crimson",
                    label="touches" if "touch" not in shown else None)
            shown.add("touch")
        ax.axvline(plan.steps[-1].segments[k].stop / v.fps, color="grey", lw=0.6)
        ax.set_ylabel(plan.takes[k][:18], fontsize=9)
        ax.set_ylim(bottom=min(0.0, float(r.min())))
    axes[0].set_title(f"{plan.interaction.name}: the plan found from each take's own motion "
                      f"({' · '.join(str(s.command) for s in plan.steps)})", fontsize=9)
    axes[-1].set_xlabel("time, s")
    handles, labels = [], []
    for ax in axes:  # one legend for all rows, below them
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.tight_layout(rect=(0, 0.09, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    return fig
