"""Clearance: hands moved out of the other body (mhvlib.editing.clearance, method §5.5)."""

import numpy as np
import pytest

from data_synth.toy import box
from mhvlib.editing import EditParams, edit_pair
from mhvlib.editing.clearance import clear_frames, movable_vertices, pushes
from mhvlib.errors import ParameterError
from mhvlib.metrics import edit_report
from mhvlib.physical import penetration
from mhvlib.skeleton import Pose
from mhvlib.video import Frame


def _box_frame(centre, size=(0.1, 0.1, 0.1)):
    V, F = box(centre, size, subdivisions=3)
    W = np.zeros((len(V), 2))
    W[:, 1] = 1.0
    return Frame(V, F, W, Pose(np.zeros(3), np.zeros((2, 3))))


def _all(frame):
    return np.ones(frame.n_vertices, dtype=bool)


def _none(frame):
    return np.zeros(frame.n_vertices, dtype=bool)


def test_a_hand_in_the_partners_hand_separates_half_each():
    a, b = _box_frame((0.0, 0, 0)), _box_frame((0.09, 0, 0))  # 1 cm overlap along x
    push = pushes([a, b], [_all(a), _all(b)], [_all(a), _all(b)])
    assert push.depth == pytest.approx(0.01, abs=1e-6)
    separation = push.vectors[1] - push.vectors[0]
    assert separation[0] == pytest.approx(0.0105, abs=1e-6)  # the depth and the margin
    np.testing.assert_allclose(push.vectors[0], -push.vectors[1], atol=1e-12)
    np.testing.assert_allclose(separation[1:], 0.0, atol=1e-9)


def test_hands_separate_along_the_pairs_normal_when_the_way_out_is_near_it():
    a, b = _box_frame((0.0, 0, 0)), _box_frame((0.09, 0, 0))  # way out: along x
    normal = np.array([np.cos(np.radians(40)), np.sin(np.radians(40)), 0.0])  # 40° from it
    push = pushes([a, b], [_all(a), _all(b)], [_all(a), _all(b)], normal=normal)
    np.testing.assert_allclose(push.vectors[1], 0.5 * 0.0105 * normal, atol=1e-6)
    np.testing.assert_allclose(push.vectors[0], -push.vectors[1], atol=1e-12)
    # B seen from A's side: the normal still points from end 0 to end 1
    push = pushes([b, a], [_all(b), _all(a)], [_all(b), _all(a)], normal=-normal)
    np.testing.assert_allclose(push.vectors[0], 0.5 * 0.0105 * normal, atol=1e-6)


def test_a_sideways_way_out_is_kept_past_the_normal_angle():
    from mhvlib.editing.clearance import NORMAL_ANGLE_DEG

    a, b = _box_frame((0.0, 0, 0)), _box_frame((0.09, 0, 0))
    angle = np.radians(NORMAL_ANGLE_DEG + 10)  # a fingertip leaving past the other's side
    normal = np.array([np.cos(angle), np.sin(angle), 0.0])
    push = pushes([a, b], [_all(a), _all(b)], [_all(a), _all(b)], normal=normal)
    separation = push.vectors[1] - push.vectors[0]
    np.testing.assert_allclose(separation, [0.0105, 0, 0], atol=1e-6)  # as without a normal


def test_a_hand_in_the_partners_body_moves_the_contact_out():
    a, b = _box_frame((0.0, 0, 0)), _box_frame((0.09, 0, 0))
    push = pushes([a, b], [_all(a), _none(b)], [_all(a), _none(b)])  # b: a body, not a hand
    assert push.vectors[0][0] == pytest.approx(-0.0105, abs=1e-6)
    np.testing.assert_allclose(push.vectors[1], push.vectors[0])  # both follow: contact kept


