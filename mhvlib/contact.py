"""Face labels, editing commands and table 1 of the paper (docs/method.md §4).

A command ``C_{a,b}`` names the face of A's MHV and the face of B's MHV that
touch: ``+`` the leading face (contact at the segment's **end** frame), ``−``
the trailing face (contact at the **start** frame), ``0`` a side face
(parallel to the axis).  Commands ``C+,−`` and ``C0,0`` are continuous
(contact on every frame of the segment), the others instantaneous (one
frame).  The mirrored commands (``C−,+``, ``C0,+``, ``C−,0``) are the same
contacts with A and B's roles swapped and are accepted too.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib.errors import ParameterError
from mhvlib.mhv import MHV, Face

__all__ = ["TABLE1", "Command", "Face", "Kind", "Suggestion", "parse_commands", "suggest_command"]

class Kind(enum.Enum):
    CONTINUOUS = "continuous"
    INSTANTANEOUS = "instantaneous"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class Command:
    """An editing command ``C_{a,b}``: which face of A meets which face of B."""

    a: Face
    b: Face

    @classmethod
    def parse(cls, text: str | Command) -> Command:
        """Parse ``"C+,−"``, ``"C+,-"``, ``"C0,0"``, ``"c+,+"`` (spaces ignored)."""
        if isinstance(text, Command):
            return text
        t = str(text).replace(" ", "")
        if len(t) < 4 or t[0] not in "Cc" or "," not in t:
            raise ParameterError(
                f"unknown command {text!r}; write it as C<face>,<face>, e.g. 'C0,0' or 'C+,-'")
        fa, _, fb = t[1:].partition(",")
        return cls(Face.parse(fa), Face.parse(fb))

    def __str__(self) -> str:
        return f"C{self.a.value},{self.b.value}"

    @property
    def kind(self) -> Kind:
        pair = {self.a, self.b}
        if pair == {Face.PLUS, Face.MINUS} or pair == {Face.ZERO}:
            return Kind.CONTINUOUS
        return Kind.INSTANTANEOUS

    @property
    def is_continuous(self) -> bool:
        return self.kind is Kind.CONTINUOUS

    def contact_frames(self, length: int) -> np.ndarray:
        """Frame indices (within a segment of ``length`` frames) that must be in contact.

        Continuous: every frame.  Instantaneous: the end frame if either face
        is ``+``, else the start frame (docs/method.md §4, Decision).
        """
        if int(length) < 2:
            raise ParameterError(f"a segment has at least 2 frames, got {length}")
        if self.is_continuous:
            return np.arange(int(length))
        if self.uses_end:
            return np.array([int(length) - 1])
        return np.array([0])

    def touching_disc(self, length: int) -> int:
        """The disc (within ``length``) where an instantaneous contact happens.

        ``length − 1`` (the end) when a face is ``+``, ``0`` (the start) when a
        face is ``−``.  Continuous contact touches on every disc: the first
        contact disc, ``0``, is returned.
        """
        return int(self.contact_frames(length)[0])

    @property
    def contact_reference(self) -> str | int:
        """Which disc's point is the segment's contact point on the body.

        ``"median"`` for continuous contact (the same part of the hand touches
        throughout: the median of every disc's point), ``-1`` for contact at
        the end frame, ``0`` at the start (the touching frame's point).  See
        :func:`mhvlib.editing.track.contact_track`.
        """
        if self.is_continuous:
            return "median"
        return -1 if self.uses_end else 0

    @property
    def uses_start(self) -> bool:
        """The start frame is in contact, so its pose is constrained (eq. 7-12)."""
        return self.is_continuous or Face.MINUS in (self.a, self.b)

    @property
    def uses_end(self) -> bool:
        """The end frame is in contact, so its pose is constrained (eq. 7-12)."""
        return self.is_continuous or Face.PLUS in (self.a, self.b)


def parse_commands(commands: Sequence[str | Command] | str) -> tuple[Command, ...]:
    """One command per segment from a list or from one string.

    Examples
    --------
    >>> [str(c) for c in parse_commands("C0,0; C+,-")]
    ['C0,0', 'C+,−']
    """
    if isinstance(commands, str):
        commands = [c for c in commands.replace(";", " ").split() if c]
    cmds = tuple(Command.parse(c) for c in commands)
    if not cmds:
        raise ParameterError("give one editing command per segment, e.g. ['C0,0', 'C0,0']")
    return cmds


@dataclass(frozen=True)
class Table1Row:
    command: Command
    meaning: str
    examples: tuple[str, ...]

    @property
    def kind(self) -> Kind:
        return self.command.kind


TABLE1: tuple[Table1Row, ...] = (
    Table1Row(Command.parse("C+,-"), "A's leading face meets B's trailing face: the MHVs "
              "overlap, one pushes and the other yields", ("push", "squeeze together")),
    Table1Row(Command.parse("C0,0"), "side faces touch: the hands move together",
              ("handshake (shaking)",)),
    Table1Row(Command.parse("C+,+"), "both leading faces meet at the end of the motion",
              ("high five", "dap", "reaching to grip")),
    Table1Row(Command.parse("C-,-"), "contact at the start, both move apart",
              ("dropping the hands", "after a dap")),
    Table1Row(Command.parse("C+,0"), "A's leading face hits B's side", ("punch",)),
    Table1Row(Command.parse("C0,-"), "A's side against B's trailing face", ("after the punch",)),
)
"""Table 1 of the paper as read in docs/method.md §4."""


@dataclass(frozen=True)
class Suggestion:
    """A command proposed from geometry, with the evidence.

    ``score`` in ``[0, 1]``: how clearly the features fall on one side of the
    thresholds that decided (0 = on a threshold, 1 = far from every one).
    """

    command: Command
    score: float
    features: dict

    def __str__(self) -> str:
        return f"{self.command} ({self.command.kind}, score {self.score:.2f})"


def _facing_face(t: float, threshold: float) -> Face:
    if t > threshold:
        return Face.PLUS
    if t < -threshold:
        return Face.MINUS
    return Face.ZERO


def suggest_command(mhv_a: MHV, mhv_b: MHV, towards: np.ndarray | None = None,
                    threshold: float = 0.35) -> Suggestion:
    """Propose the editing command from the geometry of two MHVs (beyond the paper).

    The faces that touch are the faces that **face the partner**: a performer
    whose hand moves towards the other offers its leading face ``+``, one whose
    hand moves away its trailing face ``−``, one whose hand moves across the
    line between them its side ``0``.  With ``x`` the horizontal unit vector
    from A to B (between where they stand, the MHVs' ``body_centre``; else
    between the axis midpoints; or ``towards``), A's face follows
    ``t_A = d_A · x`` and B's ``t_B = -d_B · x``: ``+`` above ``threshold``,
    ``−`` below ``-threshold``, ``0`` between.  This needs no placement: it
    holds for two MHVs captured apart as long as the performers roughly face
    each other, and it gives all nine commands (the six of table 1 and their
    mirrors).

    Parameters
    ----------
    mhv_a, mhv_b : MHV
    towards : (3,) float, optional
        Direction from A to B; default: between the body centres, horizontal.
    threshold : float, default: 0.35
        Cosine beyond which a motion counts as towards (away from) the partner.

    Returns
    -------
    Suggestion
        ``score`` is how far both cosines are from the thresholds, in ``[0, 1]``.
    """
    if towards is None and mhv_a.body_centre is not None and mhv_b.body_centre is not None:
        x = np.asarray(mhv_b.body_centre) - np.asarray(mhv_a.body_centre)
        x[2] = 0.0
    elif towards is None:
        mid_a = mhv_a.axis_point(0.5 * (mhv_a.params[0] + mhv_a.params[-1]))
        mid_b = mhv_b.axis_point(0.5 * (mhv_b.params[0] + mhv_b.params[-1]))
        x = mid_b - mid_a
        x[2] = 0.0
    else:
        x = np.asarray(towards, dtype=np.float64).copy()
    if np.linalg.norm(x) < 1e-9:
        raise ParameterError("A and B are at one place; pass `towards` (direction from A to B)")
    x /= np.linalg.norm(x)
    ta = float(mhv_a.direction @ x)
    tb = float(-(mhv_b.direction @ x))
    cmd = Command(_facing_face(ta, threshold), _facing_face(tb, threshold))
    margin = min(min(abs(abs(t) - threshold) / threshold, 1.0) for t in (ta, tb))
    return Suggestion(cmd, float(margin), {"a_towards_b": ta, "b_towards_a": tb,
                                           "towards": x.tolist()})
