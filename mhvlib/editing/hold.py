"""Holds: a performer's earlier contacts kept while a later one leans its torso (§5.7).

A performer's second hand (role ``"timed"``) is edited after its first hand made an earlier
contact.  When posture editing may lean the torso for the second hand, the first hand's
chain is solved with it (docs/method.md §5.7, "solved together"): each earlier part is a
:class:`Hold`, the bone that carries it (its palm bone, else the deepest joint of its
``l_main``) and the chain that may turn to keep that bone's whole frame where it was.  The
posture objective holds the bone's three frame points (:data:`mhvlib.ik.FRAME_LOCAL`) at the
segment's start and end (:meth:`~mhvlib.editing.posture.PostureSide.held`), and every disc
is given back its held bones' captured frames by IK (:func:`hold_pose`, on
:func:`mhvlib.ik.solve_ik_frame`): the torso turns, the earlier hand stays, its fingers as
they were.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib.errors import VideoError
from mhvlib.ik import solve_ik_frame
from mhvlib.interest import Interest
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.transforms import R_to_r, rotation_angles_deg
from mhvlib.video import Video3D

__all__ = ["Hold", "held_frames", "hold_pose", "holds_for", "lean_report"]


@dataclass(frozen=True, eq=False)
class Hold:
    """One earlier part of a performer, kept in place.

    Attributes
    ----------
    bone : int
        The joint whose world frame is kept (the part's palm bone, else the deepest joint
        of its ``l_main``).
    chain : (k,) int64
        The joints that may turn to keep it: the part's ``l_main`` joints that are the bone
        or its ancestors (the ones below it, the fingers, keep their rotations).
    """

    bone: int
    chain: np.ndarray


def holds_for(skeleton: Skeleton, main: np.ndarray,
              earlier: Sequence[tuple[Interest, np.ndarray]]) -> tuple[Hold, ...] | None:
    """The :class:`Hold` of every earlier part of a performer whose new part has ``main``.

    Parameters
    ----------
    skeleton : Skeleton
    main : (k,) int
        The new part's ``l_main``.
    earlier : sequence of (Interest, (m,) int)
        Each earlier part's interest and ``l_main``.

    Returns
    -------
    tuple of Hold, or None
        None when an earlier part cannot be held apart from the new one: its chain shares
        a joint with ``main``, or one carries the other (a forearm after its own hand).  The
        torso must then stay, as it carries both.
    """
    main = {int(j) for j in np.asarray(main).tolist()}
    carried = set(main)
    for j in main:
        carried.update(int(d) for d in skeleton.descendants(j))
    holds = []
    for interest, chain in earlier:
        chain = np.asarray(chain, dtype=np.int64)
        joints = {int(j) for j in chain.tolist()}
        below = set(joints)
        for j in joints:
            below.update(int(d) for d in skeleton.descendants(j))
        if joints & carried or main & below:
            return None
        bone = (skeleton.index(interest.palm_bone) if interest.palm_bone is not None
                else None)
        if bone is None or bone not in joints:
            depth = skeleton.depth()
            bone = int(max(joints, key=lambda j: (depth[j], j)))
        up = {bone, *(int(a) for a in skeleton.ancestors(bone))}
        holds.append(Hold(int(bone), np.array(sorted(joints & up), dtype=np.int64)))
    return tuple(holds)


def held_frames(skeleton: Skeleton, pose: Pose, holds: Sequence[Hold]) -> np.ndarray:
    """The held bones' world transforms in ``pose``, ``(h, 4, 4)``."""
    G = skeleton.fk_pose(pose)
    return np.array([G[h.bone] for h in holds]).reshape(-1, 4, 4)


def hold_pose(skeleton: Skeleton, pose: Pose, holds: Sequence[Hold], frames: np.ndarray,
              tol: float = 1e-7, max_iter: int = 200) -> tuple[Pose, float]:
    """``pose`` with each held bone put back at its frame of ``frames (h, 4, 4)`` by IK of
    its chain (:func:`mhvlib.ik.solve_ik_frame`), and the largest residual (metres, the rms
    distance of a bone's three frame points)."""
    worst = 0.0
    for h, T in zip(holds, frames):
        res = solve_ik_frame(skeleton, pose, h.bone, T, h.chain, tol, max_iter)
        pose, worst = res.pose, max(worst, res.residual)
    return pose, worst


def lean_report(before: Video3D, after: Video3D, holds: Sequence[Hold],
                torso: Sequence[int]) -> dict:
    """What a second hand's edit did to its performer, frame by frame: how far the torso
    leaned and how far each held bone moved (docs/method.md §5.7).

    Parameters
    ----------
    before, after : Video3D
        The performer before the step (as the earlier contacts left it) and after it, on
        one timeline.
    holds : sequence of Hold
    torso : sequence of int
        The torso joints the step may turn (:func:`~mhvlib.editing.posture.torso_joints`).

    Returns
    -------
    dict
        ``torso_deg (F,)``: the largest change of a torso joint's rotation, degrees;
        ``held_mm (F, h)``: each held bone's origin moved, millimetres; ``held_deg (F, h)``:
        each held bone turned, degrees.
    """
    if len(before) != len(after):
        raise VideoError(f"before has {len(before)} frames and after {len(after)}; give the "
                         "performer before and after one step, on one timeline")
    sk = after.skeleton
    torso = np.asarray(torso, dtype=np.int64)
    ang = rotation_angles_deg(before.rotations[:, torso], after.rotations[:, torso])
    moved, turned = [], []
    for fb, fa in zip(before.frames, after.frames):
        Tb, Ta = held_frames(sk, fb.pose, holds), held_frames(sk, fa.pose, holds)
        moved.append(np.linalg.norm(Ta[:, :3, 3] - Tb[:, :3, 3], axis=-1) * 1e3)
        turned.append(rotation_angles_deg(R_to_r(Tb[:, :3, :3]), R_to_r(Ta[:, :3, :3])))
    n = len(holds)
    return {"torso_deg": ang.max(axis=1) if len(torso) else np.zeros(len(after)),
            "held_mm": np.array(moved).reshape(-1, n),
            "held_deg": np.array(turned).reshape(-1, n)}