def test_when_the_partner_stays_the_mover_makes_the_whole_separation():
    """Shares (1, 0): the end that moves leaves by the depth and the margin, the one that stays
    keeps its target; along a normal too, and out of a body only the mover follows."""
    a, b = _box_frame((0.0, 0, 0)), _box_frame((0.09, 0, 0))
    push = pushes([a, b], [_all(a), _all(b)], [_all(a), _all(b)], shares=(1.0, 0.0))
    np.testing.assert_allclose(push.vectors[0], [-0.0105, 0, 0], atol=1e-6)
    assert not np.any(push.vectors[1])
    normal = np.array([np.cos(np.radians(40)), np.sin(np.radians(40)), 0.0])
    push = pushes([a, b], [_all(a), _all(b)], [_all(a), _all(b)], normal=normal,
                  shares=(0.0, 1.0))
    np.testing.assert_allclose(push.vectors[1], 0.0105 * normal, atol=1e-6)
    assert not np.any(push.vectors[0])
    push = pushes([a, b], [_all(a), _none(b)], [_all(a), _none(b)], shares=(1.0, 0.0))
    assert push.vectors[0][0] == pytest.approx(-0.0105, abs=1e-6)
    assert not np.any(push.vectors[1])


def test_apart_and_touching_frames_need_nothing():
    a = _box_frame((0.0, 0, 0))
    for x in (0.1, 0.3):
        b = _box_frame((x, 0, 0))
        push = pushes([a, b], [_all(a), _all(b)], [_all(a), _all(b)])
        assert push.depth == 0.0 and not np.any(push.vectors[0]) and not np.any(push.vectors[1])


def test_clearing_moves_the_frames_until_they_clear():
    made = [(type("S", (), {"frame": _box_frame((0.0, 0, 0))})(), 0.0),
            (type("S", (), {"frame": _box_frame((0.08, 0, 0))})(), 0.0)]
    calls = []

    def redo(k, target):
        calls.append(k)
        return (type("S", (), {"frame": _box_frame(target)})(), 0.0)

    out, targets, depth = clear_frames(made, [np.zeros(3), np.array([0.08, 0, 0])],
                                       lambda k, f: (_all(f), _all(f)), redo)
    assert depth <= 1e-3 and sorted(set(calls)) == [0, 1]
    assert penetration(out[0][0].frame, out[1][0].frame)[0] <= 1e-3
    assert targets[1][0] - targets[0][0] == pytest.approx(0.1, abs=2e-3)
    # along a normal 30° off the way out: more rounds, from below, still just touching
    normal = np.array([np.cos(np.radians(30)), np.sin(np.radians(30)), 0.0])
    out, targets, depth = clear_frames(made, [np.zeros(3), np.array([0.08, 0, 0])],
                                       lambda k, f: (_all(f), _all(f)), redo, iterations=12,
                                       normal=normal)
    assert depth <= 1e-3 and penetration(out[0][0].frame, out[1][0].frame)[0] <= 1e-3
    moved = (targets[1] - targets[0]) - np.array([0.08, 0, 0])
    np.testing.assert_allclose(moved / np.linalg.norm(moved), normal, atol=1e-9)
    assert targets[1][0] - targets[0][0] == pytest.approx(0.1, abs=2e-3)
    _, _, off = clear_frames(made, [np.zeros(3)] * 2, lambda k, f: (_all(f), _all(f)), redo,
                             iterations=0)
    assert np.isnan(off)


def _fingers_frame(offset):
    """Two 1 cm cubes, 2.6 cm apart in x: fingers either side of a plate."""
    parts = [box(np.array([x, 0.0, -0.003]) + offset, (0.01, 0.01, 0.01)) for x in (-0.013, 0.011)]
    V = np.concatenate([parts[0][0], parts[1][0]])
    F = np.concatenate([parts[0][1], parts[1][1] + len(parts[0][0])])
    W = np.zeros((len(V), 2))
    W[:, 1] = 1.0
    return Frame(V, F, W, Pose(np.zeros(3), np.zeros((2, 3))))


