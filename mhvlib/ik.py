"""Inverse kinematics with joint limits (docs/method.md §2, §5.3 c).

Damped least squares on the analytic positional Jacobian of
:meth:`mhvlib.skeleton.Skeleton.jacobian`, projected onto the joint limits
after every step (joints at a limit stop contributing in that direction);
the iteration is compiled (:func:`mhvlib._kernels.ik_dls`).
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

    root = np.asarray(start.root_translation, dtype=np.float64)
    rot = skeleton.clip(np.array(start.rotations))
    cols = skeleton.chain_columns(j, idx)
    on = cols >= 0  # joints off the point's chain cannot move it: they keep their rotations
    lo = skeleton.lower[idx[on]].ravel().astype(np.float64)
    hi = skeleton.upper[idx[on]].ravel().astype(np.float64)
    chain = skeleton._chain(j)
    rots = np.ascontiguousarray(rot[chain])
    residual, it = ik_dls(root, skeleton._chain_offsets(j), rots, q_local,
                          np.ascontiguousarray(cols[on]), lo, hi, target, float(tol),
                          int(max_iter), float(damping), float(step))
    rot[chain] = rots
    return IKResult(start.replace(rotations=rot), float(residual), int(it),
                    bool(residual <= tol))
