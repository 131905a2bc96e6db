"""A part that stays: the other end does all the closing (docs/method.md §5.2, issue 15)."""

from types import SimpleNamespace

import numpy as np
import pytest

from data_synth import scenarios
from mhvlib.editing import edit_pair
from mhvlib.editing.result import physical_params
from mhvlib.editing.track import closing_shares
from mhvlib.metrics import edit_report, joint_change_deg
from mhvlib.verdict import verdict


def test_the_end_that_moves_closes_the_contact():
    moving, still = SimpleNamespace(still=False), SimpleNamespace(still=True)
    assert closing_shares([moving, moving]) == (0.5, 0.5)
    assert closing_shares([moving, still]) == (1.0, 0.0)
    assert closing_shares([still, moving]) == (0.0, 1.0)
    assert closing_shares([still, still]) == (0.5, 0.5)


@pytest.fixture(scope="module")
def shoulder_edit():
    sc = scenarios.hand_on_shoulder(resolution=60.0)
    r = edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, *sc.interests, sc.lateral,
                  *sc.segments, params=physical_params())
    return sc, r


def test_a_hand_is_laid_on_a_shoulder_that_stays(shoulder_edit):
    """Synthetic hand on shoulder (resolution 60): B's shoulder MHV is still, so B keeps its
    captured pose in every output frame (every joint within 0.5 degrees: B's 15 standing
    frames played in 8) while A's hand reaches the top of it, 20 cm away after position
    editing: the surfaces touch, nothing passes through, the verdict is good."""
    sc, r = shoulder_edit
    st = r.segment_edits[0]
    assert r.mhvs[1][0].still and not r.mhvs[0][0].still
    assert st.posture.gap_end_before > 0.15
    eb, ob = r.edited[1], r.placed[1]
    for k in range(len(eb)):
        src = np.argmin([np.abs(ob.rotations[f] - eb.rotations[k]).max() for f in range(15)])
        assert np.degrees(np.abs(ob.rotations[src] - eb.rotations[k]).max()) < 0.5
    rep = edit_report(r, sc.lateral)
    assert rep["after"]["max_contact_gap_mm"] <= 5 and rep["after"]["max_surface_gap_mm"] <= 5
    assert rep["after"]["max_penetration_mm"] <= 3
    assert joint_change_deg(r) <= 25
    v = verdict(r, rep)
    assert v.passed, v.failed


def test_facing_turns_only_the_hand_that_moves(monkeypatch):
    """With facing asked for, and the segment faced whatever its captured miss (the hand's tip
    meets the shoulder's top 60-80 degrees off facing, past FACING_ELIGIBLE_DEG), B's shoulder,
    which stays, is still as captured: only A's hand is given an aim."""
    import mhvlib.editing.stages as stages
    from mhvlib.editing.result import FACING

    monkeypatch.setattr(stages, "FACING_ELIGIBLE_DEG", 180.0)
    sc = scenarios.hand_on_shoulder(resolution=45.0)
    from mhvlib.editing import Editor

    ed = Editor.from_videos(sc.videos, sc.interests, sc.lateral, sc.segments)
    p = physical_params(facing=FACING)
    st = ed.posture(0, sc.commands, p)
    assert st.facing and st.shares == (1.0, 0.0) and st.sides[1].aims == (None, None)
    assert st.sides[0].aims[1] is not None
    r = ed.edit(sc.commands, sc.disc_counts, p)
    eb, ob = r.edited[1], r.placed[1]
    for k in range(len(eb)):
        src = np.argmin([np.abs(ob.rotations[f] - eb.rotations[k]).max() for f in range(15)])
        assert np.degrees(np.abs(ob.rotations[src] - eb.rotations[k]).max()) < 0.5
    assert edit_report(r, sc.lateral)["after"]["max_surface_gap_mm"] <= 5
