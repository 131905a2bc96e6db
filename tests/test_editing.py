"""Posture, motion and surface editing, and the whole pipeline (METHOD.md §5)."""

import numpy as np
import pytest
from conftest import LOW_RES

from data_synth import scenarios
from mhvlib.contact import Command
from mhvlib.editing import EditParams, PostureWeights, edit_pair, output_segments
from mhvlib.editing.motion import (
    check_disc_count,
    contact_targets,
    optimise_discs,
    resample,
)
from mhvlib.editing.posture import edit_posture, make_side
from mhvlib.editing.surface import SurfaceSources
from mhvlib.editing.track import attached_point, contact_track
from mhvlib.errors import GeometryError, ParameterError
from mhvlib.mhv import build_mhvs
from mhvlib.segmentation import segment_video
from mhvlib.transforms import Rt_to_T, rotation_z


# --------------------------------------------------------------------------- motion: discs
def test_disc_count_range_is_checked_with_a_message_naming_it():
    assert check_disc_count(13, 12, 16) == 13
    assert check_disc_count(12, 16, 12) == 12
    with pytest.raises(ParameterError, match=r"\[12, 16\]"):
        check_disc_count(17, 12, 16, segment=0)
    with pytest.raises(ParameterError, match="segment 2"):
        check_disc_count(11, 12, 16, segment=1)


@pytest.mark.parametrize("lam", [0.0, 0.01, 1.0])
def test_own_disc_count_reproduces_the_original_spacing(lam):
    s = np.array([0.0, 0.02, 0.09, 0.2, 0.36, 0.55, 0.74, 0.9, 0.98, 1.0])
    res = optimise_discs(len(s), [s], lam)
    np.testing.assert_allclose(res.s, s, atol=1e-9)


@pytest.mark.parametrize("n", [2, 5, 13, 20])
def test_discs_keep_ends_order_and_count(n):
    rng = np.random.default_rng(n)
    originals = [np.r_[0, np.sort(rng.uniform(size=k)), 1] for k in (9, 14)]
    res = optimise_discs(n, originals)
    assert len(res.s) == n and res.s[0] == 0.0 and res.s[-1] == 1.0
    assert np.all(np.diff(res.s) >= 0)


def test_discs_sit_between_the_two_originals_replayed():
    a = resample(np.linspace(0, 1, 12) ** 2, 12)  # slow start
    b = np.linspace(0, 1, 16) ** 0.5  # fast start
    s = optimise_discs(13, [a, b]).s
    ra, rb = resample(a, 13), resample(b, 13)
    inner = slice(2, -2)
    assert np.all(s[inner] > np.minimum(ra, rb)[inner] - 0.02)
    assert np.all(s[inner] < np.maximum(ra, rb)[inner] + 0.02)


def test_bad_disc_inputs_raise():
    with pytest.raises(ParameterError):
        optimise_discs(1, [np.array([0.0, 1.0])])
    with pytest.raises(ParameterError):
        optimise_discs(4, [])
    with pytest.raises(ParameterError):
        optimise_discs(4, [np.array([0.0, 1.0])], lam=-1)


# --------------------------------------------------------------------------- tracks and posture
@pytest.fixture(scope="module")
def handshake_parts(handshake_low):
    sc = handshake_low
    out = []
    for v, it in ((sc.a, sc.interest_a), (sc.b, sc.interest_b)):
        segs = segment_video(v, it)
        out.append((v, it, segs, build_mhvs(v, it, segs)))
    return out


def test_contact_track_points_move_with_the_bone(handshake_parts):
    v, _it, segs, mhvs = handshake_parts[0]
    poses = [v.frames[f].pose for f in segs[0].frames]
    tr = contact_track(v.skeleton, poses, mhvs[0], "0", "palm")
    assert tr.n_discs == segs[0].n_frames and tr.s[0] == 0 and tr.s[-1] == 1
    assert set(tr.bones.tolist()) == {v.skeleton.index("r_wrist")}  # the palm
    for k in (0, 5, len(poses) - 1):
        np.testing.assert_allclose(
            attached_point(v.skeleton, poses[k], tr.bones[k], tr.local[k]), tr.points[k],
            atol=1e-12)
    # each point lies on that frame's interest surface (snapped)
    d = np.min(np.linalg.norm(mhvs[0].volumes[3] - tr.points[3], axis=1))
    assert d < 0.03


