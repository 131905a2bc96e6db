"""Captured mesh sequences: a folder of OBJ/PLY frames plus a skeleton and poses.

Real 3D video arrives as one mesh per frame, each with its own topology, and a
skeleton fitted to it (from motion capture, or a fitting tool).  This module
turns such a folder into a :class:`~mhvlib.video.Video3D`:

* frames: every ``*.obj`` / ``*.ply`` file of the folder, in name order (read
  by :func:`read_mesh`, vertices in file order, never merged);
* poses: a :class:`~mhvlib.io.bvh.BVHMotion` (its skeleton too), or an ``.npz``
  with ``root_translations (F, 3)`` and ``rotations (F, J, 3)`` plus a
  :class:`~mhvlib.skeleton.Skeleton`;
* or one rigged mesh in its rest pose, skinned to every pose when a frame is read
  (:func:`read_rigged_mesh`: a lazy video, see :meth:`mhvlib.video.Frame.skinned`);
* skinning weights: ``<stem>.weights.npy`` ``(n, J)`` beside a frame when the
  capture has them, otherwise computed from the distance of each vertex to
  each bone of that frame's posed skeleton (:func:`bone_weights`), which is
  what the method needs: the interest volume and the skinning of nearby
  frames, not production-quality weights.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from mhvlib.errors import FormatError, MHVError, ParameterError
from mhvlib.io.bvh import _Y_TO_Z, BVHMotion
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.video import Frame, Video3D, skinned_video

__all__ = ["bone_weights", "read_mesh", "read_mesh_sequence", "read_rigged_mesh"]

EXTENSIONS = (".obj", ".ply")


def read_mesh(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(n, 3)`` and triangles ``(m, 3)`` of an OBJ or PLY file (polygons split).

    OBJ through :func:`mhvlib.io.obj.read_obj`, PLY through
    :func:`mhvlib.io.ply.read_ply` (ASCII or binary, either byte order, any
    extra vertex and face properties).

    Raises
    ------
    FormatError
        The file is missing, not a mesh of those formats, or has no triangles.
    """
    from mhvlib.io.obj import read_obj
    from mhvlib.io.ply import read_ply

    path = Path(path)
    if not path.is_file():
        raise FormatError(f"{path} does not exist")
    suffix = path.suffix.lower()
    if suffix not in EXTENSIONS:
        raise FormatError(f"{path}: only {', '.join(EXTENSIONS)} meshes are read; convert it "
                          "(e.g. with trimesh or MeshLab)")
    V, F = read_obj(path) if suffix == ".obj" else read_ply(path)
    if not len(F):
        raise FormatError(f"{path} has no triangles")
    return V, F


def _poses(poses: BVHMotion | str | os.PathLike, skeleton: Skeleton | None,
           fps: float | None) -> tuple[Skeleton, np.ndarray, np.ndarray, float]:
    """The skeleton, ``(F, 3)`` root translations, ``(F, J, 3)`` rotations and frame rate of
    a BVHMotion or of a poses ``.npz`` (with its ``skeleton``)."""
    if isinstance(poses, BVHMotion):
        return (poses.skeleton, poses.root_positions, poses.rotations,
                poses.fps if fps is None else fps)
    if skeleton is None:
        raise ParameterError("poses from an .npz need the skeleton they belong to")
    try:
        with np.load(Path(poses), allow_pickle=False) as z:
            t, r = np.asarray(z["root_translations"]), np.asarray(z["rotations"])
    except FileNotFoundError:
        raise FormatError(f"{poses} does not exist") from None
    except (OSError, ValueError, KeyError, EOFError) as exc:
        raise FormatError(f"{poses} is not a poses .npz with root_translations and "
                          f"rotations ({type(exc).__name__}: {exc})") from None
    return skeleton, t, r, 30.0 if fps is None else fps


