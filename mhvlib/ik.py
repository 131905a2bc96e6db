"""Inverse kinematics with joint limits (docs/method.md §2, §5.3 c).

Damped least squares on the analytic positional Jacobian of
:meth:`mhvlib.skeleton.Skeleton.jacobian`, projected onto the joint limits
after every step (joints at a limit stop contributing in that direction);
the iteration is compiled (:func:`mhvlib._kernels.ik_dls`).  A direction of
the bone may be aligned with a world direction as well (``align``: a contact
normal made to face the partner's, docs/method.md §5.6): a second point a
lever's length along it is driven too, then the position alone is polished,
so the point lands exactly and the direction as nearly as the arm allows.
IK depends on its start (docs/method.md §5.3 c), so the caller passes the start
pose; an unreachable target ends at the closest pose found, with the
residual reported rather than an exception.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib._checks import float_array
from mhvlib._kernels import ik_dls
from mhvlib.errors import ParameterError
from mhvlib.skeleton import Pose, Skeleton

__all__ = ["ALIGN_LEVER", "FRAME_LEVER", "FRAME_LOCAL", "IKResult", "frame_points", "solve_ik",
           "solve_ik_frame"]

ALIGN_LEVER = 0.1
"""Metres: how far along an aligned direction its second point lies (``solve_ik(align=)``);
with weight 1, a 10° misalignment costs what 17 mm of position error costs."""


FRAME_LEVER = 0.1
"""Metres: how far from a held bone's origin the two other points lie that fix its frame
(:func:`solve_ik_frame`); a 1° turn of the bone then moves them 1.7 mm."""

FRAME_LOCAL = np.array([[0.0, 0.0, 0.0], [FRAME_LEVER, 0.0, 0.0], [0.0, FRAME_LEVER, 0.0]])
FRAME_LOCAL.setflags(write=False)
"""``(3, 3)``: the three points, in a bone's frame, that fix where the bone is and how it is
turned (its origin and :data:`FRAME_LEVER` along its x and y axes)."""


def frame_points(transform: np.ndarray) -> np.ndarray:
    """Where a bone at world ``transform (4, 4)`` puts its :data:`FRAME_LOCAL` points,
    ``(3, 3)``."""
    T = np.asarray(transform, dtype=np.float64)
    return FRAME_LOCAL @ T[:3, :3].T + T[:3, 3]


@dataclass(frozen=True)
class IKResult:
    """Outcome of :func:`solve_ik`.

    Attributes
    ----------
    pose : Pose
    residual : float
        Distance from the joint to the target, metres.
    iterations : int
    converged : bool
        ``residual <= tol``.
    """

    pose: Pose
    residual: float
    iterations: int
    converged: bool


def solve_ik(
    skeleton: Skeleton,
    start: Pose,
    joint: str | int,
    target: np.ndarray,
    joints: Sequence[str | int],
    tol: float = 1e-7,
    max_iter: int = 200,
    damping: float = 1e-2,
    step: float = 1.0,
    local_point: np.ndarray | None = None,
    align: tuple[np.ndarray, np.ndarray] | None = None,
    align_weight: float = 1.0,
) -> IKResult:
    """Move ``joint`` to ``target`` by turning ``joints``, within the joint limits.

    Parameters
    ----------
    skeleton : Skeleton
    start : Pose
        Initial pose; joints not in ``joints`` keep their rotations.
    joint : str or int
        The joint to place (e.g. the interest point).
    target : (3,) float
        World position, metres.
    joints : sequence of str or int
        The joints IK may turn (``l_main``).
    tol : float, default: 1e-7
        Metres.
    max_iter : int, default: 200
    damping : float, default: 1e-2
        Levenberg damping ``lambda`` of ``(J^T J + lambda^2 I) dq = J^T e``.
    step : float, default: 1.0
        Largest joint change per iteration, radians.
    local_point : (3,) float, optional
        Place this point fixed in ``joint``'s frame (e.g. a contact point on
        the palm) instead of the joint itself.
    align : ((3,) float, (3,) float), optional
        ``(direction in joint's frame, world direction)``: turn the joint so that
        the first points along the second as well (the point still lands: the
        position is polished last).  Lengths do not matter.
    align_weight : float, default: 1.0
        Weight of the alignment against the position while both are sought
        (:data:`ALIGN_LEVER`).
    """
    target = float_array(target, (3,), "target")
    idx = skeleton.indices(joints)
    if len(idx) == 0:
        raise ParameterError("IK needs at least one joint to turn")
    j = skeleton.index(joint)
    q_local = np.zeros(3) if local_point is None else float_array(local_point, (3,),
                                                                    "local_point")

    root = np.asarray(start.root_translation, dtype=np.float64)
    rot = skeleton.clip(np.array(start.rotations))
    cols = skeleton.chain_columns(j, idx)
    on = cols >= 0  # joints off the point's chain cannot move it: they keep their rotations
    lo = skeleton.lower[idx[on]].ravel().astype(np.float64)
    hi = skeleton.upper[idx[on]].ravel().astype(np.float64)
    chain = skeleton._chain(j)
    rots = np.ascontiguousarray(rot[chain])
    offsets, cols = skeleton._chain_offsets(j), np.ascontiguousarray(cols[on])
    it = 0
    if align is not None:
        d_local = _unit(align[0], "align[0]")
        d_world = _unit(align[1], "align[1]")
        if not (np.isfinite(align_weight) and align_weight >= 0):
            raise ParameterError(f"align_weight must be >= 0, got {align_weight!r}")
        points = np.stack([q_local, q_local + ALIGN_LEVER * d_local])
        goals = np.array([[*target, 1.0], [*(target + ALIGN_LEVER * d_world),
                                           float(align_weight)]])
        _, it = ik_dls(root, offsets, rots, points, cols, lo, hi, goals, float(tol),
                       int(max_iter), float(damping), float(step))
    residual, it1 = ik_dls(root, offsets, rots, q_local[None], cols, lo, hi,
                           np.array([[*target, 1.0]]), float(tol), int(max_iter),
                           float(damping), float(step))
    it += it1
    rot[chain] = rots
    return IKResult(start.replace(rotations=rot), float(residual), int(it),
                    bool(residual <= tol))


def solve_ik_frame(skeleton: Skeleton, start: Pose, joint: str | int, target: np.ndarray,
                   joints: Sequence[str | int], tol: float = 1e-7, max_iter: int = 200,
                   damping: float = 1e-2, step: float = 1.0) -> IKResult:
    """Put ``joint``'s whole frame (position and orientation) at ``target`` by turning
    ``joints``, within the joint limits: a hand held where it was while the torso that
    carries it leans (docs/method.md §5.7).

    Three points fixed to the joint, its origin and :data:`FRAME_LEVER` along its x and y
    axes, are driven onto where ``target`` puts them (damped least squares,
    :func:`mhvlib._kernels.ik_dls`); the joints below ``joint`` keep their rotations, so
    what it carries (the fingers) moves with it unchanged.

    Parameters
    ----------
    skeleton : Skeleton
    start : Pose
    joint : str or int
    target : (4, 4) float
        The joint's world transform to reach.
    joints : sequence of str or int
        The joints IK may turn (``joint`` itself and its ancestors; others cannot move it).
    tol, max_iter, damping, step
        As :func:`solve_ik`.

    Returns
    -------
    IKResult
        ``residual``: the root-mean-square distance of the three points from their
        targets, metres.
    """
    target = float_array(target, (4, 4), "target")
    idx = skeleton.indices(joints)
    if len(idx) == 0:
        raise ParameterError("IK needs at least one joint to turn")
    j = skeleton.index(joint)
    rot = skeleton.clip(np.array(start.rotations))
    cols = skeleton.chain_columns(j, idx)
    on = cols >= 0
    if not on.any():
        raise ParameterError(f"none of the joints {[skeleton.names[i] for i in idx]} moves "
                             f"joint {skeleton.names[j]!r}; give it or its ancestors")
    local = FRAME_LOCAL
    goals = np.ones((3, 4))
    goals[:, :3] = frame_points(target)
    goals[:, 3] = 1.0 / np.sqrt(3.0)  # the weighted residual is the points' rms distance
    chain = skeleton._chain(j)
    rots = np.ascontiguousarray(rot[chain])
    residual, it = ik_dls(np.asarray(start.root_translation, dtype=np.float64),
                          skeleton._chain_offsets(j), rots, local,
                          np.ascontiguousarray(cols[on]),
                          skeleton.lower[idx[on]].ravel().astype(np.float64),
                          skeleton.upper[idx[on]].ravel().astype(np.float64), goals,
                          float(tol), int(max_iter), float(damping), float(step))
    rot[chain] = rots
    return IKResult(start.replace(rotations=rot), float(residual), int(it),
                    bool(residual <= tol))


def _unit(v: np.ndarray, name: str) -> np.ndarray:
    v = float_array(v, (3,), name)
    norm = float(np.linalg.norm(v))
    if not norm > 1e-12:
        raise ParameterError(f"{name} must be a non-zero direction, got {v.tolist()}")
    return v / norm
