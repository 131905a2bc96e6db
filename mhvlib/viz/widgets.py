"""ipywidgets for the notebooks; the logic is plain functions tested without a browser.

* :func:`contact_picker`: two face dropdowns and the command they make (table 1).
* :class:`EditorPanel`: the interactive editor over an :class:`~mhvlib.editing.Editor`:
  one slider per segment for ``N_i``, one face dropdown per performer and
  segment, the weights in an expandable box; a frame scrubber, the contact
  gap plot and the disc positions update in place.  What a change does is
  :func:`apply_controls`, a plain function: it re-runs only the stages the
  change invalidates (the editor's cache), so moving ``N_2`` re-runs motion
  editing and surface generation of segment 2 only.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from mhvlib.contact import TABLE1, Command, Face, parse_commands
from mhvlib.editing.pipeline import Editor
from mhvlib.editing.posture import PostureWeights
from mhvlib.editing.result import EditParams, EditResult
from mhvlib.errors import MHVError, ParameterError
from mhvlib.viz.render import FrameRenderer

__all__ = ["Controls", "EditorPanel", "PanelState", "apply_controls", "command_text",
           "contact_picker", "controls_for", "frame_text"]

FACES = [("+ (leading)", "+"), ("− (trailing)", "-"), ("0 (side)", "0")]


def command_text(face_a: str | Face, face_b: str | Face) -> str:
    """What the picker shows for a pair of faces: the command, its kind, table 1's meaning.

    Examples
    --------
    >>> command_text("0", "0")
    'C0,0 · continuous · side faces touch: the hands move together (handshake (shaking))'
    """
    cmd = Command(Face.parse(face_a), Face.parse(face_b))
    for row in TABLE1:
        if row.command == cmd:
            return f"{cmd} · {cmd.kind} · {row.meaning} ({', '.join(row.examples)})"
    mirror = Command(cmd.b, cmd.a)
    for row in TABLE1:
        if row.command == mirror:
            return f"{cmd} · {cmd.kind} · table 1's {mirror} with A and B swapped"
    return f"{cmd} · {cmd.kind}"


def contact_picker():
    """Two dropdowns (A's face, B's face) and the resulting command, as an ipywidgets box."""
    import ipywidgets as w

    a = w.Dropdown(options=FACES, value="0", description="A's face")
    b = w.Dropdown(options=FACES, value="0", description="B's face")
    out = w.HTML(command_text(a.value, b.value))

    def update(_change=None) -> None:
        out.value = command_text(a.value, b.value)

    a.observe(update, names="value")
    b.observe(update, names="value")
    return w.VBox([w.HBox([a, b]), out])


# --------------------------------------------------------------------------- the editor panel
@dataclass(frozen=True)
class Controls:
    """Everything the editor panel lets a user change.

    Attributes
    ----------
    disc_counts : tuple of int
        ``N_i`` per segment.
    faces : (tuple of str, tuple of str)
        Per contact end (A, B), its contact face per segment (``"+"``, ``"-"``, ``"0"``).
    lambdas : (4,) float
        Posture weights ``λ1..λ4`` (eq. 7-12).
    motion_lambda : float
        ``λ`` of eq. 14-19.
    skip_posture : bool
    facing : float
        ``λ_f`` of facing contact (docs/method.md §5.6); 0: off.
    clearance_iter : int
        Rounds of clearance per output frame (docs/method.md §5.5); 0: off.
    """

    disc_counts: tuple[int, ...]
    faces: tuple[tuple[str, ...], tuple[str, ...]]
    lambdas: tuple[float, float, float, float] = PostureWeights().lambdas
    motion_lambda: float = EditParams().motion_lambda
    skip_posture: bool = False
    facing: float = 0.0
    clearance_iter: int = 0

    def commands(self) -> tuple[Command, ...]:
        if len(self.faces) != 2 or any(len(f) != len(self.disc_counts) for f in self.faces):
            raise ParameterError("one face per contact end and segment, and one N_i per segment")
        return tuple(Command(Face.parse(a), Face.parse(b)) for a, b in zip(*self.faces))

    def params(self, base: EditParams | None = None) -> EditParams:
        base = EditParams() if base is None else base
        return replace(base, posture=replace(base.posture, lambdas=tuple(self.lambdas),
                                             facing=float(self.facing)),
                       motion_lambda=float(self.motion_lambda), skip_posture=self.skip_posture,
                       clearance_iter=int(self.clearance_iter))


def controls_for(commands, disc_counts, params: EditParams | None = None) -> Controls:
    """The :class:`Controls` of commands, disc counts ``N_i`` and parameters."""
    cmds = parse_commands(commands)
    p = EditParams() if params is None else params
    ascii_face = {Face.PLUS: "+", Face.MINUS: "-", Face.ZERO: "0"}
    return Controls(tuple(int(n) for n in disc_counts),
                    (tuple(ascii_face[c.a] for c in cmds), tuple(ascii_face[c.b] for c in cmds)),
                    p.posture.lambdas, p.motion_lambda, p.skip_posture, p.posture.facing,
                    p.clearance_iter)


@dataclass(frozen=True, eq=False)
class PanelState:
    """What the panel shows after a change.

    Attributes
    ----------
    controls : Controls
    result : EditResult or None
        None when the controls were refused (see ``error``).
    text : str
        Commands, kinds, frame count, stages re-run, gaps (HTML-free).
    ran : tuple of str
        Stages that ran for this change.
    gaps : dict of str -> (k,) float64
        Contact gap per contact frame, metres: the edit and both baselines.
    error : str
    verdict : Verdict or None
        The quick checks (no surface queries) of the result.
    """

    controls: Controls
    result: EditResult | None
    text: str
    ran: tuple[str, ...]
    gaps: dict
    error: str = ""
    verdict: object = None


def apply_controls(editor: Editor, controls: Controls, base: EditParams | None = None,
                   originals: dict | None = None) -> PanelState:
    """Run the edit for ``controls``, reusing every stage the change leaves valid.

    Never raises for a user's choice: an :class:`~mhvlib.errors.MHVError`
    (e.g. two faces that cannot touch) comes back as ``error`` text, so the
    panel can say what is wrong and keep the last good views.  ``originals`` keeps the
    captured contact points between calls (:func:`mhvlib.metrics.contact_gaps`).
    """
    from mhvlib.metrics import contact_gaps
    from mhvlib.verdict import verdict

    try:
        cmds = controls.commands()
        result = editor.edit(cmds, controls.disc_counts, controls.params(base))
    except MHVError as exc:
        return PanelState(controls, None, f"cannot edit: {exc}", tuple(editor.ran), {},
                          str(exc))
    gaps = contact_gaps(result, originals=originals)
    quick = verdict(result, surfaces=False)  # the surface queries are left to the report
    lines = [" ; ".join(f"segment {i + 1}: {c} ({c.kind}), N = {n}"
                        for i, (c, n) in enumerate(zip(cmds, controls.disc_counts))),
             f"{len(result.a)} frames (Σ N_i − {len(cmds) - 1} shared); re-ran: "
             f"{', '.join(editor.ran) or 'nothing'} in {result.runtime_s['total'] * 1000:.0f} ms",
             f"max contact gap: edited {gaps['after'].max() * 1000:.2f} mm, simultaneous "
             f"{gaps['simultaneous'].max() * 1000:.0f} mm, durations equalised "
             f"{gaps['duration_matched'].max() * 1000:.0f} mm",
             str(quick)]
    return PanelState(controls, result, "\n".join(lines), tuple(editor.ran), gaps, "", quick)


STALE = "3px dashed #c62828"
"""Border of a view that shows an earlier edit than the controls (after a refused change)."""


def text_html(text: str) -> str:
    """The panel's text as HTML: failed checks and warnings in red, passed ones in green."""
    import html

    out = []
    for line in text.splitlines():
        esc = html.escape(line).replace("  ", "&nbsp;&nbsp;")
        if any(k in line for k in ("FAIL", "WARNING", "NOT GOOD", "cannot edit")):
            esc = f'<span style="color:#c62828"><b>{esc}</b></span>'
        elif line.strip().startswith("pass") or "verdict: good" in line:
            esc = f'<span style="color:#2e7d32">{esc}</span>'
        out.append(esc)
    return "<br>".join(out)


