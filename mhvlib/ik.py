"""Inverse kinematics with joint limits (docs/method.md §2, §5.3 c).

Damped least squares on the analytic positional Jacobian of
:meth:`mhvlib.skeleton.Skeleton.jacobian`, projected onto the joint limits
after every step (joints at a limit stop contributing in that direction).
IK depends on its start (docs/method.md §5.3 c), so the caller passes the start
pose; an unreachable target ends at the closest pose found, with the
residual reported rather than an exception.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib._checks import float_array
from mhvlib.errors import ParameterError
from mhvlib.skeleton import Pose, Skeleton

__all__ = ["IKResult", "solve_ik"]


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
    """
    target = float_array(target, (3,), "target")
    idx = skeleton.indices(joints)
    if len(idx) == 0:
        raise ParameterError("IK needs at least one joint to turn")
    j = skeleton.index(joint)
    q_local = np.zeros(3) if local_point is None else float_array(local_point, (3,),
                                                                    "local_point")

    root = np.array(start.root_translation)
    rot = skeleton.clip(np.array(start.rotations))
    lo, hi = skeleton.lower[idx].ravel(), skeleton.upper[idx].ravel()
    movable = hi > lo  # components pinned by their limits (hinges) are not unknowns
    best_r, best_rot = np.inf, rot
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007
        p, Jfull = skeleton.point_jacobian(root, rot, j, q_local, idx)
        e = target - p
        r = float(np.linalg.norm(e))
        if r < best_r:
            best_r, best_rot = r, rot
        if r <= tol:
            break
        Jm = Jfull[:, :-3]
        q = rot[idx].ravel()
        g = Jm.T @ e
        free = movable & ~(((q <= lo + 1e-12) & (g < 0)) | ((q >= hi - 1e-12) & (g > 0)))
        Jf = Jm[:, free]
        dq = np.zeros_like(q)
        if Jf.shape[1]:
            A = Jf.T @ Jf + damping**2 * np.eye(Jf.shape[1])
            dq[free] = np.linalg.solve(A, g[free])
        n = np.abs(dq).max()
        if n > step:
            dq *= step / n
        if n < 1e-14:
            break
        rot = np.array(rot)
        rot[idx] = np.clip(q + dq, lo, hi).reshape(-1, 3)
    p, _ = skeleton.point_jacobian(root, rot, j, q_local, idx)
    r = float(np.linalg.norm(target - p))
    if r < best_r:
        best_r, best_rot = r, rot
    return IKResult(start.replace(rotations=best_rot), best_r, it, best_r <= tol)
