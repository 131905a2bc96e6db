"""Position editing: the planar rigid motion ``T_x,y, R_z`` of METHOD.md §5.1.

ICP restricted to the floor plane: nearest neighbours in 3D (scipy
``cKDTree`` on the target), then the closed-form 2D Procrustes solution on
the x, y coordinates of the matched pairs (rotation about z with det +1,
translation in x, y; heights never change), repeated until the RMS distance
improves by less than ``tol`` or ``max_iter`` is reached.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from mhvlib._checks import float_array
from mhvlib.errors import ParameterError
from mhvlib.transforms import Rt_to_T, rotation_z

__all__ = ["PlanarICPResult", "planar_icp", "planar_procrustes"]


@dataclass(frozen=True, eq=False)
class PlanarICPResult:
    """Outcome of :func:`planar_icp`.

    Attributes
    ----------
    transform : (4, 4) float64
        Apply to the source (all of A) to align it.
    angle : float
        Rotation about z, radians.
    translation : (2,) float64
        Translation in x, y, metres.
    rms : float
        RMS nearest-neighbour distance after alignment, metres.
    history : (k,) float64
        RMS per iteration (the first entry before any motion).
    converged : bool
    """

    transform: np.ndarray
    angle: float
    translation: np.ndarray
    rms: float
    history: np.ndarray
    converged: bool

    @property
    def iterations(self) -> int:
        return len(self.history) - 1


def planar_procrustes(source: np.ndarray, target: np.ndarray) -> tuple[float, np.ndarray]:
    """Least-squares rotation about z and x, y translation mapping ``source`` onto ``target``.

    Parameters
    ----------
    source, target : (n, 3) float
        Corresponding points (only x, y matter).

    Returns
    -------
    angle : float
        Radians.
    translation : (2,) float64
    """
    P = float_array(source, (None, 3), "source")[:, :2]
    Q = float_array(target, (len(P), 3), "target")[:, :2]
    if len(P) == 0:
        raise ParameterError("planar_procrustes needs at least one point pair")
    pc, qc = P.mean(0), Q.mean(0)
    H = (P - pc).T @ (Q - qc)
    angle = float(np.arctan2(H[0, 1] - H[1, 0], H[0, 0] + H[1, 1]))
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    return angle, qc - R @ pc


def planar_icp(source: np.ndarray, target: np.ndarray, max_iter: int = 100, tol: float = 1e-9,
               init: np.ndarray | None = None) -> PlanarICPResult:
    """Align ``source`` to ``target`` by a rigid motion in the floor plane.

    Parameters
    ----------
    source : (n, 3) float
        E.g. the contact-face points of A's first MHV.
    target : (m, 3) float
        E.g. the contact-face points of B's first MHV.
    max_iter : int, default: 100
    tol : float, default: 1e-9
        Stop when the RMS improves by less than this, metres.
    init : (4, 4) float, optional
        Starting planar transform; default: identity.
    """
    P0 = float_array(source, (None, 3), "source")
    Q = float_array(target, (None, 3), "target")
    if len(P0) == 0 or len(Q) == 0:
        raise ParameterError("planar_icp needs non-empty source and target point sets")
    if max_iter < 1:
        raise ParameterError(f"max_iter must be at least 1, got {max_iter}")
    tree = cKDTree(Q)
    T = np.eye(4) if init is None else float_array(init, (4, 4), "init")
    P = P0 @ T[:3, :3].T + T[:3, 3]
    d, idx = tree.query(P)
    history = [float(np.sqrt(np.mean(d**2)))]
    converged = False
    for _ in range(max_iter):
        angle, t = planar_procrustes(P, Q[idx])
        step = Rt_to_T(rotation_z(angle), np.array([t[0], t[1], 0.0]))
        T = step @ T
        P = P0 @ T[:3, :3].T + T[:3, 3]
        d, idx = tree.query(P)
        history.append(float(np.sqrt(np.mean(d**2))))
        if history[-2] - history[-1] < tol:
            converged = True
            break
    angle = float(np.arctan2(T[1, 0], T[0, 0]))
    return PlanarICPResult(T, angle, T[:2, 3].copy(), history[-1], np.array(history), converged)
