"""Interest volumes of any body part, found from a skeleton's joint names (docs/method.md §3).

:func:`find_part` turns a part's name — ``"right hand"``, ``"left shoulder"``,
``"chest"``, ``"upper back"``, ``"head"``, ``"right upper arm"`` — into an
:class:`~mhvlib.interest.Interest` on the rigs :mod:`mhvlib.naming` reads.
Only the forearm, the hand and the head are found by name; the rest is found
from the arm's place in the tree, which every humanoid rig shares whatever it
calls its joints:

* the **arm chain** runs from the first branching joint above the forearm
  (where the arms leave the spine: CMU's ``Spine1``, Mixamo's ``Spine2``, this
  project's ``chest``) down to the forearm;
* when that chain holds two joints or more, one is the **clavicle** — the last
  but the chain's end named collar or clavicle (Daz's ``rCollar``, 3ds Max's
  ``R Clavicle``, MakeHuman's ``Clavicle_R`` after its helper ``__Clavicle_R``),
  else the first (CMU's and Mixamo's ``RightShoulder``) — and the joints after
  it the **upper arm**; with one joint, the rig has no clavicle and that joint is
  the upper arm (this project's ``r_shoulder``);
* the **shoulder** is the clavicle's volume with the shoulder joint (the upper
  arm's first joint) as its interest point — the top of the shoulder, where a
  hand rests; a rig without clavicle gives the upper arm's volume with the same
  point;
* the **chest** and the **upper back** are the branching joint's volume (one bone,
  front and back: which side touches is the contact face's lateral direction),
  its joint the interest point;
* the **head** is the joint named ``head`` and everything below it, the head
  joint its interest point and the neck its ``l_main``.

``l_main`` is the interest's default (the bones and their ancestors up to the
first branching joint: for the chest, the spine; for the head, the neck), or
find_hand's arm for hands and forearms.
"""

from __future__ import annotations

import numpy as np

from mhvlib.errors import ParameterError, SkeletonError
from mhvlib.interest import Interest, find_hand
from mhvlib.naming import normalise
from mhvlib.skeleton import Skeleton
from mhvlib.video import Video3D

__all__ = ["PARTS", "arm_chain", "body_forward", "find_part"]

PARTS = ("hand", "forearm", "upper arm", "shoulder", "chest", "upper back", "head")
"""The parts :func:`find_part` knows; the first four take a side."""

_SIDED = ("hand", "forearm", "upper arm", "shoulder")
_PREFIXES = ("bip01", "bip001", "character1")


def arm_chain(skeleton: Skeleton, side: str = "right") -> tuple[int, list[int], int]:
    """Where one arm leaves the spine: ``(branch, chain, forearm)`` joint indices.

    ``branch`` is the first joint above the forearm with more than one child,
    ``chain`` the joints from below it down to the forearm's parent (the clavicle,
    if the rig has one, then the upper arm), ``forearm`` the forearm joint found by
    :func:`~mhvlib.interest.find_hand`.

    Raises
    ------
    SkeletonError
        No forearm on that side, or the arm does not branch from a spine.
    """
    hand = find_hand(skeleton, side)
    fore = skeleton.index(hand.bones[0])
    chain = []
    j = int(skeleton.parents[fore])
    while j >= 0 and len(skeleton.children(j)) == 1:
        chain.append(j)
        j = int(skeleton.parents[j])
    if j < 0 or not chain:
        raise SkeletonError(f"the {side} forearm {skeleton.names[fore]!r} does not hang from an "
                            "upper arm that branches from the spine; build the Interest from the "
                            "bone names yourself")
    return j, chain[::-1], fore


