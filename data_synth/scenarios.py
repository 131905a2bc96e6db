"""The paper's experiments (docs/method.md §6) and table 1's other actions, as data.

Each scenario captures two performers *separately* (each in its own take,
with its own placement, facing and timing), as the paper's studio did, and
carries what the editor must supply: the command per segment pair, the
chosen disc count ``N_i`` per segment, and the interest volumes.  The
placements are chosen so that simultaneous playback is visibly inconsistent:
the hands are far apart in space and out of step in time.

Performer A stands at the origin facing +x; B stands across from A facing
roughly -x, offset sideways and turned a little, so both the position and
the facing disagree with a consistent contact.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from data_synth import motions
from data_synth.capture import placement, record
from data_synth.performer import make_performer
from mhvlib.interest import Interest
from mhvlib.parts import find_part
from mhvlib.segmentation import Segment
from mhvlib.video import Video3D

__all__ = ["SCENARIOS", "Scenario", "Separately", "cmu_handshake", "cmu_high_five", "dap",
           "hand_on_shoulder", "handshake", "high_five", "punch", "push"]


@dataclass(frozen=True)
class Scenario:
    """Two separately captured videos and the edit the paper applies to them.

    Attributes
    ----------
    name : str
    videos : (Video3D, Video3D)
        A and B (also :attr:`a`, :attr:`b`).
    commands : tuple of str
        One editing command per segment pair (docs/method.md §4), e.g. ``("C0,0", "C0,0")``.
    disc_counts : tuple of int
        The chosen common disc count ``N_i`` per segment (docs/method.md §5.3).
    interests : (Interest, Interest)
    segment_frames : (tuple of int, tuple of int)
        Per performer, how many frames each motion segment was generated with
        (for checking automatic segmentation; the library never reads them).
    lateral : str, (3,) array or a pair of them
        Lateral direction of a ``0`` contact face: ``"palm"`` (the palm normal),
        or vectors (e.g. towards the partner, for skeletons without a palm).
    description : str
    segments : (sequence of Segment or None, ...), default: (None, None)
        Per performer, the motion segments to edit (None: automatic
        segmentation); real takes give them because their phases are known
        (data/cmu/README.md).
    skip_posture : bool
        Posture editing is skipped for this experiment (the paper's high five).
    """

    name: str
    videos: tuple[Video3D, Video3D]
    commands: tuple[str, ...]
    disc_counts: tuple[int, ...]
    interests: tuple[Interest, Interest]
    segment_frames: tuple[tuple[int, ...], tuple[int, ...]]
    lateral: object = "palm"
    description: str = ""
    segments: tuple = (None, None)
    skip_posture: bool = False

    @property
    def a(self) -> Video3D:
        return self.videos[0]

    @property
    def b(self) -> Video3D:
        return self.videos[1]


def handshake(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
              fps: float = 10.0) -> Scenario:
    """The paper's §3.1: a handshake between a 180 cm and a 110 cm performer.

    A (180 cm) and B (a 155 cm performer scaled by 0.7: 108.5 cm) each shake
    the right arm up and down: A in segments of 12 and 11 frames, B in 16
    and 12, with different ranges of motion and timing.  Command ``C0,0`` on
    both segments (the palms, side faces, touch while moving together);
    chosen ``N = (13, 11)``.
    """
    pa = make_performer(1.80, name="A (180 cm)")
    pb = make_performer(1.55, scale=0.7, name="B (155 cm x 0.7)")
    ma = motions.handshake(pa.skeleton, (12, 11), start=(42, 30), rise=0.15, fall=0.18,
                           biases=(1.0, 0.8))
    mb = motions.handshake(pb.skeleton, (16, 12), start=(40, 40), rise=0.21, fall=0.17,
                           biases=(1.35, 1.0))
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(1.05, -0.25, 195.0), seed + 1, resolution, name="B")
    return Scenario("handshake", (a, b), ("C0,0", "C0,0"), (13, 11),
                    (pa.hand("r"), pb.hand("r")), (ma.segment_frames, mb.segment_frames), "palm",
                    "Handshake (paper §3.1): 180 cm and 110 cm performers shake hands, C0,0.")


def high_five(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
              fps: float = 10.0) -> Scenario:
    """The paper's §3.2: a high five between a 168 cm and a 170 cm performer.

    Each raises the right hand in one segment: A in 8 frames, B in 13.
    Command ``C+,+`` (both leading faces meet at the end of the motion);
    chosen ``N = 8``.
    """
    pa = make_performer(1.68, name="A (168 cm)")
    pb = make_performer(1.70, name="B (170 cm)")
    ma = motions.high_five(pa.skeleton, (8,), start=(30, 120), end=(125, 5), bias=0.9)
    mb = motions.high_five(pb.skeleton, (13,), start=(25, 125), end=(118, 12), bias=1.3)
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(1.1, 0.2, 170.0), seed + 1, resolution, name="B")
    return Scenario("high_five", (a, b), ("C+,+",), (8,), (pa.hand("r"), pb.hand("r")),
                    (ma.segment_frames, mb.segment_frames), "palm",
                    "High five (paper §3.2): 168 cm and 170 cm performers, C+,+.")


def push(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
         fps: float = 10.0) -> Scenario:
    """``C+,−``: A pushes forward while B's hand yields backward (continuous contact)."""
    pa = make_performer(1.75, name="A (175 cm)")
    pb = make_performer(1.65, name="B (165 cm)")
    ma = motions.push(pa.skeleton, (9,))
    mb = motions.yield_back(pb.skeleton, (11,), bias=1.2)
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(1.0, 0.15, 185.0), seed + 1, resolution, name="B")
    return Scenario("push", (a, b), ("C+,-",), (10,), (pa.hand("r"), pb.hand("r")),
                    (ma.segment_frames, mb.segment_frames), "palm",
                    "Push: A's leading face meets B's trailing face, C+,−.")


