"""Scenes with more hands or more people than the paper's (docs/method.md §5.7), as data.

Each performer is captured *separately*, in its own place, facing and tempo,
as in :mod:`data_synth.scenarios`; a :class:`GroupScenario` carries the
parts of interest per performer, the contacts between them with one command
per segment, and ``N_i`` of the first contact.
:func:`mhvlib.editing.group.edit_group` edits it.

* :func:`hands_on_shoulders`: both of A's hands on standing B's shoulders, from
  behind (two MHVs of one performer against two of another);
* :func:`two_handed_handshake`: A shakes B's right hand and covers it with the left
  (two of A's hands on one of B's); :func:`two_handed_reach`, the same with A's left arm
  captured short, so that covering leans the torso (both of A's contacts solved together);
* :func:`high_five_and_shoulder`: A and B high-five while C lays a hand on B's
  left shoulder (three performers);
* :func:`three_way_high_five`: A and B slap, and C slaps the side of B's hand
  at the same instant (three raised hands);
* :func:`shoulder_rub`: both of A's hands rubbing standing B's shoulders, to and fro
  (two sliding contacts, synthetic);
* :func:`cmu_shoulder_rub`: real capture (CMU 22/23), both of A's hands rubbing
  seated B's shoulders (two sliding contacts).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from data_synth import motions
from data_synth.capture import placement, record
from data_synth.performer import make_performer as synth_performer
from data_synth.scenarios import Separately, _cmu_pair
from mhvlib.editing.group import GroupResult, edit_group, group_report
from mhvlib.editing.result import EditParams, physical_params
from mhvlib.editing.scene import Contact, ContactEnd, Performer, make_performer
from mhvlib.errors import ParameterError
from mhvlib.interest import Interest, find_hand
from mhvlib.metrics import oscillation_period, touched_bones
from mhvlib.parts import body_forward, find_part
from mhvlib.segmentation import Segment
from mhvlib.video import Video3D

__all__ = ["GROUPS", "RUBS", "RUB_END_S", "RUB_START_S", "GroupScenario", "cmu_shoulder_rub",
           "hands_on_shoulders", "high_five_and_shoulder", "rub_report", "shoulder_rub",
           "three_way_high_five", "two_handed_handshake"]

UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class GroupScenario:
    """Separately captured performers and the contacts a group edit makes between them.

    Attributes
    ----------
    name : str
    videos : tuple of Video3D
        One per performer.
    parts : tuple of tuple of Interest
        Per performer, its parts of interest (a contact end's ``part`` indexes them).
    laterals : tuple of tuple
        Per performer, per part, the lateral direction of a ``0`` face (``"palm"`` or a
        vector in the performer's capture).
    segments : tuple of tuple
        Per performer, per part, its motion segments (a tuple of Segment) or None
        (automatic).
    contacts : tuple of Contact
        With one command per segment each.
    disc_counts : tuple of int
        ``N_i`` of the first contact.
    stays : int or None
        The performer position editing keeps in place in the first contact.
    description : str
    kept : tuple of int
        Performers kept exactly as captured (:func:`~mhvlib.editing.group.edit_group`).
    """

    name: str
    videos: tuple[Video3D, ...]
    parts: tuple[tuple[Interest, ...], ...]
    laterals: tuple[tuple, ...]
    segments: tuple[tuple, ...]
    contacts: tuple[Contact, ...]
    disc_counts: tuple[int, ...]
    stays: int | None = 0
    description: str = ""
    kept: tuple[int, ...] = ()

    def performers(self) -> list[Performer]:
        """Every performer with its parts' segments and MHVs (as captured)."""
        return [make_performer(v, list(p), tuple(lat), list(s))
                for v, p, lat, s in zip(self.videos, self.parts, self.laterals, self.segments)]

    def edit(self, params: EditParams | None = None,
             progress: Callable[[str], None] | None = None) -> GroupResult:
        """:func:`~mhvlib.editing.group.edit_group` of this scene (default: the physical
        parameters, :func:`~mhvlib.editing.result.physical_params`)."""
        return edit_group(self.performers(), self.contacts, self.disc_counts,
                          physical_params() if params is None else params,
                          stays=self.stays, kept=self.kept, progress=progress)


def _contact(a: tuple[int, int], b: tuple[int, int], commands: Sequence[str]) -> Contact:
    return Contact((ContactEnd(*a), ContactEnd(*b)), tuple(commands))


def _relaxed() -> dict:
    return {**motions.arm("l", 8, 12), **motions.arm("r", 8, 12)}


def _both_arms(flexion: float, elbow: float, adduction: float = 8.0) -> dict:
    """Both arms forward alike, palms down (the hands-on-shoulders key poses)."""
    return {**motions.arm("l", flexion, elbow, adduction=adduction, twist=90),
            **motions.arm("r", flexion, elbow, adduction=adduction, twist=90)}


def hands_on_shoulders(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
                       fps: float = 10.0) -> GroupScenario:
    """Both of A's hands laid on standing B's shoulders from behind (``C+,0`` twice).

    A (178 cm) raises both arms forward (8 frames) and lowers them a little (7 frames,
    not edited); B (165 cm) stands still for 15 frames, captured elsewhere and turned.
    A's right hand goes on B's right shoulder, the left on the left; B's shoulders are
    parts that stay, touched on top.  Position editing places A from both contacts
    (A stands behind B, both facing one way: the facing rule of one contact does not
    hold, the two contacts' points decide).  The second contact edits A's left arm only.
    """
    pa = synth_performer(1.78, name="A (178 cm)")
    pb = synth_performer(1.65, name="B (165 cm)")
    both = [_both_arms(f, e) for f, e in ((62, 45), (45, 40))]
    ma = motions.keyframe_motion(pa.skeleton, [_relaxed(), *both], (8, 7),
                                 name="hands on shoulders")
    mb = motions.keyframe_motion(pb.skeleton, [_relaxed(), _relaxed()], (15,), name="stand")
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(1.2, 0.4, 25.0), seed + 1, resolution, name="B")
    reach, stand = (Segment(0, 7),), (Segment(0, 14),)
    return GroupScenario(
        "hands_on_shoulders", (a, b),
        ((pa.hand("r"), pa.hand("l")),
         (find_part(pb.skeleton, "right shoulder"), find_part(pb.skeleton, "left shoulder"))),
        (("palm", "palm"), (UP, UP)), ((reach, reach), (stand, stand)),
        (_contact((0, 0), (1, 0), ["C+,0"]), _contact((0, 1), (1, 1), ["C+,0"])), (8,), 1,
        "Both of A's hands on B's shoulders from behind: two contacts of one performer.")


def two_handed_handshake(seed: int = 0, mode: str = "captured-like",
                         resolution: float = 150.0, fps: float = 10.0,
                         left_arm: Sequence[float] = (50.0, 40.0, 65.0, 90.0)
                         ) -> GroupScenario:
    """A shakes B's right hand (``C0,0`` twice) and covers it with the left hand.

    Two adults (180 and 172 cm) shake close, the elbows bent (70°), as a two-handed
    handshake is done; A's left arm reaches forward and across during the first
    segment and stays there.  The second contact is A's left hand on top of B's right
    hand: B's hand a second time as a part, its lateral up (its top; its palm is held by
    A's right): ``C+,0`` (it arrives at the end of the first segment) then ``C0,0`` (it
    rides along through the second).  B was edited by the first contact, so it is kept,
    and only A's left arm is fitted to it (role ``"timed"``, docs/method.md §5.7).

    ``left_arm`` is A's captured left-arm key pose for the cover, (shoulder flexion, elbow
    flexion, adduction, twist) in degrees (:func:`data_synth.motions.arm`).  The left hand's
    edit leans A's torso where its arm alone falls short, A's right hand held where the
    shake put it (docs/method.md §5.7).  Over 24 captured left arms (flexion 30-60°, elbow
    40-80°, adduction 50 or 65°; :mod:`data_synth.reach`) every edit touches (surface gap
    at most 3 mm) and 10 pass every check; the others end with an arm joint 25-52° from its
    capture, over the verdict's 25° (docs/method.md §5.7).
    """
    pa = synth_performer(1.80, name="A (180 cm)")
    pb = synth_performer(1.72, name="B (172 cm)")
    shake = motions.handshake(pa.skeleton, (12, 11), start=(30, 70), rise=0.12, fall=0.14,
                              biases=(1.0, 0.8))
    fl, el, ad, tw = (float(x) for x in left_arm)
    over = motions.arm("l", fl, el, adduction=ad, twist=tw)  # forward, across, palm down
    ma = _with_left_arm(pa.skeleton, shake, [motions.arm("l", 8, 12), over, over])
    mb = motions.handshake(pb.skeleton, (16, 12), start=(30, 70), rise=0.13, fall=0.13,
                           biases=(1.35, 1.0))
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(1.05, -0.25, 195.0), seed + 1, resolution, name="B")
    return GroupScenario(
        "two_handed_handshake", (a, b),
        ((pa.hand("r"), pa.hand("l")), (pb.hand("r"), pb.hand("r"))),
        (("palm", "palm"), ("palm", UP)), ((None, None), (None, None)),
        (_contact((0, 0), (1, 0), ["C0,0", "C0,0"]),
         _contact((0, 1), (1, 1), ["C+,0", "C0,0"])), (13, 11), 0,
        "Two-handed handshake: A's right hand shakes B's, A's left covers it.")


