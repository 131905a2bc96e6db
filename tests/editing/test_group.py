"""Several contacts, hands and performers (mhvlib.editing.group, docs/method.md §5.7)."""

import numpy as np
import pytest

from data_synth.groups import (
    cmu_shoulder_rub,
    hands_on_shoulders,
    high_five_and_shoulder,
    rub_report,
    three_way_high_five,
    two_handed_handshake,
    two_handed_reach,
)
from mhvlib.editing.group import (
    contact_editor,
    edit_group,
    group_report,
    group_verdicts,
    step_lean,
)
from mhvlib.editing.motion import smooth_path, time_discs, timed_targets
from mhvlib.editing.pipeline import Editor
from mhvlib.editing.position import unmoved
from mhvlib.editing.result import physical_params
from mhvlib.editing.scene import Contact, ContactEnd
from mhvlib.editing.track import meeting_points
from mhvlib.errors import ParameterError
from mhvlib.metrics import oscillation_period, surface_gap
from mhvlib.verdict import verdict

RES = 60.0


# ------------------------------------------------------------------ the equations
def test_meeting_points_half_way_at_the_one_that_stays_or_along_the_normal():
    p0, p1 = np.zeros(3), np.array([1.0, 2.0, 3.0])
    for q in meeting_points([p0, p1]):
        np.testing.assert_allclose(q, [0.5, 1.0, 1.5])
    for q in meeting_points([p0, p1], (1.0, 0.0)):
        np.testing.assert_allclose(q, p1)
    q0, q1 = meeting_points([p0, p1], (0.5, 0.5), np.array([0.0, 0.0, 2.0]))  # slides
    np.testing.assert_allclose(q0, [0.0, 0.0, 1.5])
    np.testing.assert_allclose(q1, [1.0, 2.0, 1.5])
    q0, q1 = meeting_points([p0, p1], (1.0, 0.0), np.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(q0, [0.0, 0.0, 3.0])  # only along the normal
    np.testing.assert_allclose(q1, p1)
    P0, P1 = np.zeros((4, 3)), np.tile(p1, (4, 1))  # curves, row by row
    Q0, _ = meeting_points([P0, P1], (1.0, 0.0), np.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(Q0, np.tile([0.0, 0.0, 3.0], (4, 1)))


def test_time_discs_are_the_own_frames_or_uniform_in_time():
    s = np.array([0.0, 0.5, 0.5, 0.5, 1.0])  # a part that stood still in the middle
    d = time_discs(s, 5)
    np.testing.assert_array_equal(d.frames, np.arange(5.0))
    np.testing.assert_array_equal(d.s, s)
    d = time_discs(s, 9)
    np.testing.assert_allclose(d.frames, np.linspace(0, 4, 9))
    np.testing.assert_allclose(d.s, np.interp(d.frames, np.arange(5.0), s))
    with pytest.raises(ParameterError):
        time_discs(s, 1)


def test_timed_targets_replay_the_points_in_time_bent_to_the_ends():
    P = np.c_[np.arange(5.0), np.zeros(5), np.zeros(5)]
    T = timed_targets(P, np.array([0.0, 1.5, 4.0]), P[0], P[-1])
    np.testing.assert_allclose(T, [[0, 0, 0], [1.5, 0, 0], [4, 0, 0]])
    shift = np.array([0.0, 0.0, 0.1])  # both ends moved alike: the whole path moves
    T = timed_targets(P, np.arange(5.0), P[0] + shift, P[-1] + shift)
    np.testing.assert_allclose(T, P + shift)


def test_a_smoothed_path_keeps_a_straight_line_and_its_ends():
    P = np.c_[np.linspace(0, 1, 9), np.zeros(9), np.zeros(9)]
    np.testing.assert_allclose(smooth_path(P), P, atol=1e-12)
    rng = np.random.default_rng(3)
    noisy = P + rng.normal(0, 0.01, P.shape)
    S = smooth_path(noisy)
    np.testing.assert_array_equal(S[[0, -1]], noisy[[0, -1]])
    assert np.abs(S - P)[2:-2].mean() < 0.7 * np.abs(noisy - P)[2:-2].mean()


def test_a_sine_gives_its_period():
    t = np.arange(50) / 20.0
    for period in (0.4, 0.58, 0.9):
        x = 0.02 * np.sin(2 * np.pi * t / period + 0.3) + 0.05 * t  # a drift on top
        assert oscillation_period(x, 20.0) == pytest.approx(period, abs=0.01)
    with pytest.raises(ParameterError):
        oscillation_period(np.zeros(3), 20.0)
    with pytest.raises(ParameterError):
        oscillation_period(t, 20.0, shortest=1.0, longest=0.5)


# ------------------------------------------------------------------ scenes
@pytest.fixture(scope="module")
def shoulders():
    sc = hands_on_shoulders(resolution=RES)
    return sc, sc.edit()


def test_both_hands_land_on_both_shoulders_together(shoulders):
    _, r = shoulders
    rep = group_report(r)
    assert [c["roles"] for c in rep["contacts"]] == [["edit", "edit"], ["timed", "kept"]]
    arrivals = []
    for c, step in zip(rep["contacts"], r.steps):
        assert c["max_surface_gap_mm"] <= 5.0
        assert c["max_penetration_mm"] <= 5.0
        assert c["frames"] == [r.n_output_frames - 1]  # C+,0: the end of the reach
        (ia, ib), (va, vb) = step.interests, step.videos
        gaps = np.array([surface_gap(fa, fb, ia.vertex_mask(fa, va.skeleton),
                                     ib.vertex_mask(fb, vb.skeleton))
                         for fa, fb in zip(va.frames, vb.frames)])
        assert gaps[0] > 0.05  # apart at the start
        arrivals.append(int(np.argmax(gaps <= 0.005)))
    assert abs(arrivals[0] - arrivals[1]) <= 1  # the two hands arrive together
    for step in r.steps:
        assert verdict(step).passed
    # A stands behind B and faces B's way (placed from both contacts)
    from mhvlib.parts import body_forward

    fa, fb = body_forward(r.videos[0]), body_forward(r.videos[1])
    assert np.degrees(np.arccos(np.clip(fa @ fb, -1, 1))) < 25.0
    ra, rb = (v.joint_positions()[-1, 0] for v in r.videos)
    assert (ra - rb) @ fb < -0.2


def _holds_the_first_hand(r, sk, palm: str) -> None:
    """The first hand of A stays where the first contact put it while the second hand's
    edit leans the torso (§5.7): its palm bone's frame, and the vertices it alone carries."""
    before = r.steps[1].performers[0].video  # A after the first contact
    after = r.videos[0]
    w = sk.index(palm)
    carried = [w, *(int(d) for d in sk.descendants(w))]
    checked = 0
    for fa, fb in zip(after.frames, before.frames):
        np.testing.assert_allclose(sk.fk_pose(fa.pose)[w], sk.fk_pose(fb.pose)[w], atol=1e-5)
        m = fb.weight_on(carried) > 0.999  # (a vertex also on the forearm moves with it)
        np.testing.assert_allclose(fa.vertices[m], fb.vertices[m], atol=1e-4)  # 0.1 mm
        checked += int(m.sum())
    assert checked >= 5 * len(after)


def test_a_second_hand_leans_the_torso_and_holds_the_first_hand(shoulders):
    _, r = shoulders
    sk = r.videos[0].skeleton
    _holds_the_first_hand(r, sk, "r_wrist")
    torso = r.steps[1].segment_edits[0].posture.sub_deltas[0]
    assert np.degrees(np.abs(torso[1]).max()) > 0.5  # solved together: the torso took a part
    np.testing.assert_array_equal(torso[0], 0.0)  # and the feet stay where they were placed


def test_a_two_handed_handshake_covers_the_shake_without_undoing_it():
    sc = two_handed_handshake(resolution=RES)
    r = sc.edit()
    rep = group_report(r)
    assert [c["roles"] for c in rep["contacts"]] == [["edit", "edit"], ["timed", "kept"]]
    for c in rep["contacts"]:
        assert c["max_surface_gap_mm"] <= 5.0 and c["max_penetration_mm"] <= 3.0
    # the left hand lands at the end of the first segment and rides through the second
    left = np.array(rep["contacts"][1]["surface_gap_every_frame_mm"])
    assert left[0] > 100 and rep["contacts"][1]["frames"][0] == r.timeline[0].stop
    _holds_the_first_hand(r, r.videos[0].skeleton, "r_wrist")
    assert all(v.passed for v in group_verdicts(r, rep))


def test_a_second_hand_short_of_its_target_leans_the_torso_and_holds_the_first():
    """The covering arm, captured 19 cm short of B's hand, gets there with the torso's help
    (both of A's contacts in one posture objective, §5.7): the cover's end gap closes in
    posture editing, the torso leans a few degrees, A's right hand stays where the shake put
    it, and both contacts are good.  With the arm alone the same scene turned the arm 42° from
    its capture at this resolution (31.5° at 150), over the verdict's 25°."""
    from data_synth.reach import reach_sweep

    (row,) = reach_sweep([(35.0, 60.0, 65.0, 90.0)], resolution=RES)
    assert row["posture_gap_mm"][0] > 150 and row["posture_gap_mm"][1] < 1.0
    assert 3.0 < row["torso_deg"] < 15.0
    assert max(row["surface_gap_mm"]) <= 5.0 and max(row["penetration_mm"]) <= 3.0
    assert row["verdicts"] == [True, True], row["failed"]
    r = two_handed_reach(resolution=RES).edit()
    _holds_the_first_hand(r, r.videos[0].skeleton, "r_wrist")
    lean = step_lean(r, 1)
    assert lean["bones"] == ["r_wrist"] and lean["held_mm"].shape == (len(r.videos[0]), 1)
    assert lean["held_mm"].max() < 0.01 and lean["held_deg"].max() < 0.01
    assert lean["torso_deg"].max() == pytest.approx(row["torso_deg"], abs=0.1)
    assert step_lean(r, 0) is None  # the first contact's step is never timed
    (alone,) = reach_sweep([(35.0, 60.0, 65.0, 90.0)], resolution=RES, torso=False)
    assert alone["torso_deg"] == 0.0 and alone["verdicts"] == [False, False]
    assert any("joint change" in f for f in alone["failed"][1])
    with pytest.raises(ParameterError, match="not one of the 2 steps"):
        step_lean(r, 2)
    root = r.videos[0].skeleton.index("pelvis")
    np.testing.assert_allclose(r.videos[0].rotations[:, root],
                               r.steps[1].performers[0].video.rotations[:, root])


@pytest.fixture(scope="module")
def three():
    sc = high_five_and_shoulder(resolution=RES)
    return sc, sc.edit()


def test_three_performers_each_contact_made_and_none_passes_through(three):
    _, r = three
    rep = group_report(r)
    assert len(r.videos) == 3 and len({len(v) for v in r.videos}) == 1
    for c in rep["contacts"]:
        assert c["max_surface_gap_mm"] <= 5.0
        assert c["max_penetration_mm"] <= 5.0
    assert max(rep["pairs_penetration_mm"].values()) <= 5.0
    assert rep["contacts"][1]["roles"] == ["edit", "kept"]


def test_a_kept_partner_is_given_back_unchanged(three):
    _, r = three
    kept_input = r.steps[1].performers[1].video  # B as the first contact made it
    for fa, fb in zip(kept_input.frames, r.videos[1].frames):
        np.testing.assert_array_equal(fa.vertices, fb.vertices)
    # and the newcomer C is on B's timeline: N is B's own count
    assert r.steps[1].disc_counts == tuple(s.n_frames for s in r.timeline)


def test_a_three_way_high_five_keeps_the_third_hand_out_of_the_others():
    r = three_way_high_five(resolution=RES).edit()
    rep = group_report(r)
    for c in rep["contacts"]:
        assert c["max_surface_gap_mm"] <= 5.0
    assert max(rep["pairs_penetration_mm"].values()) <= 5.0
    # C came from B's side face, not from across B's reach where A stands
    roots = [v.joint_positions()[-1, 0, :2] for v in r.videos]
    assert np.linalg.norm(roots[2] - roots[0]) > 0.4


def test_the_cmu_shoulder_rub_as_captured_lays_both_hands_and_keeps_the_rub():
    r = cmu_shoulder_rub().edit()
    rep = rub_report(r)
    for hand in ("right", "left"):
        h = rep["hands"][hand]
        assert h["max_surface_gap_mm"] <= 10.0
        assert h["max_penetration_mm"] <= 3.0
        assert h["period_edited_s"] == pytest.approx(0.58, rel=0.1)
    kept_in, kept_out = r.steps[0].performers[1].video, r.videos[1]  # B sits as captured
    np.testing.assert_array_equal(kept_in.frames[5].vertices, kept_out.frames[5].vertices)


def test_a_synthetic_shoulder_rub_keeps_both_hands_on_and_rubbing():
    """Two sliding contacts on a to-and-fro rub of A's hands along B's shoulders (period
    0.6 s): on the shoulders (mostly their own bones) and at their captured tempo."""
    from data_synth.groups import RUBS, shoulder_rub

    rep = rub_report(shoulder_rub(resolution=60.0).edit(), **RUBS["shoulder_rub"])
    assert rep["rubbing_s"] == pytest.approx([0.5, 2.3])
    for hand, side in (("right", "r"), ("left", "l")):
        h = rep["hands"][hand]
        assert h["max_surface_gap_mm"] <= 1.0 and h["max_penetration_mm"] <= 3.0
        assert h["period_captured_s"] == pytest.approx(0.6, rel=0.05)
        assert h["period_edited_s"] == pytest.approx(h["period_captured_s"], rel=0.05)
        assert next(iter(h["touching"])) == f"{side}_shoulder"  # its most touched bone
    with pytest.raises(ParameterError, match="axis"):
        rub_report(shoulder_rub(resolution=30.0).edit(), axis="sideways")


def test_the_cmu_shoulder_rub_with_b_moved_turned_and_time_warped_still_lays_both_hands():
    """The issue's perturbed take: clearance walked the right hand off the shoulder in a few
    frames (20 mm over the rubbing) until sliding contacts settled and walked discs were
    cleared again (clearance.settle, walked)."""
    from data_synth.scenarios import Separately

    rep = rub_report(cmu_shoulder_rub(separately=Separately(seed=0)).edit())
    for hand in ("right", "left"):
        h = rep["hands"][hand]
        assert h["max_surface_gap_mm"] <= 10.0
        assert h["max_penetration_mm"] <= 3.0
        assert h["period_edited_s"] == pytest.approx(0.58, rel=0.1)


# ------------------------------------------------------------------ bad input
def test_bad_groups_are_refused_with_what_to_do(shoulders):
    sc, _ = shoulders
    perfs = sc.performers()
    c01 = Contact((ContactEnd(0, 0), ContactEnd(1, 0)), ("C+,0",))
    with pytest.raises(ParameterError, match="not an end of the first contact"):
        edit_group(perfs, [c01], (8,), stays=5)
    with pytest.raises(ParameterError, match="kept"):
        edit_group(perfs, [c01], (8,), kept=(0, 1))
    with pytest.raises(ParameterError, match="no commands"):
        edit_group(perfs, [Contact((ContactEnd(0, 0), ContactEnd(1, 0)))], (8,))
    with pytest.raises(ParameterError, match="names no part"):
        edit_group(perfs, [Contact((ContactEnd(0, 3), ContactEnd(1, 0)), ("C+,0",))], (8,))
    with pytest.raises(ParameterError, match="two performers or more"):
        edit_group(perfs[:1], [c01], (8,))
    both_used = [c01, Contact((ContactEnd(0, 0), ContactEnd(1, 0)), ("C+,0",))]
    with pytest.raises(ParameterError, match="earlier contacts"):
        edit_group(perfs, both_used, (8,))
    with pytest.raises(ParameterError, match="in no contact"):
        edit_group([*perfs, perfs[0]], [c01], (8,))
    c12 = Contact((ContactEnd(2, 0), ContactEnd(1, 0)), ("C+,0",))
    with pytest.raises(ParameterError, match="not in the first contact"):
        edit_group([*perfs, perfs[0]], [c01, c12], (8,), kept=(2,))
    with pytest.raises(ParameterError, match="roles"):
        Editor(perfs, roles=("kept", "edit"))
    with pytest.raises(ParameterError, match="third bodies"):
        Editor(perfs, others=[perfs[0].video])


def test_a_position_that_moves_nothing_reports_the_gap(shoulders):
    sc, _ = shoulders
    pa, pb = sc.performers()
    m_a, m_b = pa.parts[0].mhvs[0], pb.parts[0].mhvs[0]
    pos = unmoved(m_a, m_b, "+", "0", "palm", np.array([0.0, 0.0, 1.0]))
    np.testing.assert_array_equal(pos.transform, np.eye(4))
    assert pos.icp.iterations == 0
    assert pos.gap_before == pos.gap_after > 0.1


def test_body_forward_is_the_way_a_performer_faces():
    from data_synth.capture import placement, record
    from data_synth.motions import arm, keyframe_motion
    from data_synth.performer import make_performer as synth
    from mhvlib.parts import body_forward

    pa = synth(1.7)
    still = keyframe_motion(pa.skeleton, [arm("r", 8, 12), arm("r", 8, 12)], (3,))
    for yaw in (0.0, 30.0, 200.0):
        v = record(pa, still, 10.0, "template", placement(0.4, -0.2, yaw), 0, 40.0)
        expected = np.array([np.cos(np.radians(yaw)), np.sin(np.radians(yaw)), 0.0])
        assert body_forward(v) @ expected > np.cos(np.radians(2.0))


def test_the_editor_of_one_contact_is_the_groups_first_edit(three):
    sc, r = three
    first = sc.contacts[0]
    ed = contact_editor(sc.performers(), first)
    alone = ed.edit(first.commands, sc.disc_counts, physical_params())
    assert alone.n_output_frames == r.n_output_frames
    assert ed.disc_ranges() == [(8, 13)]
    with pytest.raises(ParameterError, match="names no part"):
        contact_editor(sc.performers(), Contact((ContactEnd(0, 2), ContactEnd(1, 0))))


def test_the_verdict_of_a_sliding_contact_reads_its_surfaces(shoulders):
    from dataclasses import replace

    _, res = shoulders
    step = res.steps[0]
    slid = replace(step, contact=replace(step.contact, slides=True))
    names = [c.name for c in verdict(slid).checks]
    assert "contact gap" not in names and "surface gap" in names
    assert any("sliding contact" in n for n in verdict(slid).notes)
    assert "contact gap" in [c.name for c in verdict(step).checks]