def body_forward(video: Video3D) -> np.ndarray:
    """The way a performer faces over a take: a horizontal unit vector, ``(3,)``.

    Square to the line between the two upper arms' roots (the last joint of each
    :func:`arm_chain`, the shoulder joints), to the front: ``(left − right) × up``,
    the median over the frames.  For a part touched from a side of the body (a
    shoulder rubbed from behind: lateral ``−body_forward``) rather than from where the
    partner happens to stand, which a separately captured take does not know.

    Raises
    ------
    SkeletonError
        The rig has no two arms (:func:`arm_chain`).
    ParameterError
        The shoulders stand one above the other in every frame.
    """
    sk = video.skeleton
    left, right = (arm_chain(sk, side)[1][-1] for side in ("left", "right"))
    P = video.joint_positions()
    f = np.cross(P[:, left] - P[:, right], np.array([0.0, 0.0, 1.0]))
    f[:, 2] = 0.0
    n = np.linalg.norm(f, axis=1)
    ok = n > 1e-6
    if not ok.any():
        raise ParameterError("the shoulders are one above the other in every frame; give the "
                             "direction yourself")
    d = np.median(f[ok] / n[ok, None], axis=0)
    return d / np.linalg.norm(d)


def _head(skeleton: Skeleton) -> int:
    for j, name in enumerate(skeleton.names):
        n = normalise(name)
        for p in _PREFIXES:
            if n.startswith(p):
                n = n[len(p):]
        if n == "head":
            return j
    raise SkeletonError("no joint named 'head' among: " + ", ".join(skeleton.names)
                        + "; build the Interest from the bone names yourself")


def find_part(skeleton: Skeleton, part: str) -> Interest:
    """The interest volume of a named body part (module doc for how each is found).

    Parameters
    ----------
    skeleton : Skeleton
    part : str
        ``"<side> <part>"`` for a hand, forearm, upper arm or shoulder (``"left
        shoulder"``), ``"chest"``, ``"upper back"`` or ``"head"``; case and ``_`` / ``-``
        are free.

    Returns
    -------
    Interest

    Raises
    ------
    ParameterError
        The name is not a known part, or a side is missing or given where none is.
    SkeletonError
        The rig lacks the joints (the message lists its names).

    """
    words = str(part).lower().replace("_", " ").replace("-", " ").split()
    side = words[0] if words and words[0] in ("right", "left") else None
    name = " ".join(words[1:] if side else words)
    if name == "upperarm":
        name = "upper arm"
    if name not in PARTS:
        raise ParameterError(f"no body part {part!r}; known: "
                             + ", ".join(f"right/left {p}" if p in _SIDED else p for p in PARTS))
    if name in _SIDED and side is None:
        raise ParameterError(f"say which {name}: 'right {name}' or 'left {name}'")
    if name not in _SIDED and side is not None:
        raise ParameterError(f"the {name} has no side; say {name!r}")
    names = skeleton.names
    if name in ("hand", "forearm"):
        return find_hand(skeleton, side)
    if name == "head":
        h = _head(skeleton)  # IK turns the neck, not the jaw or the eyes below the head
        return Interest(tuple(names[j] for j in [h, *skeleton.descendants(h).tolist()]),
                        point=names[h], main=tuple(names[j] for j in
                                                   Interest((names[h],)).main_indices(skeleton)))
    branch, chain, fore = arm_chain(skeleton, side or "right")
    if name in ("chest", "upper back"):
        return Interest((names[branch],), point=names[branch])
    clav = _clavicle(skeleton, chain)
    upper = chain if clav is None else chain[chain.index(clav) + 1:]
    if name == "upper arm":
        return Interest(tuple(names[j] for j in upper), point=names[fore])
    bones = upper if clav is None else [clav]
    return Interest(tuple(names[j] for j in bones), point=names[upper[0]])


def _clavicle(skeleton: Skeleton, chain: list[int]) -> int | None:
    """The clavicle of an arm chain (module doc), or None when the rig has none."""
    if len(chain) < 2:
        return None
    named = [j for j in chain[:-1]
             if any(w in normalise(skeleton.names[j]) for w in ("collar", "clavicle", "clav"))]
    return named[-1] if named else chain[0]
