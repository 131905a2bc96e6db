"""Views of Motion History Volumes: the paper's figures 5-7, and the disc-spacing plot."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mhvlib.mhv import MHV, ContactPoints, Envelope, disc_outline
from mhvlib.viz._figures import figure_for
from mhvlib.viz.render import _polydata, _pv, add_shaded, place_camera

__all__ = ["FACE_COLOURS", "plot_disc_spacing", "plot_mhv", "render_mhv"]

FACE_COLOURS = {"+": "#d62728", "\u2212": "#1f77b4", "0": "#bbbbbb"}
"""Envelope face colours: + red, − blue, 0 grey."""


def render_mhv(
    mhv: MHV,
    env: Envelope | None = None,
    contacts: Sequence[ContactPoints] = (),
    show_volumes: bool = True,
    show_discs: bool = True,
    view: tuple[float, float, float] = (1.0, -1.2, 0.4),
    size: tuple[int, int] = (520, 520),
    title: str | None = None,
) -> np.ndarray:
    """Picture of one MHV: interest volumes, axis, discs, envelope faces, contact points.

    Parameters
    ----------
    mhv : MHV
    env : Envelope, optional
        Drawn semi-transparent, coloured by face label (:data:`FACE_COLOURS`).
    contacts : sequence of ContactPoints
        Drawn as spheres joined by a line (one colour per face).
    show_volumes, show_discs : bool, default: True
    view : (3,) float
        Direction from the MHV centre to the camera.
    size : (int, int), default: (520, 520)
    title : str, optional

    Returns
    -------
    image : (height, width, 3) uint8
    """
    pv = _pv()
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.set_background("white")
    N = mhv.n_discs
    if show_volumes:
        import matplotlib

        cmap = matplotlib.colormaps["viridis"]
        for k, (V, F) in enumerate(zip(mhv.volumes, mhv.volume_faces)):
            if len(F):
                pl.add_mesh(_polydata(V, F), color=cmap(k / max(N - 1, 1))[:3], opacity=0.25)
    a, b = mhv.axis_point(mhv.params[0]), mhv.axis_point(mhv.params[-1])
    ext = 0.15 * mhv.length + 0.02
    pl.add_mesh(pv.Line(a - ext * mhv.direction, b + ext * mhv.direction), color="black",
                line_width=3)
    arrow = pv.Arrow(start=b, direction=mhv.direction, scale=0.1 * mhv.length + 0.03)
    pl.add_mesh(arrow, color="black")
    if show_discs:
        for d, t in zip(mhv.discs(), mhv.params):
            o = disc_outline(d)
            if len(o) < 3:
                continue
            P = mhv.axis_point(t) + o[:, :1] * mhv.u + o[:, 1:] * mhv.v
            P = np.vstack([P, P[:1]])
            pl.add_mesh(pv.lines_from_points(P), color="#444444", line_width=1.5)
    if env is not None:
        mesh = _polydata(env.vertices, env.faces)
        rgb = np.array([pv.Color(FACE_COLOURS[label]).int_rgb for label in env.labels], np.uint8)
        mesh.point_data["rgb"] = rgb
        add_shaded(pl, mesh, env.vertices, env.faces, scalars="rgb", rgb=True, opacity=0.45)
    for c in contacts:
        colour = FACE_COLOURS[c.face.value] if c.face.value != "0" else "#2ca02c"
        pl.add_points(c.points, color=colour, point_size=12, render_points_as_spheres=True)
        pl.add_mesh(pv.lines_from_points(c.points), color=colour, line_width=2)
    allV = np.concatenate(mhv.volumes)
    place_camera(pl, allV.min(0) - 0.02, allV.max(0) + 0.02, view)
    if title:
        pl.add_text(title, font_size=10, color="black")
    img = pl.screenshot(return_img=True)
    pl.close()
    return np.asarray(img)[..., :3]


def plot_mhv(mhv: MHV, env: Envelope, contacts: Sequence[ContactPoints] = (),
             view: tuple[float, float, float] = (1.0, -1.2, 0.4), size: int = 440,
             title: str | None = None):
    """One MHV in two pictures from one camera and its discs seen along the axis, with a
    legend (the paper's figures 5-6).

    Left: what it is made of — every frame's interest volume coloured by time
    (viridis, first frame dark), the axis (arrow: first frame to last) and the disc
    outlines, each frame's volume projected on the plane across the axis at its
    interest point. Middle: the envelope coloured by face label (``+`` red, ``−``
    blue, ``0`` grey) and the contact points (green on a ``0`` face). Apart, the
    time colours and the face colours do not blend. Right: the disc outlines looking
    down the axis (in the disc plane's ``u, v``), coloured by time, with the contact
    points projected.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    left = render_mhv(mhv, None, (), True, True, view, (size, size))
    right = render_mhv(mhv, env, contacts, False, False, view, (size, size))
    # one crop for both (the same camera): the white margin around what either shows
    ink = np.any(np.concatenate([left, right], axis=1).reshape(size, 2, size, 3) < 245,
                 axis=(1, 3))
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    if len(rows) and len(cols):
        r0, r1 = max(rows[0] - 10, 0), min(rows[-1] + 11, size)
        c0, c1 = max(cols[0] - 10, 0), min(cols[-1] + 11, size)
        left, right = left[r0:r1, c0:c1], right[r0:r1, c0:c1]
    fig, axes = plt.subplots(1, 3, figsize=(3 * size / 100 + 1.6, size / 100 + 0.5),
                             gridspec_kw={"width_ratios": [1, 1, 0.8]})
    for ax, img, name in zip(axes, (left, right), ("volumes over time, axis, discs",
                                                    "envelope faces, contact points")):
        ax.imshow(img)
        ax.set_title(name, fontsize=10)
        ax.axis("off")
    cmap = plt.get_cmap("viridis")
    along = axes[2]
    for k, d in enumerate(mhv.discs()):
        o = disc_outline(d)
        if len(o) >= 3:
            o = np.vstack([o, o[:1]])
            along.plot(o[:, 0] * 100, o[:, 1] * 100, color=cmap(k / max(mhv.n_discs - 1, 1)),
                       lw=1.2)
    for c in contacts:
        colour = FACE_COLOURS[c.face.value] if c.face.value != "0" else "#2ca02c"
        q = c.points - mhv.origin
        along.plot(q @ mhv.u * 100, q @ mhv.v * 100, "o", color=colour, ms=4)
    along.set(aspect="equal", xlabel="u, cm", ylabel="v, cm")
    along.set_title("discs, looking down the axis", fontsize=10)
    handles = [Patch(color=cmap(0.0), alpha=0.6, label=f"frame {int(mhv.frames[0])} (first)"),
               Patch(color=cmap(1.0), alpha=0.6, label=f"frame {int(mhv.frames[-1])} (last)"),
               Line2D([], [], color="black", lw=2, label="axis, first to last frame"),
               Line2D([], [], color="#444444", lw=1, label="disc outlines"),
               *(Patch(color=c, alpha=0.6, label=f"{k} face") for k, c in FACE_COLOURS.items())]
    for c in contacts:
        colour = FACE_COLOURS[c.face.value] if c.face.value != "0" else "#2ca02c"
        handles.append(Line2D([], [], color=colour, marker="o", lw=1,
                              label=f"contact points ({c.face.value} face)"))
    fig.legend(handles=handles, loc="center right", fontsize=8, frameon=False)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 0.84, 1))
    return fig


def plot_disc_spacing(mhvs: Sequence[MHV], labels: Sequence[str] | None = None, ax=None):
    """Disc positions along the normalised axis, one row per MHV (dense discs = slow).

    Parameters
    ----------
    mhvs : sequence of MHV
    labels : sequence of str, optional
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """

    fig, ax = figure_for(ax, (7, 0.6 + 0.55 * len(mhvs)))
    for row, m in enumerate(mhvs):
        x = m.normalized_params
        y = np.full_like(x, len(mhvs) - 1 - row, dtype=float)
        ax.plot([0, 1], [y[0], y[0]], color="#999999", lw=1, zorder=1)
        ax.scatter(x, y, s=60, zorder=2, edgecolor="black", linewidth=0.5,
                   c=np.arange(len(x)), cmap="viridis")
        name = labels[row] if labels is not None else f"MHV {row}"
        ax.text(-0.02, y[0], f"{name} ({m.n_discs} discs, {m.length * 100:.1f} cm)",
                ha="right", va="center", fontsize=9)
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.6, len(mhvs) - 0.4)
    ax.set_yticks([])
    ax.set_xlabel("disc position along the normalised MHV axis (dense = slow)")
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    fig.tight_layout()
    return fig
