"""A plan: two takes' phases paired into segments, commands and disc counts (docs/method.md §7.2).

The editor pairs motion segments one to one and wants one command and one
``N_i`` per pair (docs/method.md §5).  A :class:`Plan` writes that down for
two takes and an interaction template, found by :func:`make_plan` from each
take's own motion (:func:`mhvlib.phases.find_phases`):

* a phase present in only one take (a handshake one performer starts with the
  hands already joined) is left out of both: the plan's frame range of the
  other take starts, or ends, where that phase does;
* a hold split into a different number of monotonic pieces in the two takes
  (a shake of three pumps against two) is merged down to the smaller number
  (:func:`mhvlib.phases.merge_pieces`: the straightest unions first);
* ``N_i`` follows the first take's tempo by default (``tempo="a"``; ``"b"`` or
  ``"mean"`` otherwise), inside the range the method allows;
* the lateral direction of a ``0`` face is the palm where the interest knows
  its normal, else the horizontal direction towards the partner.

A plan is printed as a table, changed step by step (:meth:`Plan.with_step`),
saved to and read from JSON (:func:`save_plan`, :func:`load_plan`) and run by
:func:`edit_plan`.  :func:`common_rate` resamples takes to one frame rate first.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields, replace

import numpy as np

from mhvlib.contact import Command
from mhvlib.editing.motion import check_disc_count
from mhvlib.editing.pipeline import Editor, EditParams, EditResult
from mhvlib.editing.result import physical_params
from mhvlib.editing.scene import auto_laterals
from mhvlib.errors import FormatError, ParameterError, VideoError
from mhvlib.interest import Interest
from mhvlib.phases import TakePhases, find_phases, merge_pieces
from mhvlib.segmentation import Segment, interest_trajectory
from mhvlib.templates import Template, template
from mhvlib.verdict import boundary_warnings
from mhvlib.video import Video3D

__all__ = ["Plan", "PlanStep", "common_rate", "edit_plan", "load_plan", "make_plan",
           "part_interest", "save_plan"]

TEMPOS = ("a", "b", "mean")


@dataclass(frozen=True)
class PlanStep:
    """One segment pair of a plan.

    Attributes
    ----------
    phase : str
        The template phase it belongs to.
    command : Command
    segments : tuple of Segment
        One per take, in that take's frames.
    disc_count : int
        ``N_i``, within ``[min, max]`` of the segments' frame counts.
    """

    phase: str
    command: Command
    segments: tuple[Segment, ...]
    disc_count: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "command", Command.parse(self.command))
        object.__setattr__(self, "segments", tuple(self.segments))
        n = [s.n_frames for s in self.segments]
        object.__setattr__(self, "disc_count", check_disc_count(self.disc_count, min(n), max(n)))

    @property
    def disc_range(self) -> tuple[int, int]:
        n = [s.n_frames for s in self.segments]
        return min(n), max(n)


@dataclass(frozen=True)
class Plan:
    """How to edit two takes into one interaction.

    Attributes
    ----------
    interaction : Template
    steps : tuple of PlanStep
        Consecutive: a step's segment starts where the previous one's stops.
    takes : tuple of str
        The takes' names (checked against the videos by :func:`edit_plan`).
    fps : float
        The frame rate the segments count in.
    interests : tuple of Interest
        The touching part of each take.
    lateral : tuple
        Per take, ``"palm"`` or a ``(3,)`` tuple: the side of a ``0`` face.
    notes : tuple of str
        What the planner decided that a user should know (dropped phases,
        merged pieces, boundaries that cannot touch).
    lengths : tuple of int
        Per take, its number of frames when planned (checked by :func:`edit_plan`:
        a plan's frames mean nothing on a take cut differently); empty: not checked.
    """

    interaction: Template
    steps: tuple[PlanStep, ...]
    takes: tuple[str, ...]
    fps: float
    interests: tuple[Interest, ...]
    lateral: tuple[object, ...]
    notes: tuple[str, ...] = ()
    lengths: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "steps", tuple(self.steps))
        object.__setattr__(self, "lateral", tuple(
            x if isinstance(x, str) else tuple(float(v) for v in np.asarray(x).ravel())
            for x in self.lateral))
        if not self.steps:
            raise ParameterError("a plan needs at least one step")
        k = len(self.takes)
        if any(len(s.segments) != k for s in self.steps) or len(self.interests) != k:
            raise ParameterError(f"every step of a plan needs one segment per take ({k})")
        for i in range(1, len(self.steps)):
            for t in range(k):
                if self.steps[i].segments[t].start != self.steps[i - 1].segments[t].stop:
                    raise ParameterError(
                        f"step {i + 1} of take {self.takes[t]} starts at frame "
                        f"{self.steps[i].segments[t].start}, not where step {i} stops "
                        f"({self.steps[i - 1].segments[t].stop}); consecutive segments share "
                        "their boundary frame")

    @property
    def commands(self) -> tuple[Command, ...]:
        return tuple(s.command for s in self.steps)

    @property
    def disc_counts(self) -> tuple[int, ...]:
        return tuple(s.disc_count for s in self.steps)

    @property
    def segments(self) -> tuple[tuple[Segment, ...], ...]:
        """Per take, its segments."""
        return tuple(tuple(s.segments[t] for s in self.steps) for t in range(len(self.takes)))

    @property
    def frames(self) -> tuple[tuple[int, int], ...]:
        """Per take, the first and last frame the plan edits."""
        return tuple((segs[0].start, segs[-1].stop) for segs in self.segments)

    def with_step(self, i: int, *, command: str | Command | None = None,
                  disc_count: int | None = None) -> Plan:
        """The plan with step ``i`` (0-based) given another command or ``N_i``."""
        if not 0 <= i < len(self.steps):
            raise ParameterError(f"the plan has steps 0..{len(self.steps) - 1}, not {i}")
        s = self.steps[i]
        new = PlanStep(s.phase, s.command if command is None else command, s.segments,
                       s.disc_count if disc_count is None else disc_count)
        return replace(self, steps=self.steps[:i] + (new,) + self.steps[i + 1:])

    def __str__(self) -> str:
        head = f"{self.interaction.name}: {' + '.join(self.takes)} at {self.fps:g} fps"
        rows = [f"{'step':>4}  {'phase':<10} {'command':<8} "
                + "".join(f"{t[:14]:<16}" for t in self.takes) + "N (range)"]
        for i, s in enumerate(self.steps):
            lo, hi = s.disc_range
            rows.append(f"{i + 1:>4}  {s.phase:<10} {s.command!s:<8} "
                        + "".join(f"{f'{g.start}-{g.stop} ({g.n_frames})':<16}"
                                  for g in s.segments) + f"{s.disc_count} ({lo}-{hi})")
        lat = ", ".join(x if isinstance(x, str) else "towards (" + ", ".join(
            f"{v:+.2f}" for v in x) + ")" for x in self.lateral)
        return "\n".join([head, *rows, f"lateral: {lat}", *(f"note: {n}" for n in self.notes)])

    def as_dict(self) -> dict:
        """JSON-ready (:func:`save_plan` writes it; :meth:`from_dict` reads it back)."""
        return {
            "format": "mhvlib plan 1",
            "interaction": self.interaction.as_dict(),
            "takes": list(self.takes),
            "fps": self.fps,
            "interests": [{f.name: getattr(it, f.name) for f in fields(Interest)}
                          for it in self.interests],
            "lateral": [x if isinstance(x, str) else list(x) for x in self.lateral],
            "steps": [{"phase": s.phase, "command": str(s.command),
                       "segments": [[g.start, g.stop] for g in s.segments],
                       "disc_count": s.disc_count} for s in self.steps],
            "notes": list(self.notes),
            "lengths": list(self.lengths),
        }

    @classmethod
    def from_dict(cls, data: Mapping) -> Plan:
        """The inverse of :meth:`as_dict`; a :class:`ParameterError` names what is missing."""
        try:
            inter = Template.from_dict(data["interaction"])
            interests = tuple(Interest(**{k: (tuple(v) if isinstance(v, list) else v)
                                          for k, v in it.items()}) for it in data["interests"])
            steps = tuple(PlanStep(s["phase"], s["command"],
                                   tuple(Segment(int(a), int(b)) for a, b in s["segments"]),
                                   s["disc_count"]) for s in data["steps"])
            return cls(inter, steps, tuple(str(t) for t in data["takes"]), float(data["fps"]),
                       interests, tuple(x if isinstance(x, str) else tuple(x)
                                        for x in data["lateral"]),
                       tuple(str(n) for n in data.get("notes", ())),
                       tuple(int(n) for n in data.get("lengths", ())))
        except (KeyError, TypeError, ValueError) as exc:
            raise ParameterError(f"not a plan: {type(exc).__name__} {exc}; a plan has "
                                 "interaction, takes, fps, interests, lateral and steps "
                                 "(each: phase, command, segments, disc_count)") from None


def save_plan(plan: Plan, path: str | os.PathLike) -> None:
    """Write a plan as JSON, atomically."""
    from mhvlib.io.atomic import write_text_atomic

    write_text_atomic(path, json.dumps(plan.as_dict(), indent=2) + "\n")


def load_plan(path: str | os.PathLike) -> Plan:
    """Read a plan that :func:`save_plan` wrote (or a user edited)."""
    try:
        data = json.loads(open(path, encoding="utf-8").read())
    except FileNotFoundError:
        raise FormatError(f"{path}: no such plan file") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise FormatError(f"{path} is not JSON ({exc}); write a plan with `mhv plan`") from None
    return Plan.from_dict(data)


def part_interest(video: Video3D, part: str) -> Interest:
    """The interest volume of a template's body part (``"right hand"``, ``"left shoulder"``,
    ``"chest"``), found by :func:`mhvlib.parts.find_part`."""
    from mhvlib.parts import find_part

    return find_part(video.skeleton, part)


def common_rate(videos: Sequence[Video3D], fps: float | None = None,
                progress: Callable[[str], None] | None = None) -> list[Video3D]:
    """The takes at one frame rate: ``fps``, or the first take's.

    Resampled by :func:`mhvlib.resample.resample_video` (slerped poses, the
    nearest captured mesh skinned to them); a take already at the rate is
    returned as it is.
    """
    from mhvlib.resample import resample_video

    rate = float(videos[0].fps if fps is None else fps)
    out = []
    for v in videos:
        if abs(v.fps - rate) > 1e-6 * rate:
            if progress:
                progress(f"resampling {v.name} from {v.fps:g} to {rate:g} fps")
            v = resample_video(v, rate)
        out.append(v)
    return out


def _pair_phases(found: Sequence[TakePhases], points: Sequence[np.ndarray], tmpl: Template
                 ) -> tuple[list[tuple[str, Command, tuple[Segment, ...]]], list[str]]:
    rows, notes = [], []
    for phase in tmpl.phases:
        present = [phase.name in f.phases for f in found]
        if not all(present):
            if any(present):
                notes.append(f"{phase.name} left out: not in "
                             + ", ".join(f.name for f, p in zip(found, present) if not p))
            continue
        pieces = [f.phases[phase.name] for f in found]
        n = min(len(p) for p in pieces)
        if any(len(p) != n for p in pieces):
            notes.append(f"{phase.name}: " + " and ".join(
                f"{len(p)} pieces in {f.name}" for f, p in zip(found, pieces))
                + f"; merged to {n}")
            pieces = [merge_pieces(P, p, n) for P, p in zip(points, pieces)]
        rows += [(phase.name, phase.command, segs) for segs in zip(*pieces)]
    if not rows:
        raise ParameterError(f"no phase of the {tmpl.name} is found in all takes: "
                             + "; ".join(str(f) for f in found))
    return rows, notes


def make_plan(videos: Sequence[Video3D], interaction: str | Template = "handshake",
              interests: Sequence[Interest] | None = None, lateral: object = "auto",
              tempo: str = "a", frames: Sequence[tuple[int, int] | None] | None = None,
              phases: Sequence[str] | None = None) -> Plan:
    """Find a plan for two takes of one interaction (rules in the module doc).

    Parameters
    ----------
    videos : sequence of 2 Video3D
        At one frame rate (:func:`common_rate`).
    interaction : str or Template, default: "handshake"
        A name of :data:`mhvlib.templates.TEMPLATES` or a user's own template.
    interests : sequence of Interest, optional
        Default: the template's parts, found by name (:func:`part_interest`).
    lateral : "auto", "palm", (3,) array or one per take, default: "auto"
        ``"auto"``: the palm where the interest has a normal, else towards the partner.
    tempo : {"a", "b", "mean"}, default: "a"
        Whose segment lengths set ``N_i``.
    frames : sequence of (int, int) or None, optional
        Per take, first and last frame to search.
    phases : sequence of str, optional
        Edit only these phases (consecutive ones, e.g. ``["reach"]`` for the
        paper's one-segment high five); default: every phase found in both.

    Returns
    -------
    Plan
    """
    videos = list(videos)
    if len(videos) != 2:
        raise ParameterError(f"a plan pairs two takes, got {len(videos)}")
    if len({round(v.fps, 6) for v in videos}) > 1:
        raise VideoError(f"the takes run at {[v.fps for v in videos]} fps; bring them to one "
                         "rate first (mhvlib.plan.common_rate)")
    if tempo not in TEMPOS:
        raise ParameterError(f"tempo must be one of {TEMPOS}, got {tempo!r}")
    tmpl = interaction if isinstance(interaction, Template) else template(interaction)
    ints = (tuple(part_interest(v, p) for v, p in zip(videos, tmpl.parts))
            if interests is None else tuple(interests))
    rng = [None, None] if frames is None else list(frames)
    found = [find_phases(v, it, tmpl, r) for v, it, r in zip(videos, ints, rng)]
    points = [interest_trajectory(v, it) for v, it in zip(videos, ints)]
    rows, notes = _pair_phases(found, points, tmpl)
    if phases is not None:
        names = [p.name for p in tmpl.phases]
        unknown = set(phases) - set(names)
        if unknown:
            raise ParameterError(f"the {tmpl.name} has no phase {sorted(unknown)}; its phases: "
                                 f"{names}")
        rows = [row for row in rows if row[0] in set(phases)]
        if not rows:
            raise ParameterError(f"none of the phases {list(phases)} is in both takes")
    steps = []
    for name, cmd, segs in rows:
        n = [s.n_frames for s in segs]
        want = {"a": n[0], "b": n[1], "mean": round(float(np.mean(n)))}[tempo]
        steps.append(PlanStep(name, cmd, segs, want))
    if isinstance(lateral, str) and lateral == "auto":
        lats = auto_laterals(videos, ints)
    elif isinstance(lateral, tuple) and len(lateral) == 2:
        lats = lateral
    else:
        lats = (lateral, lateral)
    notes += list(boundary_warnings([s.command for s in steps]))
    return Plan(tmpl, tuple(steps), tuple(v.name for v in videos), float(videos[0].fps), ints,
                lats, tuple(notes), tuple(len(v) for v in videos))


def edit_plan(videos: Sequence[Video3D], plan: Plan, params: EditParams | None = None,
              progress: Callable[[str], None] | None = None) -> EditResult:
    """Run the edit a plan describes on its takes (docs/method.md §5).

    ``params`` default: :func:`~mhvlib.editing.result.physical_params`: no hand left inside
    the other body (§5.5).

    Raises
    ------
    VideoError
        A take is at another frame rate than the plan, or shorter than its segments.
    """
    videos = list(videos)
    if len(videos) != len(plan.takes):
        raise ParameterError(f"the plan is for {len(plan.takes)} takes, got {len(videos)}")
    for k, (v, (first, last), name) in enumerate(zip(videos, plan.frames, plan.takes)):
        if abs(v.fps - plan.fps) > 1e-6 * plan.fps:
            raise VideoError(f"{v.name!r} runs at {v.fps:g} fps, the plan at {plan.fps:g}: "
                             "resample it (mhvlib.plan.common_rate)")
        if plan.lengths and len(v) != plan.lengths[k]:
            raise VideoError(f"the plan was made for {name!r} with {plan.lengths[k]} frames; "
                             f"{v.name!r} has {len(v)}: cut it as when planning (the same "
                             "--range-a / --range-b and --fps)")
        if last >= len(v):
            raise VideoError(f"the plan edits frames {first}..{last} of {name!r} but "
                             f"{v.name!r} has {len(v)}; is it the take the plan was made for?")
    lateral = tuple(x if isinstance(x, str) else np.asarray(x, dtype=np.float64)
                    for x in plan.lateral)
    ed = Editor.from_videos(videos, plan.interests, lateral, plan.segments, progress)
    if params is None:  # real takes: bodies cleared of each other (docs/method.md §5.5)
        params = physical_params()
    return ed.edit(plan.commands, plan.disc_counts, params)