REACH_ARM = (35.0, 60.0, 65.0, 90.0)
"""The left-arm key pose of :func:`two_handed_reach`: 19 cm short of B's hand."""


def two_handed_reach(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
                     fps: float = 10.0) -> GroupScenario:
    """:func:`two_handed_handshake` with A's left arm captured short of B's hand
    (:data:`REACH_ARM`: less forward, the elbow bent): the cover is 19 cm beyond what the arm
    reaches from its capture, so the left hand's edit leans A's torso (5-6°) and holds A's
    right hand where the shake put it (posture editing solves both contacts together,
    docs/method.md §5.7).  Edited with the arm alone, the same scene turns the arm 33° from
    its capture (the verdict's limit is 25°)."""
    sc = two_handed_handshake(seed, mode, resolution, fps, left_arm=REACH_ARM)
    return replace(sc, name="two_handed_reach",
                   description="Two-handed handshake whose covering hand must lean the torso.")


def _with_left_arm(skeleton, motion: motions.Motion, keys: Sequence[dict]) -> motions.Motion:
    """``motion`` with the left arm's rotations replaced by ``keys`` interpolated over its
    segments (one key per segment boundary)."""
    left = motions.keyframe_motion(skeleton, list(keys), motion.segment_frames, name=motion.name)
    idx = [skeleton.index(n) for n in ("l_shoulder", "l_elbow", "l_wrist")]
    rot = np.array(motion.rotations)
    rot[:, idx] = left.rotations[:, idx]
    return motions.Motion(rot, motion.root_translations, motion.segment_frames, motion.name)


