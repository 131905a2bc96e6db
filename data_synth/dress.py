"""Dressing any skeleton (e.g. one read from BVH) with a procedural body: a 3D video from mocap.

The body is one capsule per bone (from a joint to each child that is not at
the same place), with a radius that grows with the bone's length and is
clamped to a human range (trunk bones, found by name, are thick whatever
their length), one head (a sphere on the joint named head, centred along the
head's own bone whichever local axis the rig's bones run along) and one
ellipsoid per hand (the joint :func:`mhvlib.naming.find_joint` calls the hand;
finger joints stay finger capsules), blended by the same smooth union as
:mod:`data_synth.body`, meshed per frame (``captured-like``) or once and
skinned (``template``) by :func:`data_synth.capture.record`.  Zero-length
bones (CMU's wrist) get no capsule; their joints still carry weights through
the neighbouring capsules.  Not a likeness of the person: a body of the right
proportions and motion, with real topology per frame, so that the whole
pipeline (interest volumes, MHVs, contact, penetration) runs on motion capture.
"""

from __future__ import annotations

import numpy as np

from data_synth.body import CAPSULE, ELLIPSOID, Body, Primitive
from data_synth.capture import record
from data_synth.motions import Motion
from data_synth.performer import Performer
from mhvlib.errors import ParameterError
from mhvlib.naming import find_joint, normalise
from mhvlib.skeleton import Skeleton
from mhvlib.video import Video3D

__all__ = ["dress", "dress_body", "head_joint", "stature"]


TORSO = ("hips", "pelvis", "spine", "back", "chest", "torso")
LIMB_START = ("hip", "leg", "shoulder", "clavicle", "neck", "arm")
"""Name parts that mark trunk bones (thick), and the limb bones leaving the trunk."""


def head_joint(skeleton: Skeleton) -> int | None:
    """The one joint that is the head (``Head``, ``Bip01 Head``, ``mixamorig:Head``), if any.

    Tips and ends (``HeadTop_End``, ``Head_end``, ``HeadNub``) are not heads.
    """
    found = []
    for j, n in enumerate(skeleton.names):
        low = normalise(n)
        if low.endswith("head") and not any(k in low for k in ("end", "top", "nub", "site")):
            found.append(j)
    return min(found, key=lambda j: len(skeleton.ancestors(j))) if found else None


def stature(skeleton: Skeleton, root_position: np.ndarray | None = None,
            rotations: np.ndarray | None = None) -> float:
    """Floor to the top of the head, metres, in one pose (default: the rest pose).

    The top is the highest point of the head and what it carries (its end
    site); without a head joint, the pose's height.  The floor is the lowest
    joint.  Unlike the rest pose's largest extent, this is not the arm span of
    a T-pose, nor a rig's bones laid along x.
    """
    t = np.zeros(3) if root_position is None else np.asarray(root_position, float)
    r = np.zeros((skeleton.n_joints, 3)) if rotations is None else np.asarray(rotations, float)
    P = skeleton.joint_positions(t, r)
    head = head_joint(skeleton)
    if head is None:
        return float(np.ptp(P[:, 2]))
    top = [head, *skeleton.descendants(head).tolist()]
    return float(P[top, 2].max() - P[:, 2].min())


def dress_body(skeleton: Skeleton, height: float | None = None) -> Body:
    """Capsules on every bone of ``skeleton``.

    Parameters
    ----------
    skeleton : Skeleton
    height : float, optional
        Stature, metres, for the radius clamps; default: :func:`stature` of the rest pose.
    """
    H = stature(skeleton) if height is None else float(height)
    if not H > 0:
        raise ParameterError("the skeleton has no extent; cannot size a body for it")
    prims = []
    names = [n.lower() for n in skeleton.names]
    for j in range(1, skeleton.n_joints):
        p = int(skeleton.parents[j])
        off = np.asarray(skeleton.offsets[j])
        length = float(np.linalg.norm(off))
        if length < 0.01 * H:
            continue  # zero-length bones (CMU's wrist): no capsule
        r = float(np.clip(0.16 * length, 0.008 * H, 0.055 * H))
        if any(k in names[p] for k in TORSO) and not any(k in names[j] for k in LIMB_START):
            r = 0.07 * H  # a spine bone is short but the trunk around it is not
        elif "neck" in names[p]:
            r = 0.03 * H
        # the bone from joint p to joint j rides on p's frame
        prims.append(Primitive(p, CAPSULE, (0.0, 0.0, 0.0), tuple(float(x) for x in off), r))
    head = head_joint(skeleton)
    if head is not None:  # a head, not just its short bone, along the head's own bone
        kids = [k for k in skeleton.children(head)
                if np.linalg.norm(skeleton.offsets[k]) > 0.01 * H]
        d = skeleton.offsets[kids[0]] if kids else skeleton.offsets[head]
        d = np.asarray(d, float) / max(float(np.linalg.norm(d)), 1e-12)
        prims.append(Primitive(head, ELLIPSOID, tuple(float(x) for x in 0.045 * H * d),
                               (0.058 * H, 0.058 * H, 0.058 * H)))
    for side in ("right", "left"):
        hand = find_joint(skeleton.names, "hand", side)
        if hand is not None:
            prims.append(Primitive(hand, ELLIPSOID, (0.0, 0.0, 0.0),
                                   (0.028 * H, 0.028 * H, 0.028 * H)))
    if not prims:
        raise ParameterError("no bone of the skeleton is long enough to carry a body")
    return Body(tuple(prims), blend=0.012 * H, weight_falloff=0.01 * H, palm_normal={})


def dress(skeleton: Skeleton, root_positions: np.ndarray, rotations: np.ndarray, fps: float,
          mode: str = "captured-like", seed: int = 0, resolution: float = 100.0,
          name: str = "dressed") -> Video3D:
    """A 3D video of a procedural body performing the given poses.

    Parameters
    ----------
    skeleton : Skeleton
    root_positions : (F, 3) float
    rotations : (F, J, 3) float
    fps : float
    mode : {"captured-like", "template"}, default: "captured-like"
    seed : int, default: 0
    resolution : float, default: 100
        Grid cells per stature.
    name : str, default: "dressed"

    Examples
    --------
    >>> from mhvlib.io import read_bvh  # doctest: +SKIP
    >>> m = read_bvh("data/cmu/18_01.bvh", drop_tpose=True)  # doctest: +SKIP
    >>> video = dress(m.skeleton, m.root_positions, m.rotations, m.fps)  # doctest: +SKIP
    """
    r = np.asarray(rotations, dtype=np.float64)
    t = np.asarray(root_positions, dtype=np.float64)
    if r.ndim != 3 or r.shape[1:] != (skeleton.n_joints, 3) or t.shape != (len(r), 3):
        raise ParameterError(f"rotations (F, {skeleton.n_joints}, 3) and root_positions "
                             f"(F, 3) expected, got {r.shape} and {t.shape}")
    H = stature(skeleton, t[0], r[0]) if len(r) else stature(skeleton)
    if not 0.5 < H < 2.6:  # a pose lying down or a broken rig: trust the rest pose instead
        H = stature(skeleton)
    performer = Performer(name, H, skeleton, dress_body(skeleton, H))
    motion = Motion(r, t, (len(r),), name)
    return record(performer, motion, fps, mode, None, seed, resolution, noise=0.0, name=name)
