"""Off-screen pyvista rendering of 3D videos: frames, frame strips, bone colouring.

Rendering is headless (``Plotter(off_screen=True)`` through EGL); the
environment variable ``VTK_DEFAULT_OPENGL_WINDOW`` is set to the EGL window
unless the user set it, which keeps X warnings out of notebooks.
"""

from __future__ import annotations

import contextlib
import copy
import io
import os
from collections.abc import Sequence

import numpy as np

from mhvlib._arrays import bounds
from mhvlib.errors import ParameterError
from mhvlib.io.atomic import write_bytes_atomic
from mhvlib.video import Frame, Video3D

__all__ = ["SUPERSAMPLE", "TITLE_SIZE", "FrameRenderer", "bone_colours", "bone_palette",
           "downsample", "frame_strip", "kept_or_new", "render_frames", "save_image",
           "side_view", "skeleton_lines"]

PERFORMER_COLOURS = ("#d9a066", "#7da7d9", "#a0c080", "#c090c0")
HIGHLIGHT = "#e03c31"


def _pv():
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    return pv


def _polydata(V: np.ndarray, F: np.ndarray):
    pv = _pv()
    faces = np.hstack([np.full((len(F), 1), 3, dtype=np.int64), F]).ravel()
    return pv.PolyData(np.asarray(V, dtype=np.float64), faces)


def add_shaded(pl, mesh, V: np.ndarray, F: np.ndarray, **kwargs):
    """``pl.add_mesh(mesh, smooth_shading=True, **kwargs)`` with the vertex normals from
    ``igl.per_vertex_normals`` of ``(V, F)`` (the faces' own orientation) instead of VTK's
    normals filter, which pyvista runs on every mesh it adds: a body's picture 117 -> 85 ms,
    the same to a mean of 0.02 of 255 per pixel.  Returns the actor."""
    _set_normals(mesh, V, F)
    actor = pl.add_mesh(mesh, smooth_shading=False, **kwargs)
    actor.prop.interpolation = "gouraud"  # interpolates the given normals
    return actor


def _set_normals(mesh, V: np.ndarray, F: np.ndarray) -> None:
    import igl

    mesh.point_data["Normals"] = igl.per_vertex_normals(
        np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64))
    mesh.point_data.active_normals_name = "Normals"


def place_camera(pl, lo: np.ndarray, hi: np.ndarray, view: Sequence[float]) -> None:
    """Aim a plotter's camera at the box ``[lo, hi]`` from direction ``view``, z up."""
    centre = 0.5 * (np.asarray(lo) + np.asarray(hi))
    radius = np.linalg.norm(np.asarray(hi) - np.asarray(lo)) / 2
    d = np.asarray(view, dtype=np.float64)
    d /= np.linalg.norm(d)
    pl.camera.focal_point = centre
    pl.camera.position = centre + d * radius * 4.0
    pl.camera.up = (0.0, 0.0, 1.0)
    pl.camera.view_angle = 30.0


def bone_palette(n_joints: int, cmap: str = "tab20") -> np.ndarray:
    """The colour of each joint's bone in :func:`bone_colours`, ``(n_joints, 3)`` floats in
    [0, 1] (for a legend: joint ``j`` of a skeleton is drawn in row ``j``)."""
    import matplotlib

    lut = matplotlib.colormaps[cmap]
    return np.asarray([lut(i % lut.N)[:3] for i in range(int(n_joints))])


def bone_colours(frame: Frame, cmap: str = "tab20") -> np.ndarray:
    """RGB colour per vertex from its dominant bone (the paper's figure 3).

    Returns
    -------
    colours : (n, 3) uint8
    """
    rgb = bone_palette(frame.weights.shape[1], cmap)
    return (rgb[frame.bone_labels()] * 255).astype(np.uint8)


def skeleton_lines(video: Video3D, index: int):
    """The skeleton of one frame as pyvista line segments (parent to child)."""
    pv = _pv()
    P = video.joint_positions()[index]
    parents = video.skeleton.parents
    lines = [[2, int(parents[j]), j] for j in range(1, len(parents))]
    return pv.PolyData(P, lines=np.array(lines).ravel())


