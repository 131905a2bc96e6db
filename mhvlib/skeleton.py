"""Skeletons, poses, forward kinematics and positional Jacobians (docs/method.md §2).

A skeleton is a tree of joints in topological order (``parents[j] < j``, the
root has parent ``-1``).  Joint ``j`` has a rest offset from its parent, and a
pose gives the root translation and one rotation vector per joint.  The local
transform of joint ``j`` is ``Trans(offset_j) @ Rot(r_j)`` (the root also adds
the pose's root translation), so rotating joint ``j`` moves every descendant
of ``j``: the joint *is* the bone from ``j`` to its children.

Joint limits are a box in rotation-vector space (``lower <= r_j <= upper``
component-wise, radians).  That is exact for hinge joints whose axis is a
coordinate axis (elbow, knee) and a common, conservative approximation for
ball joints.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from mhvlib._checks import float_array, frozen, int_array
from mhvlib._kernels import chain_point_jacobian
from mhvlib.errors import SkeletonError
from mhvlib.transforms import left_jacobian, r_to_R

__all__ = ["Pose", "Skeleton"]


@dataclass(frozen=True, eq=False)
class Pose:
    """One pose ``l = (T0, theta_0 .. theta_Na)`` (docs/method.md §2).

    Attributes
    ----------
    root_translation : (3,) float64
        Translation added to the root joint, metres.
    rotations : (J, 3) float64
        Rotation vector of every joint in its parent's frame, radians.
    """

    root_translation: np.ndarray
    rotations: np.ndarray

    def __post_init__(self) -> None:
        t = float_array(self.root_translation, (3,), "root_translation", SkeletonError, copy=True)
        r = float_array(self.rotations, (None, 3), "rotations", SkeletonError, copy=True)
        object.__setattr__(self, "root_translation", frozen(t))
        object.__setattr__(self, "rotations", frozen(r))

    @property
    def n_joints(self) -> int:
        return self.rotations.shape[0]

    def replace(
        self, root_translation: np.ndarray | None = None, rotations: np.ndarray | None = None
    ) -> Pose:
        """A copy with some parts replaced."""
        return Pose(
            self.root_translation if root_translation is None else root_translation,
            self.rotations if rotations is None else rotations,
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Pose):
            return NotImplemented
        return bool(
            np.array_equal(self.root_translation, other.root_translation)
            and np.array_equal(self.rotations, other.rotations)
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, eq=False)
class Skeleton:
    """A joint tree with rest offsets and joint limits.

    Attributes
    ----------
    names : tuple of str, length J
        Unique joint names.
    parents : (J,) int64
        Parent index per joint, ``parents[j] < j``; ``-1`` for the root only.
    offsets : (J, 3) float64
        Rest offset of each joint from its parent, metres (root: from origin).
    lower, upper : (J, 3) float64
        Joint limits on each rotation-vector component, radians.
        default: ``-pi`` and ``pi``.
    """

    names: tuple[str, ...]
    parents: np.ndarray
    offsets: np.ndarray
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        J = len(names)
        if J == 0:
            raise SkeletonError("a skeleton needs at least one joint")
        if len(set(names)) != J:
            dup = sorted({n for n in names if names.count(n) > 1})
            raise SkeletonError(f"joint names must be unique; repeated: {dup}")
        parents = int_array(self.parents, (J,), "parents", SkeletonError, copy=True)
        offsets = float_array(self.offsets, (J, 3), "offsets", SkeletonError, copy=True)
        if parents[0] != -1:
            raise SkeletonError(f"joint 0 ({names[0]!r}) must be the root (parent -1)")
        for j in range(1, J):
            if not 0 <= parents[j] < j:
                raise SkeletonError(
                    f"parents are not in topological order: joint {j} ({names[j]!r}) has "
                    f"parent {parents[j]}; every parent index must be in [0, {j}) "
                    "(reorder the joints so each parent comes before its children)"
                )
        lower = np.full((J, 3), -np.pi) if self.lower is None else self.lower
        upper = np.full((J, 3), np.pi) if self.upper is None else self.upper
        lower = float_array(lower, (J, 3), "lower", SkeletonError, finite=False, copy=True)
        upper = float_array(upper, (J, 3), "upper", SkeletonError, finite=False, copy=True)
        if np.any(np.isnan(lower)) or np.any(np.isnan(upper)):
            raise SkeletonError("joint limits must not be NaN (use +-inf for no limit)")
        bad = np.argwhere(lower > upper)
        if len(bad):
            j, k = bad[0]
            raise SkeletonError(
                f"joint limit of {names[j]!r} axis {k} has min {lower[j, k]:.4g} > "
                f"max {upper[j, k]:.4g}; swap them"
            )
        object.__setattr__(self, "names", names)
        for field, value in (("parents", parents), ("offsets", offsets),
                             ("lower", lower), ("upper", upper)):
            object.__setattr__(self, field, frozen(value))

    # ------------------------------------------------------------------ structure
    @property
    def n_joints(self) -> int:
        return len(self.names)

    def index(self, name: str | int) -> int:
        """Index of a joint given by name (or an index, checked)."""
        if isinstance(name, (int, np.integer)):
            if not 0 <= int(name) < self.n_joints:
                raise SkeletonError(f"joint index {name} out of range [0, {self.n_joints})")
            return int(name)
        try:
            return self.names.index(name)
        except ValueError:
            raise SkeletonError(
                f"no joint named {name!r}; the skeleton has: {', '.join(self.names)}"
            ) from None

    def indices(self, names: Sequence[str | int]) -> np.ndarray:
        """Indices of several joints, ``(k,) int64``."""
        return np.array([self.index(n) for n in names], dtype=np.int64)

    def children(self, joint: str | int) -> np.ndarray:
        """Direct children of a joint, ``(k,) int64``."""
        return np.flatnonzero(self.parents == self.index(joint))

    def ancestors(self, joint: str | int) -> np.ndarray:
        """The joint and its ancestors up to the root, leaf first, ``(k,) int64``."""
        j = self.index(joint)
        chain = []
        while j >= 0:
            chain.append(j)
            j = int(self.parents[j])
        return np.array(chain, dtype=np.int64)

    def descendants(self, joint: str | int) -> np.ndarray:
        """Every joint below ``joint`` (not the joint itself), ascending, ``(k,) int64``."""
        j = self.index(joint)
        below = np.zeros(self.n_joints, dtype=bool)
        for k in range(j + 1, self.n_joints):  # topological order: parents come first
            p = int(self.parents[k])
            below[k] = p == j or (p >= 0 and below[p])
        return np.flatnonzero(below)

    def depth(self) -> np.ndarray:
        """Number of ancestors of every joint, ``(J,) int64``."""
        d = np.zeros(self.n_joints, dtype=np.int64)
        for j in range(1, self.n_joints):
            d[j] = d[self.parents[j]] + 1
        return d

    def rest_pose(self) -> Pose:
        """The pose with zero translation and zero rotations."""
        return Pose(np.zeros(3), np.zeros((self.n_joints, 3)))

    def scaled(self, factor: float) -> Skeleton:
        """The same skeleton with every offset multiplied by ``factor``."""
        return Skeleton(self.names, self.parents, self.offsets * float(factor),
                        self.lower, self.upper)

    def clip(self, rotations: np.ndarray) -> np.ndarray:
        """Rotations clipped to the joint limits, same shape ``(..., J, 3)``."""
        return np.clip(rotations, self.lower, self.upper)

    # ------------------------------------------------------------------ kinematics
    def fk(self, root_translations: np.ndarray, rotations: np.ndarray) -> np.ndarray:
        """World transforms of all joints, batched over frames.

        Parameters
        ----------
        root_translations : (F, 3) or (3,) float
        rotations : (F, J, 3) or (J, 3) float
            Rotation vectors.

        Returns
        -------
        T : (F, J, 4, 4) float64, or (J, 4, 4) for one pose
            ``T[f, j]`` maps joint ``j``'s frame to the world.
        """
        single = np.ndim(rotations) == 2
        t = float_array(np.atleast_2d(root_translations), (None, 3), "root_translations",
                        SkeletonError)
        r = float_array(rotations[None] if single else rotations, (None, self.n_joints, 3),
                        "rotations", SkeletonError)
        if t.shape[0] != r.shape[0]:
            raise SkeletonError(
                f"{t.shape[0]} root translations for {r.shape[0]} frames of rotations")
        F, J = r.shape[:2]
        if F == 1:  # one pose: compiled, the same bits (mhvlib._kernels.fk_one)
            from mhvlib._kernels import fk_one

            world = fk_one(np.ascontiguousarray(t[0]), np.ascontiguousarray(r[0]),
                           self._offsets_c, self._parents_c)[None]
            return world[0] if single else world
        local = np.zeros((F, J, 4, 4))
        local[:, :, :3, :3] = r_to_R(r)
        local[:, :, :3, 3] = self.offsets
        local[:, 0, :3, 3] += t
        local[:, :, 3, 3] = 1.0
        world = np.empty_like(local)
        world[:, 0] = local[:, 0]
        for level in self._levels:  # one batched product per tree depth
            world[:, level] = world[:, self.parents[level]] @ local[:, level]
        return world[0] if single else world

    @cached_property
    def _offsets_c(self) -> np.ndarray:
        return np.ascontiguousarray(self.offsets, dtype=np.float64)

    @cached_property
    def _parents_c(self) -> np.ndarray:
        return np.ascontiguousarray(self.parents, dtype=np.int64)

    @cached_property
    def _levels(self) -> list[np.ndarray]:
        """Non-root joints grouped by depth (each group's parents are all computed before it)."""
        d = self.depth()
        return [np.flatnonzero(d == k) for k in range(1, int(d.max()) + 1)]

    def fk_pose(self, pose: Pose) -> np.ndarray:
        """World transforms ``(J, 4, 4)`` of one :class:`Pose`."""
        return self.fk(pose.root_translation, pose.rotations)

    def joint_positions(self, root_translations: np.ndarray, rotations: np.ndarray) -> np.ndarray:
        """World joint positions, ``(F, J, 3)`` (or ``(J, 3)`` for one pose)."""
        return self.fk(root_translations, rotations)[..., :3, 3]

    def jacobian(
        self,
        pose: Pose,
        joint: str | int,
        wrt: Sequence[str | int],
        with_root_translation: bool = False,
        point: np.ndarray | None = None,
        transforms: np.ndarray | None = None,
    ) -> np.ndarray:
        """Positional Jacobian of a joint (or a point fixed to it) in one pose.

        Column block ``k`` holds ``d p / d r_wrt[k]`` for the three rotation
        vector components of joint ``wrt[k]``; with a change ``dr`` of a joint
        rotation, joint ``j``'s frame turns by the world angular increment
        ``omega = R_parent(j) J_l(r_j) dr`` and the point moves by
        ``omega x (p - p_j)``.  Joints that are not ancestors of ``joint`` give
        zero columns.

        Parameters
        ----------
        pose : Pose
        joint : str or int
            The joint whose position is differentiated.
        wrt : sequence of str or int, length k
            Joints whose rotations vary.
        with_root_translation : bool, default: False
            Append three columns for the root translation (the identity).
        point : (3,) float, optional
            A point rigidly attached to ``joint``, in world coordinates;
            default: the joint's own position.
        transforms : (J, 4, 4) float, optional
            ``fk_pose(pose)`` when the caller has it already.

        Returns
        -------
        Jp : (3, 3k) or (3, 3k + 3) float64
        """
        T = self.fk_pose(pose) if transforms is None else transforms
        target = self.index(joint)
        p = T[target, :3, 3] if point is None else float_array(point, (3,), "point")
        wrt_idx = self.indices(wrt)
        k = len(wrt_idx)
        cols = np.zeros((3, 3 * k + (3 if with_root_translation else 0)))
        anc = np.zeros(self.n_joints, dtype=bool)
        anc[self.ancestors(target)] = True
        live = np.flatnonzero(anc[wrt_idx])
        if len(live):
            js = wrt_idx[live]
            parents = self.parents[js]
            R_parent = np.where((parents >= 0)[:, None, None],
                                T[np.maximum(parents, 0), :3, :3], np.eye(3))
            omega = R_parent @ left_jacobian(pose.rotations[js])  # (m, 3, 3), columns
            arm = p - T[js, :3, 3]  # (m, 3)
            block = np.cross(np.swapaxes(omega, 1, 2), arm[:, None, :])  # (m, 3 cols, 3)
            for n, kk in enumerate(live):
                cols[:, 3 * kk:3 * kk + 3] = block[n].T
        if with_root_translation:
            cols[:, -3:] = np.eye(3)
        return cols

    def point_jacobian(self, root_translation: np.ndarray, rotations: np.ndarray, joint: int,
                       local: np.ndarray, wrt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A point fixed to ``joint`` and its Jacobian, computed along that joint's chain only.

        The fast path of :meth:`jacobian` for optimisers that call it thousands
        of times (IK, posture editing): no validation, forward kinematics of
        the root-to-``joint`` chain alone, compiled
        (:func:`mhvlib._kernels.chain_point_jacobian`: a few microseconds
        where numpy's per-call overhead on 3 x 3 arrays cost 180 µs).

        Parameters
        ----------
        root_translation : (3,) float
        rotations : (J, 3) float
        joint : int
        local : (3,) float
            The point in ``joint``'s frame.
        wrt : (k,) int
            Joints whose rotations vary; joints off the chain give zero columns.

        Returns
        -------
        p : (3,) float64
            World position.
        Jp : (3, 3k + 3) float64
            ``d p / d r_wrt`` in blocks of three, then ``d p / d root_translation``.
        """
        chain = self._chain(int(joint))
        J = np.empty((3, 3 * len(wrt) + 3))
        p = chain_point_jacobian(np.asarray(root_translation, dtype=np.float64),
                                 self._chain_offsets(int(joint)),
                                 np.ascontiguousarray(np.asarray(rotations,
                                                                 dtype=np.float64)[chain]),
                                 np.asarray(local, dtype=np.float64),
                                 self.chain_columns(int(joint), wrt), J)
        return p, J

    def chain_columns(self, joint: int, wrt: np.ndarray) -> np.ndarray:
        """``(k,) int64``: each of ``wrt``'s position on ``joint``'s chain (root first), or -1."""
        pos = self._chain_position(int(joint))
        return np.array([pos.get(int(j), -1) for j in np.asarray(wrt).tolist()], dtype=np.int64)

    def _chain_offsets(self, joint: int) -> np.ndarray:
        cache = self.__dict__.setdefault("_chain_offset_arrays", {})
        if joint not in cache:
            cache[joint] = np.ascontiguousarray(self.offsets[self._chain(joint)])
        return cache[joint]

    def _chain(self, joint: int) -> np.ndarray:
        cache = self.__dict__.setdefault("_chains", {})
        if joint not in cache:
            cache[joint] = self.ancestors(joint)[::-1].copy()  # root first
        return cache[joint]

    def _chain_position(self, joint: int) -> dict[int, int]:
        cache = self.__dict__.setdefault("_chain_positions", {})
        if joint not in cache:
            cache[joint] = {int(j): i for i, j in enumerate(self._chain(joint))}
        return cache[joint]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Skeleton):
            return NotImplemented
        return (self.names == other.names
                and all(np.array_equal(getattr(self, f), getattr(other, f))
                        for f in ("parents", "offsets", "lower", "upper")))

    __hash__ = None  # type: ignore[assignment]
