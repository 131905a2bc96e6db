"""Who takes part in an edit: performers, their body parts, and the contacts between them.

An edit is a list of :class:`Performer` (a video and the body parts of
interest on it, each with its motion segments and MHVs) and a
:class:`Contact` between two :class:`ContactEnd` — a (performer, part)
pair each — with one editing command per phase (docs/method.md §5).  The
paper's case is two performers with one hand each and one contact; more
hands or more people are more entries in these lists, not other types.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mhvlib.contact import Command
from mhvlib.errors import ParameterError
from mhvlib.interest import Interest
from mhvlib.mhv import MHV, build_mhvs
from mhvlib.segmentation import Segment, segment_video, segments_from_boundaries
from mhvlib.video import Video3D

__all__ = [
    "Contact",
    "ContactEnd",
    "Part",
    "Performer",
    "auto_laterals",
    "laterals",
    "make_performer",
    "resolve_segments",
    "towards_partner",
]


def resolve_segments(video: Video3D, interest: Interest,
                     given: Sequence[int] | Sequence[Segment] | None = None
                     ) -> tuple[Segment, ...]:
    """The motion segments of one body part: automatic, from boundaries, or as given.

    Parameters
    ----------
    video : Video3D
    interest : Interest
    given : boundary frames or Segments, optional
        ``None``: automatic (:func:`mhvlib.segmentation.segment_video`);
        boundary frames split the whole take; consecutive
        :class:`~mhvlib.segmentation.Segment` may cover only part of it.
    """
    if given is None:
        return segment_video(video, interest)
    given = list(given)
    if given and all(isinstance(s, Segment) for s in given):
        segs = tuple(given)
        if any(x.stop != y.start for x, y in itertools.pairwise(segs)):
            raise ParameterError("given segments must follow each other, sharing boundaries")
        if segs[-1].stop >= len(video):
            raise ParameterError(f"segment {segs[-1].start}..{segs[-1].stop} exceeds the "
                                 f"{len(video)} frames of {video.name!r}")
        return segs  # they may start after frame 0: the edit then uses that part of the take
    return segments_from_boundaries([int(x) for x in given], len(video))


def towards_partner(videos: Sequence[Video3D]) -> tuple[np.ndarray, np.ndarray]:
    """Per performer of a pair, the horizontal unit vector towards the other, ``(3,)`` each.

    From where each stands on average (the root over the take): the lateral
    direction of a ``0`` face when the interest volume has no palm normal
    (skeletons from BVH, found by :func:`mhvlib.interest.find_hand`).
    """
    if len(videos) != 2:
        raise ParameterError(f"towards_partner takes the two videos of a pair, got {len(videos)}")
    a, b = (v.joint_positions()[:, 0].mean(axis=0) for v in videos)
    d = b - a
    d[2] = 0.0
    n = float(np.linalg.norm(d))
    if n < 1e-6:
        raise ParameterError("the two performers stand at one place on average; give the "
                             "lateral direction as a vector")
    return d / n, -d / n


def auto_laterals(videos: Sequence[Video3D], interests: Sequence[Interest]
                  ) -> tuple[object, ...]:
    """Per performer of a pair, ``"palm"`` where its interest knows the palm normal, else
    the horizontal direction towards the partner (:func:`towards_partner`)."""
    towards = towards_partner(videos)
    return tuple("palm" if it.palm_normal is not None else d
                 for it, d in zip(interests, towards))


def laterals(lateral: object, n: int = 2) -> tuple[object, ...]:
    """One lateral direction per contact end, from one value or a tuple of ``n``.

    ``"palm"``, a ``(3,)`` vector, or a tuple of ``n`` of them.
    """
    if isinstance(lateral, tuple) and len(lateral) == n:
        return lateral
    return (lateral,) * n


@dataclass(frozen=True, eq=False)
class Part:
    """One body part of interest on a performer, prepared for editing.

    Attributes
    ----------
    interest : Interest
    segments : tuple of Segment
        Its motion segments (consecutive ones share a frame).
    mhvs : tuple of MHV
        One per segment, in the video's placement.
    lateral : "palm" or (3,) float64
        Which side of a ``0`` face touches (:func:`mhvlib.mhv.contact_points`).
    main : (k,) int64
        ``l_main``: the joints that drive it.
    surface_cache : dict
        Surface generation's region edges of its frames, kept across edits
        (:class:`~mhvlib.editing.surface.SurfaceSources` ``shared``): what a face change
        or another ``N_i`` would measure again on the same meshes.
    """

    interest: Interest
    segments: tuple[Segment, ...]
    mhvs: tuple[MHV, ...]
    lateral: object
    main: np.ndarray
    surface_cache: dict = field(default_factory=dict, repr=False)

    @property
    def disc_counts(self) -> tuple[int, ...]:
        """Each segment's number of frames, its original disc count ``N^c_i``."""
        return tuple(s.n_frames for s in self.segments)


