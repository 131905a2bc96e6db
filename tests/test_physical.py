"""Physical plausibility measures against answers known by construction (mhvlib.physical)."""

import numpy as np
import pytest
import trimesh

from mhvlib.errors import ParameterError
from mhvlib.physical import (
    boundary_jerk,
    contact_area,
    contact_normal_angle,
    foot_joints,
    foot_skate,
    penetrating_fraction,
    planted_feet,
    surface_normal,
    video_foot_skate,
)
from mhvlib.skeleton import Pose
from mhvlib.video import Frame


def _box(lo, hi, subdivisions=0):
    m = trimesh.creation.box(bounds=np.array([lo, hi], float))
    for _ in range(subdivisions):
        m = m.subdivide()
    n = len(m.vertices)
    return Frame(np.asarray(m.vertices, float), np.asarray(m.faces, np.int64), np.ones((n, 1)),
                 Pose(np.zeros(3), np.zeros((1, 3))))


def test_a_planted_foot_sliding_three_centimetres_in_one_frame_is_counted():
    P = np.zeros((5, 2, 3))
    P[3:, 0, 0] = 0.03  # foot 0 slides 3 cm between frames 2 and 3
    P[:, 1, 2] = 0.2  # foot 1 is in the air...
    P[2:, 1, 0] = 0.5  # ...so its move is no slide
    s = foot_skate(P)
    assert s.ratio == pytest.approx(1 / 4) and s.max_slide == pytest.approx(0.03)
    P[3:, 0, 0] = 0.02  # 2 cm: under the 2.5 cm of the convention
    assert foot_skate(P).ratio == 0.0
    lifted = P.copy()
    lifted[:, 0, 2] = 0.06  # 6 cm above the floor (the lowest foot, at 0): not planted
    lifted[3:, 0, 0] = 0.03
    assert foot_skate(lifted, floor=0.0).ratio == 0.0


def test_a_foot_under_the_given_floor_is_measured_and_planted_frames_are_found():
    P = np.zeros((4, 2, 3))
    P[:, 1, 2] = [0.0, 0.03, 0.3, -0.012]  # foot 1 lifts, then ends 12 mm under the floor
    planted, floor = planted_feet(P)
    assert floor == pytest.approx(-0.012)
    np.testing.assert_array_equal(planted[:, 1], [True, True, False, True])
    assert foot_skate(P, floor=0.0).below == pytest.approx(0.012)
    assert foot_skate(P).below == 0.0  # the take's own lowest foot is its floor
    with pytest.raises(ParameterError):
        planted_feet(np.zeros((3, 2)))


def test_a_cubic_path_changes_its_acceleration_evenly():
    from mhvlib.physical import acceleration_change

    t = np.arange(9.0)
    frames, change = acceleration_change(np.stack([t**3, 0 * t, 0 * t], axis=1))
    np.testing.assert_array_equal(frames, np.arange(2, 7))
    np.testing.assert_allclose(change, 12.0)  # a = 6 t per frame²: a(k+1) - a(k-1) = 12
    frames, change = acceleration_change(np.zeros((4, 3)))  # too short: defined nowhere
    assert len(frames) == len(change) == 0


def test_acceleration_jumps_are_found_where_segments_meet():
    t = np.arange(12.0)
    smooth = np.stack([0.5 * t**2, 0 * t, 0 * t], axis=1)  # constant acceleration
    assert boundary_jerk(smooth, [6]) == (0.0, 0.0)
    kinked = smooth.copy()
    kinked[6:, 1] = 0.1 * (t[6:] - 6) ** 2  # a sideways push starts at the boundary
    at, inside = boundary_jerk(kinked, [6])
    assert at == pytest.approx(0.2) and inside == pytest.approx(0.1)  # twice anything inside
    at, inside = boundary_jerk(kinked, [7])
    assert inside >= at


