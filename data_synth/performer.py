"""Procedural performers: a skeleton of a given stature and a body built on it."""

from __future__ import annotations

from dataclasses import dataclass

from data_synth.anthropometry import humanoid_skeleton
from data_synth.body import Body, make_body
from mhvlib.errors import ParameterError
from mhvlib.interest import Interest
from mhvlib.skeleton import Skeleton

__all__ = ["Performer", "make_performer"]


@dataclass(frozen=True)
class Performer:
    """A synthetic person.

    Attributes
    ----------
    name : str
    height : float
        Stature in metres after scaling.
    skeleton : Skeleton
    body : Body
    """

    name: str
    height: float
    skeleton: Skeleton
    body: Body

    def hand(self, side: str = "r") -> Interest:
        """The interest volume "hand and forearm" of one side, with its palm."""
        if side not in ("r", "l"):
            raise ParameterError(f"side must be 'r' or 'l', got {side!r}")
        return Interest((f"{side}_elbow", f"{side}_wrist"), palm_bone=f"{side}_wrist",
                        palm_normal=self.body.palm_normal[side])


def make_performer(height: float, scale: float = 1.0, name: str = "performer") -> Performer:
    """A performer of stature ``height`` metres, optionally scaled uniformly.

    Built from the anthropometric proportions of
    :func:`~data_synth.anthropometry.humanoid_skeleton` and the body of
    :func:`~data_synth.body.make_body`.  All lengths and radii are fractions of
    stature, so ``make_performer(1.55, scale=0.7)`` (the paper's performer B:
    a 155 cm person scaled by 0.7) is the performer of stature 1.085 m.

    Examples
    --------
    >>> make_performer(1.55, scale=0.7).height
    1.085
    """
    if not 0.0 < float(scale) <= 10.0:
        raise ParameterError(f"scale must be in (0, 10], got {scale!r}")
    h = round(float(height) * float(scale), 9)
    skeleton = humanoid_skeleton(h)
    return Performer(name, h, skeleton, make_body(skeleton, h))