def _bounds(videos: Sequence[Video3D], indices: Sequence[Sequence[int]]) -> np.ndarray:
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for v, idx in zip(videos, indices):
        for i in idx:
            vlo, vhi = bounds(v.frames[i].vertices)
            lo, hi = np.minimum(lo, vlo), np.maximum(hi, vhi)
    return np.stack([lo, hi])


SUPERSAMPLE = 2
"""Pictures are rendered this many times wider and taller, without multisampling, and
averaged down (a box of ``SUPERSAMPLE²`` samples a pixel).  In software OpenGL (llvmpipe)
multisampling has a cost of its own per picture whatever its size, paid again when the
picture is read back: a 20k-triangle sphere at 360 x 480 took 30 + 31 ms to render and read
with 8 samples against 12 + 16 ms at 720 x 960 without; a picture of the handshake's two
bodies 101-108 ms against 74-76 ms supersampled, its pixels 0.37 of 255 apart on average."""


TITLE_SIZE = 7
"""A picture's caption, in pyvista's font size (twice as many pixels tall, about 13)."""


def downsample(image: np.ndarray, factor: int) -> np.ndarray:
    """The mean of every ``factor`` x ``factor`` block of an ``(h, w, c) uint8`` image, rounded
    to the nearest integer, ``(h // factor, w // factor, c) uint8``."""
    from mhvlib._kernels import box_mean

    f = int(factor)
    if f == 1:
        return np.asarray(image)
    a = np.asarray(image)
    if a.dtype != np.uint8 or a.ndim != 3:
        raise ParameterError(f"downsample needs an (h, w, c) uint8 image, got {a.dtype} "
                             f"{a.shape}")
    return box_mean(np.ascontiguousarray(a), f)  # a compiled pass: 6 ms -> well under 1