def test_two_boxes_face_to_face_touch_over_their_face():
    a = _box((0, 0, 0), (0.2, 0.2, 0.2), 5)
    b = _box((0.2, 0, 0), (0.4, 0.2, 0.2), 5)
    area = contact_area(a, b)
    # both 20 x 20 cm faces, and at most the strip of one grid step (0.2 / 32 m) around them
    h = 0.2 / 2**5
    assert 2 * 0.04 <= area <= 2 * (0.04 + 0.8 * h)
    apart = _box((0.21, 0, 0), (0.41, 0.2, 0.2), 5)
    assert contact_area(a, apart) == 0.0


def test_a_box_inside_another_penetrates_with_all_its_vertices():
    inner, outer = _box((0.1, 0.1, 0.1), (0.2, 0.2, 0.2)), _box((0, 0, 0), (0.3, 0.3, 0.3))
    frac = penetrating_fraction(inner, outer)
    assert frac == pytest.approx(inner.n_vertices / (inner.n_vertices + outer.n_vertices))
    assert penetrating_fraction(_box((0, 0, 0), (0.1, 0.1, 0.1)),
                                _box((0.2, 0, 0), (0.3, 0.1, 0.1))) == 0.0


def test_the_feet_of_a_performer_stay_put_in_the_paper_handshake(handshake_edit):
    a = handshake_edit.a
    assert [a.skeleton.names[j] for j in foot_joints(a.skeleton)] == ["r_ankle", "l_ankle"]
    assert video_foot_skate(a).ratio == 0.0


def test_contact_normals_of_facing_and_tilted_boxes():
    """Two boxes face to face: 0°; the second turned 30° about an axis in the contact plane:
    30°; on a box's corner the normal is the mean of its faces' (coarse mesh, one facet
    would be 0° or 90°)."""
    from mhvlib.transforms import rotation_z

    a = _box((0, 0, 0), (0.2, 0.2, 0.2), 3)
    b = _box((0.2, 0, 0), (0.4, 0.2, 0.2), 3)
    p = np.array([0.2, 0.1, 0.1])
    np.testing.assert_allclose(surface_normal(a.vertices, a.faces, p), [1, 0, 0], atol=1e-12)
    assert contact_normal_angle(a, b, p, p) == pytest.approx(0.0, abs=1e-6)
    R = rotation_z(np.deg2rad(30.0))
    turned = Frame((b.vertices - p) @ R.T + p, b.faces, b.weights, b.pose)
    assert contact_normal_angle(a, turned, p, p) == pytest.approx(30.0, abs=1e-6)
    corner = surface_normal(a.vertices, a.faces, np.array([0.2, 0.2, 0.1]), radius=0.03)
    np.testing.assert_allclose(corner, [2 ** -0.5, 2 ** -0.5, 0.0], atol=1e-9)


def test_a_large_triangle_under_the_point_is_searched_when_other_corners_are_near():
    """A box of 12 triangles, 40 cm a side, and a 2 cm box 4 cm above the middle of its top
    face: the point on the top face has no corner of the big box within the search ball
    but all of the small one's.  Choosing the searched triangles by their corners read the
    small box's underside (facing down); by their bounding boxes, the top face: up."""
    big = _box((-0.2, -0.2, -0.2), (0.2, 0.2, 0.2))
    small = _box((-0.01, -0.01, 0.24), (0.01, 0.01, 0.26))
    V = np.concatenate([big.vertices, small.vertices])
    F = np.concatenate([big.faces, small.faces + len(big.vertices)])
    p = np.array([0.0, 0.0, 0.2])
    np.testing.assert_allclose(surface_normal(V, F, p), [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(surface_normal(big.vertices, big.faces, p), [0, 0, 1],
                               atol=1e-12)
    # a point farther than `reach` from every triangle near it: the whole mesh is searched
    far = np.array([0.0, 0.0, 0.2 + 0.1])
    np.testing.assert_allclose(surface_normal(big.vertices, big.faces, far), [0, 0, 1],
                               atol=1e-12)
