"""Motion editing: new discs along the axis, then poses by IK (docs/method.md §5.3, eq. 14-19).

Three steps per segment:

1. **The disc count** ``N_i`` lies in ``[min(N^A_i, N^B_i), max(N^A_i, N^B_i)]``
   (:func:`check_disc_count`); it is the new playback speed.
2. **Disc positions** ``s(1..N)`` on the axis normalised to ``[0, 1]``, with
   ``s(1) = 0`` and ``s(N) = 1`` fixed by posture editing
   (:func:`optimise_discs`).  Continuous contact (eq. 14-16) minimises, over
   the interior discs and every original ``c`` of the pair,

   ``Σ_k Σ_c w_c [ (s(k) − s^c(m_c(k)))² + λ (a(k) − a^c(m_c(k)))² ]``

   with ``m_c(k)`` the original disc nearest ``s(k)`` on the normalised axis
   (**Decision** of docs/method.md §5.3: correspondence on the normalised axis,
   recomputed until it no longer changes) and ``a = (N − 1)² Δ²s`` the
   second difference per unit of normalised time (``a^c`` with the
   original's ``N_c``).  Instantaneous contact (eq. 17-19) is the same with
   one original.  **Decisions**: squared norms, so that with the
   correspondences fixed the objective is a quadratic, minimised exactly by
   the (linear) conjugate gradient method, ``scipy.sparse.linalg.cg`` on its
   normal equations (the paper's minimiser, without the line searches of
   the non-linear variant: 20x faster here); the second differences are compared per unit of *time*,
   because the new segment plays in ``N`` frames what the original played
   in ``N_c`` (with ``N = N_c`` this is the paper's ``Δ²`` up to the
   constant folded into ``λ``); a penalty keeps the discs in order.
3. **From discs to poses** (:func:`disc_poses`): each disc's contact target on
   the edited contact curve, then IK of the attached contact point from the
   original frame nearest on the normalised axis, its ``l_main`` shifted by
   the posture edit blended along the segment (so IK starts close to the
   answer and consecutive frames solve alike), ``l_sub`` the frame's own plus
   the posture change.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.sparse.linalg import cg

from mhvlib.editing.track import ContactTrack, attached_point
from mhvlib.errors import ParameterError
from mhvlib.ik import solve_ik
from mhvlib.skeleton import Pose, Skeleton

__all__ = [
    "REACH_RETRY_M",
    "REACH_STEPS",
    "DiscPose",
    "DiscResult",
    "check_disc_count",
    "check_disc_counts",
    "contact_targets",
    "disc_energy",
    "disc_energy_system",
    "disc_poses",
    "disc_range",
    "disc_starts",
    "nearest_discs",
    "optimise_discs",
    "reachable_disc",
    "resample",
    "smooth_path",
    "solve_disc",
    "time_discs",
    "timed_targets",
    "with_delta",
]


def disc_range(n_a: int, n_b: int) -> tuple[int, int]:
    """``(min(N^A, N^B), max(N^A, N^B))``: the allowed common disc counts."""
    return min(int(n_a), int(n_b)), max(int(n_a), int(n_b))


def check_disc_count(n: int, n_a: int, n_b: int, segment: int | None = None) -> int:
    """``n`` as an int, or a :class:`ParameterError` that says what is wrong.

    A disc count ``N_i`` is a whole number in ``[min(N^A, N^B), max(N^A, N^B)]``
    (docs/method.md §5.3); ``13.0`` is accepted as 13, ``13.7`` is refused.
    """
    lo, hi = disc_range(n_a, n_b)
    where = "" if segment is None else f" of segment {segment + 1}"
    if isinstance(n, bool):
        raise ParameterError(f"disc counts N_i are integers; the N{where} is {n!r}")
    try:
        k = int(n)
        whole = float(n) == k
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"disc counts N_i are integers (whole numbers of frames); "
                             f"the N{where} is {n!r}") from None
    if not whole:
        raise ParameterError(f"disc counts N_i are integers (whole numbers of frames); the "
                             f"N{where} is {n!r}: choose a whole N in [{lo}, {hi}]")
    if not lo <= k <= hi:
        raise ParameterError(
            f"N = {n!r}{where} is outside [{lo}, {hi}] (the originals have {n_a} and {n_b} "
            f"discs); choose N between them (docs/method.md §5.3)")
    return k


def check_disc_counts(disc_counts: Sequence[int], ranges: Sequence[tuple[int, int]]
                      ) -> tuple[int, ...]:
    """Every segment's ``N_i`` checked against its originals' disc counts ``(N^A_i, N^B_i)``.

    Returns the checked counts, as ints; raises :class:`ParameterError` for a
    count that is not a whole number, is outside its range, or when there is
    not one count per segment.
    """
    if isinstance(disc_counts, (str, bytes)) or not hasattr(disc_counts, "__len__"):
        raise ParameterError(f"disc counts must be a sequence of whole numbers, one per "
                             f"segment, got {disc_counts!r}")
    if len(disc_counts) != len(ranges):
        raise ParameterError(f"{len(ranges)} segments but {len(disc_counts)} disc counts; give "
                             "one N_i per segment")
    return tuple(check_disc_count(n, na, nb, i)
                 for i, (n, (na, nb)) in enumerate(zip(disc_counts, ranges)))


def resample(s: np.ndarray, n: int) -> np.ndarray:
    """An original's disc positions replayed with ``n`` discs in the same time, ``(n,)``."""
    s = np.asarray(s, dtype=np.float64)
    return np.interp(np.linspace(0.0, 1.0, int(n)), np.linspace(0.0, 1.0, len(s)), s)


