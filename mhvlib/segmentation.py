"""Motion segments: the interest point moves along a near-straight line (docs/method.md §3).

Consecutive segments share their boundary frame, so segments of ``n_1`` and
``n_2`` frames cover ``n_1 + n_2 - 1`` frames.

The automatic rule (:func:`segment_trajectory`), in three passes:

1. **Reversals.**  Walking forward from a segment's start ``s``, a frame
   ``k`` whose step ``p(k+1) - p(k)`` is longer than ``still`` and points
   backwards (negative dot product) against the chord ``p(k) - p(s)`` ends
   the segment.  The boundary is placed at the frame of the segment farthest
   along the chord (the turning point), which is robust to slow starts.
2. **Straightness.**  A segment whose points stray from their least-squares
   line by more than ``max(tolerance, rel_tolerance * extent)`` is split at the
   frame of largest deviation from its chord, recursively (Douglas-Peucker).
3. **Merging.**  A segment shorter than ``min_frames`` frames, or whose
   interest point travels less than ``min_extent`` metres, is merged into its
   shorter neighbour.

Manual segmentation: :func:`segments_from_boundaries` takes the boundary
frames the user chose.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib._checks import float_array
from mhvlib.errors import ParameterError, VideoError
from mhvlib.interest import Interest
from mhvlib.video import Video3D

__all__ = [
    "Segment",
    "interest_trajectory",
    "line_fit",
    "segment_trajectory",
    "segment_video",
    "segments_from_boundaries",
]


@dataclass(frozen=True)
class Segment:
    """Frames ``start`` to ``stop`` inclusive of one video."""

    start: int
    stop: int

    def __post_init__(self) -> None:
        if not 0 <= self.start < self.stop:
            raise ParameterError(
                f"a segment needs 0 <= start < stop, got {self.start}..{self.stop}")

    @property
    def n_frames(self) -> int:
        return self.stop - self.start + 1

    @property
    def frames(self) -> range:
        return range(self.start, self.stop + 1)


def interest_trajectory(video: Video3D, interest: Interest) -> np.ndarray:
    """The interest point ``p_int`` in every frame, ``(F, 3)``."""
    return video.joint_positions()[:, interest.point_index(video.skeleton)]


def line_fit(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares line through points, oriented from the first point to the last.

    Parameters
    ----------
    points : (n, 3) float

    Returns
    -------
    centroid : (3,) float64
    direction : (3,) float64, unit
    deviation : (n,) float64
        Distance of each point from the line.
    """
    P = float_array(points, (None, 3), "points")
    c = P.mean(axis=0)
    _, _, vt = np.linalg.svd(P - c, full_matrices=False)
    d = vt[0]
    if np.dot(P[-1] - P[0], d) < 0:
        d = -d
    rel = P - c
    dev = np.linalg.norm(rel - np.outer(rel @ d, d), axis=1)
    return c, d, dev


def _reversal_cuts(P: np.ndarray, still: float) -> list[int]:
    cuts = [0]
    s = 0
    k = 1
    n = len(P)
    while k < n - 1:
        chord = P[k] - P[s]
        step = P[k + 1] - P[k]
        if np.linalg.norm(step) > still and np.linalg.norm(chord) > still and step @ chord < 0:
            u = chord / np.linalg.norm(chord)
            along = (P[s:k + 1] - P[s]) @ u
            b = s + int(np.argmax(along))
            if b <= s:
                b = k
            cuts.append(b)
            s = b
            k = b + 1
            continue
        k += 1
    cuts.append(n - 1)
    return sorted(set(cuts))


def _straight_cuts(P: np.ndarray, a: int, b: int, tol: float, rel: float, min_frames: int
                   ) -> list[int]:
    seg = P[a:b + 1]
    _, _, dev = line_fit(seg)
    extent = np.linalg.norm(seg[-1] - seg[0])
    limit = max(tol, rel * extent)
    if dev.max() <= limit or b - a + 1 < 2 * min_frames - 1:
        return []
    chord = seg[-1] - seg[0]
    if np.linalg.norm(chord) < 1e-12:
        return []
    u = chord / np.linalg.norm(chord)
    r = seg - seg[0]
    off = np.linalg.norm(r - np.outer(r @ u, u), axis=1)
    lo, hi = min_frames - 1, len(seg) - min_frames
    m = a + lo + int(np.argmax(off[lo:hi + 1]))
    return (_straight_cuts(P, a, m, tol, rel, min_frames) + [m]
            + _straight_cuts(P, m, b, tol, rel, min_frames))


