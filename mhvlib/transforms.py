"""Rotation and rigid-transform glossary, batched over leading axes.

Notation, used across mhvlib (after fairmotion's ``ops/conversions``):

==========  ===============  =====================================================
letter      shape            meaning
==========  ===============  =====================================================
``r``       ``(..., 3)``     rotation vector (axis * angle, radians)
``R``       ``(..., 3, 3)``  rotation matrix
``T``       ``(..., 4, 4)``  rigid transform, translation in ``T[..., :3, 3]``
``t``       ``(..., 3)``     translation
==========  ===============  =====================================================

Conversions delegate to :class:`scipy.spatial.transform.Rotation`.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = [
    "R_to_r",
    "Rt_to_T",
    "T_apply",
    "T_apply_inverse",
    "T_inv",
    "left_jacobian",
    "r_to_R",
    "rotation_angles_deg",
    "rotation_z",
    "skew",
]


def r_to_R(r: np.ndarray) -> np.ndarray:
    """Rotation vectors to matrices.

    Parameters
    ----------
    r : (..., 3) float
        Rotation vectors in radians.

    Returns
    -------
    R : (..., 3, 3) float64
    """
    r = np.asarray(r, dtype=np.float64)
    flat = np.array(r.reshape(-1, 3))  # scipy rejects read-only buffers
    return Rotation.from_rotvec(flat).as_matrix().reshape(*r.shape[:-1], 3, 3)


def R_to_r(R: np.ndarray) -> np.ndarray:
    """Rotation matrices to rotation vectors (angle in ``[0, pi]``).

    Parameters
    ----------
    R : (..., 3, 3) float

    Returns
    -------
    r : (..., 3) float64
    """
    R = np.asarray(R, dtype=np.float64)
    flat = np.array(R.reshape(-1, 3, 3))  # scipy rejects read-only buffers
    return Rotation.from_matrix(flat).as_rotvec().reshape(*R.shape[:-2], 3)


def Rt_to_T(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Assemble rigid transforms from rotations and translations.

    Parameters
    ----------
    R : (..., 3, 3) float
    t : (..., 3) float

    Returns
    -------
    T : (..., 4, 4) float64
    """
    R = np.asarray(R, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    shape = np.broadcast_shapes(R.shape[:-2], t.shape[:-1])
    T = np.zeros((*shape, 4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = t
    T[..., 3, 3] = 1.0
    return T


def T_inv(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms (uses ``R^T``, not a general inverse).

    Parameters
    ----------
    T : (..., 4, 4) float

    Returns
    -------
    T_inverse : (..., 4, 4) float64
    """
    T = np.asarray(T, dtype=np.float64)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return Rt_to_T(Rt, -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3]))


def T_apply(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply one rigid transform to points.

    Parameters
    ----------
    T : (4, 4) float
    points : (n, 3) float

    Returns
    -------
    moved : (n, 3) float64
    """
    T = np.asarray(T, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    return points @ T[:3, :3].T + T[:3, 3]


def T_apply_inverse(T: np.ndarray, point: np.ndarray) -> np.ndarray:
    """A world point in the frame of ``T`` (e.g. a joint's world transform), ``(3,)``.

    Parameters
    ----------
    T : (4, 4) float
    point : (3,) float
    """
    return (T_inv(T) @ np.append(np.asarray(point, dtype=np.float64), 1.0))[:3]


def rotation_angles_deg(reference: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Angle of the relative rotation between two sets of rotation vectors, degrees.

    Parameters
    ----------
    reference, rotations : (..., 3) float
        Rotation vectors (broadcast against each other).

    Returns
    -------
    angles : (...) float64
        ``angle(R_ref^T R)`` in ``[0, 180]``.

    Examples
    --------
    >>> float(rotation_angles_deg(np.zeros(3), np.array([0.0, 0.0, np.pi / 6])).round(9))
    30.0
    """
    rel = np.swapaxes(r_to_R(np.asarray(reference, float)), -1, -2) @ r_to_R(
        np.asarray(rotations, float))
    cos = np.clip((np.trace(rel, axis1=-2, axis2=-1) - 1) / 2, -1.0, 1.0)
    return np.degrees(np.arccos(cos))


def rotation_z(angle: float) -> np.ndarray:
    """Rotation matrix about the vertical z axis.

    Parameters
    ----------
    angle : float
        Radians, counter-clockwise seen from above.

    Returns
    -------
    R : (3, 3) float64
    """
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices: ``skew(v) @ u == cross(v, u)``.

    Parameters
    ----------
    v : (..., 3) float

    Returns
    -------
    S : (..., 3, 3) float64
    """
    v = np.asarray(v, dtype=np.float64)
    S = np.zeros((*v.shape[:-1], 3, 3))
    S[..., 0, 1], S[..., 0, 2] = -v[..., 2], v[..., 1]
    S[..., 1, 0], S[..., 1, 2] = v[..., 2], -v[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -v[..., 1], v[..., 0]
    return S


def left_jacobian(r: np.ndarray) -> np.ndarray:
    """Left Jacobian of SO(3) at rotation vectors ``r``.

    ``exp(r + dr) = exp(J_l(r) dr) exp(r)`` to first order, so a change ``dr``
    of a rotation vector turns the frame by the spatial angular increment
    ``J_l(r) dr``.  ``J_l = I + (1 - cos a)/a^2 [r] + (a - sin a)/a^3 [r]^2``
    with ``a = |r|``; the series is used near ``a = 0``.

    Parameters
    ----------
    r : (..., 3) float

    Returns
    -------
    J : (..., 3, 3) float64
    """
    r = np.asarray(r, dtype=np.float64)
    a2 = np.einsum("...i,...i->...", r, r)
    small = a2 < 1e-12
    a = np.sqrt(np.where(small, 1.0, a2))
    c1 = np.where(small, 0.5 - a2 / 24.0, (1.0 - np.cos(a)) / a**2)
    c2 = np.where(small, 1.0 / 6.0 - a2 / 120.0, (a - np.sin(a)) / a**3)
    # [r]^2 = r r^T - a^2 I, so J = (1 - c2 a^2) I + c1 [r] + c2 r r^T
    J = c2[..., None, None] * (r[..., :, None] * r[..., None, :])
    J += c1[..., None, None] * skew(r)
    J[..., [0, 1, 2], [0, 1, 2]] += (1.0 - c2 * a2)[..., None]
    return J