def _empty(ax) -> None:
    """``ax`` without its data, as ``ax.clear()`` leaves it, but keeping its axis and tick
    objects: clearing makes every tick again at the next draw (about a third of a redraw
    of the panel's figures).  Scales, locators and limits go back to the defaults, so a
    plot drawn on it looks as on a cleared one."""
    for artist in [*ax.lines, *ax.collections, *ax.patches, *ax.texts, *ax.images,
                   *ax.artists, *ax.tables]:
        artist.remove()
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    ax.set_xscale("linear")
    ax.set_yscale("linear")
    ax.set_title("")
    ax.set_xlabel("")
    ax.set_ylabel("")
    ax.grid(False)
    ax.dataLim.set_points(np.array([[np.inf, np.inf], [-np.inf, -np.inf]]))
    ax.ignore_existing_data_limits = True
    ax.set_autoscale_on(True)
    ax.set_prop_cycle(None)


def _png(fig, close: bool = True) -> bytes:
    buf = io.BytesIO()
    # zlib level 1: a local view's PNG is encoded several times faster, about 1.3x larger
    fig.savefig(buf, format="png", dpi=90, pil_kwargs={"compress_level": 1})
    if close:
        import matplotlib.pyplot as plt

        plt.close(fig)
    return buf.getvalue()