def segment_trajectory(
    points: np.ndarray,
    tolerance: float = 0.02,
    rel_tolerance: float = 0.15,
    min_frames: int = 3,
    min_extent: float = 0.02,
    still: float = 1e-4,
) -> tuple[Segment, ...]:
    """Split a trajectory into monotonic, near-straight motion segments (rule in the module doc).

    Parameters
    ----------
    points : (F, 3) float
        Interest point per frame, F >= 2.
    tolerance : float, default: 0.02
        Metres a segment's points may stray from its line ...
    rel_tolerance : float, default: 0.15
        ... or this fraction of the segment's extent, whichever is larger.
    min_frames : int, default: 3
    min_extent : float, default: 0.02
        Metres; segments that travel less are merged.
    still : float, default: 1e-4
        Steps shorter than this (metres) never start a reversal.

    Returns
    -------
    tuple of Segment
        Covering frames ``0 .. F-1``, consecutive ones sharing their boundary.
    """
    P = float_array(points, (None, 3), "points")
    if len(P) < 2:
        raise VideoError(f"segmentation needs at least 2 frames, got {len(P)}")
    if min_frames < 2:
        raise ParameterError(f"min_frames must be at least 2, got {min_frames}")
    cuts = _reversal_cuts(P, still)
    refined = [cuts[0]]
    for a, b in itertools.pairwise(cuts):
        refined += _straight_cuts(P, a, b, tolerance, rel_tolerance, min_frames) + [b]
    cuts = refined
    # merge short or small segments into their shorter neighbour
    while len(cuts) > 2:
        sizes = np.diff(cuts) + 1
        extents = np.array([np.ptp(P[a:b + 1] @ _unit(P[b] - P[a]), axis=0) if b > a else 0.0
                            for a, b in itertools.pairwise(cuts)])
        bad = np.flatnonzero((sizes < min_frames) | (extents < min_extent))
        if not len(bad):
            break
        i = int(bad[np.argmin(sizes[bad])])
        if i == 0:
            del cuts[1]
        elif i == len(sizes) - 1:
            del cuts[-2]
        else:
            del cuts[i if sizes[i - 1] <= sizes[i + 1] else i + 1]
    return tuple(Segment(a, b) for a, b in itertools.pairwise(cuts))


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v)
    return v / n if n > 1e-12 else np.array([1.0, 0.0, 0.0])


def segments_from_boundaries(boundaries: Sequence[int], n_frames: int) -> tuple[Segment, ...]:
    """Segments from user-chosen boundary frames.

    Parameters
    ----------
    boundaries : sequence of int
        Interior boundary frames (each shared by two segments), strictly
        increasing within ``(0, n_frames - 1)``; ``0`` and ``n_frames - 1`` may
        be included and are implied.
    n_frames : int

    Examples
    --------
    >>> [s.n_frames for s in segments_from_boundaries([11], 22)]
    [12, 11]
    """
    b = sorted(set(int(x) for x in boundaries) | {0, int(n_frames) - 1})
    if n_frames < 2:
        raise VideoError(f"segmentation needs at least 2 frames, got {n_frames}")
    if b[0] < 0 or b[-1] > n_frames - 1:
        raise ParameterError(f"boundaries must lie in [0, {n_frames - 1}], got {list(boundaries)}")
    return tuple(Segment(x, y) for x, y in itertools.pairwise(b))


def segment_video(video: Video3D, interest: Interest, boundaries: Sequence[int] | None = None,
                  **rule: float) -> tuple[Segment, ...]:
    """Motion segments of a video: automatic (keyword arguments of
    :func:`segment_trajectory`) or from user-given ``boundaries``."""
    if len(video) < 2:
        raise VideoError(
            f"video {video.name!r} has {len(video)} frame; segmentation needs 2 or more")
    if boundaries is not None:
        return segments_from_boundaries(boundaries, len(video))
    return segment_trajectory(interest_trajectory(video, interest), **rule)