@dataclass(frozen=True, eq=False)
class DiscResult:
    """Outcome of :func:`optimise_discs`.

    Attributes
    ----------
    s : (N,) float64
        New disc positions on the normalised axis, ``s[0] = 0``, ``s[-1] = 1``.
    initial : (N,) float64
        The starting guess (the originals replayed with N discs, averaged).
    objective : float
        :func:`disc_energy` at ``s`` for ``correspondence`` (the order penalty excluded).
    rounds : int
        Correspondence updates.
    iterations : int
        CG iterations over all rounds.
    correspondence : tuple of (N,) int64
        Per original, the nearest original disc of each new disc.
    settled : bool
        The correspondence no longer changed (False: ``max_rounds`` ended an
        oscillation between two correspondences, and ``s`` is the last solve's).
    frames : (N,) float64 or None
        For discs that follow their original's own time instead of its axis
        (:func:`time_discs`): each new disc's place among the original discs, fractional.
    """

    s: np.ndarray
    initial: np.ndarray
    objective: float
    rounds: int
    iterations: int
    correspondence: tuple[np.ndarray, ...]
    settled: bool = True
    frames: np.ndarray | None = None


def time_discs(s: np.ndarray, n: int) -> DiscResult:
    """New discs that follow an original's own time, uniformly (docs/method.md §5.7).

    For an end whose timing is kept (``n`` equal to its own count: every disc its own
    frame) or that slides along its partner (a hand rubbing a shoulder goes back and forth
    along its axis, where disc positions, made non-decreasing, stand still and say nothing
    of its progress).  ``frames`` holds each new disc's fractional original disc,
    ``linspace(0, N_c − 1, n)``; ``s`` the original's positions there.

    Parameters
    ----------
    s : (N_c,) float
        The original's normalised disc positions.
    n : int
        At least 2.
    """
    s = np.asarray(s, dtype=np.float64)
    if int(n) < 2 or len(s) < 2:
        raise ParameterError(f"time_discs needs two discs or more, got n={n} of {len(s)}")
    frames = np.linspace(0.0, len(s) - 1.0, int(n))
    if int(n) == len(s):
        frames = np.arange(len(s), dtype=np.float64)
    new = np.interp(frames, np.arange(len(s), dtype=np.float64), s)
    return DiscResult(new, new.copy(), 0.0, 0, 0, (np.rint(frames).astype(np.int64),),
                      True, frames)


SMOOTH_FRAMES = 5
"""Frames of the moving average that smooths a sliding contact's path (:func:`smooth_path`)."""


def smooth_path(points: np.ndarray, frames: int = SMOOTH_FRAMES) -> np.ndarray:
    """A path of points averaged over ``frames`` consecutive ones (fewer at the ends, where
    the first and last points stay), ``(N, 3)``.

    A sliding contact's point, put on the partner's captured surface frame by frame,
    follows that surface's noise and the hand's per-frame fit (±1 cm on the CMU shoulder
    rub); a hand rubbing a shoulder moves smoothly over it (§5.7).
    """
    P = np.asarray(points, dtype=np.float64)
    h = max(int(frames), 1) // 2
    if len(P) < 3 or h == 0:
        return P.copy()
    out = P.copy()
    for j in range(1, len(P) - 1):
        w = min(h, j, len(P) - 1 - j)
        out[j] = P[j - w:j + w + 1].mean(axis=0)
    return out