class EditorPanel:
    """The interactive editor: controls on the left of what they change.

    Parameters
    ----------
    editor : Editor
    controls : Controls
        The starting values (e.g. :func:`controls_for` of the paper's edit).
    base : EditParams, optional
        Parameters the panel does not expose.
    size : (int, int), default: (420, 360)
        Pixels of the 3D view.
    debounce_s : float, default: 0.3
        In a running kernel, a change on its own edits at once; changes that come
        closer together than this after it (a key held on a slider, several
        fields typed in a row) make one more edit, of the last values, this long
        after the last of them.  Without an event loop (a script, the tests)
        every change edits at once.  0: never wait.

    Attributes
    ----------
    widget : ipywidgets.VBox
        Display this.
    state : PanelState
        The last update.
    edits : int
        How many edits the panel has run (shown in its text).
    """

    def __init__(self, editor: Editor, controls: Controls, base: EditParams | None = None,
                 size: tuple[int, int] = (420, 360), debounce_s: float = 0.3) -> None:
        import ipywidgets as w

        self.editor, self.base, self.size = editor, base, size
        self.debounce_s, self.edits, self._pending = float(debounce_s), 0, None
        self._last_change = float("-inf")
        ranges = editor.disc_ranges()
        self.sliders = [w.IntSlider(value=n, min=lo, max=hi, description=f"N_{i + 1}",
                                    continuous_update=False)
                        for i, (n, (lo, hi)) in enumerate(zip(controls.disc_counts, ranges))]
        self.faces = [[w.Dropdown(options=FACES, value=f, description=f"{who} face {i + 1}")
                       for i, f in enumerate(faces)]
                      for who, faces in zip("AB", controls.faces)]
        self.lambdas = [w.FloatText(value=v, description=f"λ{k + 1}", layout={"width": "160px"})
                        for k, v in enumerate(controls.lambdas)]
        self.motion_lambda = w.FloatText(value=controls.motion_lambda, description="motion λ",
                                         layout={"width": "180px"})
        self.skip = w.Checkbox(value=controls.skip_posture, description="skip posture editing")
        self.facing = w.BoundedFloatText(value=controls.facing, min=0.0, max=1e3,
                                         description="facing λ_f", layout={"width": "180px"})
        self.clearance = w.BoundedIntText(value=controls.clearance_iter, min=0, max=50,
                                          description="clearance", layout={"width": "180px"})
        self.text = w.HTML()
        self.frame = w.IntSlider(value=0, min=0, max=1, description="frame",
                                 continuous_update=False)
        self.view = w.Image(format="png")
        self.frame_text = w.HTML(layout={"width": f"{size[0]}px"})  # wraps under the view
        self.gap_plot = w.Image(format="png")
        self.disc_plot = w.Image(format="png")
        for widget, css in ((self.text, "mhv-panel-text"), (self.view, "mhv-frame-view"),
                            (self.gap_plot, "mhv-gap-plot"), (self.disc_plot, "mhv-disc-plot"),
                            (self.frame_text, "mhv-frame-text")):
            widget.add_class(css)  # for a page's style sheet and for the browser test
        weights = w.Accordion(children=[w.VBox([w.HBox(self.lambdas),
                                                w.HBox([self.motion_lambda, self.skip]),
                                                w.HBox([self.facing, self.clearance])])])
        weights.set_title(0, "weights (posture λ1-λ4, motion λ, facing, clearance rounds)")
        per_segment = [w.HBox([s, *f]) for s, *f in zip(self.sliders, *self.faces)]
        self.widget = w.VBox([*per_segment, weights, self.text,
                              w.HBox([w.VBox([self.frame, self.view, self.frame_text]),
                                      w.VBox([self.gap_plot, self.disc_plot])])])
        for c in (*self.sliders, *(d for f in self.faces for d in f), *self.lambdas,
                  self.motion_lambda, self.skip, self.facing, self.clearance):
            c.observe(self._changed, names="value")
        self.frame.observe(self._draw_frame, names="value")
        # kept between edits and redrawn in place: a figure's axes are cleared and drawn
        # again, the 3D view keeps its window (a new one costs ~3x a render)
        self._figures: dict[str, object] = {}
        self._window = FrameRenderer(size)
        self._originals: dict = {}  # the captured contact points, kept across N_i changes
        self.state = self.update()

    def controls(self) -> Controls:
        """The controls as the widgets show them now."""
        return Controls(tuple(s.value for s in self.sliders),
                        tuple(tuple(d.value for d in f) for f in self.faces),
                        tuple(float(x.value) for x in self.lambdas),
                        float(self.motion_lambda.value), bool(self.skip.value),
                        float(self.facing.value), int(self.clearance.value))

    def _changed(self, _change=None) -> None:
        import asyncio

        try:
            loop = asyncio.get_running_loop()  # a kernel handling the browser's messages
        except RuntimeError:
            loop = None
        if loop is None or self.debounce_s <= 0:
            self.state = self.update()
            return
        now, last = loop.time(), self._last_change
        self._last_change = now
        if self._pending is None and now - last > self.debounce_s:
            self.state = self.update()  # a change on its own edits at once
            self._last_change = loop.time()  # changes queued during the edit are a burst
            return
        if self._pending is not None:
            self._pending.cancel()  # a newer change in the burst: edit its values instead
        self._pending = loop.call_later(self.debounce_s, self._run_pending)

    def _run_pending(self) -> None:
        import asyncio

        self._pending = None
        self.state = self.update()
        self._last_change = asyncio.get_running_loop().time()

    def update(self) -> PanelState:
        """Apply the widgets' controls and redraw (what every control change calls)."""
        state = apply_controls(self.editor, self.controls(), self.base, self._originals)
        self.edits += 1
        state = replace(state, text=f"{state.text}\nedits run: {self.edits}")
        if state.result is None:  # refused: say so, and mark the views as the last good edit's
            self.text.value = text_html(state.text + "\nWARNING  the views below still show the "
                                        "last edit that ran, not these controls")
            for view in (self.view, self.gap_plot, self.disc_plot):
                view.layout.border = STALE
            return state
        self.text.value = text_html(state.text)
        for view in (self.view, self.gap_plot, self.disc_plot):
            view.layout.border = None
        r = state.result
        self.state = state
        self._resizing = True  # the scrubber's own redraw would show this edit twice
        try:
            self.frame.max = len(r.a) - 1
            self.frame.value = min(self.frame.value, self.frame.max)
        finally:
            self._resizing = False
        self.gap_plot.value = _png(self._gap_figure(state), close=False)
        self.disc_plot.value = self._disc_png(r)
        self._draw_frame()
        return state

    def _figure(self, name: str, rows: int, height: float):
        """The panel's kept figure ``name`` with ``rows`` axes, cleared, and whether it is new
        (made again only when the number of axes changes; laid out only then).  Not
        pyplot's: a notebook does not show it by itself."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = self._figures.get(name)
        new = fig is None or len(fig.axes) != rows
        if new:
            fig = Figure(figsize=(5.5, height * rows))
            FigureCanvasAgg(fig)  # its own canvas: saving does not look one up each time
            fig.subplots(rows, 1, squeeze=False)
            self._figures[name] = fig
        for ax in fig.axes:
            _empty(ax)
        return fig, new

    def _gap_figure(self, state: PanelState):
        from mhvlib.viz.edit_view import plot_contact_gap

        r = state.result
        rep = {"commands": [str(c) for c in r.commands]}
        for key, gap in state.gaps.items():
            mm = np.asarray(gap) * 1000
            rep[key] = {"frames": r.contact_frames.tolist(), "contact_gap_mm": mm.tolist(),
                        "max_contact_gap_mm": float(mm.max())}
        fig, new = self._figure("gap", 1, 3.0)
        plot_contact_gap(rep, ax=fig.axes[0], tight=new, minor=False)  # decades: half the time
        return fig

    def _disc_png(self, r: EditResult) -> bytes:
        """The disc positions of every segment, one kept figure each, stacked in one PNG: a
        segment whose tracks and discs did not change (the cache gave back the same objects:
        segment 1 after an ``N_2`` change) is not drawn again."""
        from PIL import Image

        rows = [self._kept("_disc_rows", (*e.tracks, *(end.discs for end in e.ends)),
                           (i, e.disc_count, str(e.command)),
                           lambda i=i: self._disc_row(r, i), limit=8 * len(r.segment_edits))
                for i, e in enumerate(r.segment_edits)]
        buf = io.BytesIO()
        Image.fromarray(np.concatenate(rows, axis=0)).save(buf, format="png", compress_level=1)
        return buf.getvalue()

    def _disc_row(self, r: EditResult, i: int) -> np.ndarray:
        """Segment ``i``'s disc positions drawn in its kept figure, ``(h, w, 3) uint8``."""
        from mhvlib.viz.edit_view import plot_disc_positions

        fig, new = self._figure(f"discs {i}", 1, 1.9)
        if new:
            fig.set_dpi(90)  # the resolution of the panel's other PNGs (_png)
        plot_disc_positions(r, i, ax=fig.axes[0], tight=False)
        if new:
            fig.tight_layout()
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()

    def _draw_frame(self, _change=None) -> None:
        r = self.state.result
        if r is None or getattr(self, "_resizing", False):
            return
        k = int(self.frame.value)
        if getattr(self, "_edit_key", None) != id(r):
            self._edit_key, self._texts = id(r), {}
            self._aim(r)
        fa, fb = r.a.frames[k], r.b.frames[k]
        # what did not change is not drawn or measured again: a frame of a segment the edit
        # reused (the cache gives back the same frame objects) under the same camera
        self.view.value = self._kept("_pictures", (fa, fb), (k, self._camera_version),
                                     lambda: self._picture(r, k), limit=4 * len(r.a))
        if k not in self._texts:  # a frame's queries once per edit: going back costs nothing
            self._texts[k] = text_html(frame_text(r, k, depth_mm=self._depth(fa, fb)))
        self.frame_text.value = self._texts[k]

    def _picture(self, r: EditResult, k: int) -> bytes:
        """Frame ``k`` rendered under the panel's camera, as PNG bytes."""
        import matplotlib.image

        fa, fb = r.a.frames[k], r.b.frames[k]
        masks = [self._mask(fa, r.a, r.interests[0]), self._mask(fb, r.b, r.interests[1])]
        img = self._window.render([r.a, r.b], [k, k], highlight=masks, bounds=self._camera[0],
                                  title=f"frame {k}", view=self._camera[1])
        buf = io.BytesIO()
        matplotlib.image.imsave(buf, img, format="png")
        return buf.getvalue()

    def _kept(self, store: str, objects: tuple, key: tuple, make: Callable[[], object],
              limit: int = 512):
        """``make()`` once per ``objects`` (by identity: each kept, so its id stays its own)
        and ``key``, remembered in the panel's dict ``store`` (emptied at ``limit`` entries).
        The edit's cache gives back the same frame and stage objects for what an edit did
        not change, so what was drawn or measured of them is drawn or measured once."""
        kept = self.__dict__.setdefault(store, {})
        k = (*map(id, objects), *key)
        hit = kept.get(k)
        if hit is None or any(a is not b for a, b in zip(hit[0], objects)):
            if len(kept) >= limit:
                kept.clear()
            hit = (objects, make())
            kept[k] = hit
        return hit[1]

    def _aim(self, r: EditResult) -> None:
        """The camera for this edit: the last one while the scene stays within its box and
        fills at least 90 % of it and the side view turns by under 5 degrees (an ``N_i``
        change moves the bodies little), else a new one (and the pictures drawn go)."""
        from mhvlib.viz.render import _bounds, side_view

        bounds = _bounds([r.a, r.b], [list(range(len(r.a)))] * 2)
        step = max(1, len(r.a) // 8)  # across the pair, hands in front (one camera per edit)
        masks = [[self._mask(f, r.a, r.interests[0]) for f in r.a.frames],
                 [self._mask(f, r.b, r.interests[1]) for f in r.b.frames]]
        view = np.asarray(side_view([r.a, r.b], [[j, j] for j in range(0, len(r.a), step)],
                                    masks), dtype=np.float64)
        old = getattr(self, "_camera", None)
        if old is not None:
            (lo, hi), v0 = old[0], old[1]
            span, new_span = hi - lo, bounds[1] - bounds[0]
            slack = 0.02 * span
            cos = float(view @ v0 / (np.linalg.norm(view) * np.linalg.norm(v0)))
            if (np.all(bounds[0] >= lo - slack) and np.all(bounds[1] <= hi + slack)
                    and np.all(new_span >= 0.9 * span) and cos >= np.cos(np.radians(5.0))):
                return
        self._camera = (bounds, view)
        self._camera_version = getattr(self, "_camera_version", -1) + 1
        self.__dict__.pop("_pictures", None)  # drawn under the last camera

    def _mask(self, frame, video, interest) -> np.ndarray:
        """The interest volume's vertex mask of one frame, kept per frame object."""
        return self._kept("_frame_masks", (frame, interest), (),
                          lambda: interest.vertex_mask(frame, video.skeleton))

    def _depth(self, fa, fb) -> float:
        """How deep two frames pass into each other, mm (:func:`mhvlib.physical.penetration`),
        kept per pair of frame objects: a frame the edit reused is not measured again."""
        from mhvlib.physical import penetration

        return self._kept("_depths", (fa, fb), (), lambda: penetration(fa, fb)[0] * 1000)


def frame_text(result: EditResult, k: int, limit_mm: float = 5.0,
               depth_mm: float | None = None) -> str:
    """What the shown frame measures: the deepest vertex of either body inside the other and,
    on a contact frame, the contact gap and the angle between the contact normals.

    One frame's queries (tens of milliseconds), so the panel can say it for every frame a
    reader looks at; the whole-edit figures are the report's (:func:`mhvlib.verdict.verdict`).
    ``depth_mm``: the frames' penetration depth when the caller has it already.
    """
    from mhvlib.physical import contact_normal_angle, penetration

    fa, fb = result.a.frames[k], result.b.frames[k]
    depth = penetration(fa, fb)[0] * 1000 if depth_mm is None else float(depth_mm)
    mark = "FAIL" if depth > limit_mm else "pass"
    parts = [f"{mark}  frame {k}: bodies {depth:.1f} mm into each other (at most {limit_mm:g})"]
    where = np.flatnonzero(result.contact_frames == k)
    if len(where):
        gap = float(result.contact_gap[where[0]]) * 1000
        angle = contact_normal_angle(fa, fb, result.points[0][k], result.points[1][k])
        parts.append(f"contact frame: contact points {gap:.2f} mm apart, surface normals "
                     f"{angle:.0f}° from facing squarely")
    else:
        parts.append("not a contact frame")
    return "\n".join(parts)
