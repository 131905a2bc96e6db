"""Phases of an interaction found in one performer's own motion (docs/method.md §7.2).

A take captured alone knows nothing of its partner, so the phases are read off
how the performer raises the hand that will touch, measured against their own
body: the **arm raise**

.. math::  r(t) = 1 + \\frac{z_{hand}(t) - z_{shoulder}(t)}{L_{arm}}

(:func:`arm_raise`) is 0 for an arm hanging straight down, 1 for an arm held
horizontal and 2 for an arm straight up, whatever the performer's position,
facing, size, tempo or frame rate.  An interaction is one excursion of it: the
hand rises from rest, stays up or turns at the top, and falls back.

:func:`find_phases`, on the smoothed raise of one take:

1. **Rest and excursion.**  The rest level is the raise's 5th percentile,
   at most :data:`REST_RAISE` (a take already raised from its first frame
   still has its arm *up*).  Every run of frames more than 0.1 arm lengths
   above rest is a gesture; the interaction is the highest one whose top lies
   in the template's ``raise_range`` (a wave over the head is not a handshake),
   or the highest of all when none does.  Around its top, the excursion is the
   run above the rest band (``rest + REST_BAND * (peak − rest)``), and the hand
   is *up* from its first to its last frame above ``rest + ACTIVE * (peak −
   rest)`` (a shake that dips between does not end it).  The excursion starts
   at the last frame before that still at rest, or the lowest frame before
   it, and ends likewise after it.
2. **Contact marks.**  An interaction whose contact lasts (a continuous
   command, table 1: the shake, the rest on a shoulder) touches from where the
   rise ends (the raise moves slower than ``SETTLE`` of its fastest rise) to
   where the final fall begins (the same, backwards); an interaction with one
   instant of contact (a slap) touches where the raise first reaches
   ``CONTACT_LEVEL`` of its span: on the way up, as captured high fives do
   (CMU 20/21: both hands at 93 % when they meet), leaving the arm some reach
   for the edit; a take that ends at the top of its reach was cut at the
   contact, which is its last frame.
3. **Phases.**  The template's phases fall on that timeline by their
   command: an instantaneous command touching at its end (``C+,+``,
   ``C+,0``) is the approach, from the excursion's start to the contact; a
   continuous one is the hold, from the first to the last contact mark; an
   instantaneous one touching at its start (``C−,−``, ``C0,−``) is the
   leaving, from the last contact to the excursion's end.  An optional phase
   is absent when the take has no rest on its side (it begins, or ends, with
   the hand up).
4. **Pieces.**  An instantaneous phase is one motion segment (only one of
   its frames touches); a hold is split into monotonic pieces by
   :func:`mhvlib.segmentation.segment_trajectory` (the shake up, the shake
   down), one command each.

:mod:`mhvlib.plan` then pairs two takes' phases, equalising the number of
pieces of a hold by merging the extra pieces (:func:`merge_pieces`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from mhvlib.errors import ParameterError, VideoError
from mhvlib.interest import Interest
from mhvlib.segmentation import Segment, interest_trajectory, line_fit, segment_trajectory
from mhvlib.templates import Phase, Template
from mhvlib.video import Video3D

__all__ = [
    "ACTIVE",
    "CONTACT_LEVEL",
        "REST_BAND",
    "REST_RAISE",
    "SETTLE",
    "SMOOTHING_S",
    "TakePhases",
    "arm_raise",
    "find_phases",
    "merge_pieces",
    "phase_role",
    "smoothed_raise",
]

REST_RAISE = 0.2
"""Arm raise (arm lengths) an arm hanging or swinging in a walk stays below."""
ACTIVE = 0.4
"""Fraction of the rest-to-peak span above which the hand counts as raised."""
REST_BAND = 0.1
"""Fraction of the span within which the hand counts as back at rest."""
SETTLE = 0.2
"""The rise has ended (and the fall not begun) where the raise moves slower than this
fraction of its fastest rise (fall)."""
CONTACT_LEVEL = 0.9
"""An instantaneous contact (a slap) is where the raise first reaches this fraction of its
span: on the way up, as in captured high fives, not at the top where the arm has no reach
left for the edit."""
SMOOTHING_S = 0.05
"""Standard deviation (seconds) of the Gaussian that smooths the raise."""


def arm_raise(video: Video3D, interest: Interest) -> np.ndarray:
    """How high the interest point is held, in arm lengths above hanging, ``(F,)``.

    ``1 + (z_point − z_shoulder) / L``, where the shoulder is the joint the
    interest's first bone hangs from (the upper arm, for
    :func:`~mhvlib.interest.find_hand`) and ``L`` the length of the chain
    from it to the interest point in the rest pose.

    Raises
    ------
    ParameterError
        The interest's first bone is the root (nothing to hang from).
    """
    sk = video.skeleton
    point = interest.point_index(sk)
    top = int(sk.parents[sk.index(interest.bones[0])])
    if top < 0:
        raise ParameterError(f"the interest {interest.bones} starts at the root; the arm raise "
                             "needs the joint its first bone hangs from")
    chain = [point]
    while chain[-1] != top:
        parent = int(sk.parents[chain[-1]])
        if parent < 0:
            raise ParameterError(f"the interest point {sk.names[point]} is not below "
                                 f"{sk.names[top]}")
        chain.append(parent)
    rest = sk.joint_positions(np.zeros((1, 3)), np.zeros((1, sk.n_joints, 3)))[0]
    length = float(np.linalg.norm(np.diff(rest[chain], axis=0), axis=1).sum())
    if length < 1e-6:
        raise ParameterError(f"the chain {sk.names[top]} → {sk.names[point]} has no length")
    P = video.joint_positions()
    return 1.0 + (P[:, point, 2] - P[:, top, 2]) / length


def phase_role(phase: Phase) -> str:
    """``"approach"``, ``"hold"`` or ``"leave"``: where a phase falls around the contact.

    Examples
    --------
    >>> from mhvlib.templates import template
    >>> [phase_role(p) for p in template("handshake").phases]
    ['approach', 'hold', 'leave']
    """
    c = phase.command
    if c.is_continuous:
        return "hold"
    return "approach" if c.uses_end else "leave"


@dataclass(frozen=True, eq=False)
class TakePhases:
    """Where one take's phases are (:func:`find_phases`).

    Attributes
    ----------
    name : str
        The take's name.
    template : Template
    raise_ : (F,) float64
        The smoothed arm raise.
    rest, peak, threshold : float
        Rest level, highest raise and the level above which the hand is up.
    excursion : (int, int)
        First and last frame of the excursion (rest to rest, or the take's ends).
    contact : (int, int)
        First and last frame of contact (equal for an instantaneous contact).
    phases : dict of str to tuple of Segment
        Per phase of the template present in the take, its motion segments
        (an absent optional phase is not a key).
    """

    name: str
    template: Template
    raise_: np.ndarray
    rest: float
    peak: float
    threshold: float
    excursion: tuple[int, int]
    contact: tuple[int, int]
    phases: dict[str, tuple[Segment, ...]]

    @property
    def segments(self) -> tuple[Segment, ...]:
        """Every segment, phase after phase."""
        return tuple(s for p in self.template.phases for s in self.phases.get(p.name, ()))

    def __str__(self) -> str:
        parts = [f"{name} {', '.join(f'{s.start}-{s.stop}' for s in segs)}"
                 for name, segs in self.phases.items()]
        return (f"{self.name}: {self.template.name}, raise {self.rest:.2f} → {self.peak:.2f} arm "
                f"lengths, contact frames {self.contact[0]}-{self.contact[1]}; "
                + "; ".join(parts))


def smoothed_raise(video: Video3D, interest: Interest) -> np.ndarray:
    """:func:`arm_raise` smoothed by a Gaussian of ``SMOOTHING_S`` seconds, ``(F,)``."""
    from scipy.ndimage import gaussian_filter1d

    r = arm_raise(video, interest)
    sigma = SMOOTHING_S * video.fps
    return gaussian_filter1d(r, sigma, mode="nearest") if sigma >= 0.3 else r


def _gesture_top(r: np.ndarray, rest: float, wanted: tuple[float, float]) -> int:
    """The frame of the highest top among the gestures (runs over ``rest + 0.1``) whose
    top lies in ``wanted``; the highest of all when none does."""
    up = r > rest + 0.1
    tops = []
    k = 0
    while k < len(r):
        if up[k]:
            j = k
            while j + 1 < len(r) and up[j + 1]:
                j += 1
            tops.append(k + int(np.argmax(r[k:j + 1])))
            k = j + 1
        else:
            k += 1
    fitting = [t for t in tops if wanted[0] <= r[t] <= wanted[1]]
    pool = fitting or tops or [int(np.argmax(r))]
    return max(pool, key=lambda t: r[t])


def find_phases(video: Video3D, interest: Interest, template: Template,
                frames: tuple[int, int] | None = None) -> TakePhases:
    """The template's phases in one take, from its own arm raise (rule in the module doc).

    Parameters
    ----------
    video : Video3D
    interest : Interest
        The touching hand (:func:`~mhvlib.interest.find_hand`).
    template : Template
    frames : (int, int), optional
        First and last frame to search (inclusive); default: the whole take.

    Raises
    ------
    VideoError
        The take has fewer than 3 frames, or the hand never rises from rest
        (no excursion of at least 0.1 arm lengths): the message says which
        take and what to do.
    ParameterError
        A template phase that is not optional is missing from the take.
    """
    F = len(video)
    lo, hi = (0, F - 1) if frames is None else (int(frames[0]), int(frames[1]))
    if not 0 <= lo < hi <= F - 1 or hi - lo < 2:
        raise VideoError(f"{video.name!r}: frames {lo}..{hi} are not a range of at least 3 of "
                         f"its {F} frames")
    r_all = smoothed_raise(video, interest)
    r = r_all[lo:hi + 1]
    n = len(r)
    rest = float(min(np.percentile(r, 5), REST_RAISE))
    peak_i = _gesture_top(r, rest, template.raise_range)
    peak = float(r[peak_i])
    span = peak - rest
    if span < 0.1:
        raise VideoError(
            f"{video.name!r}: the hand ({interest.point or interest.bones[-1]}) rises only "
            f"{span:.2f} arm lengths above rest in frames {lo}..{hi}; no {template.name} found. "
            "Check which hand touches (--hand or --interest on the command line) or give "
            "the frame range of the interaction")
    thr = rest + ACTIVE * span
    low = rest + REST_BAND * span
    x0 = x1 = peak_i  # the excursion: frames above the rest band around the peak ...
    while x0 > 0 and r[x0 - 1] > low:
        x0 -= 1
    while x1 < n - 1 and r[x1 + 1] > low:
        x1 += 1
    up = x0 + np.flatnonzero(r[x0:x1 + 1] >= thr)  # ... and, in it, the hand up
    a, b = int(up[0]), int(up[-1])
    before = np.flatnonzero(r[:a] <= low)
    s = int(before[-1]) if len(before) else int(np.argmin(r[:a + 1]))
    after = np.flatnonzero(r[b + 1:] <= low)
    e = b + 1 + int(after[0]) if len(after) else b + int(np.argmin(r[b:]))
    raised_first, raised_last = a == 0, b == n - 1
    roles = [phase_role(p) for p in template.phases]
    if "hold" in roles:
        v = np.gradient(r) * video.fps
        rise = float(v[s:a + 1].max()) if a > s else 0.0
        fall = float(-v[b:e + 1].min()) if e > b else 0.0
        k0 = np.flatnonzero(v[a:b + 1] <= SETTLE * rise)
        c0 = 0 if raised_first else (a + int(k0[0]) if len(k0) else peak_i)
        k1 = np.flatnonzero(-v[c0:b + 1] <= SETTLE * fall)
        c1 = n - 1 if raised_last else (c0 + int(k1[-1]) if len(k1) else peak_i)
        if c1 - c0 < 1:
            c0, c1 = max(0, c0 - 1), min(n - 1, c1 + 1)
    elif peak_i == n - 1:  # the take stops at the top of the reach: cut at the contact
        c0 = c1 = peak_i
    else:  # the hands meet on the way up, before the arm is at its fullest
        c0 = c1 = a + int(np.flatnonzero(r[a:peak_i + 1] >= rest + CONTACT_LEVEL * span)[0])
    P = interest_trajectory(video, interest)[lo:hi + 1]
    spans = {"approach": (s, c0), "hold": (c0, c1), "leave": (c1, e)}
    absent = {"approach": raised_first or c0 - s < 1, "leave": raised_last or e - c1 < 1,
              "hold": False}
    phases: dict[str, tuple[Segment, ...]] = {}
    for phase, role in zip(template.phases, roles):
        x, y = spans[role]
        if absent[role] and (phase.optional or y - x < 1):
            if not phase.optional:
                raise ParameterError(
                    f"{video.name!r}: the {template.name}'s {phase.name} ({phase.command}) is "
                    f"not in frames {lo}..{hi} (the hand is {'up' if role != 'hold' else 'still'}"
                    f" from the {'first' if role == 'approach' else 'last'} frame); give a "
                    "longer take or its segments")
            continue
        if role == "hold":
            pieces = segment_trajectory(P[x:y + 1]) if y - x >= 2 else (Segment(0, y - x),)
            phases[phase.name] = tuple(Segment(p.start + x + lo, p.stop + x + lo)
                                       for p in pieces)
        else:
            phases[phase.name] = (Segment(x + lo, y + lo),)
    return TakePhases(video.name, template, r_all, rest, peak, thr, (s + lo, e + lo),
                      (c0 + lo, c1 + lo), phases)


def merge_pieces(points: np.ndarray, pieces: tuple[Segment, ...], n: int
                 ) -> tuple[Segment, ...]:
    """``pieces`` merged down to ``n``, joining each time the two neighbours whose union is
    straightest (smallest deviation from its line, relative to its extent).

    Parameters
    ----------
    points : (F, 3) float
        The interest point per frame of the take.
    pieces : tuple of Segment
        Consecutive, sharing boundary frames.
    n : int
        At least 1.

    Examples
    --------
    >>> P = np.c_[np.r_[0:5, 5:10:1.0], np.zeros(10), np.zeros(10)]
    >>> [(s.start, s.stop) for s in merge_pieces(P, (Segment(0, 4), Segment(4, 9)), 1)]
    [(0, 9)]
    """
    if n < 1:
        raise ParameterError(f"cannot merge pieces down to {n}")
    out = list(pieces)
    while len(out) > n:
        costs = []
        for x, y in itertools.pairwise(out):
            seg = points[x.start:y.stop + 1]
            _, _, dev = line_fit(seg)
            extent = max(float(np.ptp(seg, axis=0).max()), 1e-9)
            costs.append(float(dev.max()) / extent)
        i = int(np.argmin(costs))
        out[i:i + 2] = [Segment(out[i].start, out[i + 1].stop)]
    return tuple(out)
