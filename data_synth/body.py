"""A procedural body: an implicit smooth union of capsules, ellipsoids and boxes.

Every primitive is attached to one joint of the skeleton (the bone it
rides on) and is defined in that joint's frame, so a posed body is the same
primitives moved by the joints' world transforms.  The surface is the zero
level set of the smooth minimum of the primitives' signed distances (negative
inside), meshed by ``igl.marching_cubes`` on a regular grid that is only
evaluated near each primitive (a narrow band), so meshing costs little more
than the surface itself.

The hand is a flat rounded box with a thumb on its front edge: its palm is a
recognisable face whose outward normal is ``palm_normal`` in the wrist frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from data_synth._kernels import (
    BOX,
    CAPSULE,
    ELLIPSOID,
    primitive_distance,
    smooth_union_block,
    vertex_weights,
)
from data_synth.anthropometry import ARM_ABDUCTION, WINTER, rest_joint_positions
from mhvlib.errors import ParameterError
from mhvlib.meshing import Grid, contour
from mhvlib.skeleton import Pose, Skeleton

__all__ = ["Body", "Primitive", "make_body", "mesh_body", "primitive_distances", "skin_weights"]


@dataclass(frozen=True)
class Primitive:
    """One solid, in the frame of the joint it is attached to.

    ``kind`` CAPSULE: ``a``, ``b`` segment ends and ``radius``;
    ELLIPSOID: centre ``a`` and semi-axes ``b``; BOX: centre ``a``,
    half-extents ``b`` and corner rounding ``radius``, axes of the
    ``rotation`` matrix (columns) in the joint frame.
    """

    joint: int
    kind: int
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float = 0.0
    rotation: tuple[tuple[float, float, float], ...] = ((1, 0, 0), (0, 1, 0), (0, 0, 1))


@dataclass(frozen=True)
class Body:
    """Primitives of one performer and how they blend.

    Attributes
    ----------
    primitives : tuple of Primitive
    blend : float
        Smooth-union radius in metres.
    weight_falloff : float
        Metres over which skinning weights fall off between bones.
    palm_normal : dict str -> (3,) tuple
        Outward palm normal in the wrist frame, per side (``"r"``, ``"l"``).
    """

    primitives: tuple[Primitive, ...]
    blend: float
    weight_falloff: float
    palm_normal: dict


def make_body(skeleton: Skeleton, height: float) -> Body:
    """Primitives for a skeleton from :func:`~data_synth.anthropometry.humanoid_skeleton`.

    Radii are fractions of stature (adult proportions), so a performer scaled
    by ``s`` is exactly the performer of stature ``s * height``.
    """
    H = float(height)
    pos = rest_joint_positions(H)
    idx = skeleton.index
    prims: list[Primitive] = []

    def local(name: str, p: np.ndarray) -> tuple[float, float, float]:
        return tuple(float(x) for x in (p - pos[name]))

    def capsule(joint: str, a: np.ndarray, b: np.ndarray, r: float) -> None:
        prims.append(Primitive(idx(joint), CAPSULE, local(joint, a), local(joint, b), r))

    def ellipsoid(joint: str, c: np.ndarray, semi: tuple[float, float, float]) -> None:
        prims.append(Primitive(idx(joint), ELLIPSOID, local(joint, c), semi))

    ellipsoid("pelvis", np.array([0, 0, 0.555 * H]), (0.075 * H, 0.095 * H, 0.075 * H))
    ellipsoid("spine", np.array([0, 0, 0.645 * H]), (0.068 * H, 0.085 * H, 0.075 * H))
    ellipsoid("chest", np.array([0, 0, 0.735 * H]), (0.075 * H, 0.092 * H, 0.085 * H))
    capsule("chest", pos["r_shoulder"] + [0, 0.02 * H, -0.012 * H],
            pos["l_shoulder"] + [0, -0.02 * H, -0.012 * H], 0.032 * H)
    capsule("neck", pos["neck"], pos["head"] + [0, 0, 0.01 * H], 0.03 * H)
    ellipsoid("head", np.array([0.005 * H, 0, 0.935 * H]), (0.058 * H, 0.05 * H, 0.065 * H))
    palm_normal = {}
    for side, s in (("r", -1.0), ("l", 1.0)):
        capsule(f"{side}_shoulder", pos[f"{side}_shoulder"], pos[f"{side}_elbow"], 0.027 * H)
        capsule(f"{side}_elbow", pos[f"{side}_elbow"], pos[f"{side}_wrist"], 0.021 * H)
        # the hand: a flat box along the hanging direction, thin across y (palm faces medially)
        hand_dir = np.array([0.0, s * np.sin(ARM_ABDUCTION), -np.cos(ARM_ABDUCTION)])
        across = np.array([0.0, np.cos(ARM_ABDUCTION), s * np.sin(ARM_ABDUCTION)]) * -s
        fwd = np.array([1.0, 0.0, 0.0])
        L = WINTER["hand"] * H
        centre = pos[f"{side}_wrist"] + hand_dir * (0.5 * L)
        rot = np.stack([fwd, across, hand_dir], axis=1)  # columns: width, thickness, length
        prims.append(Primitive(
            idx(f"{side}_wrist"), BOX, local(f"{side}_wrist", centre),
            (0.022 * H, 0.004 * H, 0.5 * L - 0.005 * H), 0.005 * H,
            tuple(tuple(float(x) for x in row) for row in rot)))
        palm = across  # the palm faces the body's midline in the rest pose
        palm_normal[side] = tuple(float(x) for x in palm)
        # thumb on the front edge, slightly to the palm side
        t0 = pos[f"{side}_wrist"] + hand_dir * 0.15 * L + fwd * 0.02 * H
        t1 = t0 + hand_dir * 0.35 * L + fwd * 0.012 * H + palm * 0.006 * H
        capsule(f"{side}_wrist", t0, t1, 0.0075 * H)
        y = pos[f"{side}_hip"][1]
        capsule(f"{side}_hip", pos[f"{side}_hip"], pos[f"{side}_knee"], 0.043 * H)
        capsule(f"{side}_knee", pos[f"{side}_knee"], pos[f"{side}_ankle"], 0.031 * H)
        r_foot = 0.02 * H
        capsule(f"{side}_ankle", np.array([-0.03 * H, y, r_foot]),
                np.array([0.11 * H, y, r_foot]), r_foot)
    return Body(tuple(prims), blend=0.012 * H, weight_falloff=0.01 * H,
                palm_normal=palm_normal)


def _packed(body: Body) -> tuple[np.ndarray, ...]:
    """The primitives as arrays for the compiled loops: ``kinds (P,)``, ``a, b (P, 3)``,
    ``radii (P,)``, ``rotations (P, 3, 3)``, ``joints (P,)``."""
    prims = body.primitives
    return (np.array([q.kind for q in prims], dtype=np.int64),
            np.array([q.a for q in prims], dtype=np.float64),
            np.array([q.b for q in prims], dtype=np.float64),
            np.array([q.radius for q in prims], dtype=np.float64),
            np.array([q.rotation for q in prims], dtype=np.float64),
            np.array([q.joint for q in prims], dtype=np.int64))


def _bounds_local(prim: Primitive) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(prim.a)
    if prim.kind == CAPSULE:
        b = np.asarray(prim.b)
        return np.minimum(a, b) - prim.radius, np.maximum(a, b) + prim.radius
    if prim.kind == ELLIPSOID:
        r = np.asarray(prim.b)
        return a - r, a + r
    ext = np.abs(np.asarray(prim.rotation)) @ (np.asarray(prim.b) + prim.radius)
    return a - ext, a + ext


def primitive_distances(
    body: Body, skeleton: Skeleton, pose: Pose, points: np.ndarray
) -> np.ndarray:
    """Signed distance of world points to every primitive of the posed body.

    Returns
    -------
    D : (n, P) float64
    """
    T = skeleton.fk_pose(pose)
    P = np.ascontiguousarray(points, dtype=np.float64)
    kinds, A, B, radii, Rs, joints = _packed(body)
    out = np.empty((len(P), len(kinds)))
    for k in range(len(kinds)):
        out[:, k] = primitive_distance(kinds[k], A[k], B[k], radii[k], Rs[k], T[joints[k]], P,
                                       np.inf)
    return out


def mesh_body(
    body: Body, skeleton: Skeleton, pose: Pose, spacing: float, offset: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Mesh the posed body by marching cubes.

    Parameters
    ----------
    body : Body
    skeleton : Skeleton
    pose : Pose
    spacing : float
        Grid cell size, metres.
    offset : (3,) float, optional
        Grid origin shift in cells, in ``[0, 1)``; a different shift per
        frame gives every frame its own topology, as in captured 3D video.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
        Outward-oriented triangles of a closed surface.
    """
    T = skeleton.fk_pose(pose)
    boxes = []
    for prim in body.primitives:
        lo, hi = _bounds_local(prim)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        G = T[prim.joint]
        w = corners @ G[:3, :3].T + G[:3, 3]
        boxes.append((w.min(0), w.max(0)))
    margin = body.blend + 2 * spacing
    lo = np.min([b[0] for b in boxes], axis=0) - margin
    hi = np.max([b[1] for b in boxes], axis=0) + margin
    far = 4.0 * margin
    grid = Grid(lo, hi, spacing, far, offset)
    kinds, A, B, radii, Rs, joints = _packed(body)
    for k, (blo, bhi) in enumerate(boxes):  # each primitive smoothly united on its block
        i0, i1 = grid.index_box(blo - margin, bhi + margin)
        smooth_union_block(grid.S, i0, i1, grid.origin, grid.spacing, kinds[k], A[k], B[k],
                           radii[k], Rs[k], T[joints[k]], far, float(body.blend))
    return contour(grid)


def skin_weights(body: Body, skeleton: Skeleton, pose: Pose, vertices: np.ndarray,
                 max_influences: int = 4) -> np.ndarray:
    """Skinning weights from the distance of each vertex to each bone's primitives.

    ``w_j ∝ exp(-(d_j - d_min) / falloff)`` where ``d_j`` is the signed
    distance to the nearest primitive of joint ``j`` and ``d_min`` the nearest
    of all; the ``max_influences`` largest are kept and normalised.

    Returns
    -------
    W : (n, J) float64, rows summing to 1
    """
    if int(max_influences) < 1:
        raise ParameterError(f"max_influences must be at least 1, got {max_influences!r}")
    kinds, A, B, radii, Rs, joints = _packed(body)
    return vertex_weights(kinds, A, B, radii, Rs, joints, skeleton.fk_pose(pose),
                          np.ascontiguousarray(vertices, dtype=np.float64), skeleton.n_joints,
                          float(body.weight_falloff), int(max_influences))