def test_fingers_caught_either_side_separate_along_the_normal():
    # a 2 cm plate (x in ±1 cm, top at z = 0); the fingers overlap its sides by 2 and 4 mm and
    # its top by 8 mm: each way out is sideways, and each sideways move catches the other finger
    plate = _box_frame((0.0, 0.0, -0.05), (0.02, 0.1, 0.1))
    made = [(type("S", (), {"frame": plate})(), 0.0),
            (type("S", (), {"frame": _fingers_frame(np.zeros(3))})(), 0.0)]

    def redo(k, target):
        frame = _box_frame(np.array([0.0, 0, -0.05]) + target, (0.02, 0.1, 0.1)) if k == 0 \
            else _fingers_frame(target)
        return (type("S", (), {"frame": frame})(), 0.0)

    out, targets, depth = clear_frames(made, [np.zeros(3), np.zeros(3)],
                                       lambda k, f: (_all(f), _all(f)), redo, iterations=12,
                                       normal=np.array([0.0, 0.0, 1.0]))
    assert depth <= 1e-3 and penetration(out[0][0].frame, out[1][0].frame)[0] <= 1e-3
    lift = targets[1] - targets[0]
    # up out of the plate, clear of its top to the tolerance: the 8 mm overlap less 1 mm
    # (which round takes it depends on the plate's vertices lying on the fingers' sides)
    assert 0.007 - 1e-9 <= lift[2] <= 0.0115
    _, _, stuck = clear_frames(made, [np.zeros(3), np.zeros(3)],
                               lambda k, f: (_all(f), _all(f)), redo, iterations=12)
    assert stuck > 1e-3  # along each way out, the fingers only swap sides