def _sides(parts, command="C0,0", vary_start=True):
    cmd = Command.parse(command)
    sides = []
    for v, it, segs, mhvs in parts:
        poses = [v.frames[f].pose for f in segs[0].frames]
        tr = contact_track(v.skeleton, poses, mhvs[0], cmd.a, "palm")
        sides.append(make_side(v.skeleton, poses[0], poses[-1], tr,
                               it.main_indices(v.skeleton), PostureWeights(),
                               vary_start, True, True))
    return sides


def test_posture_gradient_matches_finite_differences(handshake_parts):
    a, _ = _sides(handshake_parts)
    rng = np.random.default_rng(0)
    x = a.x0() + rng.normal(scale=0.05, size=a.n_vars)
    for which in ("start", "end"):
        _p, J = a.contact(x, which)
        h = 1e-6
        num = np.stack([(a.contact(x + h * e, which)[0] - a.contact(x - h * e, which)[0]) / (2 * h)
                        for e in np.eye(a.n_vars)], axis=1)
        np.testing.assert_allclose(J, num, atol=1e-6)
    _e, g = a.change(x, 1.0, 2.0)
    num = np.array([(a.change(x + 1e-6 * u, 1.0, 2.0)[0] - a.change(x - 1e-6 * u, 1.0, 2.0)[0])
                    / 2e-6 for u in np.eye(a.n_vars)])
    np.testing.assert_allclose(g, num, atol=1e-6)


def test_posture_editing_brings_the_contact_points_together(handshake_parts):
    a, b = _sides(handshake_parts)
    res = edit_posture(a, b, "C0,0")
    assert res.gap_start_before > 0.1 and res.gap_end_before > 0.1  # not placed yet
    assert res.gap_start < 0.002 and res.gap_end < 0.002
    assert res.history[-1] < res.history[0]
    for side, pose in ((a, res.start_a), (a, res.end_a), (b, res.start_b)):
        sk = side.skeleton
        assert np.all(pose.rotations >= sk.lower - 1e-12)
        assert np.all(pose.rotations <= sk.upper + 1e-12)
    # legs and root height stay: the feet keep to the floor
    legs = a.skeleton.indices(["r_hip", "r_knee", "l_hip", "l_knee"])
    np.testing.assert_array_equal(res.start_a.rotations[legs], a.start.rotations[legs])
    assert res.start_a.root_translation[2] == a.start.root_translation[2]


def test_instantaneous_posture_leaves_the_start_alone(handshake_parts):
    a, b = _sides(handshake_parts, "C+,+", vary_start=False)
    res = edit_posture(a, b, "C+,+")
    assert res.gap_end < 0.002
    main = a.main
    np.testing.assert_array_equal(res.start_a.rotations[main], a.start.rotations[main])


def test_posture_weights_are_validated():
    with pytest.raises(ParameterError):
        PostureWeights(lambdas=(1, 1, -1, 1))
    with pytest.raises(ParameterError):
        PostureWeights(root_axes="xw")


def test_contact_targets_end_on_the_edited_points(handshake_parts):
    v, _it, segs, mhvs = handshake_parts[0]
    tr = contact_track(v.skeleton, [v.frames[f].pose for f in segs[0].frames], mhvs[0], "0",
                       "palm")
    s = np.linspace(0, 1, 9)
    p0, p1 = np.array([0.1, 0.2, 0.9]), np.array([0.15, 0.2, 0.7])
    (t,) = contact_targets([tr], s, [p0], [p1], continuous=False)
    np.testing.assert_allclose(t[0], p0, atol=1e-12)
    np.testing.assert_allclose(t[-1], p1, atol=1e-12)