def high_five_and_shoulder(seed: int = 0, mode: str = "captured-like",
                           resolution: float = 150.0, fps: float = 10.0) -> GroupScenario:
    """A and B high-five (``C+,+``) while C lays the right hand on B's left shoulder (``C+,0``).

    A and B are the paper's high five (:func:`data_synth.scenarios.high_five`); C
    (178 cm) reaches out in 9 frames, captured on its own elsewhere.  The first contact
    makes the slap; C is placed to B and fitted to B's timeline, so the hand arrives
    on the shoulder at the slap.
    """
    pa = synth_performer(1.68, name="A (168 cm)")
    pb = synth_performer(1.70, name="B (170 cm)")
    pc = synth_performer(1.78, name="C (178 cm)")
    ma = motions.high_five(pa.skeleton, (8,), start=(30, 120), end=(125, 5), bias=0.9)
    mb = motions.high_five(pb.skeleton, (13,), start=(25, 125), end=(118, 12), bias=1.3)
    reach = [_relaxed(), {**_relaxed(), **motions.arm("r", 70, 40, adduction=30, twist=90)},
             {**_relaxed(), **motions.arm("r", 45, 30, adduction=30, twist=90)}]
    mc = motions.keyframe_motion(pc.skeleton, reach, (9, 7), name="hand on shoulder")
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(1.1, 0.2, 170.0), seed + 1, resolution, name="B")
    c = record(pc, mc, fps, mode, placement(-0.5, 1.5, 30.0), seed + 2, resolution, name="C")
    return GroupScenario(
        "high_five_and_shoulder", (a, b, c),
        ((pa.hand("r"),), (pb.hand("r"), find_part(pb.skeleton, "left shoulder")),
         (pc.hand("r"),)),
        (("palm",), ("palm", UP), ("palm",)), ((None,), (None, (Segment(0, 12),)),
                                              ((Segment(0, 8),),)),
        (_contact((0, 0), (1, 0), ["C+,+"]), _contact((2, 0), (1, 1), ["C+,0"])), (8,), 0,
        "Three performers: A and B high-five while C lays a hand on B's shoulder.")


