"""Views of Motion History Volumes: the paper's figures 5-7, and the disc-spacing plot."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mhvlib.mhv import MHV, ContactPoints, Envelope, disc_outline
from mhvlib.viz.render import _polydata, _pv, place_camera

__all__ = ["FACE_COLOURS", "plot_disc_spacing", "render_mhv"]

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
        pl.add_mesh(mesh, scalars="rgb", rgb=True, opacity=0.45, smooth_shading=True)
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
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 0.6 + 0.55 * len(mhvs)))
    else:
        fig = ax.figure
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