def timed_targets(points: np.ndarray, frames: np.ndarray, start: np.ndarray,
                  end: np.ndarray) -> np.ndarray:
    """A contact curve replayed in its own time, ``(N, 3)``: the recorded contact points at the
    fractional discs ``frames`` (:func:`time_discs`), bent so that its ends land on the edited
    ``start`` and ``end`` as :func:`contact_targets` bends it.

    Parameters
    ----------
    points : (N_c, 3) float
        The recorded contact point of every original disc.
    frames : (N,) float
    start, end : (3,) float
    """
    P = np.asarray(points, dtype=np.float64)
    frames = np.asarray(frames, dtype=np.float64)
    idx = np.arange(len(P), dtype=np.float64)
    c = np.stack([np.interp(frames, idx, P[:, a]) for a in range(3)], axis=1)
    u = (frames / max(len(P) - 1.0, 1.0))[:, None]
    return c + (1 - u) * (np.asarray(start) - P[0]) + u * (np.asarray(end) - P[-1])


def _second_difference(n: int) -> np.ndarray:
    D = np.zeros((max(n - 2, 0), n))
    for k in range(n - 2):
        D[k, k:k + 3] = (1.0, -2.0, 1.0)
    return D


def nearest_discs(s: np.ndarray, original: np.ndarray) -> np.ndarray:
    """``m(k)``: the original disc nearest each new disc on the normalised axis, ``(N,) int64``.

    The correspondence of eq. 14-19 (docs/method.md §5.3, Decision).
    """
    s, o = np.asarray(s, dtype=np.float64), np.asarray(original, dtype=np.float64)
    return np.argmin(np.abs(s[:, None] - o[None, :]), axis=1)


