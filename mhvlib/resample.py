"""Poses at other times: a take replayed at another frame rate, or along any time map.

Root translations are interpolated linearly, joint rotations by spherical
linear interpolation (scipy's ``Slerp``) joint by joint, so a resampled pose
is always a valid pose and a rotation never shortcuts through the identity.
Used for BVH takes and for 3D videos alike: a video's captured meshes cannot
be interpolated (every frame has its own topology), so :func:`resample_video`
takes, for each new frame, the captured frame nearest in time and deforms it to
the interpolated pose by skinning, as surface generation does
(docs/method.md §5.4).
"""

from __future__ import annotations

import numpy as np

from mhvlib._checks import float_array
from mhvlib.errors import ParameterError
from mhvlib.skeleton import Pose
from mhvlib.skinning import relative_transforms
from mhvlib.video import Video3D

__all__ = ["resample_poses", "resample_times", "resample_video"]


def resample_times(n_frames: int, fps: float, new_fps: float) -> np.ndarray:
    """Source times (s) of every frame of the take replayed at ``new_fps``, ``(m,)``.

    The new take starts at the first frame and ends at or before the last.

    Examples
    --------
    >>> (resample_times(5, 120.0, 60.0) * 60).round(6).tolist()  # 4 steps of 1/120 s
    [0.0, 1.0, 2.0]
    """
    if not (np.isfinite(fps) and fps > 0 and np.isfinite(new_fps) and new_fps > 0):
        raise ParameterError(f"frame rates must be positive, got {fps!r} and {new_fps!r}")
    if n_frames < 1:
        raise ParameterError("a take to resample needs at least one frame")
    duration = (n_frames - 1) / fps
    n = int(np.floor(duration * new_fps + 1e-9)) + 1
    return np.arange(n) / new_fps


def resample_poses(root_positions: np.ndarray, rotations: np.ndarray, fps: float,
                   times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Poses at ``times`` (seconds from the first frame), from poses at ``fps``.

    Parameters
    ----------
    root_positions : (F, 3) float
    rotations : (F, J, 3) float
        Rotation vectors.
    fps : float
        The frame rate of the given poses.
    times : (m,) float
        Where to sample; clipped to the take's duration.

    Returns
    -------
    root_positions : (m, 3) float64
    rotations : (m, J, 3) float64

    Examples
    --------
    >>> root = np.array([[0.0, 0, 0], [1.0, 0, 0]])
    >>> rot = np.array([[[0.0, 0, 0]], [[0.0, 0, np.pi / 2]]])
    >>> r, q = resample_poses(root, rot, 1.0, np.array([0.5]))
    >>> r.round(3).tolist(), q.round(4).tolist()
    ([[0.5, 0.0, 0.0]], [[[0.0, 0.0, 0.7854]]])
    """
    from scipy.spatial.transform import Rotation, Slerp

    t = float_array(root_positions, (None, 3), "root_positions")
    r = float_array(rotations, (len(t), None, 3), "rotations")
    times = float_array(times, (None,), "times")
    if not (np.isfinite(fps) and fps > 0):
        raise ParameterError(f"fps must be positive, got {fps!r}")
    if len(t) == 0:
        raise ParameterError("no poses to resample")
    src = np.arange(len(t)) / float(fps)
    times = np.clip(times, 0.0, src[-1])
    if len(t) == 1:
        return np.repeat(t, len(times), axis=0), np.repeat(r, len(times), axis=0)
    root = np.stack([np.interp(times, src, t[:, d]) for d in range(3)], axis=1)
    out = np.empty((len(times), r.shape[1], 3))
    for j in range(r.shape[1]):
        out[:, j] = Slerp(src, Rotation.from_rotvec(r[:, j]))(times).as_rotvec()
    return root, out


def resample_video(video: Video3D, fps: float) -> Video3D:
    """The video replayed at ``fps``: interpolated poses, the nearest captured frame's mesh.

    Each new frame's pose is :func:`resample_poses` of the video's poses; its
    mesh is the captured frame nearest in time, skinned to that pose
    (:func:`mhvlib.skinning.skin_between`), so every frame keeps a captured
    surface and its own topology.

    Parameters
    ----------
    video : Video3D
    fps : float

    Returns
    -------
    Video3D
        ``floor(duration · fps) + 1`` frames at ``fps``.
    """
    times = resample_times(len(video), video.fps, fps)
    root, rot = resample_poses(video.root_translations, video.rotations, video.fps, times)
    frames = []
    for t, r, q in zip(times, root, rot):
        src = video.frames[min(round(t * video.fps), len(video) - 1)]
        pose = Pose(r, q)
        M = relative_transforms(video.skeleton, src.pose, pose)
        frames.append(src.skinned(M, pose))  # the source frame's faces and weights, shared
    return Video3D(tuple(frames), video.skeleton, float(fps), f"{video.name} @ {fps:g} fps")