def read_rigged_mesh(mesh: str | os.PathLike, poses: BVHMotion | str | os.PathLike,
                     skeleton: Skeleton | None = None, rest_pose: Pose | str | None = None,
                     weights: np.ndarray | str | os.PathLike | None = None,
                     fps: float | None = None, name: str | None = None,
                     mesh_units: str = "skeleton") -> Video3D:
    """A rigged mesh driven by motion capture, as a lazy :class:`~mhvlib.video.Video3D`.

    The mesh is read once and skinned to every pose when a frame's vertices are read
    (:func:`mhvlib.video.skinned_video`): a long take at film resolution costs its poses,
    not frames x vertices x 24 bytes.

    Parameters
    ----------
    mesh : path
        One ``.obj`` or ``.ply``: the mesh in ``rest_pose``.
    poses : BVHMotion or path to .npz
        One pose per frame, as for :func:`read_mesh_sequence`.
    skeleton : Skeleton, optional
        Required with an npz (a BVHMotion carries its own).
    rest_pose : Pose or "first", optional
        The pose the mesh is bound in.  Default: the skeleton's rest pose (zero
        rotations and translation, the offsets' pose).  ``"first"``: zero rotations at
        the first frame's root translation (a BVH whose root offset is zero carries the
        hips' height in its root channels, and :func:`~mhvlib.io.bvh.read_bvh` keeps it
        there, so its rest pose stands the hips on the floor).
    weights : (n, J) array or path to .npy, optional
        Default: ``<stem>.weights.npy`` beside the mesh, else :func:`bone_weights` in the
        rest pose.
    fps : float, optional
        Default: the BVH's, else 30.
    name : str, optional
        Default: the mesh file's stem.
    mesh_units : {"skeleton", "bvh"}, default: "skeleton"
        ``"skeleton"``: the mesh is in the skeleton's units and axes (metres, z up, as
        :func:`~mhvlib.io.bvh.read_bvh` gives the skeleton).  ``"bvh"``: it is in the BVH
        file's (exported with it): the BVHMotion's scale and up axis are applied to it too.

    Raises
    ------
    FormatError
        The mesh, weights or poses cannot be read, or the mesh does not surround the
        skeleton in the rest pose (other units or another up axis than the skeleton's).
    ParameterError
        An unknown ``mesh_units`` or ``rest_pose``, ``"bvh"`` without a BVHMotion, or an
        npz without a skeleton.
    """
    if mesh_units not in ("skeleton", "bvh"):
        raise ParameterError(f"mesh_units must be 'skeleton' or 'bvh', got {mesh_units!r}")
    if mesh_units == "bvh" and not isinstance(poses, BVHMotion):
        raise ParameterError("mesh_units='bvh' needs the poses as a BVHMotion (read_bvh): "
                             "its scale and up axis are the mesh's too")
    path = Path(mesh)
    V, F = read_mesh(path)
    if mesh_units == "bvh":  # as read_bvh turned the skeleton: metres, then y up to z up
        V = V * poses.scale
        if poses.up == "y":
            V = V @ _Y_TO_Z.T
    sk, t, r, rate = _poses(poses, skeleton, fps)
    if len(t) == 0 or len(t) != len(r):
        raise FormatError(f"the poses hold {len(t)} root translations and {len(r)} rotations; "
                          "give one of each per frame, at least one")
    if rest_pose is None:
        rest = sk.rest_pose()
    elif isinstance(rest_pose, str):
        if rest_pose != "first":
            raise ParameterError(f"rest_pose must be a Pose, 'first' or None, got {rest_pose!r}")
        rest = Pose(np.asarray(t[0], dtype=np.float64), np.zeros((sk.n_joints, 3)))
    else:
        rest = rest_pose
    _check_surrounds(V, sk, rest, path)
    try:
        if weights is None:
            W = _weights_beside(path, sk, rest, V)
        elif isinstance(weights, (str, os.PathLike)):
            W = np.load(Path(weights), allow_pickle=False)
        else:
            W = weights
        frame = Frame(V, F, W, rest)
        return skinned_video(frame, [Pose(a, b) for a, b in zip(t, r)], sk, rate,
                             path.stem if name is None else name)
    except (OSError, ValueError) as exc:
        raise FormatError(f"{path}: its weights cannot be read ({exc})") from None
    except MHVError as exc:
        raise FormatError(f"{path}: {exc}") from None


def _weights_beside(path: Path, skeleton: Skeleton, pose: Pose, V: np.ndarray) -> np.ndarray:
    """The ``<stem>.weights.npy`` beside a mesh file, else :func:`bone_weights` in ``pose``."""
    wpath = path.with_suffix(".weights.npy")
    return np.load(wpath, allow_pickle=False) if wpath.is_file() else bone_weights(
        skeleton, pose, V)