def test_only_the_arm_ik_turns_is_movable(chain):
    V, F = box((1.5, 0, 0), (3.0, 0.1, 0.1), subdivisions=2)
    W = np.zeros((len(V), 4))
    W[np.arange(len(V)), np.clip((V[:, 0] // 1).astype(int), 0, 2)] = 1.0
    frame = Frame(V, F, W, Pose(np.zeros(3), np.zeros((4, 3))))
    mv = movable_vertices(frame, chain, np.array([2]))
    np.testing.assert_array_equal(mv, np.argmax(W, axis=1) >= 2)
    with pytest.raises(ParameterError):
        movable_vertices(frame, chain, np.array([], dtype=int))


def test_the_handshake_hands_no_longer_pass_into_each_other(handshake_low, handshake_edit):
    sc = handshake_low
    cleared = edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, *sc.interests, sc.lateral,
                        params=EditParams(clearance_iter=3))
    before = edit_report(handshake_edit)["after"]["max_penetration_mm"]
    after = edit_report(cleared)["after"]
    assert before > 15  # coarse hands (45 cells per stature) overlap by about 2 cm
    assert after["max_penetration_mm"] <= 2.0
    assert after["max_surface_gap_mm"] <= 5.0  # the surfaces still touch
    with pytest.raises(ParameterError, match="clearance_iter"):
        EditParams(clearance_iter=-1)


def test_the_patch_says_inside_as_the_whole_mesh_does(handshake_edit):
    """The decision of method §5.5: near a patch of a closed surface, the patch's winding
    number has the whole mesh's sign (every frame of the low-resolution handshake)."""
    import igl
    from scipy.spatial import cKDTree

    from mhvlib.editing.clearance import points_inside

    ea, eb = handshake_edit.edited
    checked = inside = 0
    for fa, fb in zip(ea.frames, eb.frames):
        near = np.isfinite(cKDTree(fb.vertices).query(fa.vertices, distance_upper_bound=0.05)[0])
        pts = fa.vertices[near]
        whole = np.abs(igl.fast_winding_number(fb.vertices, fb.faces, pts)) > 0.5
        local, patch = points_inside(pts, fb)
        np.testing.assert_array_equal(local, whole)
        assert len(patch) < len(fb.faces) / 3  # a patch, not the body
        checked += len(pts)
        inside += int(whole.sum())
    assert checked > 500 and inside > 20  # the hands do overlap: both answers were tested


def test_the_verdict_judges_cleared_hands_by_their_surfaces(handshake_low):
    from mhvlib.verdict import verdict

    sc = handshake_low
    cleared = edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, *sc.interests, sc.lateral,
                        params=EditParams(clearance_iter=3))
    v = verdict(cleared, edit_report(cleared))
    names = [c.name for c in v.checks]
    assert "contact gap" not in names and "surface gap" in names  # the points moved apart...
    assert v.notes and "clearance moved hands" in v.notes[0]  # ... and it is said
    assert "note  the contact points end" in str(v) and v.as_dict()["notes"] == list(v.notes)


def test_a_third_body_is_left_by_the_end_that_moves_alone():
    a, b = _box_frame((0.0, 0, 0)), _box_frame((0.2, 0, 0))  # apart from each other
    c = _box_frame((0.0, 0.09, 0))  # a third body 1 cm into A along y
    push = pushes([a, b], [_all(a), _all(b)], [_all(a), _all(b)], shares=(1.0, 0.0),
                  others=[c])
    assert push.depth == pytest.approx(0.01, abs=1e-6)
    np.testing.assert_allclose(push.vectors[0], [0, -0.0105, 0], atol=1e-6)  # out of C
    np.testing.assert_allclose(push.vectors[1], 0.0, atol=1e-12)  # the kept end: nothing
    # without a share an end does not move out of a third body either
    push = pushes([a, b], [_all(a), _all(b)], [_all(a), _all(b)], shares=(0.0, 1.0),
                  others=[c])
    np.testing.assert_allclose(push.vectors[0], 0.0, atol=1e-12)
    assert push.depth == 0.0


def _two_boxes(offset, finger: bool):
    """A 10 cm cube at ``offset`` and, with ``finger``, a 2 cm cube sticking 1.5 cm out of its
    +x face (not in the interest volume)."""
    parts = [box(np.array([0.0, 0, 0]) + offset, (0.1, 0.1, 0.1), subdivisions=3)]
    if finger:
        parts.append(box(np.array([0.055, 0.0, 0.0]) + offset, (0.02, 0.02, 0.02),
                         subdivisions=2))
    V = np.concatenate([p[0] for p in parts])
    F = np.concatenate([parts[0][1]] + [p[1] + len(parts[0][0]) for p in parts[1:]])
    W = np.zeros((len(V), 2))
    W[:, 1] = 1.0
    interest = np.zeros(len(V), dtype=bool)
    interest[:len(parts[0][0])] = True
    return Frame(V, F, W, Pose(np.zeros(3), np.zeros((2, 3)))), interest


def test_the_closest_approach_of_two_interest_volumes():
    from mhvlib.editing.clearance import closest_approach

    a, b = _box_frame((0.0, 0, 0)), _box_frame((0.13, 0.0, 0))  # faces 3 cm apart along x
    gap, u = closest_approach([a, b], [_all(a), _all(b)])
    assert gap == pytest.approx(0.03, abs=1e-9)
    np.testing.assert_allclose(u, [1.0, 0, 0], atol=1e-9)
    gap, u = closest_approach([b, a], [_all(b), _all(a)])  # from end 0 towards end 1
    np.testing.assert_allclose(u, [-1.0, 0, 0], atol=1e-9)
    far = b.vertices[:, 0] > 0.17  # only B's far face (x = 0.18): 13 cm from A's near one
    assert closest_approach([a, b], [_all(a), far])[0] == pytest.approx(0.13, abs=1e-9)
    assert closest_approach([a, b], [_all(a), _none(b)])[0] == np.inf


def _settle(a_offset, finger, shares=(1.0, 0.0)):
    from mhvlib.editing.clearance import pushes, settle

    fa, ia = _two_boxes(np.array(a_offset, float), finger)
    fb = _box_frame((0.15, 0.0, 0.0))  # its -x face at x = 0.10
    ib = _all(fb)

    def wrap(f):
        return (type("S", (), {"frame": f})(), 0.0)

    def masks(k, f):
        return (_all(f), ia if k == 0 else ib)

    def redo(k, target):
        assert k == 0  # the partner has no share: never moved
        return wrap(_two_boxes(target, finger)[0])

    def test(m):
        fr = [x[0].frame for x in m]
        return pushes(fr, [_all(fr[0]), _all(fr[1])], [ia, ib], shares=shares)

    made, targets, push = settle([wrap(fa), wrap(fb)], [np.array(a_offset, float),
                                                        np.array([0.15, 0, 0])],
                                 masks, redo, test, shares)
    return made, targets, push, ia, ib


def test_settling_brings_apart_surfaces_together_as_far_as_they_stay_clear():
    """A hand walked sideways off a shoulder: it comes back along the closest approach; with
    a finger that would pass into the partner first, it stops where the finger touches."""
    from mhvlib.editing.clearance import closest_approach

    made, targets, push, ia, ib = _settle((0.02, 0.0, 0.0), finger=False)  # 3 cm apart
    fr = [m[0].frame for m in made]
    assert closest_approach(fr, [ia, ib])[0] <= 1e-9  # 3 cm closed, touching
    assert push is not None and push.depth <= 1e-3
    np.testing.assert_allclose(targets[0], [0.05, 0, 0], atol=1e-9)
    np.testing.assert_array_equal(targets[1], [0.15, 0, 0])  # the kept partner stays
    # with a finger 1.5 cm ahead: 3 cm apart, but only about 1.5 cm can close
    made, targets, push, ia, ib = _settle((0.02, 0.0, 0.0), finger=True)
    fr = [m[0].frame for m in made]
    gap = closest_approach(fr, [ia, ib])[0]
    assert 0.013 <= gap <= 0.017 and push.depth <= 1e-3
    assert penetration(fr[0], fr[1])[0] <= 1e-3
    # every bisection step from the targets given: moved by the gap closed, not more
    assert np.linalg.norm(targets[0] - [0.02, 0, 0]) == pytest.approx(0.03 - gap, abs=1e-6)
    # touching already: nothing to do
    made, targets, push, _, _ = _settle((0.05, 0.0, 0.0), finger=False)
    assert push is None and np.allclose(targets[0], [0.05, 0, 0])


def test_a_move_that_stands_out_from_its_segments_is_walked():
    from mhvlib.editing.clearance import WALK_M, walked

    rng = np.random.default_rng(0)
    moves = np.array([0.015, 0.005, -0.002]) + rng.normal(0, 0.003, (20, 3))  # pushes of ~1.5 cm
    moves[[6, 7]] = [[-0.02, 0.11, -0.04], [0.07, -0.02, -0.18]]  # two discs walked 12-19 cm
    out, median = walked(moves)
    assert np.flatnonzero(out).tolist() == [6, 7]
    np.testing.assert_allclose(median, [0.015, 0.005, -0.002], atol=0.003)
    # steady moves, however large, are not walked; nor is a change below the least
    assert not walked(np.tile([0.05, 0.0, 0.0], (8, 1)))[0].any()
    small = np.zeros((8, 3))
    small[3, 0] = 0.9 * WALK_M
    assert not walked(small)[0].any()
    assert walked(np.zeros((0, 3)))[0].shape == (0,)


def test_a_coarse_bodys_large_faces_are_in_the_patch():
    """A 40 cm box of 12 triangles: a point 3 cm under the middle of its top face is near no
    vertex (20 cm off) but inside, 3 cm above it outside, as the whole mesh's winding number
    says.  Before, the patch held only faces with a vertex near: all read outside.  Its
    centre, 20 cm from every face, is deeper than ``reach`` and counts as outside (module
    doc), on the box subdivided too (faces under ``reach``: the vertices-only rule)."""
    import igl

    from data_synth.toy import box
    from mhvlib.editing.clearance import points_inside
    from mhvlib.skeleton import Pose
    from mhvlib.video import Frame

    for sub in (0, 3):
        V, F = box([0.0, 0, 0], size=(0.4, 0.4, 0.4), subdivisions=sub)
        frame = Frame(V, F, np.ones((len(V), 1)), Pose(np.zeros(3), np.zeros((1, 3))))
        pts = np.array([[0.01, 0.02, 0.17], [0.01, 0.02, 0.23], [0.0, 0.0, 0.0],
                        [0.18, -0.1, 0.0]])
        inside, patch = points_inside(pts, frame)
        whole = igl.fast_winding_number(V, F, pts) > 0.5
        assert whole.tolist() == [True, False, True, True]
        np.testing.assert_array_equal(inside[[0, 1, 3]], whole[[0, 1, 3]])
        assert not inside[2]  # deeper than reach: left to the report
        assert len(patch) < len(F) or sub == 0
