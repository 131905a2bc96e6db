"""Property-based tests of the invariants (issue 8), with hypothesis, derandomised."""

import filecmp
import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mhvlib.editing import Editor, output_segments
from mhvlib.editing.motion import optimise_discs
from mhvlib.editing.position import planar_icp, planar_procrustes
from mhvlib.io import save_video
from mhvlib.metrics import contact_gaps
from mhvlib.transforms import Rt_to_T, rotation_z

FAST = settings(max_examples=60, deadline=None, derandomize=True)
SLOW = settings(max_examples=6, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


@st.composite
def originals(draw):
    k = draw(st.integers(2, 18))
    inner = draw(st.lists(st.floats(0.0, 1.0), min_size=k - 2, max_size=k - 2))
    return np.array([0.0, *sorted(inner), 1.0])


@FAST
@given(originals(), originals(), st.integers(2, 25), st.floats(0.0, 10.0))
def test_discs_keep_count_ends_and_order(a, b, n, lam):
    for group in ([a], [a, b]):
        s = optimise_discs(n, group, lam).s
        assert len(s) == n and s[0] == 0.0 and s[-1] == 1.0
        assert np.all(np.diff(s) >= 0)  # disc order preserved


@FAST
@given(st.lists(st.integers(2, 30), min_size=1, max_size=6))
def test_output_frames_are_the_sum_minus_shared(ns):
    segs = output_segments(ns)
    assert segs[-1].stop + 1 == sum(ns) - (len(ns) - 1)
    assert all(x.stop == y.start for x, y in itertools.pairwise(segs))
    assert [s.n_frames for s in segs] == ns


@FAST
@given(st.floats(-np.pi, np.pi), st.floats(-2, 2), st.floats(-2, 2), st.integers(0, 10_000))
def test_procrustes_is_equivariant_under_a_planar_motion(angle, tx, ty, seed):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(20, 3))
    G = Rt_to_T(rotation_z(angle), np.array([tx, ty, 0.0]))
    a, t = planar_procrustes(P, P @ G[:3, :3].T + G[:3, 3])
    assert np.isclose(np.cos(a), np.cos(angle)) and np.isclose(np.sin(a), np.sin(angle))
    np.testing.assert_allclose(t, [tx, ty], atol=1e-9)


@FAST
@given(st.floats(-0.2, 0.2), st.floats(-0.05, 0.05), st.floats(-0.05, 0.05),
       st.floats(-np.pi, np.pi), st.floats(-3, 3), st.floats(-3, 3))
def test_icp_result_moves_with_the_scene(angle, tx, ty, g_angle, gx, gy):
    rng = np.random.default_rng(0)
    xy = rng.uniform(-0.3, 0.3, size=(300, 2))
    P = np.column_stack([xy, 0.2 * np.sin(4 * xy[:, 0]) * np.cos(3 * xy[:, 1])])
    T = Rt_to_T(rotation_z(angle), np.array([tx, ty, 0.0]))
    Q = P @ T[:3, :3].T + T[:3, 3]
    G = Rt_to_T(rotation_z(g_angle), np.array([gx, gy, 0.0]))
    base = planar_icp(P, Q)
    moved = planar_icp(P @ G[:3, :3].T + G[:3, 3], Q @ G[:3, :3].T + G[:3, 3])
    np.testing.assert_allclose(moved.transform, G @ base.transform @ np.linalg.inv(G),
                               atol=1e-6)


@pytest.fixture(scope="module")
def editor(handshake_low):
    sc = handshake_low
    return Editor.from_videos(sc.videos, sc.interests, sc.lateral)


@SLOW
@given(st.data())
def test_any_allowed_n_gives_the_right_frames_and_closes_the_gap(editor, handshake_low, data):
    ns = [data.draw(st.integers(lo, hi)) for lo, hi in editor.disc_ranges()]
    r = editor.edit(handshake_low.commands, ns)
    assert len(r.a) == len(r.b) == sum(ns) - (len(ns) - 1)
    gaps = contact_gaps(r)
    assert gaps["after"].max() <= gaps["simultaneous"].min()  # the gap after <= before
    assert gaps["after"].max() <= gaps["duration_matched"].min()
    assert gaps["after"].max() < 0.005