class FrameRenderer:
    """An off-screen view kept from one picture to the next.

    A new window's first render compiles its shaders, about three times what a kept
    window's render costs; an interactive view (the editor panel's frame scrubber) keeps
    one of these and pays one render per picture.  :func:`render_frames` is one picture of
    a new one.  Call :meth:`close` (or use it in a ``with`` block) to free the window.

    Parameters
    ----------
    size : (int, int), default: (360, 480)
        Width and height in pixels.
    supersample : int, default: :data:`SUPERSAMPLE`
        Render this many times wider and taller and average down (1: one sample a pixel,
        edges stepped).
    """

    def __init__(self, size: tuple[int, int] = (360, 480),
                 supersample: int = SUPERSAMPLE) -> None:
        if int(supersample) < 1:
            raise ParameterError(f"supersample must be at least 1, got {supersample!r}")
        self.size = (int(size[0]), int(size[1]))
        self.supersample = int(supersample)
        self._pl = None
        self._forget()

    def _forget(self) -> None:
        """No window's actors kept: the bodies' (one a slot), the last picture's others, the
        floor's with its box."""
        self._bodies, self._extras, self._floor = [], [], (None, None)

    def _window_size(self) -> list[int]:
        return [self.size[0] * self.supersample, self.size[1] * self.supersample]

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def resize(self, size: tuple[int, int]) -> FrameRenderer:
        """Make later pictures ``size`` (width, height) pixels, keeping the window; returns
        itself."""
        self.size = (int(size[0]), int(size[1]))
        if self._pl is not None and list(self._pl.window_size) != self._window_size():
            self._pl.window_size = self._window_size()
        return self

    def close(self) -> None:
        """Free the window (a later :meth:`render` opens a new one)."""
        if self._pl is not None:
            self._pl.close()
            self._pl = None
            self._forget()

    def _show_body(self, k: int, V: np.ndarray, F: np.ndarray, rgb: np.ndarray,
                   opacity: float) -> None:
        """Body ``k`` of the picture: its actor kept from the last picture with the new mesh
        handed to its mapper (pyvista's ``add_mesh`` builds a mapper, an actor and their
        properties: about 5 ms a body), or added the first time."""
        mesh = _polydata(V, F)
        mesh.point_data["rgb"] = rgb
        if k < len(self._bodies):
            actor = self._bodies[k]
            _set_normals(mesh, V, F)
            actor.mapper.dataset = mesh
            actor.prop.opacity = opacity
            actor.visibility = True
        else:
            self._bodies.append(add_shaded(self._pl, mesh, V, F, scalars="rgb", rgb=True,
                                           opacity=opacity, render=False))

    def _show_floor(self, b: np.ndarray) -> None:
        """A floor for scale under the box ``b (2, 3)``, kept while the box is the same (a
        strip or an animation keeps one camera)."""
        key = tuple(np.asarray(b, dtype=np.float64).ravel().tolist())
        if self._floor[0] == key:
            return
        pv = _pv()
        if self._floor[1] is not None:
            self._pl.remove_actor(self._floor[1], render=False)
        centre = b.mean(0)
        floor = pv.Plane(center=(centre[0], centre[1], 0.0), direction=(0, 0, 1),
                         i_size=(b[1, 0] - b[0, 0]) + 1.0, j_size=(b[1, 1] - b[0, 1]) + 1.0)
        self._floor = (key, self._pl.add_mesh(floor, color="#e8e8e8", render=False))

    def render(
        self,
        videos: Sequence[Video3D],
        indices: Sequence[int],
        highlight: Sequence[np.ndarray | None] | None = None,
        colour_by_bone: bool = False,
        show_skeleton: bool = False,
        bounds: np.ndarray | None = None,
        view: tuple[float, float, float] = (0.35, -1.0, 0.3),
        title: str | None = None,
        marks: np.ndarray | None = None,
    ) -> np.ndarray:
        """One frame of each video together in one picture (:func:`render_frames`'s
        parameters but ``size``), ``(height, width, 3) uint8``."""
        pv = _pv()
        if len(videos) != len(indices):
            raise ParameterError(f"{len(videos)} videos but {len(indices)} frame indices")
        if self._pl is None:
            theme = copy.deepcopy(pv.global_theme)
            theme.multi_samples = 0  # supersampled instead (SUPERSAMPLE)
            self._pl = pv.Plotter(off_screen=True, window_size=self._window_size(), theme=theme)
            self._pl.set_background("white")
            self._rendered = False
        pl, s = self._pl, self.supersample
        for actor in self._extras:  # last picture's skeletons, marks and caption
            pl.remove_actor(actor, render=False)
        self._extras = []
        idx = [min(int(i), len(v) - 1) for v, i in zip(videos, indices)]
        opacity = 0.45 if show_skeleton else 1.0
        for k, (v, i) in enumerate(zip(videos, idx)):
            f = v.frames[i]
            V = f.vertices  # read once (a lazy frame makes them)
            if colour_by_bone:
                rgb = bone_colours(f)
            else:
                rgb = np.tile(np.array(pv.Color(PERFORMER_COLOURS[k % 4]).int_rgb, np.uint8),
                              (f.n_vertices, 1))
                if highlight is not None and highlight[k] is not None:
                    rgb[np.asarray(highlight[k], bool)] = pv.Color(HIGHLIGHT).int_rgb
            self._show_body(k, V, f.faces, rgb, opacity)
            if show_skeleton:
                self._extras.append(pl.add_mesh(skeleton_lines(v, i), color="black",
                                                line_width=3 * s, render=False))
                self._extras.append(pl.add_mesh(
                    pv.PolyData(v.joint_positions()[i]), color="black", point_size=8 * s,
                    render_points_as_spheres=True, style="points", render=False))
        for actor in self._bodies[len(videos):]:  # slots of a picture with more bodies
            actor.visibility = False
        if marks is not None and len(marks):
            self._extras.append(pl.add_mesh(
                pv.PolyData(np.asarray(marks, dtype=np.float64).reshape(-1, 3)), color="red",
                point_size=9 * s, render_points_as_spheres=True, style="points", render=False))
        b = _bounds(videos, [[i] for i in idx]) if bounds is None else np.asarray(bounds)
        place_camera(pl, b[0], b[1], view)
        self._show_floor(b)
        if title:
            # a text actor, its size in pixels whatever the window's (a corner annotation
            # scales with the window: its text would grow in a supersampled one)
            height = self._window_size()[1]
            self._extras.append(pl.add_text(title, font_size=TITLE_SIZE * s, color="black",
                                            render=False,
                                            position=(4 * s, height - (4 + 2 * TITLE_SIZE) * s)))
        if self._rendered:  # a window's first screenshot renders it, later ones do not
            pl.render()
        self._rendered = True
        image = np.asarray(pl.screenshot(return_img=True))[..., :3]  # one render per picture
        return downsample(image, s)


