"""The verdict: it passes the paper's edits and catches the bad ones users made in the widget."""

import numpy as np
import pytest

from mhvlib.editing import EditParams, PostureWeights, edit_pair
from mhvlib.errors import ParameterError
from mhvlib.metrics import edit_report
from mhvlib.verdict import Thresholds, boundary_warnings, contact_timing, verdict


def _edit(sc, commands, params=None, lateral=None):
    return edit_pair(sc.a, sc.b, commands, sc.disc_counts, *sc.interests,
                     sc.lateral if lateral is None else lateral, params=params)


def test_the_paper_handshake_passes_but_for_its_coarse_hands(handshake_edit):
    """At test resolution (45 cells per stature) the hands are two cells thick and pass
    23 mm into each other (1.3 mm at the default 150): the verdict says so, and only that."""
    v = verdict(handshake_edit, edit_report(handshake_edit))
    assert [c.name for c in v.failed] == ["penetration"] and not v.warnings, str(v)
    assert v.failed[0].value > 5.0
    names = [c.name for c in v.checks]
    assert names == ["contact gap", "surface gap", "penetration", "joint change",
                     "distorted frames", "contact timing", "foot skating", "feet above floor",
                     "boundary jerk"]
    assert "verdict: NOT GOOD" in str(v) and v.as_dict()["passed"] is False
    quick = verdict(handshake_edit, surfaces=False)  # what the widget shows
    assert [c.name for c in quick.checks] == ["contact gap", "joint change", "distorted frames",
                                              "contact timing", "foot skating",
                                              "feet above floor", "boundary jerk"]


def test_weights_that_give_up_contact_fail(handshake_low):
    bad = _edit(handshake_low, handshake_low.commands,
                EditParams(posture=PostureWeights(lambdas=(10.0, 10.0, 1.0, 1.0))))
    v = verdict(bad, surfaces=False)
    assert not v.passed and "contact gap" in [c.name for c in v.failed]


def test_a_command_that_leaves_the_hands_apart_at_a_shared_frame_is_warned(handshake_low):
    assert boundary_warnings(["C0,-", "C0,0"]) and not boundary_warnings(["C0,0", "C-,-"])
    r = _edit(handshake_low, ["C0,-", "C0,0"])
    v = verdict(r, surfaces=False)
    assert not v.passed and v.warnings and "segment 1 (C0,−)" in v.warnings[0]


def test_the_high_five_is_on_time_and_thresholds_are_the_users(high_five_low):
    r = _edit(high_five_low, high_five_low.commands, EditParams(skip_posture=True))
    assert contact_timing(r) <= 1
    strict = Thresholds(contact_gap_mm=0.0, joint_change_deg=0.0)
    v = verdict(r, surfaces=False, thresholds=strict)
    assert {c.name for c in v.failed} >= {"joint change"}
    with pytest.raises(ParameterError, match="penetration_mm"):
        Thresholds(penetration_mm=-1)


def test_a_measured_report_is_judged_as_it_says(handshake_edit):
    report = edit_report(handshake_edit)
    report["after"] = {**report["after"], "max_penetration_mm": 0.5}
    assert verdict(handshake_edit, report).passed
    report["after"] = {**report["after"], "max_penetration_mm": 37.0}  # a Bandai-like result
    v = verdict(handshake_edit, report)
    assert [c.name for c in v.failed] == ["penetration"]
    assert "FAIL  penetration: 37 mm" in str(v)
    assert np.isfinite([c.value for c in v.checks]).all()


def test_pushing_through_a_handshake_fails(handshake_low):
    """Issue 13: the widget accepted C+,− on the handshake (A bent over B)."""
    r = _edit(handshake_low, ["C+,-", "C+,-"])
    failed = {c.name for c in verdict(r, edit_report(r)).failed}
    assert {"penetration", "joint change"} <= failed


def test_one_lateral_vector_for_both_hands_is_refused_or_still_meets_on_the_hands(handshake_low):
    """Issue 13: one vector instead of the pair left the hands 19.9 mm apart, because the side
    face's point was sought over the whole forearm.  Now it is refused when the two faces point
    the same way; otherwise the pair's shared normal and the hands' own vertices (the interest
    names its palm bone) give contact points on both hands, and the verdict judges the edit as
    it judges the right one at this coarse resolution: in contact, only the penetration of the
    two-cell-thick hands failed."""
    from mhvlib.errors import GeometryError

    try:
        r = _edit(handshake_low, handshake_low.commands, lateral=np.array([0.0, 1.0, 0.0]))
    except GeometryError as exc:
        assert "point the same way" in str(exc)
        return
    v = verdict(r, edit_report(r))
    assert [c.name for c in v.failed] == ["penetration"], str(v)
    assert float(r.contact_gap.max()) <= 5e-3
    for k, video in enumerate(r.videos):
        wrist = video.skeleton.index(r.interests[k].palm_bone)
        assert all(set(e.ends[k].track.bones.tolist()) == {wrist} for e in r.segment_edits)


def _with_jerk(report: dict, at: float, inside: float, input_at: float, input_inside: float):
    phys = {k: list(v) for k, v in report["physical"].items()}
    phys["boundary_jerk_mm_per_frame2"] = [
        {**j, "interest": {"at_boundaries_mm": at, "inside_mm": inside,
                           "input_at_boundaries_mm": input_at, "input_inside_mm": input_inside}}
        for j in phys["boundary_jerk_mm_per_frame2"]]
    return {**report, "physical": phys}


def test_a_jerk_where_segments_meet_fails_unless_the_capture_itself_does_it(handshake_edit):
    """A hand stopping hard where it lands is the performer's, not the edit's: the limit is
    the input's own ratio at its segment boundaries where that is above the threshold."""
    report = edit_report(handshake_edit)

    def jerk(rep):
        return next(c for c in verdict(handshake_edit, rep).checks if c.name == "boundary jerk")

    added = jerk(_with_jerk(report, 12.0, 10.0, 5.0, 10.0))  # the edit jerks, the input not
    assert not added.passed and added.value == pytest.approx(1.2) and added.threshold == 1.0
    kept = jerk(_with_jerk(report, 10.6, 10.0, 10.8, 10.0))  # the capture's own hard stop
    assert kept.passed and kept.threshold == pytest.approx(1.08)
    assert "input itself does 1.08x" in kept.detail
    more = jerk(_with_jerk(report, 13.0, 10.0, 10.8, 10.0))  # more than the capture did
    assert not more.passed and more.threshold == pytest.approx(1.08)