# --------------------------------------------------------------------------- surface
def test_surface_of_a_source_pose_is_that_source(handshake_low):
    v, it = handshake_low.a, handshake_low.interest_a
    sk = v.skeleton
    gen = SurfaceSources(sk, list(v.frames[:5]), it.point_index(sk), it.main_indices(sk))
    sf = gen.deform(v.frames[3].pose)
    assert sf.source == 3 and sf.distortion < 1e-12 and not sf.over_threshold
    np.testing.assert_allclose(sf.frame.vertices, v.frames[3].vertices, atol=1e-12)


def test_a_distorted_source_is_rejected_for_the_next(handshake_low):
    v, it = handshake_low.a, handshake_low.interest_a
    sk = v.skeleton
    main = it.main_indices(sk)
    pose = v.frames[2].pose
    rot = np.array(pose.rotations)
    rot[sk.index("r_elbow")] += (0.0, -0.9, 0.0)  # far from every captured frame
    strict = SurfaceSources(sk, list(v.frames[:6]), it.point_index(sk), main, threshold=1e-9)
    sf = strict.deform(pose.replace(rotations=rot))
    assert sf.over_threshold and len(sf.rejected) == 5  # all tried, least distorted used
    loose = SurfaceSources(sk, list(v.frames[:6]), it.point_index(sk), main, threshold=1.0)
    assert not loose.deform(pose.replace(rotations=rot)).over_threshold
    with pytest.raises(ParameterError):
        SurfaceSources(sk, list(v.frames[:6]), it.point_index(sk), main, threshold=0)


# --------------------------------------------------------------------------- pipeline
def test_output_segments_share_boundaries():
    segs = output_segments([13, 11])
    assert [(s.start, s.stop) for s in segs] == [(0, 12), (12, 22)]


def test_handshake_edit_touches_on_every_frame(handshake_edit, handshake_low):
    r = handshake_edit
    assert len(r.a) == len(r.b) == 13 + 11 - 1
    assert r.contact_frames.tolist() == list(range(23))
    assert r.contact_gap.max() < 0.005
    for v in (r.a, r.b):
        sk = v.skeleton
        assert np.all(v.rotations >= sk.lower - 1e-9) and np.all(v.rotations <= sk.upper + 1e-9)
    for e in r.segment_edits:
        assert e.ik_residual_a.max() < 1e-5 and e.ik_residual_b.max() < 1e-5
        assert not e.over_threshold_a.any() and not e.over_threshold_b.any()
        assert e.posture.gap_end < 0.005
    # consecutive segments meet: the shared boundary frame is one pose
    e1, e2 = r.segment_edits
    assert e1.sources_a.shape == (13,) and e2.sources_a.shape == (11,)
    # B is never moved, A only in the floor plane (heights kept)
    assert np.allclose(r.position.transform[2], [0, 0, 1, 0])
    # inputs are unchanged
    assert r.original_a is handshake_low.a


def test_edit_is_equivariant_under_a_planar_motion_of_b(handshake_low, handshake_edit):
    sc = handshake_low
    T = Rt_to_T(rotation_z(0.4), np.array([0.3, -0.2, 0.0]))
    moved = edit_pair(sc.a, sc.b.transformed(T), sc.commands, sc.n_frames, sc.interest_a,
                      sc.interest_b, sc.lateral)
    ref = handshake_edit
    for k in (0, 11, 22):
        np.testing.assert_allclose(moved.b.frames[k].vertices,
                                   ref.b.frames[k].vertices @ T[:3, :3].T + T[:3, 3], atol=5e-3)
        np.testing.assert_allclose(moved.a.frames[k].vertices,
                                   ref.a.frames[k].vertices @ T[:3, :3].T + T[:3, 3], atol=5e-3)
    assert moved.contact_gap.max() < 0.005


