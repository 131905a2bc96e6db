"""Every measure of mhvlib.metrics against an answer known by construction."""

import numpy as np
import pytest
import trimesh

from mhvlib.metrics import (
    interpolated_original,
    penetration_depth,
    played_frames,
    rotation_angles_deg,
    surface_gap,
)
from mhvlib.skeleton import Pose
from mhvlib.transforms import R_to_r, r_to_R
from mhvlib.video import Frame


def _frame(mesh: trimesh.Trimesh) -> Frame:
    n = len(mesh.vertices)
    return Frame(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64),
                 np.ones((n, 1)), Pose(np.zeros(3), np.zeros((1, 3))))


def _box(lo, hi) -> Frame:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return _frame(trimesh.creation.box(bounds=np.stack([lo, hi])))


def test_two_boxes_overlapping_by_one_centimetre_penetrate_ten_millimetres():
    a = _box((0.0, 0.0, 0.0), (0.2, 0.2, 0.2))
    b = _box((0.19, -0.05, -0.05), (0.39, 0.25, 0.25))  # A's +x face is 1 cm inside B
    assert penetration_depth(a, b) == pytest.approx(0.010, abs=1e-9)
    assert penetration_depth(b, a) == pytest.approx(0.010, abs=1e-9)


def test_boxes_apart_do_not_penetrate():
    a = _box((0.0, 0.0, 0.0), (0.2, 0.2, 0.2))
    b = _box((0.25, 0.0, 0.0), (0.45, 0.2, 0.2))
    assert penetration_depth(a, b) == 0.0


def test_two_spheres_three_centimetres_apart_have_a_surface_gap_of_thirty_millimetres():
    s = trimesh.creation.icosphere(subdivisions=3, radius=0.05)
    v = s.vertices[0] / np.linalg.norm(s.vertices[0])  # a vertex; -v is one too (symmetric)
    a = _frame(s)
    b = _frame(trimesh.Trimesh(s.vertices + v * (0.1 + 0.03), s.faces, process=False))
    mask_a, mask_b = np.ones(a.n_vertices, bool), np.ones(b.n_vertices, bool)
    assert surface_gap(a, b, mask_a, mask_b) == pytest.approx(0.030, abs=1e-9)
    # touching or overlapping: 0
    c = _frame(trimesh.Trimesh(s.vertices + v * 0.09, s.faces, process=False))
    assert surface_gap(a, c, mask_a, np.ones(c.n_vertices, bool)) == 0.0


def test_a_known_rotation_is_a_joint_change_of_that_angle():
    rng = np.random.default_rng(4)
    ref = rng.normal(size=(5, 7, 3))
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    turned = R_to_r(r_to_R(ref) @ r_to_R(np.radians(30.0) * axis))
    np.testing.assert_allclose(rotation_angles_deg(ref, turned), 30.0, atol=1e-9)
    np.testing.assert_allclose(rotation_angles_deg(ref, ref), 0.0, atol=1e-5)


def test_an_original_replayed_at_its_own_discs_is_itself():
    rng = np.random.default_rng(5)
    rot = rng.normal(size=(6, 4, 3))
    s = np.array([0.0, 0.1, 0.3, 0.6, 0.8, 1.0])
    np.testing.assert_allclose(interpolated_original(rot, s, s), rot, atol=1e-12)
    half = interpolated_original(rot, s, np.array([0.2]))  # half-way between discs 1 and 2
    np.testing.assert_allclose(half[0], 0.5 * (rot[1] + rot[2]), atol=1e-12)


def test_baselines_play_the_frames_they_say():
    assert played_frames(4, 4, "simultaneous").tolist() == [0, 1, 2, 3]
    assert played_frames(5, 3, "duration_matched").tolist() == [0, 2, 4]
    with pytest.raises(Exception, match="playback mode"):
        played_frames(3, 3, "sideways")


