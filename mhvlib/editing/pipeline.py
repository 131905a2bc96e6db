"""The whole edit of docs/method.md §5 (figure 8): :class:`Editor` and :func:`edit_pair`.

position editing once on all of the first performer → for every segment,
posture editing then motion editing, each segment starting from the previous
one's result → surface generation.  The result holds the edited videos of
equal length (``Σ N_i`` minus the shared boundary frames) and what every
stage did (:mod:`mhvlib.editing.result`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from mhvlib.contact import Command, parse_commands
from mhvlib.editing.motion import check_disc_counts
from mhvlib.editing.position import PositionResult
from mhvlib.editing.result import EditParams, EditResult, EndEdit, SegmentEdit, output_segments
from mhvlib.editing.scene import Contact, Performer, laterals, make_performer
from mhvlib.editing.stages import (
    Placement,
    PostureStage,
    Stage,
    boundary_stage,
    motion_stage,
    place,
    posture_stage,
    resolve_ends,
    surface_stage,
)
from mhvlib.errors import ParameterError, VideoError
from mhvlib.interest import Interest
from mhvlib.segmentation import Segment
from mhvlib.video import Video3D

__all__ = ["EditParams", "EditResult", "Editor", "SegmentEdit", "edit_pair", "output_segments"]

STAGES = ("position", "posture", "motion", "surface")


class Editor:
    """An edit problem whose stages are cached: re-running only what a change invalidates.

    The performers, their motion segments and MHVs are fixed at construction;
    :meth:`edit` takes the commands, the disc counts and the parameters.
    Every stage result is kept under a key of exactly what it depends on:

    * position editing: the first command's faces, the envelope spacing, ``rotate``;
    * posture editing of segment ``i``, and its last disc (which does not
      depend on ``N_i``): position, the commands up to ``i``, the posture, IK
      and distortion parameters;
    * motion editing of segment ``i``: its posture key, ``N_i``, ``λ`` and the weights;
    * surface generation of segment ``i``: its motion key.

    So changing ``N_2`` re-runs motion editing and surface generation of
    segment 2 only (:attr:`ran` lists what the last :meth:`edit` ran); this is what
    lets the notebook widgets answer while a slider moves. :meth:`position`,
    :meth:`posture`, :meth:`motion` and :meth:`surface` run one stage through the same
    cache (and add to :attr:`ran`), so a later :meth:`edit` reuses them.

    Parameters
    ----------
    performers : sequence of Performer
        From :func:`~mhvlib.editing.scene.make_performer`; all at one frame rate.
    contact : Contact, optional
        Its ends; default: performer 0's part 0 with performer 1's part 0.
    progress : callable, optional
        Called with a short message at every stage.
    roles : (str, str), optional
        Per contact end, what the edit may change: one of
        :data:`~mhvlib.editing.stages.ROLE_PAIRS` (docs/method.md §5.7); the default is
        the paper's edit.  :func:`~mhvlib.editing.group.edit_group` chooses them.
    position : PositionResult, optional
        Position editing done already (from several contacts,
        :func:`~mhvlib.editing.position.edit_position_contacts`), applied as it is.
    others : sequence of Video3D, optional
        Third bodies on a kept end's timeline, kept out of by clearance (§5.5, §5.7).
    """

    def __init__(self, performers: Sequence[Performer], contact: Contact | None = None,
                 progress: Callable[[str], None] | None = None,
                 roles: Sequence[str] = ("edit", "edit"),
                 position: PositionResult | None = None,
                 others: Sequence[Video3D] = ()) -> None:
        self._given_position, self.others = position, tuple(others)
        self.performers, self.roles = tuple(performers), tuple(roles)
        self.contact = Contact() if contact is None else replace(contact, commands=())
        self._ends = resolve_ends(self.performers, self.contact, self.roles, self.others)
        self._say = progress or (lambda _msg: None)
        self.mhv_seconds, self._mhv_reported = 0.0, False
        self._cache: dict = {}
        self.ran: list[str] = []

    @classmethod
    def from_videos(cls, videos: Sequence[Video3D], interests: Sequence[Interest],
                    lateral: object = "palm",
                    segments: Sequence[Sequence[int] | Sequence[Segment] | None] | None = None,
                    progress: Callable[[str], None] | None = None) -> Editor:
        """An editor of one contact between ``videos[0]`` and ``videos[1]``, one part each.

        ``lateral`` is one value or a tuple with one per video; ``segments``
        one entry per video (boundaries, Segments or None for automatic).
        """
        if len({v.fps for v in videos}) > 1:
            raise VideoError(f"A runs at {videos[0].fps} fps and B at {videos[1].fps} fps; "
                             "resample one first (mhvlib.resample.resample_video)")
        t = time.perf_counter()
        given = [None] * len(videos) if segments is None else list(segments)
        perfs = [make_performer(v, i, lat, s)
                 for v, i, lat, s in zip(videos, interests, laterals(lateral, len(videos)), given)]
        ed = cls(perfs, progress=progress)
        ed.mhv_seconds = time.perf_counter() - t
        ed._say("segments: " + ", ".join(
            f"{'AB'[k] if k < 2 else k} {list(p.parts[0].disc_counts)}"
            for k, p in enumerate(perfs)) + " frames")
        return ed

    @property
    def segments(self) -> tuple[tuple[Segment, ...], ...]:
        """Per contact end, its motion segments."""
        return tuple(e.part.segments for e in self._ends)

    @property
    def mhvs(self) -> tuple[tuple, ...]:
        """Per contact end, its MHVs (in the captured placement)."""
        return tuple(e.part.mhvs for e in self._ends)

    @property
    def n_segments(self) -> int:
        return len(self._ends[0].part.segments)

    def disc_ranges(self) -> list[tuple[int, int]]:
        """The allowed ``N_i`` per segment, ``[(lo, hi), ...]``: between the two originals'
        counts, or the kept end's own count when one end is kept (``roles``)."""
        if self.roles[1] == "kept":
            return [(c, c) for c in self._ends[1].part.disc_counts]
        return [(min(c), max(c)) for c in zip(*(e.part.disc_counts for e in self._ends))]

    def forget(self, stages: Sequence[str] = STAGES, segment: int | None = None) -> None:
        """Drop cached stage results (of one segment, 0-based, or all), e.g. to time a stage."""
        def hit(key: tuple) -> bool:
            stage = "posture" if key[0] == "boundary" else key[0]
            if stage not in stages:
                return False
            if segment is None or stage == "position":
                return True
            return (key[1] if key[0] == "posture" else key[1][1]) == segment

        self._cache = {k: v for k, v in self._cache.items() if not hit(k)}

    # ------------------------------------------------------------------ stages
    def _cached(self, key: tuple, name: str, make: Callable[[], object]) -> object:
        if key not in self._cache:
            self._cache[key] = make()
            self.ran.append(name)
        return self._cache[key]

    def _position(self, cmd: Command, p: EditParams) -> Placement:
        return self._cached(("position", cmd.a, cmd.b, p.envelope_spacing, p.rotate), "position",
                            lambda: place(self._ends, self.performers, cmd, p, self._say,
                                          self.roles, self._given_position))

    def _posture_key(self, i: int, cmds: tuple[Command, ...], p: EditParams) -> tuple:
        return ("posture", i, cmds[0].a, cmds[0].b, cmds[:i + 1], p.envelope_spacing, p.rotate,
                p.posture, p.skip_posture, p.ik_tol, p.ik_iter, p.distortion_threshold,
                p.clearance, p.clearance_iter)

    def _posture(self, i: int, cmds: tuple[Command, ...], p: EditParams) -> PostureStage:
        def make() -> PostureStage:
            prev = (self._posture(i - 1, cmds, p), self._boundary(i - 1, cmds, p)) if i else None
            return posture_stage(i, self._ends, self._position(cmds[0], p), cmds,
                                 *(prev or (None, None)), p, self._say, self.roles,
                                 self.contact.slides)

        return self._cached(self._posture_key(i, cmds, p), f"posture {i + 1}", make)

    def _boundary(self, i: int, cmds: tuple[Command, ...], p: EditParams) -> Stage:
        # part of posture editing for the cache: same key, and not listed in `ran`
        key = ("boundary", self._posture_key(i, cmds, p))
        if key not in self._cache:
            self._cache[key] = boundary_stage(self._ends, self._posture(i, cmds, p), cmds[i], p,
                                              self.others)
        return self._cache[key]

    def _motion(self, i: int, cmds: tuple[Command, ...], n: int, p: EditParams) -> Stage:
        key = ("motion", self._posture_key(i, cmds, p), n, p.motion_lambda, p.motion_weights)
        return self._cached(key, f"motion {i + 1}", lambda: motion_stage(
            i, self._ends, self._posture(i, cmds, p), cmds[i], n, p, self._say))

    def _surface(self, i: int, cmds: tuple[Command, ...], n: int, p: EditParams) -> Stage:
        key = ("surface", self._posture_key(i, cmds, p), n, p.motion_lambda, p.motion_weights)
        return self._cached(key, f"surface {i + 1}", lambda: surface_stage(
            i, self._ends, self._posture(i, cmds, p), self._motion(i, cmds, n, p),
            self._boundary(i - 1, cmds, p) if i else None, self._boundary(i, cmds, p), p,
            self._say, self.others))

    # ------------------------------------------------------------------ one stage at a time
    def position(self, commands: Sequence[str | Command] | str,
                 params: EditParams | None = None) -> Placement:
        """Position editing (docs/method.md §5.1): the placed scene (the first command's
        faces decide it), the very stage :meth:`edit` runs and caches."""
        return self._position(self._commands(commands)[0], params or EditParams())

    def posture(self, i: int, commands: Sequence[str | Command] | str,
                params: EditParams | None = None) -> PostureStage:
        """Posture editing of segment ``i`` (0-based, docs/method.md §5.2), after those before."""
        return self._posture(*self._stage(i, commands)[:2], params or EditParams())

    def motion(self, i: int, commands: Sequence[str | Command] | str, n: int,
               params: EditParams | None = None) -> Stage:
        """Motion editing of segment ``i``, ``N_i = n`` (§5.3): discs, targets, IK poses."""
        return self._motion(*self._stage(i, commands, n), params or EditParams())

    def surface(self, i: int, commands: Sequence[str | Command] | str, n: int,
                params: EditParams | None = None) -> Stage:
        """Surface generation of segment ``i``, ``N_i = n`` (docs/method.md §5.4)."""
        return self._surface(*self._stage(i, commands, n), params or EditParams())

    def _stage(self, i: int, commands, n: int | None = None) -> tuple:
        if not isinstance(i, (int, np.integer)) or not 0 <= i < self.n_segments:
            raise ParameterError(f"segment index {i!r} is not in 0..{self.n_segments - 1}")
        cmds, ranges = self._commands(commands), [self.disc_ranges()[i]]
        return int(i), cmds, None if n is None else check_disc_counts([n], ranges)[0]

    def _commands(self, commands: Sequence[str | Command] | str) -> tuple[Command, ...]:
        cmds = parse_commands(commands)
        if len(cmds) != self.n_segments:
            raise ParameterError(
                f"A and B have {self.n_segments} motion segments, but {len(cmds)} commands were "
                "given; give one per segment, or boundaries (segments_a / segments_b) for as many")
        return cmds

    # ------------------------------------------------------------------ the edit
    def edit(self, commands: Sequence[str | Command] | str, disc_counts: Sequence[int],
             params: EditParams | None = None) -> EditResult:
        """Run (or reuse) every stage for these commands and disc counts ``N_i``.

        Raises
        ------
        ParameterError
            Commands and segments disagree in number, or an ``N_i`` is not a
            whole number within its range.
        """
        p = EditParams() if params is None else params
        t_all = time.perf_counter()
        self.ran = []
        cmds = self._commands(commands)
        ns = check_disc_counts(disc_counts, self.disc_ranges())
        rt = {"mhv": 0.0 if self._mhv_reported else self.mhv_seconds}  # the first edit pays it
        self._mhv_reported = True
        pos = self._position(cmds[0], p)
        rt.update(position=pos.seconds if "position" in self.ran else 0.0, posture=0.0,
                  motion=0.0, surface=0.0)
        n_ends = len(self._ends)
        frames: list[list] = [[] for _ in range(n_ends)]
        edits = []
        for i, (cmd, n) in enumerate(zip(cmds, ns)):
            n_ran = len(self.ran)
            st, bd = self._posture(i, cmds, p), self._boundary(i, cmds, p)
            mo, su = self._motion(i, cmds, n, p), self._surface(i, cmds, n, p)
            new = set(self.ran[n_ran:])
            seg_rt = {name: stage.seconds if f"{name} {i + 1}" in new else 0.0
                      for name, stage in (("posture", st), ("motion", mo), ("surface", su))}
            seg_rt["posture"] += bd.seconds if f"posture {i + 1}" in new else 0.0
            for name, sec in seg_rt.items():
                rt[name] += sec
            parts = []
            for k in range(len(self._ends)):
                sf = su.frames[k]
                frames[k] += sf[0 if i == 0 else 1:]  # a shared frame is the previous segment's
                parts.append(EndEdit(  # the stages' sources know their video frames
                    st.tracks[k], mo.discs[k], mo.targets[k], su.residuals[k],
                    np.array([x.source_frame for x in sf]),
                    tuple(x.rejected_frames for x in sf),
                    np.array([x.distortion for x in sf]), np.array([x.over_threshold for x in sf]),
                    np.array([x.point for x in sf]), np.array([x.cut_faces for x in sf])))
            edits.append(SegmentEdit(cmd, n, tuple(e.part.disc_counts[i] for e in self._ends),
                                     st.normal, st.posture, tuple(parts), seg_rt))
        out_segs = output_segments(ns)
        contact = np.unique(np.concatenate([s.start + c.contact_frames(s.n_frames)
                                            for s, c in zip(out_segs, cmds)]))
        rt["total"] = time.perf_counter() - t_all + rt["mhv"]
        videos = [None] * len(self.performers)
        for end, fr in zip(self._ends, frames):
            videos[end.performer] = end.who.video.with_frames(
                [x.frame for x in fr], name=f"{end.who.name} (edited)")
        self._say(f"done: {len(videos[0])} frames in {rt['total']:.2f} s")
        return EditResult(tuple(videos), Contact(self.contact.ends, cmds, self.contact.slides),
                          ns, out_segs, contact,
                          tuple(np.array([x.point for x in fr]) for fr in frames), pos.result,
                          tuple(edits), self.performers, pos.videos, rt, p)


