"""Clearance: bodies that touch without passing through each other (docs/method.md §5.5).

Contact points are brought together on the surfaces, but the rest of two
hands (a fingertip past the other palm), or a hand and the partner's body (a
low shake in front of a thigh), may still pass into the other mesh.  After
surface generation, every output frame is checked (:func:`pushes`): the
vertices of each performer that IK can move (the ``l_main`` chain and
everything below it) within ``reach`` of the other's mesh are tested against it:
inside where the whole mesh's winding number, counted exactly along rays up and
down from the vertex (:func:`mhvlib.queries.ray_winding_numbers`), is positive
(where the two rays disagree the mesh has a hole and the winding number of its
patch within ``reach`` decides), how deep and which way out by the patch's
closest point.  This costs a few milliseconds a frame.  The
deepest one inside says how far, and which way, the contact target must move
for that vertex to leave:

* inside the partner's **interest volume** (hand into hand): the two targets
  move apart, half the depth each, so the hands separate until they just touch
  (the contact points end the overlap's depth apart: coarse or ill-fitting hands
  trade a contact-point gap for no overlap); along the pair's contact normal (one
  direction per segment, so consecutive frames move alike), unless the deepest
  vertex leaves more than :data:`NORMAL_ANGLE_DEG` from it;
* inside the partner's **body** elsewhere (hand into thigh): both targets
  move, so the contact itself moves out of the body and stays made.

IK runs again on the moved targets and the frame is re-meshed, up to
``EditParams.clearance_iter`` times, until no movable vertex is deeper than
``EditParams.clearance`` inside the other; then the last move is bisected back
towards where the two still passed through, keeping the closest targets that
clear (:func:`clear_frames`), so the surfaces end touching rather than apart.  Where
the ends must touch at every disc and the rounds walked them sideways apart (a hand laid
at its captured angle on a rounded shoulder, whose way out turns from round to round),
:func:`settle` brings the two interest surfaces back together along their closest
approach, as far as they stay clear; and a disc whose move stands out from its segment's
(:func:`walked`: walked down the partner's arm) is cleared again from the segment's median
move, kept when it ends closer.  Parts IK cannot move (a torso in a torso) are left, and the
verdict reports them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib._arrays import bounds
from mhvlib.errors import ParameterError
from mhvlib.queries import orientation, ray_winding_numbers
from mhvlib.skeleton import Skeleton
from mhvlib.video import Frame

__all__ = ["NORMAL_ANGLE_DEG", "WALK_M", "Push", "clear_frames", "closest_approach",
           "movable_vertices", "points_inside", "pushes", "settle", "walked"]


def points_inside(points: np.ndarray, frame: Frame, reach: float = 0.05
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Which points are inside a closed mesh, and the mesh's surface patch near them.

    The patch is the mesh's faces with a vertex within ``reach`` of the points' bounding
    box, and the faces with a side longer than ``reach`` that meet that box (a coarse
    mesh's large triangles, which have no vertex near most of their points).  A point
    within ``reach`` of a mesh vertex, or of a point of such a large face (sampled at most
    ``reach / 2`` apart), is inside where the mesh's winding number is positive: the
    signed count of its faces crossed by the ray up the z axis, when the ray down counts
    the same (always, on a closed, consistently oriented mesh: exact, whatever its
    self-intersections, :func:`mhvlib.queries.ray_winding_numbers`), else the patch's
    winding number (libigl's fast winding number: a mesh with a hole on one of the rays).
    A point farther away counts as outside (a deeper penetration is not resolved by
    clearance; the report measures it).  On a mesh of faces no larger than ``reach`` (a
    captured body) the samples are its vertices.  The patch's winding number decided
    every point before (about 2 ms a call, 4x the rays): the same answers off the
    surface; a point on it is either side.

    Parameters
    ----------
    points : (n, 3) float
    frame : Frame
        A closed mesh.
    reach : float, default: 0.05

    Returns
    -------
    inside : (n,) bool
    patch : (m, 3) int64
        The patch's faces (indices into ``frame.vertices``).
    """
    return _points_inside(points, frame.vertices, frame.faces, reach)


