"""The paper's experiments (METHOD.md §6) and table 1's other actions, as data.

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

from data_synth import motions
from data_synth.capture import placement, record
from data_synth.performer import make_performer
from mhvlib.interest import Interest
from mhvlib.video import Video3D

__all__ = ["SCENARIOS", "Scenario", "dap", "handshake", "high_five", "punch", "push"]


@dataclass(frozen=True)
class Scenario:
    """Two separately captured videos and the edit the paper applies to them.

    Attributes
    ----------
    name : str
    a, b : Video3D
    commands : tuple of str
        One editing command per segment pair (METHOD.md §4), e.g. ``("C0,0", "C0,0")``.
    n_frames : tuple of int
        The chosen common disc count ``N_i`` per segment (METHOD.md §5.3).
    interest_a, interest_b : Interest
    segment_frames_a, segment_frames_b : tuple of int
        How many frames each motion segment was generated with (for checking
        automatic segmentation; the library never reads them).
    lateral : str
        Lateral direction of a ``0`` contact face: ``"palm"`` (the palm normal).
    description : str
    """

    name: str
    a: Video3D
    b: Video3D
    commands: tuple[str, ...]
    n_frames: tuple[int, ...]
    interest_a: Interest
    interest_b: Interest
    segment_frames_a: tuple[int, ...]
    segment_frames_b: tuple[int, ...]
    lateral: str = "palm"
    description: str = ""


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
    return Scenario("handshake", a, b, ("C0,0", "C0,0"), (13, 11), pa.hand("r"), pb.hand("r"),
                    ma.segment_frames, mb.segment_frames, "palm",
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
    return Scenario("high_five", a, b, ("C+,+",), (8,), pa.hand("r"), pb.hand("r"),
                    ma.segment_frames, mb.segment_frames, "palm",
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
    return Scenario("push", a, b, ("C+,-",), (10,), pa.hand("r"), pb.hand("r"),
                    ma.segment_frames, mb.segment_frames, "palm",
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
    return Scenario("punch", a, b, ("C+,0", "C0,-"), (7, 6), pa.hand("r"), pb.hand("r"),
                    ma.segment_frames, mb.segment_frames, "palm",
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
    return Scenario("dap", a, b, ("C+,+", "C-,-"), (8, 6), pa.hand("r"), pb.hand("r"),
                    ma.segment_frames, mb.segment_frames, "palm",
                    "Dap (fist bump): C+,+ as the fists meet, C−,− as they part.")


SCENARIOS = {"handshake": handshake, "high_five": high_five, "push": push, "punch": punch,
             "dap": dap}
"""Every scenario by name."""