def test_edit_of_a_moved_scene_is_the_moved_edit(handshake_low, handshake_edit):
    sc = handshake_low
    G = Rt_to_T(rotation_z(2.1), np.array([-1.3, 0.7, 0.0]))
    moved = Editor.from_videos([sc.a.transformed(G), sc.b.transformed(G)], sc.interests,
                   sc.lateral).edit(sc.commands, sc.disc_counts)
    for k in (0, 12, 22):
        for m, ref in ((moved.a, handshake_edit.a), (moved.b, handshake_edit.b)):
            np.testing.assert_allclose(m.frames[k].vertices,
                                       ref.frames[k].vertices @ G[:3, :3].T + G[:3, 3],
                                       atol=5e-3)
    np.testing.assert_allclose(moved.contact_gap, handshake_edit.contact_gap, atol=1e-3)


def test_inputs_are_never_modified(handshake_low):
    sc = handshake_low
    before = [(f.vertices.copy(), f.weights.toarray(), f.pose.rotations.copy())
              for f in (*sc.a.frames, *sc.b.frames)]
    Editor.from_videos(sc.videos, sc.interests).edit(sc.commands, (14, 12))
    for (V, W, R), f in zip(before, (*sc.a.frames, *sc.b.frames)):
        assert np.array_equal(V, f.vertices) and np.array_equal(W, f.weights.toarray())
        assert np.array_equal(R, f.pose.rotations)
        assert not f.vertices.flags.writeable and not f.weights.data.flags.writeable


def test_same_seed_gives_byte_identical_folders(tmp_path):
    from data_synth import scenarios
    from mhvlib.editing import edit_pair

    folders = []
    for run in range(2):
        sc = scenarios.high_five(seed=3, resolution=35)
        r = edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, sc.interests[0], sc.interests[1])
        for tag, v in (("in", sc.a), ("out", r.a), ("out_b", r.b)):
            save_video(v, tmp_path / f"{run}" / tag)
        folders.append(tmp_path / f"{run}")
    for tag in ("in", "out", "out_b"):
        cmp = filecmp.dircmp(folders[0] / tag, folders[1] / tag)
        assert not cmp.diff_files and not cmp.left_only and not cmp.right_only
        files = sorted(p.name for p in (folders[0] / tag).rglob("*") if p.is_file())
        match, mismatch, errors = filecmp.cmpfiles(folders[0] / tag, folders[1] / tag,
                                                   [str(p.relative_to(folders[0] / tag))
                                                    for p in (folders[0] / tag).rglob("*")
                                                    if p.is_file()], shallow=False)
        assert not mismatch and not errors and len(match) == len(files)


def test_edit_is_unchanged_by_a_uniform_time_shift(handshake_low, handshake_edit):
    """The same takes with k extra frames in front, edited on the same (shifted) segments."""
    from mhvlib.segmentation import Segment

    sc = handshake_low
    k_a, k_b = 3, 5
    a = sc.a.with_frames([*sc.a.frames[-k_a:], *sc.a.frames])  # any frames: they are not used
    b = sc.b.with_frames([*sc.b.frames[-k_b:], *sc.b.frames])
    ref = handshake_edit
    segs_a = [Segment(s.start + k_a, s.stop + k_a) for s in ref.input_segments[0]]
    segs_b = [Segment(s.start + k_b, s.stop + k_b) for s in ref.input_segments[1]]
    shifted = Editor.from_videos([a, b], sc.interests, sc.lateral, [segs_a, segs_b]).edit(
        sc.commands, sc.disc_counts)
    assert len(shifted.a) == len(ref.a)
    for k in range(len(ref.a)):
        np.testing.assert_allclose(shifted.a.frames[k].vertices, ref.a.frames[k].vertices,
                                   atol=1e-9)
        np.testing.assert_allclose(shifted.b.frames[k].vertices, ref.b.frames[k].vertices,
                                   atol=1e-9)
    src = np.concatenate([e.ends[0].sources for e in shifted.segment_edits])
    assert src.min() >= k_a  # the padding frames never serve as a source
