"""How the edited bodies behave: the feet seen from above (docs/method.md §6, the measures).

The numbers are :mod:`mhvlib.physical`'s; a picture shows where a planted foot
slid, and whether the edit's feet follow the input's.  The bodies passing into
each other are shown by :func:`mhvlib.viz.contact_closeups` with ``show="inside"``.
"""

from __future__ import annotations

from mhvlib.editing.pipeline import EditResult
from mhvlib.errors import ParameterError
from mhvlib.metrics import retimed_input
from mhvlib.physical import FLOOR_BAND, foot_joints, foot_skate, planted_feet

__all__ = ["plot_feet"]

FOOT_COLOURS = ("#1f77b4", "#d62728")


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
    import matplotlib.pyplot as plt

    if not 0 <= int(end) < len(result.contact.ends):
        raise ParameterError(f"end must be in [0, {len(result.contact.ends)}), got {end!r}")
    if ax is None:
        fig, ax = plt.subplots(figsize=(5, 5))
    else:
        fig = ax.figure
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