def _points_inside(points: np.ndarray, V: np.ndarray, F: np.ndarray, reach: float,
                   rays: tuple[np.ndarray, np.ndarray] | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`points_inside` on a mesh's ``vertices (n, 3)`` and ``faces (m, 3)`` (a lazy
    frame's vertices read once); ``rays``: the points' :func:`ray_winding_numbers`, when
    the caller has counted them."""
    import igl
    from scipy.spatial import cKDTree

    from mhvlib._kernels import faces_meeting_box, faces_touching, in_box, longest_sides
    from mhvlib.meshing import surface_samples

    points = np.asarray(points, dtype=np.float64)
    inside = np.zeros(len(points), dtype=bool)
    if not len(points):
        return inside, F[:0]
    lo, hi = bounds(points)
    lo, hi = lo - reach, hi + reach
    # faces larger than reach (a coarse mesh): their inner points are near no vertex, so
    # they are sampled, and they join the patch where they meet its box
    large = longest_sides(V, F) > reach
    if large.any():
        meet = large & faces_meeting_box(V, F, lo, hi)
        S = np.concatenate([V[in_box(V, lo, hi)], surface_samples(V, F[meet], reach / 2)])
    else:
        S = V[in_box(V, lo, hi)]
    if not len(S):
        return inside, F[:0]
    d, _ = cKDTree(S).query(points, distance_upper_bound=reach)
    near = np.flatnonzero(np.isfinite(d))
    if not len(near):
        return inside, F[:0]
    lo, hi = bounds(points[near])
    lo, hi = lo - reach, hi + reach
    keep = faces_touching(F, in_box(V, lo, hi))
    if large.any():
        keep |= large & faces_meeting_box(V, F, lo, hi)
    patch = F[keep]
    P = points[near]
    # the rays up and down count the whole mesh's winding number exactly when it is closed
    # (and agree); where they differ a ray passes a hole: the patch's winding number decides
    up, down = ray_winding_numbers(V, F, P) if rays is None else (rays[0][near], rays[1][near])
    w = up.astype(np.float64)
    holed = up != down
    if holed.any():
        w[holed] = igl.fast_winding_number(V, patch, P[holed])
    inside[near] = w * orientation(V, F) > 0
    return inside, patch


def movable_vertices(frame: Frame, skeleton: Skeleton, main: np.ndarray) -> np.ndarray:
    """Vertices IK on ``main`` moves: dominant bone ``main[0]`` or below it, ``(n,)`` bool."""
    main = np.asarray(main, dtype=np.int64)
    if not len(main):
        raise ParameterError("l_main is empty: nothing can move")
    below = np.zeros(skeleton.n_joints, dtype=bool)
    below[int(main[0])] = True
    below[skeleton.descendants(int(main[0]))] = True
    return below[frame.bone_labels()]


@dataclass(frozen=True)
class Push:
    """How to move each performer's contact target so that its deepest movable vertex leaves.

    Attributes
    ----------
    vectors : tuple of (3,) float64
        Per performer, added to its contact target.
    depth : float
        The deepest movable vertex's depth inside the other body before, metres.
    """

    vectors: tuple[np.ndarray, ...]
    depth: float


NORMAL_ANGLE_DEG = 60.0
"""Hands in hands separate along the pair's contact normal when the deepest vertex's own way
out is within this many degrees of it (:func:`pushes`), else along that way out."""


def pushes(frames: Sequence[Frame], movable: Sequence[np.ndarray],
           interest: Sequence[np.ndarray], tolerance: float = 1e-3,
           margin: float = 5e-4, reach: float = 0.05,
           normal: np.ndarray | None = None, normal_angle: float = NORMAL_ANGLE_DEG,
           shares: Sequence[float] = (0.5, 0.5), others: Sequence[Frame] = ()) -> Push:
    """What each performer's contact target must do for the two frames to clear (module doc).

    Parameters
    ----------
    frames : (Frame, Frame)
    movable : ((n_0,) bool, (n_1,) bool)
        Per frame, the vertices IK can move (:func:`movable_vertices`).
    interest : ((n_0,) bool, (n_1,) bool)
        Per frame, its interest volume's vertices.
    tolerance : float, default: 1e-3
        Metres a vertex may be inside the other before it counts.
    margin : float, default: 5e-4
        Metres beyond the surface a pushed vertex is sent.
    reach : float, default: 0.05
        Metres around the tested vertices within which the partner's faces are searched
        (deeper penetrations are not resolved here).
    normal : (3,) float, optional
        The pair's contact normal, from the first end towards the second
        (:func:`~mhvlib.editing.track.pair_normal`): hands in hands separate along it,
        by the overlap's depth, when the deepest vertex's way out is within
        :data:`NORMAL_ANGLE_DEG` of it.  One direction for a whole segment, where the
        way out of the deepest vertex turns from frame to frame with the meshes, so the
        frames' moves follow each other (no jerk of clearance's own); the way out is kept
        for a vertex that leaves sideways (a fingertip past the side of the other hand),
        which along the normal would need the hands far apart.  Without it, the way out.
    normal_angle : float, default: :data:`NORMAL_ANGLE_DEG`
        Degrees between the way out and the normal up to which the normal is taken
        (180: always).
    shares : (float, float), default: (0.5, 0.5)
        How much of a separation each end makes (summing to 1): half each, or all of it
        by the end that moves when the other stays (:func:`~mhvlib.editing.track.closing_shares`);
        out of a partner's body only the ends with a share follow.
    others : sequence of Frame, optional
        Third bodies at the same instant (a group edit's other performers, §5.7): an
        end with a share whose movable vertex is inside one moves out of it alone.

    Returns
    -------
    Push
        Zero vectors and depth 0 when nothing movable is deeper than ``tolerance``.
    """
    import igl

    from mhvlib._kernels import in_box

    def deepest_inside(k: int, q: Frame):  # end k's deepest movable vertex inside q
        P, Q = frames[k].vertices, q.vertices  # read once (a lazy frame makes them)
        lo, hi = bounds(Q)
        lo, hi = lo - tolerance, hi + tolerance
        cand = np.flatnonzero(np.asarray(movable[k]) & in_box(P, lo, hi))
        if not len(cand):
            return None
        rays = ray_winding_numbers(Q, q.faces, P[cand])
        if not (rays[0].any() or (rays[0] != rays[1]).any()):
            return None  # wound around by nothing, no hole on the rays: none inside
        inside, faces = _points_inside(P[cand], Q, q.faces, reach, rays)
        cand = cand[inside]
        if not len(cand):
            return None
        d2, face, C = igl.point_mesh_squared_distance(P[cand], Q, faces)
        i = int(np.argmax(d2))
        depth = float(np.sqrt(d2[i]))
        if depth <= tolerance:
            return None
        out = C[i] - P[cand[i]]
        n = float(np.linalg.norm(out))
        return depth, out / n * (n + margin) if n > 1e-12 else np.zeros(3), faces[int(face[i])]

    vec = [np.zeros(3), np.zeros(3)]
    deepest, apart = 0.0, None
    for k in (0, 1):
        for q in others if shares[k] > 0 else ():  # a third body: this end leaves it alone
            hit = deepest_inside(k, q)
            if hit is not None:
                deepest = max(deepest, hit[0])
                vec[k] = vec[k] + hit[1]
        hit = deepest_inside(k, frames[1 - k])
        if hit is None:
            continue
        depth, push, corners = hit
        deepest = max(deepest, depth)
        if bool(np.asarray(interest[1 - k])[corners].any()):
            # into the partner's hand: the two separate, half each (seen from either
            # side it is the same overlap: the deeper view decides)
            if apart is None or depth > apart[0]:
                apart = (depth, k, push)
        else:  # out of the partner's body: the contact moves, the ends that move follow
            for j in (0, 1):
                if shares[j] > 0:
                    vec[j] = vec[j] + push
    along = None
    if apart is not None and normal is not None:  # end 0 leaves along −n, end 1 along +n
        n = np.asarray(normal, dtype=np.float64) * (1.0 if apart[1] == 1 else -1.0)
        if float(apart[2] @ n) >= np.cos(np.radians(normal_angle)) * float(
                np.linalg.norm(apart[2])):
            along = n
    if along is not None:
        k, full = apart[1], (apart[0] + margin) * along
        vec[k], vec[1 - k] = vec[k] + shares[k] * full, vec[1 - k] - shares[1 - k] * full
    elif apart is not None:
        _, k, push = apart
        vec[k] = vec[k] + shares[k] * push
        vec[1 - k] = vec[1 - k] - shares[1 - k] * push
    return Push((vec[0], vec[1]), deepest)


def clear_frames(made: Sequence[tuple], targets: Sequence[np.ndarray],
                 masks: Callable[[int, Frame], tuple[np.ndarray, np.ndarray]],
                 redo: Callable[[int, np.ndarray], tuple], tolerance: float = 1e-3,
                 iterations: int = 3, refine: int = 5, normal: np.ndarray | None = None,
                 normal_angle: float = NORMAL_ANGLE_DEG, shares: Sequence[float] = (0.5, 0.5),
                 others: Sequence[Frame] = (), touch: bool = False
                 ) -> tuple[list[tuple], list[np.ndarray], float]:
    """Move the contact targets and redo the frames until the two clear (module doc).

    Parameters
    ----------
    made : ((SurfaceFrame, residual), (SurfaceFrame, residual))
        One disc's generated frame per performer, as surface generation gives it.
    targets : ((3,), (3,))
        The contact targets they were made for.
    masks : callable
        ``masks(k, frame)`` gives performer ``k``'s movable and interest vertex masks.
    redo : callable
        ``redo(k, target)`` makes performer ``k``'s disc again for a new target (IK, then
        surface generation), returning ``(SurfaceFrame, residual)``.
    tolerance : float, default: 1e-3
    iterations : int, default: 3
        At most this many rounds (0: nothing is done).
    refine : int, default: 5
        Bisection steps back from the last move towards where the two still passed
        through, keeping the closest targets that clear: the deepest vertex decides a
        move, which may leave the rest of the surfaces apart.  Fewer when the targets
        are known to within a quarter of ``tolerance``.
    normal : (3,) float, optional
        The pair's contact normal (:func:`pushes`).
    normal_angle : float, default: :data:`NORMAL_ANGLE_DEG`
        See :func:`pushes`.  A frame still passing through when the rounds are spent
        (parts caught on both sides of the other: fingers round a hand, which along
        each way out only swap sides) is cleared again from the start along the normal
        whatever the angle (180), and the shallower of the two kept.
    shares : (float, float), default: (0.5, 0.5)
        See :func:`pushes`.
    others : sequence of Frame, optional
        Third bodies at this instant, see :func:`pushes`.
    touch : bool, default: False
        The two must touch here (every disc of a sliding contact): interest surfaces left
        apart by the rounds are brought back together as far as they stay clear
        (:func:`settle`).

    Returns
    -------
    made : list of (SurfaceFrame, residual)
    targets : list of (3,) float64
    depth : float
        The deepest movable vertex inside the other after the last round (``nan`` when
        ``iterations`` is 0: not measured).
    """
    made, targets = list(made), [np.asarray(t, dtype=np.float64) for t in targets]
    if int(iterations) <= 0:
        return made, targets, float("nan")

    given = (list(made), [t.copy() for t in targets])

    def test(m: list[tuple]) -> Push:
        frames = [x[0].frame for x in m]
        mv = [masks(k, f) for k, f in enumerate(frames)]
        return pushes(frames, [x[0] for x in mv], [x[1] for x in mv], tolerance, normal=normal,
                      normal_angle=normal_angle, shares=shares, others=others)

    push = test(made)
    best = (push.depth, list(made), [t.copy() for t in targets], push)
    last = None  # the targets before the last move, which still passed through
    for _ in range(int(iterations)):
        if push.depth <= tolerance:
            break
        last = [t.copy() for t in targets]
        moved = list(made)
        for k in (0, 1):
            if np.any(push.vectors[k]):
                targets[k] = targets[k] + push.vectors[k]
                moved[k] = redo(k, targets[k])
        made = moved
        push = test(made)
        if push.depth < best[0]:
            best = (push.depth, list(made), [t.copy() for t in targets], push)
    if push.depth > tolerance:  # out of rounds: the shallowest state met
        _, made, targets, push = best
        last = None
        if normal is not None and normal_angle < 180.0:
            # stuck: parts caught on both sides of the other (fingers round a hand) only
            # swap sides along each way out; apart along the normal frees both
            again = clear_frames(*given, masks, redo, tolerance, iterations, refine, normal,
                                 180.0, shares, others, touch)
            if again[2] < push.depth:
                return again
    if last is not None and push.depth <= tolerance:
        # the deepest vertex decided the move, and the rest may now stand apart: back
        # off towards where the two still passed through, as far as they stay clear
        lo, hi = last, targets
        for _ in range(refine):
            if max(float(np.linalg.norm(x - y)) for x, y in zip(lo, hi)) < 0.25 * tolerance:
                break  # closer than a quarter of the tolerance: as good as touching
            mid = [0.5 * (x + y) for x, y in zip(lo, hi)]
            trial = [redo(k, mid[k]) if not np.allclose(mid[k], targets[k]) else made[k]
                     for k in (0, 1)]
            p = test(trial)
            if p.depth <= tolerance:
                hi, made, targets, push = mid, trial, mid, p
            else:
                lo = mid
    if touch:
        made, targets, settled = settle(made, targets, masks, redo, test, shares, tolerance)
        push = push if settled is None else settled
    return made, targets, float(push.depth)


def closest_approach(frames: Sequence[Frame], interest: Sequence[np.ndarray]
                     ) -> tuple[float, np.ndarray]:
    """How far apart two interest volumes' surfaces are, and which way they would meet.

    The closest distance from either's interest vertices to the other's interest faces
    (the faces with every corner in it), and the unit direction from end 0's closest
    point towards end 1's.

    Parameters
    ----------
    frames : (Frame, Frame)
    interest : ((n_0,) bool, (n_1,) bool)

    Returns
    -------
    gap : float
        Metres; ``inf`` when a volume has no vertex or no face.
    direction : (3,) float64
        Zero when the two touch at a point (gap 0) or are out of reach.
    """
    import igl

    best, u = np.inf, np.zeros(3)
    for k in (0, 1):
        p, q = frames[k], frames[1 - k]
        P = p.vertices[np.asarray(interest[k], bool)]
        mask = np.asarray(interest[1 - k], bool)
        F = q.faces[mask[q.faces].all(axis=1)]
        if not len(P) or not len(F):
            return np.inf, np.zeros(3)
        d2, _, C = igl.point_mesh_squared_distance(P, q.vertices, F)
        i = int(np.argmin(d2))
        d = float(np.sqrt(d2[i]))
        if d < best:
            best = d
            way = C[i] - P[i]  # from end k's point to the other's
            u = (way / d if d > 0 else np.zeros(3)) * (1.0 if k == 0 else -1.0)
    return best, u


def settle(made: Sequence[tuple], targets: Sequence[np.ndarray],
           masks: Callable[[int, Frame], tuple[np.ndarray, np.ndarray]],
           redo: Callable[[int, np.ndarray], tuple], test: Callable[[list[tuple]], Push],
           shares: Sequence[float] = (0.5, 0.5), tolerance: float = 1e-3, steps: int = 5
           ) -> tuple[list[tuple], list[np.ndarray], Push | None]:
    """Bring two cleared frames' interest surfaces together where they stand apart.

    Each end with a share moves its contact target by its share of the closest approach
    (:func:`closest_approach`): the whole gap first, then bisected back over ``steps``
    as long as the two pass into each other deeper than ``tolerance``, every step from
    the targets given.  The closest targets that stay clear are kept; nothing changes when
    none does (a forearm resting on the partner's arm blocks the hand) or the surfaces
    already touch.

    Parameters
    ----------
    made, targets, masks, redo
        As :func:`clear_frames`.
    test : callable
        ``test(made)`` gives the :class:`Push` of a pair of frames (:func:`pushes`).
    shares : (float, float), default: (0.5, 0.5)
    tolerance : float, default: 1e-3
    steps : int, default: 5

    Returns
    -------
    made : list of (SurfaceFrame, residual)
    targets : list of (3,) float64
    push : Push or None
        The kept frames' test, None when nothing changed.
    """
    made, targets = list(made), [np.asarray(t, dtype=np.float64) for t in targets]

    def apart(m: list[tuple]) -> tuple[float, np.ndarray]:
        fr = [x[0].frame for x in m]
        return closest_approach(fr, [masks(k, f)[1] for k, f in enumerate(fr)])

    def along(u: np.ndarray, gap: float) -> tuple | None:
        """The closest clear state moving the targets along ``u`` by at most ``gap``,
        ``(made, targets, gap, push)``, or None."""
        lo, hi, s, best = 0.0, gap, gap, None
        for _ in range(max(1, int(steps))):
            trial_t = [t + sign[k] * shares[k] * s * u for k, t in enumerate(targets)]
            trial = [redo(k, trial_t[k]) if shares[k] > 0 else made[k] for k in (0, 1)]
            push = test(trial)
            if push.depth <= tolerance:
                g = apart(trial)[0]
                if best is None or g < best[2]:
                    best = (trial, trial_t, g, push)
                lo = s
                if s == hi:  # the whole way, clear: done
                    break
            else:
                hi = s
            s = 0.5 * (lo + hi)
        return best

    gap, u = apart(made)
    if not np.isfinite(gap) or gap <= tolerance or not np.any(u):
        return made, targets, None
    sign = (1.0, -1.0)  # end 0 moves along u, end 1 against it
    best = along(u, gap)
    if best is None or best[2] >= gap:
        return made, targets, None
    return best[0], best[1], best[3]


WALK_M = 0.02
"""Metres by which a disc's clearance move must stand out from the segment's before
:func:`walked` calls it walked off."""


def walked(moves: np.ndarray, least: float = WALK_M) -> tuple[np.ndarray, np.ndarray]:
    """The discs whose clearance move stands out from the segment's: walked off, not pushed.

    The moves of a segment's discs follow the overlap of its ends, which changes little
    from disc to disc; a disc whose rounds followed a way out that turned from round to
    round can end far from the others (a hand laid at its captured angle on a rounded
    shoulder, walked down the partner's arm).  A move farther from the segment's median
    move than ``least`` and three median deviations is walked; clearing that disc again
    from the median move is worth a try (:func:`mhvlib.editing.stages.retry_walked`).

    Parameters
    ----------
    moves : (n, 3) float
        Per disc, its cleared contact target less the one it was given.
    least : float, default: :data:`WALK_M`

    Returns
    -------
    walked : (n,) bool
    median : (3,) float64
        The segment's median move, each coordinate's.

    Examples
    --------
    >>> m = np.tile([0.01, 0.0, 0.0], (6, 1)); m[3] = [0.15, 0.05, 0.0]
    >>> np.flatnonzero(walked(m)[0]).tolist()
    [3]
    """
    M = np.asarray(moves, dtype=np.float64).reshape(-1, 3)
    if not len(M):
        return np.zeros(0, dtype=bool), np.zeros(3)
    mid = np.median(M, axis=0)
    off = np.linalg.norm(M - mid, axis=1)
    return off > max(float(least), 3.0 * float(np.median(off))), mid
