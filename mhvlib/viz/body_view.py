"""How the edited bodies behave: the feet seen from above, the jerk where segments meet
(docs/method.md §6, the measures).

The numbers are :mod:`mhvlib.physical`'s; a picture shows where a planted foot
slid, and whether the edit's feet follow the input's.  The bodies passing into
each other are shown by :func:`mhvlib.viz.contact_closeups` with ``show="inside"``.
"""

from __future__ import annotations

from mhvlib.editing.pipeline import EditResult
from mhvlib.errors import ParameterError
from mhvlib.metrics import retimed_input
from mhvlib.physical import (
    FLOOR_BAND,
    acceleration_change,
    boundary_jerk,
    foot_joints,
    foot_skate,
    planted_feet,
)
from mhvlib.viz._figures import figure_for

__all__ = ["plot_boundary_jerk", "plot_contact_normals", "plot_feet"]

FOOT_COLOURS = ("#1f77b4", "#d62728")
PERFORMER_COLOURS = ("#1f77b4", "#ff7f0e")


def plot_feet(result: EditResult, end: int = 0, ax=None):
    """One performer's feet seen from above: the input as the edit retimed and placed it,
    and the edit.

    Each foot's path is a line over the output frames; the frames where it is planted
    (within 5 cm of the input's floor) are dots, filled for the edit and hollow for the
    input, so a planted foot that stays put is one dot and a skating one a trail. The
    legend gives each foot-skate ratio and largest slide (:func:`mhvlib.physical.foot_skate`).

    Parameters
    ----------
    result : EditResult
    end : int, default: 0
        The contact end whose performer is drawn.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """

    if not 0 <= int(end) < len(result.contact.ends):
        raise ParameterError(f"end must be in [0, {len(result.contact.ends)}), got {end!r}")
    fig, ax = figure_for(ax, (5, 5))
    edited = result.edited[int(end)]
    before = retimed_input(result, int(end), placed=True)
    feet = foot_joints(edited.skeleton)
    P_in = before.joint_positions()[:, feet]
    P_out = edited.joint_positions()[:, feet]
    planted_in, floor = planted_feet(P_in)
    planted_out, _ = planted_feet(P_out, floor)
    s_in, s_out = foot_skate(P_in, floor), foot_skate(P_out, floor)
    for j, foot in enumerate(feet):
        c = FOOT_COLOURS[j % len(FOOT_COLOURS)]
        name = edited.skeleton.names[int(foot)]
        ax.plot(*P_in[:, j, :2].T, color=c, lw=1, ls="--", alpha=0.6)
        ax.plot(*P_out[:, j, :2].T, color=c, lw=1.5, label=name)
        ax.scatter(*P_in[planted_in[:, j], j, :2].T, s=40, facecolors="none", edgecolors=c,
                   alpha=0.6)
        ax.scatter(*P_out[planted_out[:, j], j, :2].T, s=12, color=c)
    ax.plot([], [], color="grey", ls="--", label=f"input: skates {s_in.ratio:.0%} of the steps, "
            f"largest slide {s_in.max_slide * 100:.1f} cm")
    ax.plot([], [], color="grey", label=f"edit: skates {s_out.ratio:.0%}, largest slide "
            f"{s_out.max_slide * 100:.1f} cm, {s_out.below * 1000:.0f} mm under the floor")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x, m")
    ax.set_ylabel("y, m")
    ax.set_title(f"{edited.name}: feet from above (dots: within {FLOOR_BAND * 100:.0f} cm "
                 "of the floor)", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def plot_boundary_jerk(result: EditResult, ax=None):
    """The interest point's acceleration change per output frame, per performer, with the
    segment boundaries marked: a jump where segments meet stands out of the rest.

    The curve is :func:`mhvlib.physical.acceleration_change` of each performer's interest
    point; the boundaries are dotted verticals with their values as dots (red when above
    the largest inside the segments, the dashed line of the same colour); the legend gives
    each performer's ratio, the verdict's ``boundary jerk``.

    Parameters
    ----------
    result : EditResult
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import numpy as np

    from mhvlib.segmentation import interest_trajectory

    fig, ax = figure_for(ax, (8, 3.6))
    bounds = np.array([s.start for s in result.segments[1:]], dtype=np.int64)
    for b in bounds:
        ax.axvline(b, color="grey", ls=":", lw=0.8)
    for k, (video, interest) in enumerate(zip(result.edited, result.interests)):
        c = PERFORMER_COLOURS[k % len(PERFORMER_COLOURS)]
        path = interest_trajectory(video, interest)
        frames, change = acceleration_change(path)
        at, inside = boundary_jerk(path, bounds)
        ratio = at / max(inside, 1e-12)
        ax.plot(frames, change * 1e3, color=c, lw=1.2,
                label=f"{video.name}: boundaries {ratio:.2f}x the largest inside")
        ax.axhline(inside * 1e3, color=c, ls="--", lw=0.8)
        hit = np.isin(frames, bounds)
        over = change[hit] > inside
        ax.scatter(frames[hit][~over], change[hit][~over] * 1e3, s=18, color=c, zorder=3)
        ax.scatter(frames[hit][over], change[hit][over] * 1e3, s=30, color="red", zorder=4)
    ax.set_xlabel("output frame (dotted: segment boundaries)")
    ax.set_ylabel("acceleration change, mm / frame²")
    ax.set_title("interest point: |a(k+1) − a(k−1)| (dashed: the largest inside the segments)",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def plot_contact_normals(results, ax=None, limit: float = 20.0):
    """How far the touching surfaces miss facing each other, per contact frame, for several
    edits of the same pair (e.g. without and with facing contact, docs/method.md §5.6).

    Parameters
    ----------
    results : mapping of str to EditResult
        Label -> edit; each drawn as degrees per output contact frame
        (:func:`mhvlib.metrics.contact_normal_angles`), its median and maximum in the legend.
    ax : matplotlib Axes, optional
    limit : float, default: 20
        Degrees, drawn dashed: the issue's "palms opposed within" line.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import numpy as np

    from mhvlib.metrics import contact_normal_angles

    if not results:
        raise ParameterError("plot_contact_normals needs at least one labelled edit")
    fig, ax = figure_for(ax, (8, 3.2))
    for k, (label, result) in enumerate(results.items()):
        angles = contact_normal_angles(result)
        ax.plot(result.contact_frames, angles, "osd^v"[k % 5] + "-", ms=3.5, lw=1.2,
                color=f"C{k % 10}",
                label=f"{label}: median {np.median(angles):.1f}°, max {angles.max():.1f}°")
    ax.axhline(limit, color="grey", ls="--", lw=0.8)
    ax.set_xlabel("output frame (contact frames)")
    ax.set_ylabel("normals off facing, °")
    ax.set_ylim(bottom=0)
    ax.set_title("angle between A's surface normal at its contact point and B's, reversed "
                 f"(0: flat against each other; dashed: {limit:g}°)", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig
