"""Position editing: the planar rigid motion ``T_x,y, R_z`` of docs/method.md §5.1.

ICP restricted to the floor plane: nearest neighbours in 3D (scipy
``cKDTree`` on the target), then the closed-form 2D Procrustes solution on
the x, y coordinates of the matched pairs (rotation about z with det +1,
translation in x, y; heights never change), repeated until the RMS distance
improves by less than ``tol`` or ``max_iter`` is reached.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from mhvlib._checks import float_array
from mhvlib.contact import Command, Face
from mhvlib.errors import GeometryError, ParameterError
from mhvlib.mhv import MHV, contact_points, envelope, envelope_near
from mhvlib.transforms import Rt_to_T, T_apply, rotation_z

__all__ = [
    "PlanarICPResult",
    "PositionResult",
    "edit_position",
    "edit_position_contacts",
    "face_point_set",
    "facing_transform",
    "planar_icp",
    "planar_icp_translation",
    "planar_procrustes",
    "unmoved",
]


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
    return _icp(source, target, max_iter, tol, init, rotate=True)


def _icp(source: np.ndarray, target: np.ndarray, max_iter: int, tol: float,
         init: np.ndarray | None, rotate: bool) -> PlanarICPResult:
    P0 = float_array(source, (None, 3), "source")
    Q = float_array(target, (None, 3), "target")
    if len(P0) == 0 or len(Q) == 0:
        raise ParameterError("planar ICP needs non-empty source and target point sets")
    if max_iter < 1:
        raise ParameterError(f"max_iter must be at least 1, got {max_iter}")
    tree = cKDTree(Q)
    T = np.eye(4) if init is None else np.array(float_array(init, (4, 4), "init"))
    P = T_apply(T, P0)
    d, idx = tree.query(P, workers=-1)
    history = [float(np.sqrt(np.mean(d**2)))]
    converged = False
    for _ in range(max_iter):
        if rotate:
            angle, t = planar_procrustes(P, Q[idx])
            T = Rt_to_T(rotation_z(angle), np.array([t[0], t[1], 0.0])) @ T
        else:
            T[:2, 3] += (Q[idx] - P)[:, :2].mean(axis=0)
        P = T_apply(T, P0)
        d, idx = tree.query(P, workers=-1)
        history.append(float(np.sqrt(np.mean(d**2))))
        if history[-2] - history[-1] < tol:
            converged = True
            break
    angle = float(np.arctan2(T[1, 0], T[0, 0]))
    return PlanarICPResult(T, angle, T[:2, 3].copy(), history[-1], np.array(history), converged)


# --------------------------------------------------------------------------- on MHVs
@dataclass(frozen=True, eq=False)
class PositionResult:
    """Outcome of :func:`edit_position`.

    Attributes
    ----------
    transform : (4, 4) float64
        The planar rigid motion to apply to all of A.
    initial : (4, 4) float64
        The facing initialisation ICP started from.
    icp : PlanarICPResult
    points : ((n, 3) float64, (m, 3) float64)
        The contact-face point sets aligned, A's (before the motion) and B's.
    gap_before, gap_after : float
        Distance between the two first contact points before and after, metres.
    """

    transform: np.ndarray
    initial: np.ndarray
    icp: PlanarICPResult
    points: tuple[np.ndarray, np.ndarray]
    gap_before: float
    gap_after: float


def face_point_set(mhv: MHV, face: Face | str, lateral: str | np.ndarray | None = None,
                   spacing: float = 0.006, cone: float = 60.0, radius: float = 0.05,
                   discs: np.ndarray | None = None) -> np.ndarray:
    """The points of one contact face of an MHV: envelope vertices and contact points.

    For ``+`` and ``−`` these are the envelope vertices with that label; for
    ``0`` (a side face all around the axis) only the side vertices whose
    normal is within ``cone`` degrees of the mean lateral direction, i.e. the
    side that touches.  Of these, only the vertices within ``radius`` of a
    contact point are kept: the side face of a hand-and-forearm volume runs
    back along the forearm, and two forearms that meet hand to hand point in
    opposite directions, so the whole faces would be matched centre to
    centre (A's palm against B's wrist) rather than where they touch.  The
    contact points of the ``discs`` that touch (default: every disc) are
    appended (docs/method.md §5.1: "contact points included").

    Returns
    -------
    points : (k, 3) float64
    """
    import igl

    face = Face.parse(face)
    cp = contact_points(mhv, face, lateral)
    pts = cp.points if discs is None else cp.points[np.asarray(discs, dtype=np.int64)]
    # only the envelope near the contact points is kept: made only there (the same vertices)
    env = (envelope(mhv, spacing=spacing) if radius is None or radius <= 0
           else envelope_near(mhv, pts, radius, spacing=spacing))
    mask = env.labels == face.value
    if face is Face.ZERO:
        n = igl.per_vertex_normals(env.vertices, env.faces)
        d = cp.directions.mean(axis=0)
        d /= np.linalg.norm(d)
        mask &= n @ d >= np.cos(np.deg2rad(cone))
    if not mask.any():
        raise GeometryError(
            f"the MHV's envelope has no {face} face vertices (labels present: "
            f"{sorted(set(env.labels.tolist()))}); choose a face it has, or a finer spacing")
    if radius is not None and radius > 0:
        near, _ = cKDTree(pts).query(env.vertices, distance_upper_bound=radius)
        mask &= np.isfinite(near)
    return np.concatenate([env.vertices[mask], pts])


def facing_transform(points_a: np.ndarray, centre_a: np.ndarray, points_b: np.ndarray,
                     centre_b: np.ndarray, rotate: bool = True,
                     approach: np.ndarray | None = None) -> np.ndarray:
    """The planar motion of A that makes the two performers face each other across the contact.

    A turns about z so that its reach (from its body centre to its contact
    points, in the floor plane) points opposite B's reach, then shifts so
    that the x, y centroids of the contact points coincide.  Two people who
    touch hands stand on either side of the hands: this holds for every
    command of table 1.

    Parameters
    ----------
    points_a, points_b : (n, 3), (m, 3) float
        Contact points (or contact-face points).
    centre_a, centre_b : (3,) float
        Where each performer stands (e.g. :attr:`mhvlib.mhv.MHV.body_centre`).
    rotate : bool, default: True
        False keeps A's facing (translation only).
    approach : (3,) float, optional
        The horizontal direction from B's contact towards where A stands (a side face's
        lateral, §5.7: C slapping the side of B's hand comes from that side, not from
        across B's reach, where the partner B already touches stands); A's reach then
        points against it.  Default: A reaches towards B's body centre.
    """
    Pa, Pb = np.asarray(points_a, float), np.asarray(points_b, float)
    reach_a = (Pa.mean(axis=0) - np.asarray(centre_a, float))[:2]
    reach_b = -(Pb.mean(axis=0) - np.asarray(centre_b, float))[:2]
    if approach is not None and np.linalg.norm(np.asarray(approach, float)[:2]) > 1e-6:
        reach_b = -np.asarray(approach, float)[:2]
    angle = 0.0
    if rotate and np.linalg.norm(reach_a) > 1e-6 and np.linalg.norm(reach_b) > 1e-6:
        angle = float(np.arctan2(reach_b[1], reach_b[0]) - np.arctan2(reach_a[1], reach_a[0]))
    R = rotation_z(angle)
    ca = R @ Pa.mean(axis=0)
    cb = Pb.mean(axis=0)
    return Rt_to_T(R, np.array([cb[0] - ca[0], cb[1] - ca[1], 0.0]))


ROTATE = ("facing", "icp", "none")


def edit_position(mhv_a: MHV, mhv_b: MHV, face_a: Face | str, face_b: Face | str,
                  lateral_a: str | np.ndarray | None = None,
                  lateral_b: str | np.ndarray | None = None, spacing: float = 0.006,
                  rotate: str = "facing", max_iter: int = 100,
                  approach: np.ndarray | None = None) -> PositionResult:
    """Position editing (docs/method.md §5.1): the planar motion of A bringing the faces together.

    ICP of A's contact-face points onto B's, started from :func:`facing_transform`, then the
    x, y shift that puts the touching discs' contact points on each other (heights are posture
    editing's). **Decision** (``rotate="facing"``, the default): the rotation about z is the
    facing rotation and ICP fits the x, y translation.  Full planar ICP (``rotate="icp"``)
    turns A until its face *coincides in shape* with B's, i.e. until A faces the same way as
    B: on the high five it turned A by 171° onto B's body.  Two faces that touch are mirror
    images across the contact, not copies, so the facing is decided by where the bodies stand
    and ICP by where the faces are.

    Parameters
    ----------
    mhv_a, mhv_b : MHV
        The first segments' MHVs.
    face_a, face_b : Face or str
        The contact faces of the first command.
    lateral_a, lateral_b : "palm" or array, optional
        Lateral directions of ``0`` faces.
    spacing : float, default: 0.006
        Envelope grid cell, metres.
    rotate : {"facing", "icp", "none"}, default: "facing"
        How A may turn: to face B (then ICP translates), by planar ICP from
        the facing start, or not at all (translation only).
    max_iter : int, default: 100
    approach : (3,) float, optional
        Where A comes from, seen from B's contact (:func:`facing_transform`).
    """
    if rotate not in ROTATE:
        raise ParameterError(f"rotate must be one of {ROTATE}, got {rotate!r}")
    if mhv_a.body_centre is None or mhv_b.body_centre is None:
        raise ParameterError("position editing needs the MHVs' body centres (build_mhv sets them)")
    fa, fb = Face.parse(face_a), Face.parse(face_b)
    cmd = Command(fa, fb)
    ka, kb = cmd.contact_frames(mhv_a.n_discs), cmd.contact_frames(mhv_b.n_discs)
    Pa = face_point_set(mhv_a, fa, lateral_a, spacing, discs=ka)
    Pb = face_point_set(mhv_b, fb, lateral_b, spacing, discs=kb)
    ca, cb = contact_points(mhv_a, fa, lateral_a), contact_points(mhv_b, fb, lateral_b)
    # the discs that touch decide where the bodies stand (for C+,+ the end, not the whole
    # trajectory, which in a take where both walk in starts far apart)
    T0 = facing_transform(ca.points[ka], mhv_a.body_centre, cb.points[kb], mhv_b.body_centre,
                          rotate != "none", approach)
    if rotate == "icp":
        icp = planar_icp(Pa, Pb, max_iter=max_iter, init=T0)
    else:
        icp = planar_icp_translation(Pa, Pb, max_iter=max_iter, init=T0)
    T = np.array(icp.transform)
    # finish on the contact points themselves: the x, y shift that puts the touching discs'
    # contact points on each other (ICP matched whole face patches, whose centres need not
    # be where they touch; at coarse resolution that left 5 cm, more than a straight arm
    # can reach when posture editing is skipped)
    pa = T_apply(T, ca.points[ka])
    T[:2, 3] += (cb.points[kb].mean(axis=0) - pa.mean(axis=0))[:2]
    disc = -1 if cmd.touching_disc(2) else 0  # the first disc that touches, of each
    before = float(np.linalg.norm(ca.points[disc] - cb.points[disc]))
    after = float(np.linalg.norm(T_apply(T, ca.points[disc]) - cb.points[disc]))
    return PositionResult(T, T0, icp, (Pa, Pb), before, after)


SPREAD_M = 0.05
"""Several contacts between two performers decide A's turn when their points on B are at
least this far apart in the floor plane (:func:`edit_position_contacts`)."""


def edit_position_contacts(contacts: Sequence[tuple], spacing: float = 0.006,
                           rotate: str = "facing", max_iter: int = 100,
                           approach: np.ndarray | None = None) -> PositionResult:
    """Position editing from several contacts between the same two performers (§5.7).

    One contact: :func:`edit_position`.  Several (both hands of A on B's two shoulders):
    the facing rule does not hold (A may stand behind B, both facing one way), but the
    contacts' points fix the planar motion by themselves.  It is the least-squares
    rotation about z and shift (:func:`planar_procrustes`) taking A's contact points of
    the touching discs, one mean point per contact, onto B's.  When B's points are less
    than :data:`SPREAD_M` apart (two hands meeting one hand), the first contact decides,
    as alone.  ``rotate="none"`` keeps A's facing and shifts the centroids together.

    Parameters
    ----------
    contacts : sequence of (MHV, MHV, face, face, lateral, lateral)
        Per contact, :func:`edit_position`'s first six arguments: A's first MHV of the
        part, B's, the first command's faces, the laterals.
    spacing, rotate, max_iter, approach
        As :func:`edit_position` (``approach`` for the first contact when it decides).
    """
    contacts = list(contacts)
    if not contacts:
        raise ParameterError("position editing needs at least one contact")
    if rotate not in ROTATE:
        raise ParameterError(f"rotate must be one of {ROTATE}, got {rotate!r}")
    src, dst = [], []
    for mhv_a, mhv_b, face_a, face_b, lat_a, lat_b in contacts:
        fa, fb = Face.parse(face_a), Face.parse(face_b)
        cmd = Command(fa, fb)
        ka, kb = cmd.contact_frames(mhv_a.n_discs), cmd.contact_frames(mhv_b.n_discs)
        src.append(contact_points(mhv_a, fa, lat_a).points[ka].mean(axis=0))
        dst.append(contact_points(mhv_b, fb, lat_b).points[kb].mean(axis=0))
    P, Q = np.array(src), np.array(dst)
    spread = max((float(np.linalg.norm((q - r)[:2])) for q in Q for r in Q), default=0.0)
    if len(contacts) == 1 or spread < SPREAD_M:
        return edit_position(*contacts[0], spacing=spacing, rotate=rotate, max_iter=max_iter,
                             approach=approach)
    if rotate == "none":
        angle, shift = 0.0, (Q.mean(axis=0) - P.mean(axis=0))[:2]
    else:
        angle, shift = planar_procrustes(P, Q)
    T = Rt_to_T(rotation_z(angle), np.array([shift[0], shift[1], 0.0]))
    moved = T_apply(T, P)
    rms0 = float(np.sqrt(np.mean(np.sum((P - Q)[:, :2] ** 2, axis=1))))
    rms = float(np.sqrt(np.mean(np.sum((moved - Q)[:, :2] ** 2, axis=1))))
    icp = PlanarICPResult(T, angle, np.asarray(shift, float), rms, np.array([rms0, rms]), True)
    return PositionResult(T, T, icp, (P, Q), float(np.linalg.norm(P[0] - Q[0])),
                          float(np.linalg.norm(moved[0] - Q[0])))


def unmoved(mhv_a: MHV, mhv_b: MHV, face_a: Face | str, face_b: Face | str,
            lateral_a: str | np.ndarray | None = None,
            lateral_b: str | np.ndarray | None = None) -> PositionResult:
    """Position editing that moves nothing: A was placed by an earlier contact (a second
    hand of a performer already edited, docs/method.md §5.7).

    The :class:`PositionResult` of the identity, with the first touching discs' contact
    point gap (before and after are the same) and no ICP iterations.
    """
    fa, fb = Face.parse(face_a), Face.parse(face_b)
    ca, cb = contact_points(mhv_a, fa, lateral_a), contact_points(mhv_b, fb, lateral_b)
    disc = -1 if Command(fa, fb).touching_disc(2) else 0
    gap = float(np.linalg.norm(ca.points[disc] - cb.points[disc]))
    eye = np.eye(4)
    icp = PlanarICPResult(eye, 0.0, np.zeros(2), gap, np.array([gap]), True)
    return PositionResult(eye, eye, icp, (np.zeros((0, 3)), np.zeros((0, 3))), gap, gap)


def planar_icp_translation(source: np.ndarray, target: np.ndarray, max_iter: int = 100,
                           tol: float = 1e-9, init: np.ndarray | None = None
                           ) -> PlanarICPResult:
    """:func:`planar_icp` with the rotation held at ``init``'s: x, y translation only."""
    return _icp(source, target, max_iter, tol, init, rotate=False)
