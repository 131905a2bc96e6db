"""Motions driven by joint-angle curves with controllable timing, range and frame count.

A motion is a list of key poses joined by motion segments.  Segment ``k``
runs from key ``k`` to key ``k + 1`` over ``n_k`` frames, and consecutive
segments share their boundary frame (docs/method.md §3), so a motion of segments
``(12, 11)`` has 22 frames.  Within a segment every joint's rotation vector
is interpolated by ``s = ease(t, bias)``: a smoothstep (zero speed at both
keys, so the motion is monotonic and reverses only at keys) whose ``bias``
moves the moment of peak speed earlier (``bias < 1``) or later (``> 1``): the
kinematics a Motion History Volume records in its disc spacing.

Angles of the presets are in degrees, about the performer's axes (x forward,
y left, z up); shoulder and elbow *flexion* raise the arm forward.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from mhvlib._checks import frozen
from mhvlib.errors import ParameterError
from mhvlib.skeleton import Skeleton

__all__ = [
    "Motion",
    "arm",
    "dap",
    "ease",
    "handshake",
    "high_five",
    "keyframe_motion",
    "punch",
    "push",
    "yield_back",
]


@dataclass(frozen=True, eq=False)
class Motion:
    """Poses over time.

    Attributes
    ----------
    rotations : (F, J, 3) float64
    root_translations : (F, 3) float64
    segment_frames : tuple of int
        Frames per segment (shared boundaries counted in both).
    name : str
    """

    rotations: np.ndarray
    root_translations: np.ndarray
    segment_frames: tuple[int, ...]
    name: str = "motion"

    @property
    def n_frames(self) -> int:
        return self.rotations.shape[0]

    def boundaries(self) -> tuple[int, ...]:
        """Frame index of every segment start and of the last frame."""
        b = [0]
        for n in self.segment_frames:
            b.append(b[-1] + n - 1)
        return tuple(b)


def ease(t: np.ndarray, bias: float = 1.0) -> np.ndarray:
    """Smoothstep of ``t ** bias``: 0 at 0, 1 at 1, zero speed at both ends, monotonic."""
    if not bias > 0:
        raise ParameterError(f"bias must be positive, got {bias!r}")
    s = np.clip(np.asarray(t, dtype=np.float64), 0.0, 1.0) ** bias
    return s * s * (3.0 - 2.0 * s)


def arm(side: str, flexion: float, elbow: float, adduction: float = 0.0,
        twist: float = 0.0) -> dict[str, tuple[float, float, float]]:
    """Key-pose entries for one arm, degrees.

    ``flexion`` raises the upper arm forward, ``elbow`` bends the forearm
    forward, ``adduction`` swings the arm towards the body's midline,
    ``twist`` turns the hand about the forearm.
    """
    s = -1.0 if side == "r" else 1.0
    d = np.pi / 180.0
    return {
        f"{side}_shoulder": (0.0, -flexion * d, -s * adduction * d),
        f"{side}_elbow": (0.0, -elbow * d, 0.0),
        f"{side}_wrist": (0.0, 0.0, -s * twist * d),
    }


def keyframe_motion(
    skeleton: Skeleton,
    keys: Sequence[Mapping[str, Sequence[float]]],
    segment_frames: Sequence[int],
    biases: Sequence[float] | None = None,
    base: Mapping[str, Sequence[float]] | None = None,
    name: str = "motion",
    straight: tuple[str, Sequence[str]] | None = None,
) -> Motion:
    """Interpolate key poses over motion segments.

    Parameters
    ----------
    skeleton : Skeleton
    keys : sequence of mappings joint name -> (3,) rotation vector (radians), length K + 1
    segment_frames : sequence of int, length K
        Frames of each segment, at least 2 each (the shared boundary counts in both).
    biases : sequence of float, length K, optional
        Timing of each segment (see :func:`ease`); default: 1.
    base : mapping, optional
        Rotations of joints that no key names; default: zero.
    straight : (joint, joints), optional
        Make ``joint`` (e.g. the hand's end) travel on the straight line between
        its key positions, with the same eased timing: each frame's
        interpolated angles are corrected by IK over ``joints``.  Without it a
        joint-space blend sweeps the hand along an arc.

    Returns
    -------
    Motion
        ``sum(segment_frames) - (K - 1)`` frames, root translation zero.
    """
    K = len(segment_frames)
    if K == 0 or len(keys) != K + 1:
        raise ParameterError(f"{K} segments need {K + 1} key poses, got {len(keys)}")
    if any(int(n) < 2 for n in segment_frames):
        raise ParameterError(f"every segment needs at least 2 frames, got {list(segment_frames)}")
    biases = [1.0] * K if biases is None else list(biases)
    if len(biases) != K:
        raise ParameterError(f"{K} segments need {K} biases, got {len(biases)}")
    J = skeleton.n_joints
    base_r = np.zeros((J, 3))
    for n, r in (base or {}).items():
        base_r[skeleton.index(n)] = r
    key_r = []
    for key in keys:
        r = base_r.copy()
        for n, v in key.items():
            r[skeleton.index(n)] = v
        key_r.append(r)
    key_r = [skeleton.clip(r) for r in key_r]
    pieces = []
    for k, n in enumerate(segment_frames):
        s = ease(np.linspace(0.0, 1.0, int(n)), biases[k])[:, None, None]
        seg = (1.0 - s) * key_r[k] + s * key_r[k + 1]
        if straight is not None:
            seg = _straighten(skeleton, seg, s[:, 0, 0], *straight)
        pieces.append(seg if k == 0 else seg[1:])
    rot = skeleton.clip(np.concatenate(pieces))
    return Motion(frozen(rot), frozen(np.zeros((len(rot), 3))),
                  tuple(int(n) for n in segment_frames), name)


def _straighten(skeleton: Skeleton, seg: np.ndarray, s: np.ndarray, joint: str,
                joints: Sequence[str]) -> np.ndarray:
    from mhvlib.ik import solve_ik
    from mhvlib.skeleton import Pose

    j = skeleton.index(joint)
    zero = np.zeros(3)
    p0 = skeleton.joint_positions(zero, seg[0])[j]
    p1 = skeleton.joint_positions(zero, seg[-1])[j]
    out = np.array(seg)
    for i in range(1, len(seg) - 1):
        target = (1.0 - s[i]) * p0 + s[i] * p1
        out[i] = solve_ik(skeleton, Pose(zero, seg[i]), j, target, joints, tol=1e-9).pose.rotations
    return out


RIGHT_ARM = ("r_hand_end", ("r_shoulder", "r_elbow"))
"""Straight-line option of :func:`keyframe_motion` for the right hand."""


def _relaxed(side: str = "l") -> dict[str, tuple[float, float, float]]:
    return arm(side, 8.0, 12.0)


def handshake(skeleton: Skeleton, segment_frames: Sequence[int] = (12, 11),
              start: tuple[float, float] = (45.0, 30.0), rise: float = 0.16, fall: float = 0.18,
              biases: Sequence[float] = (1.0, 1.0)) -> Motion:
    """Shaking hands: the right arm extended forward, the hand up then down (two segments).

    ``start`` is (shoulder flexion, elbow flexion) in degrees; the hand then
    rises ``rise`` metres straight up and falls ``fall`` metres straight down
    (the key poses are found by IK).  The palm faces the body's midline,
    where the partner's palm will be.
    """
    from mhvlib.ik import solve_ik
    from mhvlib.skeleton import Pose

    hand, joints = RIGHT_ARM
    first = {**_relaxed(), **arm("r", *start, adduction=8.0)}
    r0 = keyframe_motion(skeleton, [first, first], [2]).rotations[0]
    zero = np.zeros(3)
    p0 = skeleton.joint_positions(zero, r0)[skeleton.index(hand)]
    top = solve_ik(skeleton, Pose(zero, r0), hand, p0 + [0, 0, rise], joints).pose.rotations
    low = solve_ik(skeleton, Pose(zero, top), hand, p0 + [0, 0, rise - fall], joints).pose.rotations
    names = skeleton.names
    keys = [{n: r[i] for i, n in enumerate(names)} for r in (r0, top, low)]
    return keyframe_motion(skeleton, keys, segment_frames, biases, name="handshake",
                           straight=RIGHT_ARM)


def high_five(skeleton: Skeleton, segment_frames: Sequence[int] = (8,),
              start: tuple[float, float] = (30.0, 120.0), end: tuple[float, float] = (125.0, 5.0),
              bias: float = 1.0) -> Motion:
    """The right hand raised to meet a partner above head height (one segment).

    ``start`` and ``end`` are (shoulder flexion, elbow flexion); the hand is
    turned so that the palm faces forward at the top.
    """
    keys = [{**_relaxed(), **arm("r", f, e, adduction=5.0, twist=90.0)} for f, e in (start, end)]
    return keyframe_motion(skeleton, keys, segment_frames, [bias], name="high_five",
                           straight=RIGHT_ARM)


def punch(skeleton: Skeleton, segment_frames: Sequence[int] = (7,),
          guard: tuple[float, float] = (35.0, 115.0), strike: tuple[float, float] = (85.0, 5.0),
          bias: float = 1.4) -> Motion:
    """A straight right punch from the guard to full extension (one segment)."""
    keys = [{**_relaxed(), **arm("r", f, e, adduction=12.0)} for f, e in (guard, strike)]
    return keyframe_motion(skeleton, keys, segment_frames, [bias], name="punch",
                           straight=RIGHT_ARM)


def dap(skeleton: Skeleton, segment_frames: Sequence[int] = (7, 7),
        ready: tuple[float, float] = (30.0, 95.0), bump: tuple[float, float] = (70.0, 20.0),
        drop: tuple[float, float] = (25.0, 100.0), biases: Sequence[float] = (1.0, 1.0)) -> Motion:
    """A fist bump ("dap"): the fist forward to meet (segment 1), then dropped away (segment 2)."""
    keys = [{**_relaxed(), **arm("r", f, e, adduction=10.0)} for f, e in (ready, bump, drop)]
    return keyframe_motion(skeleton, keys, segment_frames, biases, name="dap",
                           straight=RIGHT_ARM)


def push(skeleton: Skeleton, segment_frames: Sequence[int] = (9,),
         start: tuple[float, float] = (40.0, 110.0), end: tuple[float, float] = (80.0, 15.0),
         bias: float = 1.0) -> Motion:
    """The right hand pushed forward from the chest (one segment, leading face ``+``)."""
    keys = [{**_relaxed(), **arm("r", f, e, adduction=10.0)} for f, e in (start, end)]
    return keyframe_motion(skeleton, keys, segment_frames, [bias], name="push",
                           straight=RIGHT_ARM)


def yield_back(skeleton: Skeleton, segment_frames: Sequence[int] = (9,),
               start: tuple[float, float] = (80.0, 15.0), end: tuple[float, float] = (45.0, 110.0),
               bias: float = 1.0) -> Motion:
    """The right hand drawn back towards the chest, yielding to a push (one segment)."""
    keys = [{**_relaxed(), **arm("r", f, e, adduction=10.0)} for f, e in (start, end)]
    return keyframe_motion(skeleton, keys, segment_frames, [bias], name="yield",
                           straight=RIGHT_ARM)