def punch(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
          fps: float = 10.0) -> Scenario:
    """``C+,0`` then ``C0,−``: A's fist strikes the side of B's forearm, then B's arm leaves.

    A punches (segment 1) and holds the arm out while drawing it back a
    little (segment 2); B sweeps the forearm into the punch's path (segment 1)
    and then lifts it away (segment 2).
    """
    pa = make_performer(1.75, name="A (175 cm)")
    pb = make_performer(1.72, name="B (172 cm)")
    ma = motions.keyframe_motion(
        pa.skeleton,
        [motions.arm("r", 35, 115, adduction=12), motions.arm("r", 85, 5, adduction=12),
         motions.arm("r", 55, 5, adduction=12)], (7, 6), biases=(1.4, 1.0),
        name="punch", straight=motions.RIGHT_ARM)
    mb = motions.keyframe_motion(
        pb.skeleton,
        [motions.arm("r", 50, 95, adduction=-25), motions.arm("r", 55, 95, adduction=35),
         motions.arm("r", 30, 135, adduction=35)], (8, 6), name="block",
        straight=motions.RIGHT_ARM)
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(0.95, 0.1, 190.0), seed + 1, resolution, name="B")
    return Scenario("punch", (a, b), ("C+,0", "C0,-"), (7, 6), (pa.hand("r"), pb.hand("r")),
                    (ma.segment_frames, mb.segment_frames), "palm",
                    "Punch: A's leading face hits the side of B's forearm (C+,0), then C0,−.")


def dap(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
        fps: float = 10.0) -> Scenario:
    """A fist bump: ``C+,+`` as the fists meet, then ``C−,−`` as both drop away."""
    pa = make_performer(1.78, name="A (178 cm)")
    pb = make_performer(1.70, name="B (170 cm)")
    ma = motions.dap(pa.skeleton, (7, 7))
    mb = motions.dap(pb.skeleton, (9, 6), biases=(1.3, 0.8))
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(1.0, -0.1, 175.0), seed + 1, resolution, name="B")
    return Scenario("dap", (a, b), ("C+,+", "C-,-"), (8, 6), (pa.hand("r"), pb.hand("r")),
                    (ma.segment_frames, mb.segment_frames), "palm",
                    "Dap (fist bump): C+,+ as the fists meet, C−,− as they part.")