def kept_or_new(window: FrameRenderer | None, size: tuple[int, int]
                ) -> contextlib.AbstractContextManager[FrameRenderer]:
    """For a ``with`` block: ``window`` resized to ``size`` and left open, or (``None``) a new
    window of that size, closed after the block.  Functions that draw several pictures
    take a ``window`` so that a caller drawing many (``mhv reproduce``'s strips and
    animation) pays a new window's first render once."""
    if window is None:
        return FrameRenderer(size)
    return contextlib.nullcontext(window.resize(size))


def render_frames(
    videos: Sequence[Video3D],
    indices: Sequence[int],
    highlight: Sequence[np.ndarray | None] | None = None,
    colour_by_bone: bool = False,
    show_skeleton: bool = False,
    bounds: np.ndarray | None = None,
    view: tuple[float, float, float] = (0.35, -1.0, 0.3),
    size: tuple[int, int] = (360, 480),
    title: str | None = None,
    marks: np.ndarray | None = None,
    window: FrameRenderer | None = None,
) -> np.ndarray:
    """Render one frame of each video together in one picture.

    Parameters
    ----------
    videos : sequence of Video3D
    indices : sequence of int
        The frame to show of each video (clamped to its last frame).
    highlight : sequence of (n_i,) bool or None, optional
        Vertices to paint in the highlight colour (e.g. the interest volume).
    colour_by_bone : bool, default: False
        Colour vertices by dominant bone instead of one colour per performer.
    show_skeleton : bool, default: False
    bounds : (2, 3) float, optional
        Scene bounds that fix the camera (use one for every picture of a strip).
    view : (3,) float, default: (0.35, -1, 0.3)
        Direction from the scene centre to the camera.
    size : (int, int), default: (360, 480)
        Width and height in pixels.
    title : str, optional
    marks : (k, 3) float, optional
        Points drawn as red dots over the meshes (e.g. vertices inside the other body,
        too few to see as a colour).
    window : FrameRenderer, optional
        Draw in this kept window (:func:`kept_or_new`) instead of a new one.

    Returns
    -------
    image : (height, width, 3) uint8

    See Also
    --------
    FrameRenderer : the same pictures from a kept window, for many in a row.
    """
    with kept_or_new(window, size) as r:
        return r.render(videos, indices, highlight, colour_by_bone, show_skeleton, bounds, view,
                        title, marks)


def side_view(videos: Sequence[Video3D], frames: Sequence[Sequence[int]] | None = None,
              highlight: Sequence[Sequence[np.ndarray] | None] | None = None,
              elevation: float = 0.3) -> tuple[float, float, float]:
    """A camera direction that puts the line between two performers across the picture.

    Horizontal and square to the line between the two roots (over the frames shown), on
    the side where the highlighted vertices (the interest volumes: the hands) lie, so
    they are in front of the bodies rather than behind them; raised by ``elevation``.
    One video, or two standing on one spot: the default view.

    Returns
    -------
    (3,) float
        Direction from the scene centre to the camera (:func:`render_frames` ``view``).
    """
    default = (0.35, -1.0, 0.3)
    if len(videos) != 2:
        return default
    picks = frames or [[0, 0]]
    roots = [np.mean([v.joint_positions()[min(f[k], len(v) - 1), 0] for f in picks], axis=0)
             for k, v in enumerate(videos)]
    line = roots[1] - roots[0]
    line[2] = 0.0
    if np.linalg.norm(line) < 1e-6:
        return default
    side = np.array([-line[1], line[0], 0.0]) / np.linalg.norm(line)
    if highlight is not None:
        pts = [v.frames[min(f[k], len(v) - 1)].vertices[
                   np.asarray(highlight[k][min(f[k], len(highlight[k]) - 1)], bool)]
               for f in picks for k, v in enumerate(videos) if highlight[k] is not None]
        pts = [p for p in pts if len(p)]
        if pts:
            hands = np.concatenate(pts).mean(axis=0)
            if np.dot(hands - 0.5 * (roots[0] + roots[1]), side) < 0:
                side = -side
    return (float(side[0]), float(side[1]), float(elevation))