def disc_energy_system(n: int, originals: Sequence[np.ndarray],
                       correspondence: Sequence[np.ndarray], lam: float = 0.01,
                       weights: Sequence[float] | None = None, active: np.ndarray | None = None,
                       order_penalty: float = 1e4) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 14-16 (two originals) or 17-19 (one) as a least-squares system ``‖A x − r‖²``.

    Over the interior discs ``x = s[1:N−1]`` (``s[0] = 0`` and ``s[N−1] = 1``
    are fixed), for fixed correspondences ``m_c``:

    ``E = Σ_c w_c [ Σ_k (s(k) − s^c(m_c(k)))² + λ Σ_k (a(k) − a^c(m_c(k) − 1))² ]
    + μ Σ_{k ∈ active} (s(k+1) − s(k))²``

    with ``a = (N − 1)² Δ²s`` the acceleration per unit of normalised time
    (``a^c`` with the original's own ``N_c``), and ``μ`` the order penalty on
    the gaps held open (``active``).  :func:`disc_energy` evaluates it,
    :func:`optimise_discs` minimises it.

    Parameters
    ----------
    n : int
        ``N_i`` (at least 3).
    originals : sequence of (N_c,) float
    correspondence : sequence of (N,) int
        ``m_c`` per original (:func:`nearest_discs`).
    lam : float, default: 0.01
    weights : sequence of float, optional
        ``w_c``; default: all 1.
    active : (N − 1,) bool, optional
        The gaps held open by the order penalty; default: none.
    order_penalty : float, default: 1e4

    Returns
    -------
    A : (rows, N − 2) float64
    r : (rows,) float64
    """
    orig = [np.asarray(o, dtype=np.float64) for o in originals]
    w = np.ones(len(orig)) if weights is None else np.asarray(weights, dtype=np.float64)
    D = _second_difference(n) * (n - 1) ** 2  # accelerations per unit normalised time
    d2 = [np.diff(o, 2) * (len(o) - 1) ** 2 for o in orig]
    Di, d_end = D[:, 1:-1], D[:, -1]  # s[0] = 0 and s[-1] = 1 are fixed
    eye = np.eye(n - 2)
    rows, rhs = [], []
    for wc, o, dd, mc in zip(w, orig, d2, correspondence):
        rows.append(np.sqrt(wc) * eye)
        rhs.append(np.sqrt(wc) * o[mc[1:-1]])
        if len(dd) and lam > 0:
            j = np.clip(mc[1:-1] - 1, 0, len(dd) - 1)
            rows.append(np.sqrt(wc * lam) * Di)
            rhs.append(np.sqrt(wc * lam) * (dd[j] - d_end))
    if active is not None and np.any(active):
        G = np.diff(np.eye(n), axis=0)  # consecutive gaps s[k+1] - s[k]
        rows.append(np.sqrt(order_penalty) * G[:, 1:-1][active])
        rhs.append(-np.sqrt(order_penalty) * G[:, -1][active])
    return np.concatenate(rows), np.concatenate(rhs)


def disc_energy(s: np.ndarray, originals: Sequence[np.ndarray], lam: float = 0.01,
                weights: Sequence[float] | None = None,
                correspondence: Sequence[np.ndarray] | None = None
                ) -> tuple[float, np.ndarray]:
    """The motion-editing energy of eq. 14-16 / 17-19 at disc positions ``s``, and its gradient.

    Parameters
    ----------
    s : (N,) float
        Disc positions on the normalised axis, ``s[0] = 0``, ``s[-1] = 1``.
    originals, lam, weights
        As :func:`disc_energy_system`.
    correspondence : sequence of (N,) int, optional
        Default: :func:`nearest_discs` of ``s``.

    Returns
    -------
    E : float
    gradient : (N − 2,) float64
        With respect to the interior discs ``s[1:-1]``.

    Examples
    --------
    >>> s = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    >>> round(disc_energy(s, [s])[0], 12)
    0.0
    """
    s = np.asarray(s, dtype=np.float64)
    if len(s) < 3:
        return 0.0, np.zeros(0)
    m = [nearest_discs(s, o) for o in originals] if correspondence is None else correspondence
    A, r = disc_energy_system(len(s), originals, m, lam, weights)
    res = A @ s[1:-1] - r
    return float(res @ res), 2.0 * (A.T @ res)


def optimise_discs(n: int, originals: Sequence[np.ndarray], lam: float = 0.01,
                   weights: Sequence[float] | None = None, max_rounds: int = 10,
                   order_penalty: float = 1e4) -> DiscResult:
    """New disc positions for ``n`` discs: the minimum of :func:`disc_energy`.

    With the correspondences fixed the energy is a quadratic
    (:func:`disc_energy_system`), minimised exactly by the linear conjugate
    gradient method on its normal equations; the correspondences are then
    recomputed (:func:`nearest_discs`) until they no longer change, and gaps
    that would let one disc overtake another are held open by the order
    penalty.

    Parameters
    ----------
    n : int
        Disc count ``N_i`` (at least 2).
    originals : sequence of (N_c,) float
        Each original's normalised disc positions (non-decreasing, 0 to 1).
    lam : float, default: 0.01
        ``λ``, the weight of the second-difference (kinematics) term.
    weights : sequence of float, optional
        ``w_c`` per original; default: all 1.
    max_rounds : int, default: 10
    order_penalty : float, default: 1e4
        Weight of the squared amount by which consecutive discs would swap.

    Examples
    --------
    >>> s = np.array([0.0, 0.1, 0.35, 0.7, 1.0])
    >>> bool(np.allclose(optimise_discs(5, [s]).s, s))
    True
    """
    n = int(n)
    if n < 2:
        raise ParameterError(f"a segment needs at least 2 discs, got {n}")
    orig = [np.asarray(o, dtype=np.float64) for o in originals]
    if not orig or any(o.ndim != 1 or len(o) < 2 for o in orig):
        raise ParameterError("originals must be one or more 1-D arrays of 2 or more positions")
    w = np.ones(len(orig)) if weights is None else np.asarray(weights, dtype=np.float64)
    if w.shape != (len(orig),) or np.any(w < 0) or not np.any(w > 0):
        raise ParameterError(f"weights must be {len(orig)} non-negative numbers, not all 0")
    if not np.isfinite(lam) or lam < 0:
        raise ParameterError(f"lam must be a non-negative number, got {lam!r}")
    init = sum(wc * resample(o, n) for wc, o in zip(w, orig)) / w.sum()
    init[0], init[-1] = 0.0, 1.0
    if n == 2:
        return DiscResult(init, init.copy(), 0.0, 0, 0, tuple(np.array([0, len(o) - 1])
                                                              for o in orig))
    G = np.diff(np.eye(n), axis=0)  # consecutive gaps s[k+1] - s[k]
    Gi, g_end = G[:, 1:-1], G[:, -1]

    def solve(m: list[np.ndarray], active: np.ndarray, x0: np.ndarray) -> tuple[np.ndarray, float,
                                                                               int]:
        """Minimise the quadratic of fixed correspondences and active order constraints."""
        A, r = disc_energy_system(n, orig, m, lam, w, active, order_penalty)
        steps = [0]
        x, _ = cg(A.T @ A, A.T @ r, x0=x0, rtol=1e-13, maxiter=20 * n,
                  callback=lambda _xk: steps.__setitem__(0, steps[0] + 1))
        res = A @ x - r
        return x, float(res @ res), steps[0]

    s = init.copy()
    m = [nearest_discs(s, o) for o in orig]
    iterations = rounds = 0
    settled = False
    for rounds in range(1, max_rounds + 1):  # noqa: B007
        active = np.zeros(n - 1, dtype=bool)
        x = s[1:-1]
        for _ in range(n):  # grow the set of gaps held open until no disc overtakes another
            x, _value, k = solve(m, active, x)
            iterations += k
            gaps = Gi @ x + g_end
            new = (gaps < 0) & ~active
            if not new.any():
                break
            active |= new
        s = np.concatenate([[0.0], x, [1.0]])
        m_new = [nearest_discs(s, o) for o in orig]
        settled = all(np.array_equal(a, b) for a, b in zip(m, m_new))
        if settled:
            break
        m = m_new
    s = np.maximum.accumulate(np.clip(s, 0.0, 1.0))
    value = disc_energy(s, orig, lam, w, m)[0]  # the energy of the result, without the penalty
    return DiscResult(s, init, value, rounds, iterations, tuple(m), settled)


def contact_targets(tracks: Sequence[ContactTrack], s: np.ndarray, starts: Sequence[np.ndarray],
                    ends: Sequence[np.ndarray], continuous: bool,
                    shares: Sequence[float] | None = None,
                    slide: np.ndarray | None = None) -> list[np.ndarray]:
    """Contact point targets of every new disc, per performer, ``(N, 3)`` each.

    Each performer's recorded contact curve (:meth:`ContactTrack.curve`) is
    replayed at the new positions ``s`` and bent so that its ends land on the
    edited start and end contact points (the shape of the recorded path,
    arcs included, is kept; with a straight path this is the MHV axis).  For
    continuous contact the two performers share one point: the mean of the
    two curves (their ends already coincide after posture editing), or, with
    ``shares`` (each end's part of closing the contact,
    :func:`~mhvlib.editing.track.closing_shares`), the curve of the end that stays
    weighted by the other's share: ``Σ_c (1 − share_c) curve_c``.

    Parameters
    ----------
    tracks : sequence of ContactTrack
    s : (N,) float
    starts, ends : sequence of (3,) float
        Edited contact points at the start and end disc, per performer.
    continuous : bool
    shares : (float, float), optional
        Default: half each (the mean).
    slide : (3,) float, optional
        A sliding continuous contact's normal (from the first end towards the second):
        the two curves close their gap along it only
        (:func:`~mhvlib.editing.track.meeting_points`, §5.7), so each keeps its own
        motion along the other's surface.
    """
    s = np.asarray(s, dtype=np.float64)
    out = []
    for tr, p0, p1 in zip(tracks, starts, ends):
        c = tr.curve(s)
        c0, c1 = tr.curve(np.array([0.0, 1.0]))
        out.append(c + (1 - s)[:, None] * (np.asarray(p0) - c0) + s[:, None] * (np.asarray(p1)
                                                                                  - c1))
    if continuous:
        from mhvlib.editing.track import meeting_points

        out = meeting_points(out, (0.5, 0.5) if shares is None else shares, slide)
    return out


@dataclass(frozen=True, eq=False)
class DiscPose:
    """The pose of one new disc.

    Attributes
    ----------
    pose : Pose
    source : int
        Index (within the segment) of the original disc IK started from.
    residual : float
        Distance of the contact point from its target after IK, metres.
    iterations : int
    start : Pose or None
        The pose IK started from (the original at ``source`` with the posture edit's
        changes blended in; None when not recorded).
    """

    pose: Pose
    source: int
    residual: float
    iterations: int
    start: Pose | None = None


def with_delta(pose: Pose, delta: tuple[np.ndarray, np.ndarray]) -> Pose:
    """``pose`` with a change of ``l_sub`` (root translation, rotations) added."""
    return Pose(pose.root_translation + delta[0], pose.rotations + delta[1])


def solve_disc(skeleton: Skeleton, init: Pose, track: ContactTrack, disc: int,
               target: np.ndarray, main: np.ndarray, ik_tol: float = 1e-7,
               ik_iter: int = 200,
               attachment: tuple[int, np.ndarray] | None = None,
               align: np.ndarray | None = None) -> DiscPose:
    """The pose of one new disc: IK of the contact point of ``disc`` onto ``target``.

    The one place the editors run inverse kinematics (docs/method.md §5.3 c):
    the point attached to the track's bone at ``disc``
    (:class:`~mhvlib.editing.track.ContactTrack`) is moved onto ``target`` by
    the ``l_main`` joints, from ``init``.

    Parameters
    ----------
    skeleton : Skeleton
    init : Pose
        Where IK starts (IK depends strongly on its start).
    track : ContactTrack
    disc : int
        The original disc whose attached point is driven.
    target : (3,) float
    main : (k,) int
        ``l_main``.
    ik_tol, ik_iter : float, int
        Passed to :func:`mhvlib.ik.solve_ik`.
    attachment : (int, (3,) float), optional
        Drive this bone's point instead of the track's at ``disc`` (a source frame from
        outside the segment: its own contact point on its surface).
    align : (3,) float, optional
        Turn the track's surface normal at ``disc`` (:attr:`ContactTrack.normals`)
        towards this world direction as well (facing contact, docs/method.md §5.6);
        ignored where the track has no normal or the attachment is on another bone.
    """
    bone, local = ((int(track.bones[disc]), track.local[disc]) if attachment is None
                   else (int(attachment[0]), np.asarray(attachment[1], dtype=np.float64)))
    normal = track.normal_at(disc) if bone == int(track.bones[disc]) else None
    pair = (None if align is None or normal is None
            else (normal, np.asarray(align, dtype=np.float64)))
    res = solve_ik(skeleton, init, bone, target, main, tol=ik_tol, max_iter=ik_iter,
                   local_point=local, align=pair)
    return DiscPose(res.pose, int(disc), res.residual, res.iterations, init)


REACH_RETRY_M = 1e-3
"""Metres: a disc that does not touch whose IK ends further than this from its target is
aimed again at the part of the way it reaches (:func:`reachable_disc`)."""

REACH_STEPS = 6
"""Bisection steps of :func:`reachable_disc` (the way's fraction to 1/64)."""


def reachable_disc(skeleton: Skeleton, init: Pose, track: ContactTrack, first: DiscPose,
                   target: np.ndarray, main: np.ndarray, ik_tol: float = 1e-7,
                   ik_iter: int = 200, reached: float = 1e-4) -> DiscPose:
    """A disc that does not touch, aimed at the part of the way to ``target`` it reaches
    (docs/method.md §5.3 c).

    Such a disc's target is a path (the contact point's captured path shifted towards the
    contact), not a contact.  When the arm cannot reach it, damped least squares ends at the
    closest pose it finds, which at full stretch is one that turns the wrist (up to 90° on the
    two-handed handshake's approach) for the last millimetres.  So the target is moved back
    along the way from where ``init`` puts the contact point, ``p0 + α (target − p0)``, to the
    largest ``α`` (bisection, :data:`REACH_STEPS` steps) whose IK lands within ``reached``.

    Parameters
    ----------
    skeleton : Skeleton
    init : Pose
        Where IK started (:func:`disc_starts`).
    track : ContactTrack
    first : DiscPose
        :func:`solve_disc`'s pose for the whole way, returned when no part of it is reached.
    target : (3,) float
    main : (k,) int
    ik_tol, ik_iter : float, int
    reached : float, default: 1e-4
        Metres.

    Returns
    -------
    DiscPose
        Its ``residual`` is the distance to ``target`` itself.
    """
    disc = int(first.source)
    bone, local = int(track.bones[disc]), track.local[disc]
    target = np.asarray(target, dtype=np.float64)
    p0 = attached_point(skeleton, init, bone, local)
    lo, hi, best = 0.0, 1.0, None
    for _ in range(REACH_STEPS):
        a = 0.5 * (lo + hi)
        dp = solve_disc(skeleton, init, track, disc, p0 + a * (target - p0), main, ik_tol,
                        ik_iter)
        if dp.residual <= reached:
            lo, best = a, dp
        else:
            hi = a
    if best is None:
        return first
    miss = float(np.linalg.norm(attached_point(skeleton, best.pose, bone, local) - target))
    return DiscPose(best.pose, disc, miss, best.iterations, init)


def disc_starts(skeleton: Skeleton, originals: Sequence[Pose], track: ContactTrack,
                main: np.ndarray, start: Pose, end: Pose,
                sub_delta: tuple[np.ndarray, np.ndarray], s: np.ndarray,
                with_end: bool = True, sources: Sequence[int] | None = None
                ) -> list[tuple[Pose, int]]:
    """Where IK of every new disc starts, and the original disc it drives (§5.3 c).

    The first disc starts from ``start``, the last (``with_end``) from ``end``, the
    others from the original frame nearest on the normalised axis (or ``sources[k]``,
    given: an end whose timing is kept starts every disc from its own frame, §5.7), its
    ``l_main`` shifted by the posture edit blended along the segment and ``l_sub``
    changed by ``sub_delta``.  Parameters as :func:`disc_poses`.
    """
    main = np.asarray(main, dtype=np.int64)
    d_st = start.rotations[main] - with_delta(originals[0], sub_delta).rotations[main]
    d_en = end.rotations[main] - with_delta(originals[-1], sub_delta).rotations[main]
    out = []
    n = len(s)
    for k in range(n):
        if k == 0:
            out.append((start, 0))
        elif k == n - 1 and with_end:
            out.append((end, track.n_discs - 1))
        else:
            j = track.nearest_disc(s[k]) if sources is None else int(sources[k])
            base = with_delta(originals[j], sub_delta)
            rot = np.array(base.rotations)
            rot[main] += (1 - s[k]) * d_st + s[k] * d_en
            out.append((base.replace(rotations=skeleton.clip(rot)), j))
    return out


def disc_poses(skeleton: Skeleton, originals: Sequence[Pose], track: ContactTrack,
               main: np.ndarray, start: Pose, end: Pose,
               sub_delta: tuple[np.ndarray, np.ndarray], s: np.ndarray, targets: np.ndarray,
               fixed_start: bool, ik_tol: float = 1e-7, ik_iter: int = 200,
               with_end: bool = True, align: Sequence[np.ndarray | None] | None = None,
               starts: Sequence[tuple[Pose, int]] | None = None) -> list[DiscPose]:
    """Poses of the new discs by IK (docs/method.md §5.3 c).

    Parameters
    ----------
    skeleton : Skeleton
    originals : sequence of Pose, length N_c
        The segment's original poses (in the edited placement, before posture editing).
    track : ContactTrack
    main : (k,) int
        ``l_main``.
    start, end : Pose
        Posture-edited start and end poses.
    sub_delta : ((3,), (J, 3))
        The posture edit's change of ``l_sub``, applied to every frame.
    s : (N,) float
    targets : (N, 3) float
        Contact point target per disc.
    fixed_start : bool
        The first disc is the previous segment's last pose: keep it as it is.
    ik_tol, ik_iter : float, int
        Passed to :func:`mhvlib.ik.solve_ik`.
    with_end : bool, default: True
        The last given disc is the segment's last (IK starts from ``end``);
        False when the caller solves the last disc itself.
    align : sequence of (3,) float or None, optional
        Per disc, the world direction its contact normal turns to (facing contact,
        :func:`solve_disc`), or None.
    starts : sequence of (Pose, int), optional
        :func:`disc_starts` of these arguments, when the caller has them already.
    """
    main = np.asarray(main, dtype=np.int64)
    if starts is None:
        starts = disc_starts(skeleton, originals, track, main, start, end, sub_delta, s,
                             with_end)
    out = []
    for k, (init, j) in enumerate(starts):
        if k == 0 and fixed_start:
            out.append(DiscPose(start, 0, 0.0, 0, start))
            continue
        out.append(solve_disc(skeleton, init, track, j, targets[k], main, ik_tol, ik_iter,
                              align=None if align is None else align[k]))
    return out