def hand_on_shoulder(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
                     fps: float = 10.0) -> Scenario:
    """``C+,0``: A reaches out and lays the right hand on standing B's left shoulder.

    A (178 cm) raises the right arm forwards and across (8 frames), then lowers it a
    little (7 frames, not edited); B (165 cm) stands with the arms relaxed for 15
    frames.  The contact end on B is a part that stays (``find_part(skeleton, "left
    shoulder")``, docs/method.md §3 and §5.2): its MHV is still, so B keeps its
    postures and A does all the reaching.  B's ``0`` face touches on its top
    (lateral up); A's leading face is the hand's.  Not in the paper (issue 15).
    """
    pa = make_performer(1.78, name="A (178 cm)")
    pb = make_performer(1.65, name="B (165 cm)")
    relaxed = {**motions.arm("l", 8, 12), **motions.arm("r", 8, 12)}
    reach = {**relaxed, **motions.arm("r", 70, 40, adduction=30, twist=90)}
    lower = {**relaxed, **motions.arm("r", 45, 30, adduction=30, twist=90)}
    ma = motions.keyframe_motion(pa.skeleton, [relaxed, reach, lower], (8, 7),
                                 name="hand on shoulder")
    mb = motions.keyframe_motion(pb.skeleton, [relaxed, relaxed], (15,), name="stand")
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(0.55, -0.2, 180.0), seed + 1, resolution, name="B")
    return Scenario("hand_on_shoulder", (a, b), ("C+,0",), (8,),
                    (pa.hand("r"), find_part(pb.skeleton, "left shoulder")),
                    (ma.segment_frames, mb.segment_frames), ("palm", np.array([0.0, 0.0, 1.0])),
                    "Hand on shoulder: A's hand reaches standing B's left shoulder, which "
                    "stays (C+,0).", ((Segment(0, 7),), (Segment(0, 14),)))


CMU = Path(__file__).resolve().parents[1] / "data" / "cmu"
"""The CMU takes copied into the project (see data/cmu/README.md for the credit)."""


@dataclass(frozen=True)
class Separately:
    """How experiment 2 pretends one performer of a real pair was captured alone.

    B is moved ``shift`` metres in the floor plane (direction seeded), turned
    ``turn`` degrees about its own vertical axis, and replayed with a tempo that
    varies over the take: speed ``1 + tempo * sin(2 pi t / period + phase)``
    (phase seeded), so B's phases start and end at other times than A's.
    """

    shift: float = 0.5
    turn: float = 30.0
    tempo: float = 0.2
    period: float = 1.5
    seed: int = 0

    def source_times(self, duration: float, fps: float) -> np.ndarray:
        """Source time (s) of every output frame at ``fps``, up to ``duration``."""
        rng = np.random.default_rng(self.seed)
        phase = rng.uniform(0, 2 * np.pi)
        t = np.arange(0.0, 4 * duration, 1.0 / fps / 8)
        speed = 1.0 + self.tempo * np.sin(2 * np.pi * t / self.period + phase)
        src = np.concatenate([[0.0], np.cumsum(speed[:-1]) / (fps * 8)])
        k = np.arange(0.0, 4 * duration, 1.0 / fps)
        out = np.interp(k, t, src)
        return out[out <= duration]

    def placement(self, centre: np.ndarray) -> np.ndarray:
        """The planar motion applied to B (turn about ``centre``, then shift)."""
        from mhvlib.transforms import Rt_to_T, rotation_z

        rng = np.random.default_rng(self.seed + 1)
        ang = rng.uniform(0, 2 * np.pi)
        R = rotation_z(np.deg2rad(self.turn))
        c = np.array([centre[0], centre[1], 0.0])
        shift = self.shift * np.array([np.cos(ang), np.sin(ang), 0.0])
        return Rt_to_T(R, c - R @ c + shift)


def _resample(m, times: np.ndarray):
    """Poses of a BVH motion at ``times`` (s): slerp per joint, linear root."""
    from mhvlib.resample import resample_poses

    return resample_poses(m.root_positions, m.rotations, m.fps, times)


