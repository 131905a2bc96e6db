"""What an edit takes and gives: :class:`EditParams`, :class:`EditResult` and its parts.

Everything per performer or per contact end is a tuple in the order of the
edit's performers (``videos[0]`` is A, the one position editing moves) or of
the contact's ends; ``result.a`` and ``result.b`` name the two videos of the
paper's case.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mhvlib.contact import Command
from mhvlib.editing.motion import DiscResult
from mhvlib.editing.position import ROTATE, PositionResult
from mhvlib.editing.posture import PostureResult, PostureWeights
from mhvlib.editing.scene import Contact, Part, Performer
from mhvlib.editing.surface import DEFAULT_THRESHOLD
from mhvlib.editing.track import ContactTrack
from mhvlib.errors import ParameterError
from mhvlib.segmentation import Segment
from mhvlib.video import Video3D

__all__ = ["FACING", "PHYSICAL_CLEARANCE_ITER", "EditParams", "EditResult", "EndEdit",
           "SegmentEdit", "output_segments", "physical_params"]


@dataclass(frozen=True)
class EditParams:
    """Every tunable of an edit, with the defaults used to reproduce the paper.

    Attributes
    ----------
    posture : PostureWeights
        Weights of eq. 6-12, and ``facing`` (``λ_f``, eq. 12b): with ``facing > 0``
        the surface normals at the contact points are turned to face each other in
        posture editing and in the IK of every disc where the pair touches
        (docs/method.md §5.6); 0, the default, is the paper's edit.
    skip_posture : bool, default: False
        Skip posture editing (the paper did for the high five).
    motion_lambda : float, default: 0.01
        ``λ`` of eq. 14-19 (second-difference term).
    motion_weights : (2,) float, default: (1, 1)
        Weights of the two originals in continuous motion editing.
    distortion_threshold : float, default: 0.02
        Surface generation (docs/method.md §5.4).
    envelope_spacing : float, default: 0.01
        Grid cell of the MHV envelopes used by position editing, metres.
    rotate : {"facing", "icp", "none"}, default: "facing"
        How position editing may turn A (see :func:`mhvlib.editing.position.edit_position`).
    ik_tol : float, default: 1e-7
        Metres.
    ik_iter : int, default: 200
    clearance : float, default: 0.001
        Metres a movable vertex may be inside the other body before its contact target
        is moved (docs/method.md §5.5).
    clearance_iter : int, default: 0
        Rounds of that per output frame; 0 (the paper's edit) turns it off,
        :data:`PHYSICAL_CLEARANCE_ITER` is what plans and ``mhv edit`` use
        (:func:`physical_params`).
    """

    posture: PostureWeights = field(default_factory=PostureWeights)
    skip_posture: bool = False
    motion_lambda: float = 0.01
    motion_weights: tuple[float, float] = (1.0, 1.0)
    distortion_threshold: float = DEFAULT_THRESHOLD
    envelope_spacing: float = 0.01
    rotate: str = "facing"
    ik_tol: float = 1e-7
    ik_iter: int = 200
    clearance: float = 1e-3
    clearance_iter: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.posture, PostureWeights):
            raise ParameterError("posture must be a PostureWeights")
        for name in ("distortion_threshold", "envelope_spacing", "ik_tol", "clearance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ParameterError(f"{name} must be a positive number, got {v!r}")
        if not (np.isfinite(self.motion_lambda) and self.motion_lambda >= 0):
            raise ParameterError(f"motion_lambda must be >= 0, got {self.motion_lambda!r}")
        w = tuple(float(x) for x in self.motion_weights)
        if len(w) != 2 or min(w) < 0 or max(w) == 0:
            raise ParameterError(f"motion_weights must be two non-negative numbers, not both 0, "
                                 f"got {self.motion_weights!r}")
        object.__setattr__(self, "motion_weights", w)
        if self.rotate not in ROTATE:
            raise ParameterError(f"rotate must be one of {ROTATE}, got {self.rotate!r}")
        if int(self.ik_iter) < 1:
            raise ParameterError(f"ik_iter must be at least 1, got {self.ik_iter!r}")
        if isinstance(self.clearance_iter, bool) or int(self.clearance_iter) < 0:
            raise ParameterError(f"clearance_iter must be a whole number >= 0, got "
                                 f"{self.clearance_iter!r}")


PHYSICAL_CLEARANCE_ITER = 12
"""Rounds of clearance (docs/method.md §5.5) that plans and ``mhv edit`` run by default."""

FACING = 10.0
"""``λ_f``, the weight of facing contact (docs/method.md §5.6) when it is asked for
(``physical_params(facing=FACING)``, ``mhv edit --facing 10``).  Off by default: on the blind
CMU handshake it raised the edit's joint change from 10-13 to 15-24 degrees and left one frame
of one seed over the distortion threshold, which the edit without it never does."""


def physical_params(clearance_iter: int = PHYSICAL_CLEARANCE_ITER, facing: float = 0.0,
                    **changes) -> EditParams:
    """The :class:`EditParams` of an edit that should look physically right (plans, ``mhv edit``,
    the real takes): hands cleared of the other body (§5.5), on top of the paper's edit;
    with ``facing > 0`` (e.g. :data:`FACING`) the touching surfaces are also turned to face
    each other (§5.6).

    ``changes``: any other :class:`EditParams` field; a ``posture`` given keeps its own
    weights and takes ``facing`` from here.

    Examples
    --------
    >>> p = physical_params(skip_posture=True)
    >>> p.clearance_iter, p.posture.facing, p.skip_posture
    (12, 0.0, True)
    >>> physical_params(facing=FACING).posture.facing
    10.0
    """
    from dataclasses import replace

    posture = replace(changes.pop("posture", PostureWeights()), facing=float(facing))
    return EditParams(posture=posture, clearance_iter=clearance_iter, **changes)


@dataclass(frozen=True, eq=False)
class EndEdit:
    """What motion editing and surface generation did to one contact end in one segment.

    Attributes
    ----------
    track : ContactTrack
        The end's original contact points (A's in its edited placement).
    discs : DiscResult
        New disc positions (one object shared by both ends for continuous contact).
    targets : (N, 3) float64
        Contact point target per new disc.
    ik_residual : (N,) float64
    sources : (N,) int64
        Video frame of the original each output frame's mesh came from.
    rejected : tuple of tuple of int
        Video frames rejected for distortion, per output frame.
    distortion : (N,) float64
    over_threshold : (N,) bool
    points : (N, 3) float64
        Contact points carried by the output meshes.
    cut_faces : (N,) int64
        Faces of fused bridges cut from each output mesh (0: the captured topology;
        :mod:`mhvlib.bridges`).
    """

    track: ContactTrack
    discs: DiscResult
    targets: np.ndarray
    ik_residual: np.ndarray
    sources: np.ndarray
    rejected: tuple[tuple[int, ...], ...]
    distortion: np.ndarray
    over_threshold: np.ndarray
    points: np.ndarray
    cut_faces: np.ndarray


@dataclass(frozen=True, eq=False)
class SegmentEdit:
    """What posture editing, motion editing and surface generation did to one segment.

    Attributes
    ----------
    command : Command
    disc_count : int
        ``N_i``.
    original_disc_counts : tuple of int
        The originals' disc counts ``(N^A_i, N^B_i)``.
    normal : (3,) float64
        The pair's contact normal, first end towards second
        (:func:`~mhvlib.editing.track.pair_normal`).
    posture : PostureResult
    ends : tuple of EndEdit
        One per contact end.
    runtime_s : dict
    """

    command: Command
    disc_count: int
    original_disc_counts: tuple[int, ...]
    normal: np.ndarray
    posture: PostureResult
    ends: tuple[EndEdit, ...]
    runtime_s: dict

    @property
    def tracks(self) -> tuple[ContactTrack, ...]:
        return tuple(e.track for e in self.ends)


@dataclass(frozen=True, eq=False)
class EditResult:
    """Outcome of an edit (:func:`~mhvlib.editing.pipeline.edit_pair`, ``Editor.edit``).

    Attributes
    ----------
    videos : tuple of Video3D
        The edited videos, one per performer, of equal length.
    contact : Contact
        Its ends and commands.
    disc_counts : tuple of int
        ``N_i`` per segment.
    segments : tuple of Segment
        The output's segments (consecutive ones share their boundary frame).
    contact_frames : (k,) int64
        Output frames that must be in contact (docs/method.md §4).
    points : tuple of (F, 3) float64
        Per contact end, the contact point carried by the output meshes, per output frame.
    position : PositionResult
    segment_edits : tuple of SegmentEdit
    performers : tuple of Performer
        The inputs as given, with their parts' segments and MHVs (A's in its
        original placement).
    placed : tuple of Video3D
        Each performer after position editing (only the first end's moves).
    runtime_s : dict
        Seconds per stage and ``total``.
    params : EditParams
    """

    videos: tuple[Video3D, ...]
    contact: Contact
    disc_counts: tuple[int, ...]
    segments: tuple[Segment, ...]
    contact_frames: np.ndarray
    points: tuple[np.ndarray, ...]
    position: PositionResult
    segment_edits: tuple[SegmentEdit, ...]
    performers: tuple[Performer, ...]
    placed: tuple[Video3D, ...]
    runtime_s: dict
    params: EditParams

    @property
    def a(self) -> Video3D:
        """The first performer's edited video."""
        return self.videos[0]

    @property
    def b(self) -> Video3D:
        """The second performer's edited video."""
        return self.videos[1]

    @property
    def commands(self) -> tuple[Command, ...]:
        return self.contact.commands

    @property
    def n_output_frames(self) -> int:
        return len(self.videos[0])

    def end_parts(self) -> tuple[tuple[int, Part], ...]:
        """Per contact end, ``(performer index, Part)``."""
        return tuple((e.performer, self.performers[e.performer].parts[e.part])
                     for e in self.contact.ends)

    @property
    def interests(self) -> tuple:
        """Per contact end, its interest volume."""
        return tuple(part.interest for _, part in self.end_parts())

    @property
    def input_segments(self) -> tuple[tuple[Segment, ...], ...]:
        """Per contact end, the input's motion segments."""
        return tuple(part.segments for _, part in self.end_parts())

    @property
    def mhvs(self) -> tuple[tuple, ...]:
        """Per contact end, the inputs' MHVs (in the original placement)."""
        return tuple(part.mhvs for _, part in self.end_parts())

    @property
    def originals(self) -> tuple[Video3D, ...]:
        """Per contact end, its performer's input video."""
        return tuple(self.performers[p].video for p, _ in self.end_parts())

    @property
    def edited(self) -> tuple[Video3D, ...]:
        """Per contact end, its performer's edited video."""
        return tuple(self.videos[p] for p, _ in self.end_parts())

    @property
    def contact_gap(self) -> np.ndarray:
        """Distance between the contact points on the contact frames, metres, ``(k,)``."""
        f = self.contact_frames
        return np.linalg.norm(self.points[0][f] - self.points[1][f], axis=1)


def output_segments(disc_counts: Sequence[int]) -> tuple[Segment, ...]:
    """Output segments for disc counts ``N_i`` sharing boundaries: ``Σ N_i − (k − 1)`` frames.

    Examples
    --------
    >>> [(s.start, s.stop) for s in output_segments([13, 11])]
    [(0, 12), (12, 22)]
    """
    out, start = [], 0
    for n in disc_counts:
        out.append(Segment(start, start + int(n) - 1))
        start += int(n) - 1
    return tuple(out)
