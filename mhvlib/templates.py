"""Interactions as templates: a sequence of phases, each with its command and body parts.

A handshake is a reach that ends in the grip (``C+,+``), a shake in which the
hands move together (``C0,0``) and a release from contact (``C−,−``); a high
five is one reach to a slap (``C+,+``).  A :class:`Template` writes such an
interaction down once, with the body part of each performer that touches, so
that the commands of a take follow from how many monotonic pieces each phase
spans (:meth:`Template.commands`).  The vocabulary below covers the common
contacts; users define their own (:meth:`Template.from_dict` reads the JSON
that :meth:`Template.as_dict` writes).  Finding the phases in a take is the
next step and not done here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from mhvlib.contact import Command
from mhvlib.errors import ParameterError

__all__ = ["TEMPLATES", "Phase", "Template", "template"]


@dataclass(frozen=True)
class Phase:
    """One phase of an interaction.

    Attributes
    ----------
    name : str
        ``"reach"``, ``"shake"``, ``"release"`` ...
    command : Command
        Which faces touch in it (docs/method.md §4).
    optional : bool
        The phase may be absent from a take (a handshake seen only while shaking).
    """

    name: str
    command: Command
    optional: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "command", Command.parse(self.command))


@dataclass(frozen=True)
class Template:
    """An interaction: its phases, the parts that touch, and what contact means for it.

    Attributes
    ----------
    name : str
    phases : tuple of Phase
    parts : (str, str)
        The body part of A and of B that touch (``"right hand"``, ``"left shoulder"``).
    contact : str
        What "in contact" means for it, in words (palms against each other ...).
    raise_range : (float, float), default: (0, 2)
        Where the touching hand's arm raise tops out in it (arm lengths above hanging:
        1 horizontal, 2 straight up; :func:`mhvlib.phases.arm_raise`), so that another
        gesture of the take (a wave over the head before a handshake) is not taken for it.
    """

    name: str
    phases: tuple[Phase, ...]
    parts: tuple[str, str] = ("right hand", "right hand")
    contact: str = ""
    raise_range: tuple[float, float] = (0.0, 2.0)

    def __post_init__(self) -> None:
        phases = tuple(p if isinstance(p, Phase) else Phase(*p) for p in self.phases)
        if not phases:
            raise ParameterError(f"template {self.name!r} has no phase")
        names = [p.name for p in phases]
        if len(set(names)) != len(names):
            raise ParameterError(f"template {self.name!r} repeats a phase name: {names}")
        object.__setattr__(self, "phases", phases)
        object.__setattr__(self, "parts", tuple(self.parts))
        lo, hi = (float(x) for x in self.raise_range)
        if not 0.0 <= lo < hi:
            raise ParameterError(f"template {self.name!r}: raise_range must be 0 <= low < high, "
                                 f"got {self.raise_range}")
        object.__setattr__(self, "raise_range", (lo, hi))

    def commands(self, pieces: Mapping[str, int] | Sequence[int]) -> tuple[Command, ...]:
        """One command per motion segment, for ``pieces`` segments per phase.

        A continuous phase spanning several monotonic pieces (a shake up and
        down) repeats its command; an instantaneous phase (a reach, a release)
        is one segment, since only one frame of it touches; an optional phase
        may span 0.

        Examples
        --------
        >>> [str(c) for c in template("handshake").commands({"reach": 1, "shake": 3,
        ...                                                 "release": 1})]
        ['C+,+', 'C0,0', 'C0,0', 'C0,0', 'C−,−']
        >>> [str(c) for c in template("handshake").commands([0, 2, 0])]  # the paper's shake
        ['C0,0', 'C0,0']
        """
        if isinstance(pieces, Mapping):
            unknown = set(pieces) - {p.name for p in self.phases}
            if unknown:
                raise ParameterError(f"{self.name} has no phase {sorted(unknown)}; its phases: "
                                     f"{[p.name for p in self.phases]}")
            counts = [int(pieces.get(p.name, 0)) for p in self.phases]
        else:
            counts = [int(n) for n in pieces]
            if len(counts) != len(self.phases):
                raise ParameterError(f"{self.name} has {len(self.phases)} phases, "
                                     f"{len(counts)} piece counts given")
        out = []
        for phase, n in zip(self.phases, counts):
            if n < 0 or (n == 0 and not phase.optional):
                raise ParameterError(f"phase {phase.name!r} of {self.name} needs at least one "
                                     f"segment, got {n}")
            if n > 1 and not phase.command.is_continuous:
                raise ParameterError(
                    f"phase {phase.name!r} of {self.name} ({phase.command}, instantaneous) "
                    f"touches on one frame, so it is one segment, not {n}: merge its pieces "
                    "into one (segment boundaries)")
            out += [phase.command] * n
        if not out:
            raise ParameterError(f"no segment in any phase of {self.name}")
        return tuple(out)

    def as_dict(self) -> dict:
        """JSON-ready: ``{"name", "parts", "contact", "phases": [{"name", "command", ...}]}``."""
        return {"name": self.name, "parts": list(self.parts), "contact": self.contact,
                "raise_range": list(self.raise_range),
                "phases": [{"name": p.name, "command": str(p.command), "optional": p.optional}
                           for p in self.phases]}

    @classmethod
    def from_dict(cls, data: Mapping) -> Template:
        """The inverse of :meth:`as_dict` (a user's own interaction)."""
        try:
            phases = tuple(Phase(p["name"], p["command"], bool(p.get("optional", False)))
                           for p in data["phases"])
            return cls(str(data["name"]), phases, tuple(data.get("parts", ("right hand",) * 2)),
                       str(data.get("contact", "")),
                       tuple(data.get("raise_range", (0.0, 2.0))))
        except (KeyError, TypeError) as exc:
            raise ParameterError(f"a template needs a name and phases with a name and a "
                                 f"command each ({exc})") from None


def _t(name: str, phases: Sequence[tuple], parts: tuple[str, str], contact: str,
       raise_range: tuple[float, float]) -> Template:
    return Template(name, tuple(Phase(*p) for p in phases), parts, contact, raise_range)


TEMPLATES: dict[str, Template] = {t.name: t for t in (
    _t("handshake", [("reach", "C+,+", True), ("shake", "C0,0"), ("release", "C-,-", True)],
       ("right hand", "right hand"), "the palms against each other while they shake",
       (0.2, 1.2)),
    _t("high five", [("reach", "C+,+"), ("withdraw", "C-,-", True)],
       ("right hand", "right hand"), "the palms meet flat at the top of the reach",
       (0.9, 2.0)),
    _t("low five", [("reach", "C+,+"), ("withdraw", "C-,-", True)],
       ("right hand", "right hand"), "the palms meet flat low, one from above",
       (0.0, 0.9)),
    _t("fist bump", [("reach", "C+,+"), ("withdraw", "C-,-", True)],
       ("right hand", "right hand"), "the knuckles meet at the end of the reach",
       (0.3, 1.3)),
    _t("push", [("push", "C+,-")], ("right hand", "chest"),
       "A's palm on B, B yielding as A pushes", (0.4, 1.4)),
    _t("punch", [("strike", "C+,0"), ("withdraw", "C0,-", True)],
       ("right hand", "right forearm"), "A's fist reaches the side of B's guard",
       (0.4, 1.6)),
    _t("hand on shoulder", [("reach", "C+,0"), ("rest", "C0,0", True),
                            ("release", "C0,-", True)],
       ("right hand", "left shoulder"), "A's palm on top of B's shoulder",
       (0.3, 1.3)),
)}
"""The vocabulary: the paper's handshake and high five, and the other common contacts."""


def template(name: str) -> Template:
    """A template of :data:`TEMPLATES` by name (``"handshake"``, ``"high five"`` ...)."""
    key = name.strip().lower().replace("_", " ").replace("-", " ")
    if key not in TEMPLATES:
        raise ParameterError(f"no interaction template {name!r}; known: {sorted(TEMPLATES)}")
    return TEMPLATES[key]