def frame_strip(
    videos: Sequence[Video3D],
    frames: Sequence[Sequence[int]] | None = None,
    n: int = 6,
    highlight: Sequence[Sequence[np.ndarray] | None] | None = None,
    labels: Sequence[str] | None = None,
    window: FrameRenderer | None = None,
    **kwargs,
) -> np.ndarray:
    """A strip of frames side by side, as the paper's figures 13-17.

    Parameters
    ----------
    videos : sequence of Video3D
        Shown together in every picture (e.g. A and B played simultaneously).
    frames : sequence of sequences of int, optional
        Per picture, the frame of each video; default: ``n`` pictures evenly
        over the longest video, every video at the same frame index.
    n : int, default: 6
    highlight : per video, a sequence of per-frame vertex masks, optional
    labels : sequence of str, optional
        A caption per picture; default: the frame numbers.
    window : FrameRenderer, optional
        Draw in this kept window (:func:`kept_or_new`); default: a new one for the strip.
    **kwargs
        Passed to :func:`render_frames`; without ``view``, two videos are seen from
        the side (:func:`side_view`).

    Returns
    -------
    image : (height, width * pictures, 3) uint8
    """
    if frames is None:
        longest = max(len(v) for v in videos)
        picks = np.unique(np.linspace(0, longest - 1, max(1, int(n))).round().astype(int))
        frames = [[int(p)] * len(videos) for p in picks]
    idx_per_video = [[min(f[k], len(v) - 1) for f in frames] for k, v in enumerate(videos)]
    bounds = _bounds(videos, idx_per_video)
    if "view" not in kwargs:
        kwargs = {**kwargs, "view": side_view(videos, frames, highlight)}
    pictures = []
    size = kwargs.pop("size", (360, 480))
    with kept_or_new(window, size) as window:  # one window: one render per picture
        for j, f in enumerate(frames):
            hl = None
            if highlight is not None:
                hl = [None if h is None else h[min(f[k], len(h) - 1)]
                      for k, h in enumerate(highlight)]
            title = labels[j] if labels is not None else strip_label(videos, f)
            pictures.append(window.render(videos, f, highlight=hl, bounds=bounds, title=title,
                                          **kwargs))
    return np.concatenate(pictures, axis=1)


def strip_label(videos: Sequence[Video3D], frames: Sequence[int]) -> str:
    """The caption of one picture: the frame each video actually shows (a shorter one holds
    its last frame), e.g. ``"frame 21 / 26"`` for frame 26 of a 22- and a 27-frame video."""
    return "frame " + " / ".join(str(min(int(f), len(v) - 1)) for v, f in zip(videos, frames))


def show(image: np.ndarray, title: str | None = None, dpi: float = 110.0) -> None:
    """Show an RGB image (a render or a strip) at its own size in a notebook or window.

    Parameters
    ----------
    image : (h, w, 3) uint8
    title : str, optional
    dpi : float, default: 110
        Pixels per inch of the figure: the image is drawn one pixel per pixel.
    """
    import matplotlib.pyplot as plt

    image = np.asarray(image)
    if image.ndim != 3:
        raise ParameterError(f"show needs an (h, w, 3) image, got shape {image.shape}")
    plt.figure(figsize=(image.shape[1] / dpi, image.shape[0] / dpi))
    plt.imshow(image)
    plt.axis("off")
    if title:
        plt.title(title)
    plt.show()


def save_image(image: np.ndarray, path: str | os.PathLike) -> None:
    """Write an RGB(A) image ``(h, w, 3 or 4)`` as PNG, atomically: ``uint8`` pixels, or
    floats in [0, 1].

    At zlib level 1: a strip of twelve pictures is written in 48 ms instead of 129 ms
    (matplotlib's ``imsave``, level 6), its file 7 % larger."""
    from PIL import Image

    img = np.asarray(image)
    if img.ndim != 3 or img.shape[2] not in (3, 4):
        raise ParameterError(f"save_image needs an (h, w, 3) image, got shape {img.shape}")
    if img.dtype.kind == "f":
        if not (np.isfinite(img).all() and img.min() >= 0.0 and img.max() <= 1.0):
            raise ParameterError("save_image needs float pixels in [0, 1] (or uint8 ones)")
        img = np.round(img * 255.0).astype(np.uint8)
    elif img.dtype != np.uint8:
        raise ParameterError(f"save_image needs uint8 pixels or floats in [0, 1], got "
                             f"{img.dtype}")
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(img)).save(buf, format="png", compress_level=1)
    write_bytes_atomic(path, buf.getvalue())
