"""The interest volume and its interest point (docs/method.md §3, footnote 1 of the paper).

The interest volume is the moving body part of interest, e.g. the right hand
and forearm: the vertices whose skinning weight on the interest bones is at
least a half.  Its interest point ``p_int`` is the most distal skeleton node
inside it: the deepest joint among the interest bones and their children
(for hand + forearm, the hand's end site).  ``l_main`` (docs/method.md §5.2) are
the joints that drive the volume: the interest bones and their ancestors up
to the first branching joint (for the arm: shoulder, elbow, wrist).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mhvlib._checks import float_array
from mhvlib.errors import GeometryError, ParameterError
from mhvlib.skeleton import Skeleton
from mhvlib.video import Frame

__all__ = ["Interest"]


@dataclass(frozen=True)
class Interest:
    """Which bones form the interest volume, and which joints move it.

    Attributes
    ----------
    bones : tuple of str
        Joints whose bones form the interest volume (e.g. ``("r_elbow", "r_wrist")``).
    point : str, optional
        The interest point joint; default: the most distal node (see module doc).
    main : tuple of str, optional
        ``l_main``: joints that posture and motion editing may turn;
        default: the bones and their ancestors up to the first branching joint.
    palm_bone : str, optional
        The bone that carries the palm (for the named lateral direction ``"palm"``).
    palm_normal : (3,) tuple, optional
        Outward palm normal in ``palm_bone``'s frame.
    threshold : float, default: 0.5
        A vertex belongs to the volume when its weight on ``bones`` is at least this.
    """

    bones: tuple[str, ...]
    point: str | None = None
    main: tuple[str, ...] | None = None
    palm_bone: str | None = None
    palm_normal: tuple[float, float, float] | None = None
    threshold: float = 0.5

    def __post_init__(self) -> None:
        if isinstance(self.bones, str):
            object.__setattr__(self, "bones", (self.bones,))
        object.__setattr__(self, "bones", tuple(self.bones))
        if not self.bones:
            raise ParameterError("an interest volume needs at least one bone")
        if self.main is not None:
            object.__setattr__(self, "main", tuple(self.main))
        if not 0.0 < float(self.threshold) <= 1.0:
            raise ParameterError(f"threshold must be in (0, 1], got {self.threshold!r}")
        if self.palm_normal is not None:
            n = float_array(self.palm_normal, (3,), "palm_normal")
            norm = float(np.linalg.norm(n))
            if norm < 1e-12:
                raise ParameterError("palm_normal must be a non-zero vector")
            object.__setattr__(self, "palm_normal", tuple(float(x) for x in n / norm))

    def bone_indices(self, skeleton: Skeleton) -> np.ndarray:
        """``(k,) int64`` indices of the interest bones (raises for unknown names)."""
        return skeleton.indices(self.bones)

    def point_index(self, skeleton: Skeleton) -> int:
        """Index of the interest point joint."""
        if self.point is not None:
            return skeleton.index(self.point)
        bones = self.bone_indices(skeleton)
        nodes = set(bones.tolist())
        for b in bones:
            nodes.update(skeleton.children(int(b)).tolist())
        depth = skeleton.depth()
        nodes_sorted = sorted(nodes, key=lambda j: (depth[j], -j))
        return int(nodes_sorted[-1])

    def main_indices(self, skeleton: Skeleton) -> np.ndarray:
        """``(k,) int64`` indices of ``l_main``, root side first."""
        if self.main is not None:
            return skeleton.indices(self.main)
        bones = self.bone_indices(skeleton)
        j = int(bones[np.argmax(skeleton.depth()[bones])])  # the deepest interest bone
        chain = [j]
        while True:
            p = int(skeleton.parents[j])
            if p < 0 or (p not in bones and len(skeleton.children(p)) > 1):
                break
            chain.append(p)
            j = p
        return np.array(sorted(chain), dtype=np.int64)

    def sub_indices(self, skeleton: Skeleton) -> np.ndarray:
        """``(k,) int64`` joints of ``l_sub`` (every joint not in ``l_main``)."""
        main = set(self.main_indices(skeleton).tolist())
        return np.array([j for j in range(skeleton.n_joints) if j not in main], dtype=np.int64)

    def vertex_mask(self, frame: Frame, skeleton: Skeleton, frame_index: int | None = None
                    ) -> np.ndarray:
        """``(n,) bool``: the frame's vertices inside the interest volume.

        Raises :class:`GeometryError` when the volume is empty in this frame.
        """
        w = frame.weight_on(self.bone_indices(skeleton))
        mask = w >= self.threshold
        if not mask.any():
            where = "" if frame_index is None else f" in frame {frame_index}"
            raise GeometryError(
                f"the interest volume {self.bones} is empty{where}: no vertex has weight "
                f">= {self.threshold} on those bones; check the bone names and the weights")
        return mask

    def palm_direction(self, skeleton: Skeleton, transforms: np.ndarray) -> np.ndarray:
        """World palm normal per frame, ``(F, 3)``, from world transforms ``(F, J, 4, 4)``."""
        if self.palm_bone is None or self.palm_normal is None:
            raise ParameterError(
                "this Interest has no palm (palm_bone and palm_normal); give the lateral "
                "direction as a vector instead of 'palm'")
        R = transforms[:, skeleton.index(self.palm_bone), :3, :3]
        return R @ np.asarray(self.palm_normal)


def find_hand(skeleton: Skeleton, side: str = "right") -> Interest:
    """The hand-and-forearm interest volume of a skeleton, found by joint names.

    The forearm joint (where the forearm starts: ``RightForeArm``,
    ``r_elbow``, ``rradius``, ``LowerArm_R`` …) and, below it, the nearest
    hand or wrist joint, matched by :mod:`mhvlib.naming` across the common
    conventions (CMU, Mixamo, this project's, LAFAN1, Bandai Namco, Axis
    Neuron, 3ds Max Biped, Kinect, Daz, Poser, OptiTrack, Biovision, ASF/AMC,
    SMPL, Unreal).  The interest volume is the forearm, the hand and every joint
    below the hand; ``l_main`` is the arm from the first branching joint down to
    the hand joint (the fingers keep their captured motion).  The palm bone is
    the hand joint; its normal is not known from names, so a ``0`` contact face
    needs a lateral vector (or set ``palm_normal``).

    Raises
    ------
    SkeletonError
        No forearm with a hand below it is found on that side; the message
        lists the names.
    """
    from mhvlib.errors import SkeletonError
    from mhvlib.naming import find_joint

    if side not in ("right", "left"):
        raise ParameterError(f"side must be 'right' or 'left', got {side!r}")
    names = skeleton.names
    fore = find_joint(names, "forearm", side)
    hand = None
    if fore is not None:  # the nearest hand or wrist below the forearm
        below = sorted(skeleton.descendants(fore).tolist(),
                       key=lambda j: len(skeleton.ancestors(j)))
        hand = find_joint(names, "hand", side, among=below)
    if hand is None or fore is None:
        raise SkeletonError(
            f"no {side} forearm with a hand below it recognised among: {', '.join(names)}; "
            "build the Interest from the bone names yourself")
    below = skeleton.descendants(hand).tolist()
    # l_main: the arm down to the hand joint, not the fingers (IK should not curl them)
    main = Interest((names[fore], names[hand])).main_indices(skeleton)
    return Interest(tuple(names[j] for j in [fore, hand, *below]),
                    main=tuple(names[j] for j in main), palm_bone=names[hand])
