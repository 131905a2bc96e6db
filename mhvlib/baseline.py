"""The baseline a user would try first: time warping of the hands, then a rigid fit.

To put two separately captured takes of one interaction together without the
method, one aligns them in time by **dynamic time warping** (DTW) of the
touching hands' trajectories, each expressed in its own body's frame (root at
the origin, facing turned away; :func:`body_frame_trajectory`), and then
places B by the **rigid planar motion** (a turn about z and a shift) that best
lays B's aligned hand path onto A's (:func:`mhvlib.editing.position.planar_procrustes`).
No pose is changed.  :func:`dtw_baseline` does this on A's timeline and
measures the result with the edit's own measures
(:func:`mhvlib.metrics.pair_metrics`), so the two can be compared.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib.editing.position import planar_procrustes
from mhvlib.errors import ParameterError
from mhvlib.interest import Interest
from mhvlib.metrics import PairMetrics, pair_metrics
from mhvlib.segmentation import interest_trajectory
from mhvlib.transforms import Rt_to_T, rotation_z
from mhvlib.video import Video3D

__all__ = ["BaselineResult", "body_frame_trajectory", "dtw_baseline", "dtw_path"]


def body_frame_trajectory(video: Video3D, interest: Interest) -> np.ndarray:
    """The interest point in the performer's own frame, ``(F, 3)``.

    Relative to the root joint and turned by minus the root's heading (the yaw
    of its x axis) about z, so that walking, standing elsewhere or facing
    elsewhere does not change it.
    """
    P = video.joint_positions()
    G = video.transforms()[:, 0]
    x = G[:, :3, 0]
    yaw = np.arctan2(x[:, 1], x[:, 0])
    rel = interest_trajectory(video, interest) - P[:, 0]
    c, s = np.cos(-yaw), np.sin(-yaw)
    return np.stack([c * rel[:, 0] - s * rel[:, 1], s * rel[:, 0] + c * rel[:, 1], rel[:, 2]],
                    axis=1)


def dtw_path(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The dynamic-time-warping alignment of two trajectories, ``(k, 2)`` index pairs.

    Euclidean cost, steps (1, 0), (0, 1), (1, 1); from ``(0, 0)`` to
    ``(len(a) − 1, len(b) − 1)``.

    Examples
    --------
    >>> dtw_path(np.array([[0.0], [1], [2]]), np.array([[0.0], [0], [1], [2]])).tolist()
    [[0, 0], [0, 1], [1, 2], [2, 3]]
    """
    if not len(a) or not len(b):
        raise ParameterError("dynamic time warping needs two non-empty trajectories")
    a = np.asarray(a, dtype=np.float64).reshape(len(a), -1)
    b = np.asarray(b, dtype=np.float64).reshape(len(b), -1)
    cost = np.linalg.norm(a[:, None] - b[None], axis=2)
    n, m = cost.shape
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            acc[i, j] = cost[i - 1, j - 1] + min(acc[i - 1, j], acc[i, j - 1], acc[i - 1, j - 1])
    path = [(n - 1, m - 1)]
    i, j = n, m
    while (i, j) != (1, 1):
        steps = ((i - 1, j - 1), (i - 1, j), (i, j - 1))
        i, j = min((s for s in steps if s[0] >= 1 and s[1] >= 1), key=lambda s: acc[s])
        path.append((i - 1, j - 1))
    return np.array(path[::-1], dtype=np.int64)


@dataclass(frozen=True, eq=False)
class BaselineResult:
    """What :func:`dtw_baseline` did and measured.

    Attributes
    ----------
    b_frames : (F, ) int64
        For each of A's frames in the range, the frame of B played with it.
    transform : (4, 4) float64
        The planar motion applied to B.
    metrics : PairMetrics
        On A's contact frames (indices into the range).
    """

    b_frames: np.ndarray
    transform: np.ndarray
    metrics: PairMetrics


def dtw_baseline(videos: Sequence[Video3D], interests: Sequence[Interest],
                 contact_frames: Sequence[int], ranges: Sequence[tuple[int, int]] | None = None
                 ) -> BaselineResult:
    """Align B to A by DTW of their hands in their own frames, place it by a planar fit.

    Parameters
    ----------
    videos : (Video3D, Video3D)
    interests : (Interest, Interest)
    contact_frames : sequence of int
        A's frames that should touch (e.g. a plan's contact frames of A).
    ranges : ((int, int), (int, int)), optional
        First and last frame of each take to align (a plan's ``frames``);
        default: the whole takes.

    Returns
    -------
    BaselineResult
    """
    a, b = videos
    ia, ib = interests
    (a0, a1), (b0, b1) = ranges if ranges is not None else ((0, len(a) - 1), (0, len(b) - 1))
    qa = body_frame_trajectory(a, ia)[a0:a1 + 1]
    qb = body_frame_trajectory(b, ib)[b0:b1 + 1]
    path = dtw_path(qa, qb)
    matched = np.zeros(len(qa), dtype=np.int64)
    for i in range(len(qa)):
        matched[i] = round(float(np.mean(path[path[:, 0] == i, 1])))
    b_frames = matched + b0
    pa = interest_trajectory(a, ia)[a0:a1 + 1]
    pb = interest_trajectory(b, ib)[b_frames]
    angle, shift = planar_procrustes(pb, pa)
    T = Rt_to_T(rotation_z(angle), np.array([shift[0], shift[1], 0.0]))
    placed = b.transformed(T)
    frames_a = [a.frames[f] for f in range(a0, a1 + 1)]
    frames_b = [placed.frames[f] for f in b_frames]
    cf = np.asarray(contact_frames, dtype=np.int64) - a0
    if cf.min() < 0 or cf.max() >= len(frames_a):
        raise ParameterError(f"contact frames {list(contact_frames)} are outside A's range "
                             f"{a0}..{a1}")
    pb_placed = interest_trajectory(placed, ib)[b_frames]
    m = pair_metrics(frames_a, frames_b, pa, pb_placed, cf, ia, ib, a, placed)
    return BaselineResult(b_frames, T, m)