def three_way_high_five(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
                        fps: float = 10.0) -> GroupScenario:
    """Three raised right hands: A and B slap palm to palm (``C+,+``), and C's palm slaps
    the side of B's hand at the same instant (``C+,0``, B's lateral towards C).

    Three performers of 168-175 cm, each captured alone raising the right hand (8, 13
    and 10 frames).  B's ``0`` face for C is the little-finger side of its raised hand:
    the lateral is B's own left, given in B's capture (B faces about −x there).
    """
    pa = synth_performer(1.68, name="A (168 cm)")
    pb = synth_performer(1.70, name="B (170 cm)")
    pc = synth_performer(1.75, name="C (175 cm)")
    ma = motions.high_five(pa.skeleton, (8,), start=(30, 120), end=(125, 5), bias=0.9)
    mb = motions.high_five(pb.skeleton, (13,), start=(25, 125), end=(118, 12), bias=1.3)
    mc = motions.high_five(pc.skeleton, (10,), start=(28, 115), end=(120, 10), bias=1.1)
    yaw_b = 170.0
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(1.1, 0.2, yaw_b), seed + 1, resolution, name="B")
    c = record(pc, mc, fps, mode, placement(0.3, -1.4, 75.0), seed + 2, resolution, name="C")
    left_b = np.array([-np.sin(np.radians(yaw_b)), np.cos(np.radians(yaw_b)), 0.0])
    return GroupScenario(
        "three_way_high_five", (a, b, c),
        ((pa.hand("r"),), (pb.hand("r"), pb.hand("r")), (pc.hand("r"),)),
        (("palm",), ("palm", left_b), ("palm",)), ((None,), (None, None), (None,)),
        (_contact((0, 0), (1, 0), ["C+,+"]), _contact((2, 0), (1, 1), ["C+,0"])), (8,), 0,
        "Three-way high five: A and B slap, C slaps the side of B's hand at the same time.")


