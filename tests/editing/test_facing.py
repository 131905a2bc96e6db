"""Facing contact: touching surfaces turned to face each other (docs/method.md §5.6)."""

import numpy as np
import pytest

from mhvlib.contact import Face
from mhvlib.editing import edit_pair
from mhvlib.editing.result import FACING, physical_params
from mhvlib.editing.track import (
    FACING_TURN_DEG,
    ContactTrack,
    facing_directions,
    facing_mismatch,
)
from mhvlib.metrics import edit_report
from mhvlib.skeleton import Pose


def _deg(u, v):
    return float(np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v),
                                              -1, 1))))


def test_each_normal_turns_half_way_to_facing():
    """Normals 90 degrees off facing (+x and -y, facing would be +x and -x): with room to turn,
    each turns 45 degrees and they face; by default each turns FACING_TURN_DEG at most, along
    the great circle towards the other."""
    na, nb = np.array([2.0, 0, 0]), np.array([0.0, -1, 0])
    ta, tb = facing_directions([na, nb], max_turn=90)
    assert _deg(ta, na) == pytest.approx(45) and _deg(tb, nb) == pytest.approx(45)
    assert _deg(ta, -tb) == pytest.approx(0, abs=1e-9)
    ta, tb = facing_directions([na, nb])
    assert _deg(ta, na) == pytest.approx(FACING_TURN_DEG)
    assert _deg(tb, nb) == pytest.approx(FACING_TURN_DEG)
    assert _deg(ta, -tb) == pytest.approx(90 - 2 * FACING_TURN_DEG)
    assert ta[2] == 0 and tb[2] == 0  # in the plane of the two
    small = np.array([np.cos(0.1), np.sin(0.1), 0.0])  # 0.1 rad off: both turn all the way
    ta, tb = facing_directions([np.array([1.0, 0, 0]), -small])
    assert _deg(ta, -tb) == pytest.approx(0, abs=1e-9)
    assert facing_directions([na, na]) == [None, None]  # the same way: nothing to face
    assert facing_directions([na, None]) == [None, None]
    # B's part stays (closing shares (1, 0)): B keeps its normal, A turns to face it alone
    ta, tb = facing_directions([na, nb], max_turn=90, shares=(1.0, 0.0))
    assert tb is None and _deg(ta, -nb) == pytest.approx(0, abs=1e-9)
    ta, tb = facing_directions([na, nb], shares=(1.0, 0.0))
    assert tb is None and _deg(ta, na) == pytest.approx(FACING_TURN_DEG)
    assert _deg(ta, -nb) == pytest.approx(90 - FACING_TURN_DEG)
    ta, tb = facing_directions([na, nb], max_turn=90, shares=(0.0, 1.0))
    assert ta is None and _deg(tb, -na) == pytest.approx(0, abs=1e-9)


def _track(normals):
    n = len(normals)
    return ContactTrack(Face.ZERO, np.zeros((n, 3)), np.linspace(0, 1, n), np.zeros(n, int),
                        np.zeros((n, 3)), np.arange(n), np.zeros((n, 3)),
                        np.asarray(normals, dtype=float))


def test_the_mismatch_is_the_median_over_the_touching_discs(chain):
    """Root-bone normals: A's +x throughout, B's -x tilted by 10, 30, 50 degrees over three
    discs: 30 degrees in the median for continuous contact, 50 for C+,+ (the last disc only),
    10 for C-,+ (touching at the start, as the instantaneous commands with - do)."""
    t = np.radians([10.0, 30.0, 50.0])
    tb = _track(np.stack([-np.cos(t), np.sin(t), 0 * t], axis=1))
    ta = _track(np.tile([1.0, 0, 0], (3, 1)))
    pose = Pose(np.zeros(3), np.zeros((chain.n_joints, 3)))
    poses = [[pose] * 3, [pose] * 3]
    assert facing_mismatch([chain, chain], poses, [ta, tb], "C0,0") == pytest.approx(30)
    assert facing_mismatch([chain, chain], poses, [ta, tb], "C+,+") == pytest.approx(50)
    no = ContactTrack(*[getattr(ta, f) for f in ("face", "points", "s", "bones", "local",
                                                 "frames", "directions")])
    assert facing_mismatch([chain, chain], poses, [ta, no], "C0,0") is None


def _angles(result):
    return edit_report(result)["physical"]["contact_normal_angle_deg"]


def test_the_handshake_palms_face_each_other(handshake_low):
    """The low-resolution synthetic handshake (hands two cells thick, noisy normals), facing
    on: the palms' median miss of facing falls from about 27 to under 10 degrees and fewer
    frames are over 20, the surfaces still touch, and the report says facing was on."""
    sc = handshake_low
    args = (sc.a, sc.b, sc.commands, sc.disc_counts, *sc.interests, sc.lateral)
    faced = edit_pair(*args, params=physical_params(facing=FACING))
    plain = edit_pair(*args, params=physical_params(facing=0.0))
    before, after = _angles(plain), _angles(faced)
    assert np.median(before) > 20 and np.median(after) < 10
    assert sum(a > 20 for a in after) < sum(a > 20 for a in before)
    rep = edit_report(faced)
    assert rep["after"]["max_surface_gap_mm"] <= 5.0
    assert rep["after"]["max_penetration_mm"] <= 2.0
    assert rep["params"]["facing"] == FACING > 0
    assert edit_report(plain)["params"]["facing"] == 0


def test_a_contact_met_edge_on_is_left_as_captured(handshake_low, monkeypatch):
    """Above FACING_ELIGIBLE_DEG of captured miss a segment is not turned: with the limit at
    0 degrees, the physical edit is the edit without facing, frame for frame."""
    import mhvlib.editing.stages as stages

    monkeypatch.setattr(stages, "FACING_ELIGIBLE_DEG", 0.0)
    sc = handshake_low
    args = (sc.a, sc.b, sc.commands, sc.disc_counts, *sc.interests, sc.lateral)
    faced = edit_pair(*args, params=physical_params(facing=FACING))
    plain = edit_pair(*args, params=physical_params(facing=0.0))
    for fa, fb in zip(faced.a.frames, plain.a.frames):
        np.testing.assert_array_equal(fa.vertices, fb.vertices)