def edit_pair(
    a: Video3D,
    b: Video3D,
    commands: Sequence[str | Command] | str,
    disc_counts: Sequence[int],
    interest_a: Interest,
    interest_b: Interest,
    lateral: object = "palm",
    segments_a: Sequence[int] | Sequence[Segment] | None = None,
    segments_b: Sequence[int] | Sequence[Segment] | None = None,
    params: EditParams | None = None,
    progress: Callable[[str], None] | None = None,
) -> EditResult:
    """Edit two separately captured videos into one consistent contact (docs/method.md §5).

    Position editing once on all of A, then per segment posture editing,
    motion editing and surface generation (see :class:`Editor`, which this
    runs once).

    Parameters
    ----------
    a, b : Video3D
        The two performers; B stays where it was captured, A is moved.
    commands : sequence of str or Command, or one string
        One editing command per segment pair, e.g. ``["C0,0", "C0,0"]`` or ``"C0,0;C0,0"``.
    disc_counts : sequence of int
        The common disc count ``N_i`` per segment, each within the originals'.
    interest_a, interest_b : Interest
        The interest volumes (e.g. ``performer.hand("r")``).
    lateral : "palm", (3,) array, or a pair of them, default: "palm"
        Which side of a ``0`` contact face touches (per performer as a pair).
    segments_a, segments_b : boundaries or Segments, optional
        Motion segments; default: automatic (:func:`mhvlib.segmentation.segment_video`).
        Boundary frames split the whole take; a sequence of consecutive
        :class:`~mhvlib.segmentation.Segment` may cover only part of it (the
        edit then uses those frames).
    params : EditParams, optional
    progress : callable, optional
        Called with a short message at every stage.

    Returns
    -------
    EditResult

    Raises
    ------
    ParameterError
        Commands and segments disagree in number, or an ``N_i`` is not a
        whole number within its range.
    """
    ed = Editor.from_videos([a, b], [interest_a, interest_b], lateral, [segments_a, segments_b],
                            progress)
    return ed.edit(commands, disc_counts, params)