def shoulder_rub(seed: int = 0, mode: str = "captured-like", resolution: float = 150.0,
                 fps: float = 20.0, period_s: float = 0.6) -> GroupScenario:
    """A synthetic shoulder rub: A's hands on standing B's shoulders from behind, sliding to
    and fro along them together (two sliding ``C0,0`` contacts, B kept).

    A (178 cm) holds both arms forward, hands on, for the first 0.5 s (placed from the
    first frame, as the CMU take is) and then rubs: the upper arms swing in and out by ±6°
    with ``period_s``, three cycles, so the hands slide along the tops of the shoulders.
    B (165 cm) stands still, captured elsewhere and turned.  A's capture does not know
    where B stood: position editing places A from both contacts, and the edit lays the
    hands on and keeps the rub, as for the CMU take (:func:`cmu_shoulder_rub`);
    :func:`rub_report` measures both (``RUBS["shoulder_rub"]``: along each hand's own
    principal direction, to the end of the take).  The rub goes along the surface: a
    sliding contact closes what a hand does along the normal (docs/method.md §5.7).
    """
    pa = synth_performer(1.78, name="A (178 cm)")
    pb = synth_performer(1.65, name="B (165 cm)")

    quarter = max(2, round(period_s * fps / 4))  # frames of a quarter cycle
    hold = max(2, round(RUB_START_S * fps))  # the hands placed, still
    keys = [_both_arms(62, 45), _both_arms(62, 45)]
    for _ in range(3):  # in, back, out, back
        keys += [_both_arms(62, 45, 14), _both_arms(62, 45), _both_arms(62, 45, 2),
                 _both_arms(62, 45)]
    ma = motions.keyframe_motion(pa.skeleton, keys, (hold + 1,) + (quarter + 1,) * 12,
                                 name="shoulder rub")
    mb = motions.keyframe_motion(pb.skeleton, [_relaxed(), _relaxed()], (len(ma.rotations),),
                                 name="stand")
    a = record(pa, ma, fps, mode, placement(0.0, 0.0, 0.0), seed, resolution, name="A")
    b = record(pb, mb, fps, mode, placement(1.2, 0.4, 25.0), seed + 1, resolution, name="B")
    seg_a, seg_b = (Segment(0, len(a) - 1),), (Segment(0, len(b) - 1),)
    back = -body_forward(b)
    front = body_forward(a)
    return GroupScenario(
        "shoulder_rub", (a, b),
        ((pa.hand("r"), pa.hand("l")),
         (find_part(pb.skeleton, "right shoulder"), find_part(pb.skeleton, "left shoulder"))),
        ((front, front), (back, back)), ((seg_a, seg_a), (seg_b, seg_b)),
        (Contact((ContactEnd(0, 0), ContactEnd(1, 0)), ("C0,0",), True),
         Contact((ContactEnd(0, 1), ContactEnd(1, 1)), ("C0,0",), True)),
        (seg_b[0].n_frames,), None,
        "A synthetic shoulder rub: both of A's hands on standing B's shoulders, rubbing.",
        (1,))


RUB_START_S, RUB_END_S = 0.5, 2.2
"""The shoulder rub's phases, seconds (data/cmu/README.md): the hands placed (to 0.5 s),
then rubbing (to 2.2 s); the edit is one segment to 2.2 s, the rest of the take is not
edited."""


def cmu_shoulder_rub(seed: int = 0, mode: str = "captured-like", resolution: float = 60.0,
                     step: int = 6, separately: Separately | None = None) -> GroupScenario:
    """CMU subjects 22 and 23, take 09: A rubs seated B's shoulders with both hands.

    Captured together (data/cmu/README.md): the skeletons' hands stay 16-17 cm from B's
    shoulder joints (no flesh, no wrist bone).  The edit lays both hands on B's
    shoulders over the first 2.2 s (placed to 0.5 s, then rubbing with a period of about
    0.58 s: one segment), as two sliding continuous contacts (``C0,0``,
    :attr:`Contact.slides`): each hand
    keeps its own rubbing motion and is brought onto the shoulder along the contact
    normal (docs/method.md §5.7).  B sits still and is kept as captured; A is placed
    from both contacts (behind B), posed and, with ``separately``
    (:class:`data_synth.scenarios.Separately`: B moved, turned and time-warped first),
    timed to B.  The ``0`` faces touch on B's back and A's front
    (:func:`mhvlib.parts.body_forward`): B's shoulders are rubbed from behind, wherever
    the partner stood in its own take.
    """
    a, b = _cmu_pair(("22_09", "23_09"), step, resolution, seed, mode, separately)
    end_a = end_b = round(RUB_END_S * a.fps)
    if separately is not None:  # B's frame at 2.2 s of its own (warped) take
        times = separately.source_times(10 * RUB_END_S, b.fps)  # source time per frame
        end_b = min(int(np.searchsorted(times, RUB_END_S)), len(b) - 1)
    seg_a, seg_b = (Segment(0, end_a),), (Segment(0, end_b),)
    front, back = body_forward(a), -body_forward(b)
    tag = "separately" if separately is not None else "as captured"
    return GroupScenario(
        "cmu_shoulder_rub", (a, b),
        ((find_hand(a.skeleton, "right"), find_hand(a.skeleton, "left")),
         (find_part(b.skeleton, "right shoulder"), find_part(b.skeleton, "left shoulder"))),
        ((front, front), (back, back)), ((seg_a, seg_a), (seg_b, seg_b)),
        (Contact((ContactEnd(0, 0), ContactEnd(1, 0)), ("C0,0",), True),
         Contact((ContactEnd(0, 1), ContactEnd(1, 1)), ("C0,0",), True)),
        (seg_b[0].n_frames,), None,
        f"CMU 22/23 take 09: a real shoulder rub, {tag}, both hands laid on the shoulders.",
        (1,))