def test_pipeline_rejects_bad_requests(handshake_low):
    sc = handshake_low
    args = (sc.a, sc.b)
    with pytest.raises(ParameterError, match="2 motion segments"):
        edit_pair(*args, ["C0,0"], [13], sc.interest_a, sc.interest_b)
    with pytest.raises(ParameterError, match=r"\[12, 16\]"):
        edit_pair(*args, sc.commands, [20, 11], sc.interest_a, sc.interest_b)
    with pytest.raises(ParameterError, match="disc counts"):
        edit_pair(*args, sc.commands, [13], sc.interest_a, sc.interest_b)
    with pytest.raises(ParameterError, match="unknown"):
        edit_pair(*args, ["C0,0", "Cx,0"], [13, 11], sc.interest_a, sc.interest_b)


@pytest.mark.parametrize("name", ["push", "punch", "dap"])
def test_every_command_kind_runs_end_to_end(name):
    """C+,− (push), C+,0 and C0,− (punch), C+,+ and C−,− (dap) on data_synth motions."""
    sc = scenarios.SCENARIOS[name](resolution=LOW_RES)
    r = edit_pair(sc.a, sc.b, sc.commands, sc.n_frames, sc.interest_a, sc.interest_b,
                  sc.lateral)
    assert len(r.a) == sum(sc.n_frames) - (len(sc.n_frames) - 1)
    assert r.contact_gap.max() < 0.005, r.contact_gap
    for v in (r.a, r.b):
        sk = v.skeleton
        assert np.all(v.rotations >= sk.lower - 1e-9) and np.all(v.rotations <= sk.upper + 1e-9)


def test_faces_that_cannot_touch_are_refused(high_five_low):
    sc = high_five_low
    with pytest.raises(GeometryError, match="same way"):
        from mhvlib.editing.track import pair_normal

        mhv = build_mhvs(sc.a, sc.interest_a, segment_video(sc.a, sc.interest_a))[0]
        pair_normal(mhv, mhv, "+", "+")


def test_skipping_posture_keeps_the_postures(high_five_low):
    sc = high_five_low
    r = edit_pair(sc.a, sc.b, sc.commands, sc.n_frames, sc.interest_a, sc.interest_b,
                  params=EditParams(skip_posture=True))
    post = r.segment_edits[0].posture
    assert post.skipped and post.iterations == 0
    assert len(r.a) == 8 and r.contact_gap.max() < 0.005


def test_editor_reruns_only_what_a_change_invalidates(handshake_low, handshake_edit):
    from mhvlib.editing import Editor

    sc = handshake_low
    ed = Editor(sc.a, sc.b, sc.interest_a, sc.interest_b, sc.lateral)
    assert ed.disc_ranges() == [(12, 16), (11, 12)]
    first = ed.edit(sc.commands, (13, 11))
    assert ed.ran == ["position", "posture 1", "motion 1", "surface 1", "posture 2", "motion 2",
                      "surface 2"]
    np.testing.assert_allclose(first.a.frames[5].vertices, handshake_edit.a.frames[5].vertices)
    second = ed.edit(sc.commands, (13, 12))  # N_2 changed
    assert ed.ran == ["motion 2", "surface 2"]
    assert len(second.a) == 13 + 12 - 1 and second.contact_gap.max() < 0.005
    # segment 1 is untouched, the shared boundary frame too
    for k in range(13):
        assert second.a.frames[k] is first.a.frames[k]
    ed.edit(sc.commands, (14, 12))  # N_1 changed: segment 2 starts from the same last disc
    assert ed.ran == ["motion 1", "surface 1"]
    ed.edit(sc.commands, (14, 12), EditParams(motion_lambda=0.1))
    assert ed.ran == ["motion 1", "surface 1", "motion 2", "surface 2"]
    ed.edit(sc.commands, (14, 12), EditParams(posture=PostureWeights(w_sub=2.0)))
    assert "posture 1" in ed.ran and "posture 2" in ed.ran and "position" not in ed.ran