def test_segment_distances_match_dense_sampling():
    from mhvlib.metrics import segment_distances

    rng = np.random.default_rng(3)
    p0, p1, q0, q1 = (rng.normal(size=(6, 3)) for _ in range(4))
    q1[0] = q0[0]  # a degenerate segment (a point)
    d = segment_distances(p0, p1, q0, q1)
    u = np.linspace(0, 1, 401)
    for i in range(6):
        P = p0[i] + u[:, None] * (p1[i] - p0[i])
        for j in range(6):
            Q = q0[j] + u[:, None] * (q1[j] - q0[j])
            dense = np.linalg.norm(P[:, None] - Q[None], axis=2).min()
            assert d[i, j] <= dense + 1e-12 and d[i, j] >= dense - 5e-3


def test_crossed_bars_a_millimetre_apart_measure_a_millimetre():
    """Two surfaces closest inside their triangles: no vertex is near the other."""
    import trimesh

    from mhvlib.metrics import surface_gap
    from mhvlib.skeleton import Pose
    from mhvlib.video import Frame

    def bar(extents, z):
        m = trimesh.creation.box(extents=extents)
        V = np.asarray(m.vertices) + [0.0, 0.0, z]
        return Frame(V, np.asarray(m.faces), np.ones((len(V), 1)), Pose(np.zeros(3),
                                                                          np.zeros((1, 3))))

    a = bar((1.0, 0.02, 0.02), 0.0)  # along x, top at z = 0.01
    b = bar((0.02, 1.0, 0.02), 0.021)  # along y, bottom at z = 0.011
    mask = np.ones(8, dtype=bool)
    assert surface_gap(a, b, mask, mask) == pytest.approx(0.001, abs=1e-9)


def test_the_retimed_input_is_the_captured_frames_in_output_order(handshake_edit):
    from mhvlib.metrics import motion_report, retimed_input

    r = handshake_edit
    for end in (0, 1):
        perf, part = r.end_parts()[end]
        v = retimed_input(r, end)
        assert len(v) == len(r.videos[perf])  # one captured frame per output frame
        first, last = part.segments[0].start, part.segments[-1].stop
        assert v.frames[0].pose == r.originals[perf].frames[first].pose
        assert v.frames[-1].pose == r.originals[perf].frames[last].pose
    rows = motion_report(r)["foot_skate"]
    assert all(0.0 <= row["retimed_input_ratio"] <= 1.0 for row in rows)


def test_touched_bones_says_which_of_the_partners_bones_a_part_lies_on():
    from mhvlib.metrics import touched_bones

    mesh = trimesh.creation.box(bounds=[[0.0, 0, 0], [0.2, 0.1, 0.1]]).subdivide().subdivide()
    V = np.asarray(mesh.vertices, float)
    W = np.zeros((len(V), 2))
    W[V[:, 0] < 0.1, 0] = 1.0  # B's left half on bone "a", its right half on "b"
    W[V[:, 0] >= 0.1, 1] = 1.0
    b = Frame(V, np.asarray(mesh.faces, np.int64), W, Pose(np.zeros(3), np.zeros((2, 3))))
    def part(lo, hi):  # a box with vertices all over its faces
        m = trimesh.creation.box(bounds=np.array([lo, hi], float))
        return _frame(m.subdivide().subdivide().subdivide())

    hand = part([0.12, 0.0, 0.1], [0.2, 0.1, 0.15])  # resting on B's right half's top
    near = touched_bones([hand], [np.ones(hand.n_vertices, bool)], [b], ("a", "b"))
    assert list(near) == ["b"] and near["b"] == 1.0
    wide = part([0.05, 0.0, 0.1], [0.2, 0.1, 0.15])  # across both halves, more on b
    shares = touched_bones([wide], [np.ones(wide.n_vertices, bool)], [b], ("a", "b"))
    assert list(shares) == ["b", "a"] and sum(shares.values()) == pytest.approx(1.0)
    assert shares["b"] > shares["a"] > 0
    far = part([0.0, 0.0, 0.3], [0.1, 0.1, 0.4])
    assert touched_bones([far], [np.ones(far.n_vertices, bool)], [b], ("a", "b")) == {}