@dataclass(frozen=True, eq=False)
class Performer:
    """One performer: a captured video and its body parts of interest.

    Attributes
    ----------
    video : Video3D
    parts : tuple of Part
    """

    video: Video3D
    parts: tuple[Part, ...]

    @property
    def name(self) -> str:
        return self.video.name


@dataclass(frozen=True)
class ContactEnd:
    """One end of a contact: performer ``performer``'s body part ``part`` (indices)."""

    performer: int
    part: int = 0


@dataclass(frozen=True)
class Contact:
    """A contact between two ends, with one editing command per phase (segment).

    Attributes
    ----------
    ends : (ContactEnd, ContactEnd)
        The first end's performer is the one position editing moves (A).
    commands : tuple of Command
        Empty until the commands are chosen.
    slides : bool, default: False
        Continuous contact slides (docs/method.md §5.7): the ends close their gap along
        the contact normal only, each keeping its own motion along the other's surface (a
        hand rubbing a shoulder).  False: the paper's, one point of each end held on the
        other's.
    """

    ends: tuple[ContactEnd, ContactEnd] = (ContactEnd(0), ContactEnd(1))
    commands: tuple[Command, ...] = ()
    slides: bool = False

    def __post_init__(self) -> None:
        if len(self.ends) != 2:
            raise ParameterError(f"a contact has two ends, got {len(self.ends)}")
        if self.ends[0].performer == self.ends[1].performer:
            raise ParameterError("a contact joins two different performers; "
                                 f"both ends are performer {self.ends[0].performer}")


def make_performer(video: Video3D, interests: Interest | Sequence[Interest],
                   lateral: object = "palm",
                   segments: Sequence[int] | Sequence[Segment] | None = None) -> Performer:
    """A :class:`Performer` with its parts' segments and MHVs computed.

    Parameters
    ----------
    video : Video3D
    interests : Interest or sequence of Interest
        The body parts of interest.
    lateral : "palm", (3,) array, or one per part (a tuple), default: "palm"
    segments : boundaries or Segments, or one per part (a list of those), optional
        See :func:`resolve_segments`; default: automatic.  One part's may also be given
        as a list of one entry (``[None]``, ``[[Segment(0, 7)]]``).
    """
    ints = (interests,) if isinstance(interests, Interest) else tuple(interests)
    if not ints:
        raise ParameterError("a performer needs at least one interest volume")
    lats = laterals(lateral, len(ints))
    per_part = (segments is not None and not isinstance(segments, (str, bytes))
                and len(segments) == len(ints)
                and all(g is None or not isinstance(g, (Segment, int, np.integer))
                        for g in segments))  # one entry per part, not one part's segments
    segs_given = (list(segments) if per_part else [segments] if len(ints) == 1
                  else list(segments or [None] * len(ints)))
    if len(segs_given) != len(ints):
        raise ParameterError(f"{len(ints)} interest volumes but {len(segs_given)} segment lists")
    parts = []
    for interest, lat, given in zip(ints, lats, segs_given):
        segs = resolve_segments(video, interest, given)
        parts.append(Part(interest, segs, build_mhvs(video, interest, segs), lat,
                          interest.main_indices(video.skeleton)))
    return Performer(video, tuple(parts))
