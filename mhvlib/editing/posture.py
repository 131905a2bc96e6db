"""Posture editing: the start and end postures of one segment (docs/method.md §5.2, eq. 6-12).

For each performer ``c`` the pose splits into ``l_main`` (the joints that
drive the interest volume) and ``l_sub`` (the root translation and the
other joints).  Posture editing changes ``l_sub`` once for the segment and
``l_main`` at the segment's start and end frames so that the contact points
meet:

``E = λ1 e_A + λ2 e_B + λ3 ρ(v^A_st − v^B_st) + λ4 ρ(v^A_end − v^B_end)``  (eq. 7-9)

``e_c = w_sub ‖Δl_sub‖² + w_main (‖Δl_st,main‖² + ‖Δl_end,main‖²)``       (eq. 6)

with the instantaneous forms keeping only the end terms (``+``, eq. 10-12)
or only the start terms (``−``).  For segments after the first the start
posture is fixed to the previous segment's result and only the end is free.

**Decisions** (where the paper is silent or cannot be taken literally):

* The pose-change terms are squared norms and the contact terms a smoothed
  norm ``ρ(d) = sqrt(‖d‖² + ε²) − ε``: a gradient-based minimiser needs a
  differentiable objective, and the paper's plain norm is not differentiable
  at ``Δl = 0`` where the unchanged pose sits.  The contact term keeps the
  norm's linear growth, so above a moderate ``λ3, λ4`` the minimum is exact
  contact (an exact penalty), not a compromise.
* Which parts of ``l_sub`` may change (:attr:`PostureWeights.sub_joints`):
  by default the torso joints between the root and ``l_main`` (spine and
  chest lean and turn) and the root translation in x, y; the legs and the
  root height stay, so the feet stay on the floor rather than the body
  floating or sinking to reach a partner of another height.
* Joint limits: a quadratic penalty outside the limit box during the
  minimisation, then the result is clipped to the limits.
* Minimiser: ``scipy.optimize.minimize(method="BFGS")`` (quasi-Newton) with
  the analytic gradient from :meth:`mhvlib.skeleton.Skeleton.jacobian`, in two
  passes: the contact norm smoothed over 1 cm first (well conditioned), then
  over ``epsilon`` from there.  The paper minimises by conjugate gradients
  (``PostureWeights(minimiser="CG")``); BFGS finds the same minimum (the
  handshake's objective equal to 9 digits) in a quarter of the iterations
  (segment 1: 57 against 250, 0.03 against 0.13 s; with facing terms 82
  against 683), because with a few dozen variables its dense inverse-Hessian
  estimate costs nothing and follows the contact penalty's curvature, which CG
  zigzags across.
* Beyond the paper: facing terms (eq. 12b, docs/method.md §5.6) turn the surface
  normals at the contact points towards aims that face each other
  (:func:`facing_energy`, ``PostureWeights.facing``); a side whose part stays
  (docs/method.md §5.2, ``closing_shares``) is given no variables; a performer's second
  hand is posed with its earlier contacts (docs/method.md §5.7): its side carries
  ``holds``, the bones of its earlier parts, whose chains' start and end rotations are
  variables too and whose frames the hold term keeps where they were
  (:meth:`PostureSide.held`, ``PostureWeights.timed_torso``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from mhvlib.contact import Command
from mhvlib.editing.track import ContactTrack, attached_point
from mhvlib.errors import ParameterError
from mhvlib.ik import FRAME_LOCAL
from mhvlib.skeleton import Pose, Skeleton

__all__ = [
    "PostureResult",
    "PostureSide",
    "PostureWeights",
    "edit_posture",
    "facing_energy",
    "limit_penalty",
    "make_side",
    "pose_change",
    "posture_energy",
    "posture_terms",
    "skip_posture",
    "smoothed_norm",
    "torso_joints",
]


MINIMISERS = ("BFGS", "CG")
"""The methods of ``scipy.optimize.minimize`` posture editing offers (PostureWeights.minimiser)."""


@dataclass(frozen=True)
class PostureWeights:
    """Weights and options of eq. 6-12.

    Attributes
    ----------
    lambdas : (4,) float, default: (1, 1, 10, 10)
        ``λ1`` (A's pose change), ``λ2`` (B's), ``λ3`` (start contact),
        ``λ4`` (end contact).  A contact weight of a few times the pose
        weights already gives exact contact (see the module doc).
    w_sub, w_main : float, default: 1, 1
        Weights of the ``l_sub`` and ``l_main`` changes in ``e_c`` (eq. 6).
    epsilon : float, default: 1e-3
        Metres; smoothing of the contact norm.
    limit_penalty : float, default: 1e3
        Weight of the squared violation of the joint limits.
    root_axes : str, default: "xy"
        Which root translation components ``l_sub`` may change ("" for none,
        "xyz" to let the body rise or sink).
    sub_joints : tuple of str, optional
        The joints of ``l_sub`` that may turn; default: :func:`torso_joints`.
    max_iter : int, default: 2000
    gtol : float, default: 1e-5
    facing : float, default: 0
        ``λ_f``: weight of the facing terms (the surface normals at the contact points
        opposed, :func:`facing_energy`, docs/method.md §5.6); 0 is the paper's objective.
    minimiser : {"BFGS", "CG"}, default: "BFGS"
        ``scipy.optimize.minimize``'s method: quasi-Newton, or the paper's conjugate
        gradients (the same minimum, about four times the iterations; module doc).
    timed_torso : bool, default: True
        A performer's later contact (a second hand, role ``"timed"``) is posed together
        with its earlier ones: its torso may lean, the earlier parts held where they are
        (docs/method.md §5.7).  False: the torso stays and the new part's chain alone moves.
    """

    lambdas: tuple[float, float, float, float] = (1.0, 1.0, 10.0, 10.0)
    w_sub: float = 1.0
    w_main: float = 1.0
    epsilon: float = 1e-3
    limit_penalty: float = 1e3
    root_axes: str = "xy"
    sub_joints: tuple[str, ...] | None = None
    max_iter: int = 2000
    gtol: float = 1e-5
    facing: float = 0.0
    minimiser: str = "BFGS"
    timed_torso: bool = True

    def __post_init__(self) -> None:
        if self.minimiser not in MINIMISERS:
            raise ParameterError(f"minimiser must be one of {MINIMISERS}, got {self.minimiser!r}")
        lam = tuple(float(x) for x in self.lambdas)
        if len(lam) != 4 or any(not np.isfinite(x) or x < 0 for x in lam):
            raise ParameterError(f"lambdas must be four non-negative numbers, got {self.lambdas!r}")
        object.__setattr__(self, "lambdas", lam)
        for name in ("w_sub", "w_main", "limit_penalty", "facing"):
            v = float(getattr(self, name))
            if not np.isfinite(v) or v < 0:
                raise ParameterError(f"{name} must be a non-negative number, got {v!r}")
        if not float(self.epsilon) > 0:
            raise ParameterError(f"epsilon must be positive, got {self.epsilon!r}")
        if set(self.root_axes) - set("xyz") or len(set(self.root_axes)) != len(self.root_axes):
            raise ParameterError(f"root_axes must be letters of 'xyz', got {self.root_axes!r}")
        if self.sub_joints is not None:
            object.__setattr__(self, "sub_joints", tuple(self.sub_joints))


def torso_joints(skeleton: Skeleton, main: np.ndarray) -> np.ndarray:
    """Joints strictly between the root and the ``l_main`` chain, ``(k,) int64``.

    For an arm these are the spine and chest: turning them leans the upper
    body towards the partner without lifting a foot.
    """
    first = int(np.min(main))
    anc = [int(j) for j in skeleton.ancestors(first) if int(j) not in set(main.tolist())]
    return np.array(sorted(j for j in anc if j != 0), dtype=np.int64)


@dataclass(frozen=True, eq=False)
class PostureSide:
    """One performer's part of a posture problem.

    Attributes
    ----------
    skeleton : Skeleton
    start, end : Pose
        The segment's first and last pose (in the edited placement).
    track : ContactTrack
        Its contact points (disc 0 and disc N-1 are used).
    main : (k,) int64
        ``l_main`` joint indices.
    sub : (m,) int64
        ``l_sub`` joints that may turn.
    root_axes : (r,) int64
        Root translation components that may change.
    vary_start, vary_end, vary_sub : bool
    aims : ((3,) float or None, (3,) float or None)
        World directions the contact normal at the start and the end disc is turned
        towards by the facing terms (docs/method.md §5.6), or None (no facing term).
    holds : tuple of Hold
        The performer's earlier parts kept in place while its torso changes
        (:mod:`mhvlib.editing.hold`, docs/method.md §5.7); their chains' start and end
        rotations are variables too when ``vary_sub``.
    hold_targets : tuple of ((3, 3) float, (3, 3) float)
        Per hold, the world points (:data:`mhvlib.ik.FRAME_LOCAL` of its bone) to keep at
        the start and at the end.
    """

    skeleton: Skeleton
    start: Pose
    end: Pose
    track: ContactTrack
    main: np.ndarray
    sub: np.ndarray
    root_axes: np.ndarray
    vary_start: bool
    vary_end: bool
    vary_sub: bool
    aims: tuple = (None, None)
    holds: tuple = ()
    hold_targets: tuple = ()

    @property
    def n_vars(self) -> int:
        n = (len(self.root_axes) + 3 * len(self.sub)) if self.vary_sub else 0
        return (n + 3 * len(self.main) * (int(self.vary_start) + int(self.vary_end))
                + self._n_hold())

    def _n_hold(self) -> int:
        """Variables of the held chains: a start and an end block each, with the torso."""
        return 6 * sum(len(h.chain) for h in self.holds) if self.vary_sub else 0

    def _hold_offset(self) -> int:
        return self.n_vars - self._n_hold()

    def _hold_blocks(self, x: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per hold, its chain's start and end rotations ``((k, 3), (k, 3))`` from ``x``."""
        if not (self.vary_sub and self.holds):
            return [(self.start.rotations[h.chain], self.end.rotations[h.chain])
                    for h in self.holds]
        i, out = self._hold_offset(), []
        for h in self.holds:
            k = 3 * len(h.chain)
            out.append((x[i:i + k].reshape(-1, 3), x[i + k:i + 2 * k].reshape(-1, 3)))
            i += 2 * k
        return out

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(d_root (3,), d_rot (J, 3), main_start (k, 3), main_end (k, 3))`` from ``x``."""
        i = 0
        d_root = np.zeros(3)
        d_rot = np.zeros((self.skeleton.n_joints, 3))
        if self.vary_sub:
            d_root[self.root_axes] = x[i:i + len(self.root_axes)]
            i += len(self.root_axes)
            d_rot[self.sub] = x[i:i + 3 * len(self.sub)].reshape(-1, 3)
            i += 3 * len(self.sub)
        k = 3 * len(self.main)
        ms = self.start.rotations[self.main]
        me = self.end.rotations[self.main]
        if self.vary_start:
            ms = x[i:i + k].reshape(-1, 3)
            i += k
        if self.vary_end:
            me = x[i:i + k].reshape(-1, 3)
        return d_root, d_rot, ms, me

    def poses(self, x: np.ndarray) -> tuple[Pose, Pose]:
        """The edited start and end poses for variables ``x``."""
        (r0, q0), (r1, q1) = self.pose_arrays(x)
        return Pose(r0, q0), Pose(r1, q1)

    def pose_arrays(self, x: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
        """:meth:`poses` as ``((root (3,), rotations (J, 3)), (root, rotations))`` arrays,
        without building (and validating) :class:`~mhvlib.skeleton.Pose` objects: the
        objective asks for them at every evaluation."""
        d_root, d_rot, ms, me = self.unpack(x)
        held = self._hold_blocks(x) if self.vary_sub and self.holds else ()
        out = []
        for w, (base, m) in enumerate(((self.start, ms), (self.end, me))):
            rot = base.rotations + d_rot
            rot[self.main] = m
            for h, blocks in zip(self.holds, held):
                rot[h.chain] = blocks[w]
            out.append((base.root_translation + d_root, rot))
        return out[0], out[1]

    def x0(self) -> np.ndarray:
        parts = []
        if self.vary_sub:
            parts.append(np.zeros(len(self.root_axes) + 3 * len(self.sub)))
        if self.vary_start:
            parts.append(self.start.rotations[self.main].ravel())
        if self.vary_end:
            parts.append(self.end.rotations[self.main].ravel())
        if self.vary_sub:
            for h in self.holds:
                parts += [self.start.rotations[h.chain].ravel(),
                          self.end.rotations[h.chain].ravel()]
        return np.concatenate(parts) if parts else np.zeros(0)

    def held(self, x: np.ndarray, which: str, arrays: tuple | None = None
             ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Per hold, its bone's frame points at the start or end, ``(3, 3)``, their targets
        ``(3, 3)`` and their Jacobian ``(3, 3, n_vars)`` (none unless ``vary_sub``: without
        a torso change the held chains do not move)."""
        if not (self.vary_sub and self.holds):
            return []
        start, end = self.pose_arrays(x) if arrays is None else arrays
        root, rot = start if which == "start" else end
        w = 0 if which == "start" else 1
        out, i = [], self._hold_offset()
        n_sub = len(self.root_axes) + 3 * len(self.sub)
        for h, targets in zip(self.holds, self.hold_targets):
            k = 3 * len(h.chain)
            wrt = np.concatenate([self.sub, h.chain])
            P, J = np.zeros((3, 3)), np.zeros((3, 3, self.n_vars))
            for r, local in enumerate(FRAME_LOCAL):
                P[r], Jfull = self.skeleton.point_jacobian(root, rot, h.bone, local, wrt)
                J[r, :, :len(self.root_axes)] = Jfull[:, -3:][:, self.root_axes]
                J[r, :, len(self.root_axes):n_sub] = Jfull[:, :3 * len(self.sub)]
                J[r, :, i + w * k:i + (w + 1) * k] = Jfull[:, 3 * len(self.sub):-3]
            out.append((P, np.asarray(targets[w], dtype=np.float64), J))
            i += 2 * k
        return out

    def contact(self, x: np.ndarray, which: str, arrays: tuple | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
        """Contact point at the start or end disc and its Jacobian ``(3, n_vars)``
        (``arrays``: :meth:`pose_arrays` of ``x``, when the caller has them)."""
        disc = 0 if which == "start" else self.track.n_discs - 1
        return self._attached(x, which, self.track.local[disc], arrays)

    def normal(self, x: np.ndarray, which: str, arrays: tuple | None = None
               ) -> tuple[np.ndarray, np.ndarray] | None:
        """The surface normal at the start or end disc's contact point, world, and its
        Jacobian ``(3, n_vars)``; None when the track has no normal there.

        A direction fixed to a bone turns with it: ``u = G(q + n) − G(q)`` for the
        contact point ``q`` and the bone-frame normal ``n``, so its Jacobian is the
        difference of the two points' (exact: the translation cancels).
        """
        disc = 0 if which == "start" else self.track.n_discs - 1
        n = self.track.normal_at(disc)
        if n is None:
            return None
        q = self.track.local[disc]
        arrays = self.pose_arrays(x) if arrays is None else arrays
        p1, J1 = self._attached(x, which, q + n, arrays)
        p0, J0 = self._attached(x, which, q, arrays)
        return p1 - p0, J1 - J0

    def _attached(self, x: np.ndarray, which: str, local: np.ndarray,
                  arrays: tuple | None = None) -> tuple[np.ndarray, np.ndarray]:
        start, end = self.pose_arrays(x) if arrays is None else arrays
        (root, rot), disc = (start, 0) if which == "start" else (end, self.track.n_discs - 1)
        b = int(self.track.bones[disc])
        wrt = self.__dict__.get("_wrt")
        if wrt is None:  # the joints the objective varies, as point_jacobian takes them
            wrt = np.concatenate([self.sub, self.main])
            object.__setattr__(self, "_wrt", wrt)
        p, Jfull = self.skeleton.point_jacobian(root, rot, b, local, wrt)
        J = np.zeros((3, self.n_vars))
        i = 0
        if self.vary_sub:
            J[:, :len(self.root_axes)] = Jfull[:, -3:][:, self.root_axes]
            i = len(self.root_axes)
            J[:, i:i + 3 * len(self.sub)] = Jfull[:, :3 * len(self.sub)]
            i += 3 * len(self.sub)
        k = 3 * len(self.main)
        main_cols = Jfull[:, 3 * len(self.sub):3 * len(self.sub) + k]
        if self.vary_start:
            if which == "start":
                J[:, i:i + k] = main_cols
            i += k
        if self.vary_end and which == "end":
            J[:, i:i + k] = main_cols
        return p, J


# --------------------------------------------------------------------------- the energies
def pose_change(side: PostureSide, x: np.ndarray, w_sub: float, w_main: float
                ) -> tuple[float, np.ndarray]:
    """``e_c`` of eq. 6 (eq. 10 when only one of the start and end is free), and its gradient.

    ``e_c = w_sub ‖Δl_sub‖² + w_main (‖l'_st,main − l_st,main‖² + ‖l'_end,main − l_end,main‖²)``

    Squared norms where the paper writes plain ones (docs/method.md §5.2: the
    plain norm has no gradient at ``Δl = 0``, where the unchanged pose sits).

    Parameters
    ----------
    side : PostureSide
    x : (side.n_vars,) float
        The side's variables (:meth:`PostureSide.x0` is the unchanged pose).
    w_sub, w_main : float

    Returns
    -------
    e : float
    gradient : (side.n_vars,) float64
    """
    g = np.zeros_like(x)
    e = 0.0
    i = 0
    if side.vary_sub:
        n = len(side.root_axes) + 3 * len(side.sub)
        e += w_sub * float(x[:n] @ x[:n])
        g[:n] = 2 * w_sub * x[:n]
        i = n
    k = 3 * len(side.main)
    for vary, base in ((side.vary_start, side.start), (side.vary_end, side.end)):
        if vary:
            d = x[i:i + k] - base.rotations[side.main].ravel()
            e += w_main * float(d @ d)
            g[i:i + k] = 2 * w_main * d
            i += k
    if side.vary_sub:  # the held chains (§5.7) change at the start and the end like l_main
        i = side._hold_offset()
        for h in side.holds:
            k = 3 * len(h.chain)
            for base in (side.start, side.end):
                d = x[i:i + k] - base.rotations[h.chain].ravel()
                e += w_main * float(d @ d)
                g[i:i + k] = 2 * w_main * d
                i += k
    return e, g


def limit_penalty(side: PostureSide, x: np.ndarray, weight: float) -> tuple[float, np.ndarray]:
    """Squared violation of the joint limits by the varied rotations, and its gradient.

    ``weight Σ_j ‖max(q_j − upper_j, 0) − max(lower_j − q_j, 0)‖²`` over the
    free joints (the torso's change is checked on the start pose).
    """
    sk = side.skeleton
    g = np.zeros_like(x)
    pen = 0.0
    i = 0
    blocks = []
    if side.vary_sub:
        i = len(side.root_axes)
        for j in side.sub:  # the torso's change is added to each frame: check the start
            blocks.append((i, j, side.start.rotations[j]))
            i += 3
    for vary in (side.vary_start, side.vary_end):
        if vary:
            for j in side.main:
                blocks.append((i, j, np.zeros(3)))
                i += 3
    if side.vary_sub:
        for h in side.holds:
            for _ in range(2):
                for j in h.chain:
                    blocks.append((i, j, np.zeros(3)))
                    i += 3
    for i0, j, base in blocks:
        q = x[i0:i0 + 3] + base
        over = np.maximum(q - sk.upper[j], 0.0) - np.maximum(sk.lower[j] - q, 0.0)
        pen += weight * float(over @ over)
        g[i0:i0 + 3] += 2 * weight * over
    return pen, g


def smoothed_norm(d: np.ndarray, epsilon: float, weight: float = 1.0
                  ) -> tuple[float, np.ndarray]:
    """``weight ρ(d)`` with ``ρ(d) = sqrt(‖d‖² + ε²) − ε``, and its gradient in ``d``.

    The contact terms ``λ3 ‖v^A_st − v^B_st‖`` and ``λ4 ‖v^A_end − v^B_end‖`` of
    eq. 7-9 and 11-12, smoothed at 0 so that the gradient exists where the
    contact points meet (docs/method.md §5.2).  ``ρ`` grows like the norm, so
    above moderate weights the minimum is exact contact.

    Examples
    --------
    >>> v, g = smoothed_norm(np.array([3.0, 4.0, 0.0]), 1e-9)
    >>> round(v, 6), g.round(3).tolist()
    (5.0, [0.6, 0.8, 0.0])
    """
    d = np.asarray(d, dtype=np.float64)
    r = float(np.sqrt(d @ d + epsilon**2))
    return weight * (r - epsilon), weight * d / r


def facing_energy(u: np.ndarray, aim: np.ndarray, weight: float = 1.0
                  ) -> tuple[float, np.ndarray]:
    """``weight (1 − u · aim)``: how far a contact normal is from the direction it is turned
    to, and its gradient in ``u`` (docs/method.md §5.6, eq. 12b).

    0 when the unit vectors agree, ``2 weight`` when opposed; ``weight θ²/2`` for a
    small angle ``θ`` between them.  The aims of the two ends face each other
    (:func:`~mhvlib.editing.track.facing_directions`).

    Examples
    --------
    >>> e, g = facing_energy(np.array([1.0, 0, 0]), np.array([0.0, 1, 0]), 2.0)
    >>> e, g.tolist()
    (2.0, [-0.0, -2.0, -0.0])
    """
    u = np.asarray(u, dtype=np.float64)
    aim = np.asarray(aim, dtype=np.float64)
    return weight * (1.0 - float(u @ aim)), -weight * aim


def posture_energy(x: np.ndarray, sides: Sequence[PostureSide], command: Command | str,
                   weights: PostureWeights, epsilon: float | None = None,
                   terms: dict | None = None) -> tuple[float, np.ndarray]:
    """The posture objective of eq. 7-9 (continuous) or 11-12 (instantaneous), and its gradient.

    ``E = Σ_c λ_c e_c + Σ_c P_c + λ3 ρ(v^A_st − v^B_st) + λ4 ρ(v^A_end − v^B_end)
    [+ λ_f Σ_c (1 − n^c_st · t^c_st) + λ_f Σ_c (1 − n^c_end · t^c_end)]
    [+ (λ_h / 3) Σ_c Σ_holds Σ_r ρ(h_r − h*_r) at the start and the end]``

    with ``e_c`` :func:`pose_change`, ``P_c`` :func:`limit_penalty` and ``ρ``
    :func:`smoothed_norm`; the start term only when the command touches at
    the start (``C0,0``, ``C+,−``, ``C−,·``), the end term only when it
    touches at the end.  The contact points ``v_c`` are the sides' tracked
    points at the first and last disc (:meth:`PostureSide.contact`).  The
    bracketed facing terms (:func:`facing_energy`) are the project's, not the
    paper's: with ``weights.facing > 0`` the surface normal ``n^c`` at each
    contact point (:meth:`PostureSide.normal`) is turned towards its aim ``t^c``
    (:attr:`PostureSide.aims`, directions that face each other), so the touching
    surfaces face (docs/method.md §5.6).  The second bracket, also the project's, holds a
    performer's earlier contacts while its torso leans for a later one (§5.7): the three
    frame points ``h_r`` of each held bone (:meth:`PostureSide.held`) stay at their
    captured ``h*_r``, with ``λ_h = max(λ3, λ4)``, an exact penalty as the contacts are.

    Parameters
    ----------
    x : (Σ n_vars,) float
        The sides' variables, concatenated in order.
    sides : sequence of PostureSide
        The two ends of the contact (A, B).
    command : Command or str
    weights : PostureWeights
        ``lambdas = (λ1, λ2, λ3, λ4)``: one pose weight per side, then the
        start and end contact weights.
    epsilon : float, optional
        Smoothing of ``ρ``; default: ``weights.epsilon``.
    terms : dict, optional
        Filled with each term's value: ``"pose 0"``, ``"pose 1"`` (``λ_c e_c``),
        ``"limits"``, ``"contact start"``, ``"contact end"``, ``"facing start"``,
        ``"facing end"``, ``"hold start"``, ``"hold end"`` (the used ones), summing to E.

    Returns
    -------
    E : float
    gradient : (Σ n_vars,) float64
    """
    terms = {} if terms is None else terms
    if len(sides) != 2:
        raise ParameterError(f"a contact has two ends, got {len(sides)} posture sides")
    cmd = Command.parse(command)
    eps = weights.epsilon if epsilon is None else epsilon
    lam_pose, lam_contact = weights.lambdas[:2], weights.lambdas[2:]
    cuts = np.cumsum([0] + [s.n_vars for s in sides])
    xs = [x[cuts[k]:cuts[k + 1]] for k in range(len(sides))]
    f = 0.0
    grads = []
    for k, (side, xc, lam) in enumerate(zip(sides, xs, lam_pose)):
        e, g = pose_change(side, xc, weights.w_sub, weights.w_main)
        f += lam * e
        terms[f"pose {k}"] = lam * e
        grads.append(lam * g)
    terms["limits"] = 0.0
    for k, (side, xc) in enumerate(zip(sides, xs)):
        p, gp = limit_penalty(side, xc, weights.limit_penalty)
        f += p
        terms["limits"] += p
        grads[k] = grads[k] + gp
    arrays = [side.pose_arrays(xc) for side, xc in zip(sides, xs)]
    for use, lam, which in ((cmd.uses_start, lam_contact[0], "start"),
                            (cmd.uses_end, lam_contact[1], "end")):
        if not use:
            continue
        if lam > 0:
            (va, Ja), (vb, Jb) = (side.contact(xc, which, ar)
                                  for side, xc, ar in zip(sides, xs, arrays))
            value, gd = smoothed_norm(va - vb, eps, lam)
            f += value
            terms[f"contact {which}"] = value
            grads[0] += gd @ Ja
            grads[1] += -gd @ Jb
        if weights.facing > 0:
            for k, (side, xc) in enumerate(zip(sides, xs)):
                aim = side.aims[0 if which == "start" else 1]
                normal = None if aim is None else side.normal(xc, which, arrays[k])
                if normal is None:
                    continue
                value, gu = facing_energy(normal[0], aim, weights.facing)
                f += value
                terms[f"facing {which}"] = terms.get(f"facing {which}", 0.0) + value
                grads[k] += gu @ normal[1]
    lam_hold = max(lam_contact) / 3  # each of a held bone's three points, as a contact's
    for k, (side, xc) in enumerate(zip(sides, xs)):
        for which in ("start", "end"):
            for P, T, J in side.held(xc, which, arrays[k]):
                for r in range(3):
                    value, gd = smoothed_norm(P[r] - T[r], eps, lam_hold)
                    f += value
                    terms[f"hold {which}"] = terms.get(f"hold {which}", 0.0) + value
                    grads[k] += gd @ J[r]
    return f, np.concatenate(grads)


@dataclass(frozen=True, eq=False)
class PostureResult:
    """Outcome of :func:`edit_posture`.

    Attributes
    ----------
    starts, ends : tuple of Pose
        Edited start and end postures per side (clipped to the joint limits).
    sub_deltas : tuple of ((3,) float64, (J, 3) float64)
        Per side, the change of ``l_sub`` (root translation, rotations) to
        apply to every frame of the segment.
    gap_start, gap_end : float
        Distance between the contact points at the start and end after editing, metres.
    gap_start_before, gap_end_before : float
        The same before editing.
    history : (k,) float64
        Objective value per iteration (the first before any step).
    path : (k, n_vars) float64
        The variables at each of those iterations (:func:`posture_terms` splits the
        objective along it).
    iterations : int
    converged : bool
    skipped : bool
        Posture editing was skipped (the postures are the inputs).
    """

    starts: tuple[Pose, ...]
    ends: tuple[Pose, ...]
    sub_deltas: tuple[tuple[np.ndarray, np.ndarray], ...]
    gap_start: float
    gap_end: float
    gap_start_before: float
    gap_end_before: float
    history: np.ndarray = field(default_factory=lambda: np.zeros(0))
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    iterations: int = 0
    converged: bool = True
    skipped: bool = False


def _split(sides: Sequence[PostureSide], x: np.ndarray) -> list[np.ndarray]:
    cuts = np.cumsum([0] + [s.n_vars for s in sides])
    return [x[cuts[k]:cuts[k + 1]] for k in range(len(sides))]


def _gaps(sides: Sequence[PostureSide], xs: Sequence[np.ndarray]) -> tuple[float, float]:
    a, b = sides
    return tuple(float(np.linalg.norm(a.contact(xs[0], w)[0] - b.contact(xs[1], w)[0]))
                 for w in ("start", "end"))


def _point(side: PostureSide, pose: Pose, disc: int) -> np.ndarray:
    return attached_point(side.skeleton, pose, int(side.track.bones[disc]),
                          side.track.local[disc])


def make_side(skeleton: Skeleton, start: Pose, end: Pose, track: ContactTrack,
              main: np.ndarray, weights: PostureWeights, vary_start: bool, vary_end: bool,
              vary_sub: bool) -> PostureSide:
    """The :class:`PostureSide` of one performer (``sub`` and root axes from ``weights``)."""
    main = np.asarray(main, dtype=np.int64)
    if weights.sub_joints is None:
        sub = torso_joints(skeleton, main)
    else:
        sub = skeleton.indices(weights.sub_joints)
        clash = set(sub.tolist()) & set(main.tolist())
        if clash:
            names = [skeleton.names[j] for j in sorted(clash)]
            raise ParameterError(f"sub_joints {names} are also l_main joints; a joint is one or "
                                 "the other")
    axes = np.array(["xyz".index(c) for c in weights.root_axes], dtype=np.int64)
    return PostureSide(skeleton, start, end, track, main, sub, axes, vary_start, vary_end,
                       vary_sub)


def edit_posture(sides: Sequence[PostureSide], command: Command | str,
                 weights: PostureWeights | None = None) -> PostureResult:
    """Minimise :func:`posture_energy` (eq. 7-9 or 11-12) by ``weights.minimiser`` (BFGS, or
    the paper's conjugate gradients).

    Two passes (docs/method.md §5.2): the contact norm smoothed over
    ``max(10 ε, 1 cm)`` first, then over ``ε`` from there.

    Parameters
    ----------
    sides : sequence of PostureSide
        The two ends of the contact, built by :func:`make_side`; their
        ``vary_*`` flags say which postures are free (e.g. the start is fixed
        after the first segment).
    command : Command or str
    weights : PostureWeights, optional

    Returns
    -------
    PostureResult
    """
    sides = tuple(sides)
    cmd = Command.parse(command)
    w = PostureWeights() if weights is None else weights

    def objective(x: np.ndarray, eps: float = w.epsilon) -> tuple[float, np.ndarray]:
        return posture_energy(x, sides, cmd, w, eps)

    x0 = np.concatenate([side.x0() for side in sides])
    if len(sides) != 2:
        raise ParameterError(f"a contact has two ends, got {len(sides)} posture sides")
    gap0 = _gaps(sides, _split(sides, x0))
    history, path = [objective(x0)[0]], [x0.copy()]
    if len(x0):
        def record(intermediate_result) -> None:
            history.append(float(intermediate_result.fun))
            path.append(np.array(intermediate_result.x))

        # continuation: the contact norm smoothed over 1 cm first (well conditioned: it
        # travels far in few steps), then over epsilon from there (exact contact)
        coarse = minimize(objective, x0, args=(max(10 * w.epsilon, 0.01),), jac=True,
                          method=w.minimiser, callback=record,
                          options={"maxiter": w.max_iter, "gtol": w.gtol})
        res = minimize(objective, coarse.x, jac=True, method=w.minimiser, callback=record,
                       options={"maxiter": w.max_iter, "gtol": w.gtol})
        x, iterations, converged = res.x, int(coarse.nit + res.nit), bool(res.success)
    else:
        x, iterations, converged = x0, 0, True
    xs = _split(sides, x)
    starts, ends = [], []
    for side, xc in zip(sides, xs):
        st, en = side.poses(xc)
        sk = side.skeleton
        starts.append(st.replace(rotations=sk.clip(st.rotations)))
        ends.append(en.replace(rotations=sk.clip(en.rotations)))
    gap = (float(np.linalg.norm(_point(sides[0], starts[0], 0) - _point(sides[1], starts[1], 0))),
           float(np.linalg.norm(_point(sides[0], ends[0], -1) - _point(sides[1], ends[1], -1))))
    deltas = tuple(side.unpack(xc)[:2] for side, xc in zip(sides, xs))
    return PostureResult(tuple(starts), tuple(ends), deltas, gap[0], gap[1], gap0[0], gap0[1],
                         np.array(history), np.array(path), iterations, converged)


def posture_terms(result: PostureResult, sides: Sequence[PostureSide], command: Command | str,
                  weights: PostureWeights | None = None) -> dict[str, np.ndarray]:
    """The objective of :func:`edit_posture` split into its terms at every iteration.

    Evaluated with the final smoothing ``ε`` (the first pass minimised a norm smoothed
    over ``max(10 ε, 1 cm)``, so there the terms sum to slightly more than its history).

    Returns
    -------
    dict of str -> (k,) float64
        ``"pose 0"``, ``"pose 1"`` (``λ1 e_A``, ``λ2 e_B``), ``"limits"`` and the contact
        terms the command uses (``"contact start"``, ``"contact end"``).
    """
    w = PostureWeights() if weights is None else weights
    rows = []
    for x in result.path:
        t: dict = {}
        posture_energy(x, sides, command, w, w.epsilon, t)
        rows.append(t)
    return {k: np.array([r[k] for r in rows]) for k in (rows[0] if rows else {})}


def skip_posture(sides: Sequence[PostureSide]) -> PostureResult:
    """The identity posture edit (the paper skipped posture editing for the high five)."""
    sides = tuple(sides)
    g = _gaps(sides, [side.x0() for side in sides])
    zeros = tuple((np.zeros(3), np.zeros((side.skeleton.n_joints, 3))) for side in sides)
    return PostureResult(tuple(side.start for side in sides), tuple(side.end for side in sides),
                         zeros, g[0], g[1], g[0], g[1], skipped=True)