def _along(path: np.ndarray, axis: str) -> np.ndarray:
    """A hand's path ``(F, 3)`` as one number per frame: its height, or its position along
    its own principal direction (a to-and-fro rub in any direction)."""
    if axis == "vertical":
        return path[:, 2]
    centred = path - path.mean(axis=0)
    return centred @ np.linalg.svd(centred, full_matrices=False)[2][0]


def rub_report(result: GroupResult, start_s: float = RUB_START_S,
               stop_s: float | None = RUB_END_S, axis: str = "vertical") -> dict:
    """The shoulder rub against its facts (data/cmu/README.md), from a group edit of
    :func:`cmu_shoulder_rub` or :func:`shoulder_rub`: per hand, the largest surface gap and
    penetration over the rubbing phase (``start_s`` to ``stop_s`` of the output; None: to
    its end), the period of the hand joint's motion there, captured and edited
    (:func:`mhvlib.metrics.oscillation_period`; ``axis``: ``"vertical"``, its height, as
    the CMU rub goes up and down, or ``"principal"``, along each path's own principal
    direction), and which of B's bones it touches (:func:`mhvlib.metrics.touched_bones`:
    the surface gap reads touching B anywhere as on)."""
    if axis not in ("vertical", "principal"):
        raise ParameterError(f"axis must be 'vertical' or 'principal', got {axis!r}")
    rep = group_report(result)
    a, step = result.videos[0], result.steps[0]
    captured = step.performers[0].video
    fps = a.fps
    lo = round(start_s * fps)
    hi = len(a) - 1 if stop_s is None else min(round(stop_s * fps), len(a) - 1)
    out = {}
    for c, name, st in zip(rep["contacts"], ("right", "left"), result.steps):
        it = st.interests[0]  # A's hand: its palm bone is the hand joint, whose path rubs
        j = a.skeleton.index(it.palm_bone or it.bones[0])
        gap = np.array(c["surface_gap_mm"], dtype=float)[lo:hi + 1]
        out[name] = {
            "max_surface_gap_mm": round(float(np.nanmax(gap)), 3),
            "max_penetration_mm": round(float(np.max(c["penetration_mm"][lo:hi + 1])), 3),
            "period_captured_s": round(oscillation_period(
                _along(captured.joint_positions()[lo:hi + 1, j], axis), fps), 3),
            "period_edited_s": round(oscillation_period(
                _along(a.joint_positions()[lo:hi + 1, j], axis), fps), 3),
            "touching": touched_bones(
                a.frames[lo:hi + 1],
                [it.vertex_mask(f, a.skeleton) for f in a.frames[lo:hi + 1]],
                result.videos[1].frames[lo:hi + 1], result.videos[1].skeleton.names)}
    return {"rubbing_s": [start_s, hi / fps], "hands": out, "group": rep}


RUBS = {"cmu_shoulder_rub": {}, "shoulder_rub": {"stop_s": None, "axis": "principal"}}
"""The rubbing scenes and how :func:`rub_report` measures each: the CMU rub up and down
over 0.5-2.2 s, the synthetic one to and fro from 0.5 s to its end."""


GROUPS = {"hands_on_shoulders": hands_on_shoulders, "two_handed_handshake": two_handed_handshake,
          "two_handed_reach": two_handed_reach,
          "high_five_and_shoulder": high_five_and_shoulder,
          "three_way_high_five": three_way_high_five, "shoulder_rub": shoulder_rub,
          "cmu_shoulder_rub": cmu_shoulder_rub}
"""Every group scenario by name."""