def _check_surrounds(V: np.ndarray, skeleton: Skeleton, rest: Pose, path: Path) -> None:
    """Refuse a mesh that does not surround its skeleton's joints in the rest pose (another
    unit or up axis than the skeleton's would skin it around the wrong bones, silently)."""
    P = skeleton.fk_pose(rest)[:, :3, 3]
    lo, hi = V.min(axis=0), V.max(axis=0)
    size = max(float(np.max(hi - lo)), 1e-12)
    joints = max(float(np.max(P.max(axis=0) - P.min(axis=0))), 1e-12)
    pad = 0.1 * size
    inside = np.all((P >= lo - pad) & (P <= hi + pad), axis=1).mean()
    if not (0.5 <= size / joints <= 2.0) or inside < 0.9:
        raise FormatError(
            f"{path}: the mesh ({size:.3g} across, box {np.round(lo, 3).tolist()} .. "
            f"{np.round(hi, 3).tolist()}) does not surround the skeleton's joints in the rest "
            f"pose ({joints:.3g} across, {100 * inside:.0f} % of the joints in the mesh's box): "
            "the mesh and the skeleton are in other units or axes, or the mesh is bound in "
            "another pose. A mesh exported with the BVH: mesh_units='bvh' (read_bvh's scale= "
            "and up= then apply to it too), otherwise convert the mesh to metres, z up; a "
            "BVH with the hips' height in its root channels: rest_pose='first'; or give the "
            "bind pose as a Pose")


def bone_weights(skeleton: Skeleton, pose: Pose, vertices: np.ndarray, falloff: float = 0.02,
                 max_influences: int = 4) -> np.ndarray:
    """Skinning weights from each vertex's distance to each bone of the posed skeleton.

    Bone ``j`` is the segment from joint ``j`` to each of its children (a
    point for a leaf); ``w_j ∝ exp(-(d_j - d_min) / falloff)``, the
    ``max_influences`` largest kept, rows normalised.

    Returns
    -------
    W : (n, J) float64
    """
    V = np.asarray(vertices, dtype=np.float64)
    P = skeleton.fk_pose(pose)[:, :3, 3]
    J = skeleton.n_joints
    D = np.full((len(V), J), np.inf)
    for j in range(J):
        kids = skeleton.children(j)
        ends = [P[k] for k in kids] or [P[j]]
        for e in ends:
            a, ba = P[j], e - P[j]
            h = np.clip((V - a) @ ba / max(float(ba @ ba), 1e-18), 0.0, 1.0)
            D[:, j] = np.minimum(D[:, j], np.linalg.norm(V - a - h[:, None] * ba, axis=1))
    W = np.exp(-(D - D.min(axis=1, keepdims=True)) / float(falloff))
    if max_influences < J:
        cut = np.partition(W, J - max_influences, axis=1)[:, J - max_influences][:, None]
        W = np.where(W >= cut, W, 0.0)
    return W / W.sum(axis=1, keepdims=True)


def read_mesh_sequence(folder: str | os.PathLike, poses: BVHMotion | str | os.PathLike,
                       skeleton: Skeleton | None = None, fps: float | None = None,
                       name: str | None = None) -> Video3D:
    """A captured mesh sequence as a :class:`~mhvlib.video.Video3D`.

    Parameters
    ----------
    folder : path
        One ``.obj`` or ``.ply`` per frame (name order), optionally
        ``<stem>.weights.npy`` beside each.
    poses : BVHMotion or path to .npz
        One pose per frame (``root_translations``, ``rotations`` in the npz).
    skeleton : Skeleton, optional
        Required with an npz (a BVHMotion carries its own).
    fps : float, optional
        Default: the BVH's, else 30.
    name : str, optional
        Default: the folder's name.

    Raises
    ------
    FormatError
        A frame or the poses cannot be read, or their counts differ.
    ParameterError
        An npz is given without a skeleton.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FormatError(f"{folder} is not a folder")
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in EXTENSIONS)
    if not files:
        raise FormatError(f"{folder} holds no .obj or .ply frame")
    sk, t, r, rate = _poses(poses, skeleton, fps)
    if len(t) != len(files) or len(r) != len(files):
        raise FormatError(f"{folder} has {len(files)} frames but the poses {len(r)}; give one "
                          "pose per frame")
    frames = []
    for i, path in enumerate(files):
        V, F = read_mesh(path)
        try:
            pose = Pose(t[i], r[i])
            W = _weights_beside(path, sk, pose, V)
            frames.append(frames[-1].like(V, F, W, pose) if frames else Frame(V, F, W, pose))
        except (OSError, ValueError) as exc:
            raise FormatError(f"{path}: its weights cannot be read ({exc})") from None
        except MHVError as exc:
            raise FormatError(f"frame {i} ({path}): {exc}") from None
    return Video3D(tuple(frames), sk, rate, folder.name if name is None else name)