def _cmu_pair(files: tuple[str, str], step: int, resolution: float, seed: int, mode: str,
              separately: Separately | None = None) -> tuple[Video3D, Video3D]:
    from data_synth.dress import dress
    from mhvlib.io import read_bvh

    videos = []
    for k, f in enumerate(files):
        # frame 0 is a T-pose; unit and up axis as data/cmu/README.md states them
        m = read_bvh(CMU / f"{f}.bvh", scale="cmu", up="y", drop_tpose=True)
        fps = m.fps / step
        if k == 1 and separately is not None:
            root, rot = _resample(m, separately.source_times((m.n_frames - 1) / m.fps, fps))
        else:
            root, rot = m.root_positions[::step], m.rotations[::step]
        videos.append(dress(m.skeleton, root, rot, fps, mode, seed + k, resolution, name=f))
    a, b = videos
    if separately is not None:
        b = b.transformed(separately.placement(b.joint_positions()[:, 0].mean(axis=0)))
    return a, b


def _planned(name: str, videos: tuple[Video3D, Video3D], interaction: str, description: str,
             phases: tuple[str, ...] | None = None) -> Scenario:
    """A real pair's scenario from the plan the library finds (mhvlib.plan): no phase
    table, no knowledge of how B was moved or time-warped."""
    from mhvlib.plan import make_plan

    plan = make_plan(videos, interaction, phases=phases)
    lateral = tuple(x if isinstance(x, str) else np.asarray(x) for x in plan.lateral)
    return Scenario(name, videos, tuple(str(c) for c in plan.commands), plan.disc_counts,
                    plan.interests,
                    tuple(tuple(s.n_frames for s in segs) for segs in plan.segments), lateral,
                    description, plan.segments)


def cmu_handshake(seed: int = 0, mode: str = "captured-like", resolution: float = 60.0,
                  step: int = 6, separately: Separately | None = None) -> Scenario:
    """CMU subjects 18 and 19, take 01: a real handshake captured together.

    Played at 120 / ``step`` fps (20 by default).  The edit is the plan
    :func:`mhvlib.plan.make_plan` finds for a handshake from each take's own
    motion: the reach (``C+,+``), the shake's monotonic pieces (``C0,0``)
    and the release (``C−,−``), ``N_i`` at A's tempo.  As captured
    (experiment 1) the edit only closes the gap the dropped wrist bone leaves
    (0.23-0.29 m, data/cmu/README.md); with ``separately`` (experiment 2) B
    is moved, turned and time-warped first (:class:`Separately`), and the plan
    knows nothing of it.
    """
    tag = "separately" if separately is not None else "as captured"
    return _planned("cmu_handshake",
                    _cmu_pair(("18_01", "19_01"), step, resolution, seed, mode, separately),
                    "handshake",
                    f"CMU 18/19 take 01: a real handshake, {tag}, edited into contact.")


def cmu_high_five(seed: int = 0, mode: str = "captured-like", resolution: float = 60.0,
                  step: int = 6, separately: Separately | None = None) -> Scenario:
    """CMU subjects 20 and 21, take 11: a real high five captured together.

    The plan's reach to the slap (``C+,+``), one segment as in the paper's
    high five; the withdrawal after it is left out (an edited ``C−,−`` from a
    contact this high asks the arm for more than it has: the verdict fails it
    on joint change).  ``separately`` as for :func:`cmu_handshake`.
    """
    tag = "separately" if separately is not None else "as captured"
    return _planned("cmu_high_five",
                    _cmu_pair(("20_11", "21_11"), step, resolution, seed, mode, separately),
                    "high five",
                    f"CMU 20/21 take 11: a real high five, {tag}, edited into contact.",
                    phases=("reach",))


SCENARIOS = {"handshake": handshake, "high_five": high_five, "push": push, "punch": punch,
             "dap": dap, "hand_on_shoulder": hand_on_shoulder, "cmu_handshake": cmu_handshake,
             "cmu_high_five": cmu_high_five}
"""Every scenario by name."""
