import numpy as np
import pytest
from helpers import INTEREST, line, moving_hand

from mhvlib.contact import Face
from mhvlib.errors import GeometryError, MHVError, VideoError
from mhvlib.interest import Interest
from mhvlib.mhv import build_mhv, contact_points, disc_outline, envelope, envelope_near
from mhvlib.segmentation import Segment
from mhvlib.transforms import Rt_to_T, r_to_R

PATH = line([0.0, 0, 1.0], [0.0, 0, 1.3], 9, bias=1.3)


@pytest.fixture(scope="module")
def mhv():
    return build_mhv(moving_hand(PATH), INTEREST)


def test_axis_is_the_fitted_line_oriented_first_to_last(mhv):
    np.testing.assert_allclose(mhv.direction, [0, 0, 1], atol=1e-12)
    assert mhv.length == pytest.approx(0.3, abs=1e-12)
    np.testing.assert_allclose(mhv.normalized_params[[0, -1]], [0, 1])
    # tip is the interest point: hand joint + 0.1 m along x
    np.testing.assert_allclose(mhv.interest_points, PATH + [0.1, 0, 0], atol=1e-12)
    assert np.all(np.diff(mhv.params) >= 0)
    assert mhv.n_discs == 9 and len(mhv.discs()) == 9


def test_disc_projection_and_outline(mhv):
    d = mhv.discs()[0]
    assert d.shape[1] == 2
    outline = disc_outline(d)
    # the 0.1 x 0.04 box seen along z: its hull spans the box
    ext = np.ptp(outline @ np.stack([mhv.u[:2], mhv.v[:2]]), axis=0)
    assert sorted(np.round(ext, 6)) == pytest.approx([0.04, 0.1])


def test_mhv_of_moved_video_is_moved_mhv(mhv):
    T = Rt_to_T(r_to_R(np.array([0.3, -0.5, 1.1])), np.array([0.4, -1.0, 0.2]))
    moved = build_mhv(moving_hand(PATH).transformed(T), INTEREST)
    expected = mhv.transformed(T)
    np.testing.assert_allclose(moved.origin, expected.origin, atol=1e-9)
    np.testing.assert_allclose(moved.direction, expected.direction, atol=1e-9)
    np.testing.assert_allclose(moved.params, expected.params, atol=1e-9)
    for face, lateral in ((Face.PLUS, None), (Face.MINUS, None), (Face.ZERO, "palm")):
        a = contact_points(moved, face, lateral).points
        b = contact_points(expected, face, lateral).points
        np.testing.assert_allclose(a, b, atol=1e-9)
    for Va, Vb in zip(moved.volumes, expected.volumes):
        np.testing.assert_allclose(Va, Vb, atol=1e-9)


def test_scaling_keeps_spacing_ratios_exactly(mhv):
    s = mhv.scaled(1.7)
    np.testing.assert_allclose(s.spacing / s.spacing.sum(), mhv.spacing / mhv.spacing.sum(),
                               rtol=0, atol=1e-15)
    assert s.length == pytest.approx(1.7 * mhv.length)
    # discs keep their shape
    np.testing.assert_allclose(s.discs()[4], mhv.discs()[4], atol=1e-12)
    with pytest.raises(MHVError):
        mhv.scaled(0.0)


def test_split_returns_the_right_discs(mhv):
    first, second = mhv.split(3)
    assert first.frames.tolist() == [0, 1, 2, 3] and second.frames.tolist() == [3, 4, 5, 6, 7, 8]
    np.testing.assert_allclose(second.interest_points[0], first.interest_points[-1])
    np.testing.assert_allclose(first.direction, mhv.direction)
    np.testing.assert_allclose(second.axis_point(second.params), mhv.axis_point(mhv.params[3:]),
                               atol=1e-12)
    with pytest.raises(MHVError):
        mhv.split(0)


def test_contact_points_on_each_face(mhv):
    plus = contact_points(mhv, "+")
    minus = contact_points(mhv, "-")
    side = contact_points(mhv, "0", lateral="palm")
    # box 0.02 thick in z, 0.04 in y: + is the top (z + 0.01), 0/palm the +y side
    np.testing.assert_allclose(plus.points[:, 2], PATH[:, 2] + 0.01, atol=1e-9)
    np.testing.assert_allclose(minus.points[:, 2], PATH[:, 2] - 0.01, atol=1e-9)
    np.testing.assert_allclose(side.points[:, 1], 0.02, atol=1e-9)
    np.testing.assert_allclose(side.points[:, 0], PATH[:, 0] + 0.05, atol=1e-9)  # palm centre
    with pytest.raises(MHVError, match="lateral"):
        contact_points(mhv, "0")
    with pytest.raises(MHVError, match="parallel"):
        contact_points(mhv, "0", lateral=[0, 0, 1.0])


def test_lateral_towards_the_partner(mhv):
    from mhvlib.mhv import towards

    other = build_mhv(moving_hand(PATH + [0.3, 0.5, 0.0], root=(0.3, 0.5, 0)), INTEREST)
    d = towards(mhv, other)
    np.testing.assert_allclose(d, np.tile([0.3, 0.5, 0] / np.hypot(0.3, 0.5), (9, 1)), atol=1e-12)
    side = contact_points(mhv, "0", lateral=d)
    # the support point of the 0.1 x 0.04 box towards (0.3, 0.5): its far corner edge
    np.testing.assert_allclose(side.points[:, :2], np.tile([0.1, 0.02], (9, 1)), atol=1e-9)
    with pytest.raises(MHVError, match="coincide"):
        towards(mhv, mhv)


def test_envelope_is_watertight_and_contains_every_interest_vertex(mhv):
    import igl
    import trimesh

    env = envelope(mhv, spacing=0.006)
    m = trimesh.Trimesh(env.vertices, env.faces, process=False)
    assert m.is_watertight and m.volume > 0
    allV = np.concatenate(mhv.volumes)
    w = igl.fast_winding_number(env.vertices, env.faces, allV)
    assert w.min() > 0.5
    # the sweep: 0.1 x 0.04 box moved 0.3 up, so about 0.1 x 0.04 x 0.32
    assert m.volume == pytest.approx(0.1 * 0.04 * 0.32, rel=0.2)
    labels = set(env.labels.tolist())
    assert labels == {"+", "\u2212", "0"}
    assert env.face_points("+")[:, 2].min() > 1.15  # the + face is at the top end
    assert env.face_points("-")[:, 2].max() < 1.15


def test_envelope_of_a_scenario_segment(handshake_low):
    import igl
    import trimesh

    from mhvlib.mhv import build_mhvs
    from mhvlib.segmentation import segment_video

    sc = handshake_low
    mhv = build_mhvs(sc.a, sc.interests[0], segment_video(sc.a, sc.interests[0]))[0]
    env = envelope(mhv)
    assert trimesh.Trimesh(env.vertices, env.faces, process=False).is_watertight
    w = igl.fast_winding_number(env.vertices, env.faces, np.concatenate(mhv.volumes))
    assert w.min() > 0.5
    # the level set is min_k d_k = dilation (one 6 mm cell) with exact distances: off the
    # cap closing the cut at the elbow, the vertices sit at 6 mm from the nearest frame's
    # surface (measured at this resolution: 87 % within 0.5 mm, median 0.02 mm off; with
    # libigl's fast-winding-number signed distance, used before, 75 % and 0.13 mm)
    d = np.min([np.sqrt(igl.point_mesh_squared_distance(env.vertices, V, F)[0])
                for V, F in zip(mhv.volumes, mhv.volume_faces) if len(F)], axis=0)
    err = np.abs(d - 0.006)
    assert np.median(err) < 5e-5
    assert np.mean(err < 5e-4) > 0.83


def test_envelope_near_points_is_the_whole_envelope_there():
    # a fresh MHV (the module's may have its whole envelope cached, which is then returned)
    m = build_mhv(moving_hand(PATH), INTEREST)
    points, radius = contact_points(m, "+").points[-2:], 0.03
    near = envelope_near(m, points, radius, spacing=0.006)
    full = envelope(build_mhv(moving_hand(PATH), INTEREST), spacing=0.006)
    inside = np.min(np.linalg.norm(full.vertices[:, None] - points[None], axis=2), axis=1)
    want = inside < radius
    assert 20 < len(near.vertices) == want.sum() < len(full.vertices) / 3
    order_n = np.lexsort(np.round(near.vertices, 9).T)
    order_f = np.lexsort(np.round(full.vertices[want], 9).T)
    np.testing.assert_allclose(near.vertices[order_n], full.vertices[want][order_f], atol=1e-12)
    assert (near.labels[order_n] == full.labels[want][order_f]).all()
    assert "+" in near.labels.tolist()  # the points are at the top end
    assert len(near.faces) and near.faces.max() < len(near.vertices)
    assert envelope_near(m, points, radius, spacing=0.006) is near  # kept
    with pytest.raises(MHVError, match="at least one point"):
        envelope_near(m, np.zeros((0, 3)), radius)


def test_a_part_that_stays_has_its_own_direction_as_axis():
    # the toy hand held at one place, trembling 0.2 mm: its axis is hand joint -> tip (+x)
    tremble = np.random.default_rng(0).normal(scale=2e-4, size=(7, 3))
    still = moving_hand(np.tile([0.0, 0, 1], (7, 1)) + tremble)
    mhv = build_mhv(still, INTEREST)
    assert mhv.still and mhv.length < 1e-3
    np.testing.assert_allclose(mhv.direction, [1.0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(mhv.normalized_params, np.linspace(0, 1, 7))  # evenly in time
    tip = contact_points(mhv, Face.PLUS).points  # the far end of the box, 10 cm past the joint
    np.testing.assert_allclose(tip[:, 0], 0.1 + tremble[:, 0], atol=1e-9)
    back = contact_points(mhv, Face.MINUS).points  # the root side, at the hand joint
    np.testing.assert_allclose(back[:, 0], tremble[:, 0], atol=1e-9)
    side = contact_points(mhv, Face.ZERO, np.array([0.0, 1.0, 0.0])).points  # the palm (+y)
    np.testing.assert_allclose(side[:, 1], 0.02 + tremble[:, 1], atol=1e-9)
    assert not build_mhv(moving_hand(PATH), INTEREST).still


def test_degenerate_input():
    still = moving_hand(np.tile([0.0, 0, 1], (5, 1)))
    # the root, at the hand joint's place: no motion, no parent, a child of length 0
    with pytest.raises(GeometryError, match="neither moves nor has a bone direction"):
        build_mhv(still, Interest(("root",), point="root"))

    with pytest.raises(MHVError, match="no joint named"):
        build_mhv(moving_hand(PATH), Interest(("wrist",)))
    with pytest.raises(GeometryError, match="empty in frame 0"):
        build_mhv(moving_hand(PATH), Interest(("tip",)))
    with pytest.raises(VideoError, match="exceeds"):
        build_mhv(moving_hand(PATH), INTEREST, Segment(0, 20))


def test_a_side_contact_is_sought_on_the_hand_when_the_interest_names_it():
    """A forearm that juts out further towards the partner than the hand (a bent wrist, a
    fused mesh) is not taken for the contact: with a lateral *vector* too (takes without a
    palm normal), a 0 face's point lies on the palm bone and its fingers."""
    from data_synth.toy import box
    from mhvlib.skeleton import Pose, Skeleton
    from mhvlib.video import Frame, Video3D

    sk = Skeleton(("root", "forearm", "hand", "finger"), np.array([-1, 0, 1, 2]),
                  np.array([[0.0, 0, 0], [0, 0, 0], [0.25, 0, 0], [0.08, 0, 0]]))
    frames = []
    for z in np.linspace(1.0, 1.3, 7):
        parts = [(box([0.125, 0.02, z], (0.25, 0.1, 0.05), 1), 1),  # forearm: reaches y 0.07
                 (box([0.29, 0.0, z], (0.08, 0.04, 0.02), 1), 2),  # palm: y 0.02
                 (box([0.36, 0.0, z], (0.06, 0.03, 0.02), 1), 3)]  # fingers: y 0.015
        V = np.concatenate([p[0][0] for p in parts])
        offs = np.cumsum([0] + [len(p[0][0]) for p in parts[:-1]])
        F = np.concatenate([p[0][1] + o for p, o in zip(parts, offs)])
        W = np.zeros((len(V), 4))
        for (mesh, j), o in zip(parts, offs):
            W[o:o + len(mesh[0]), j] = 1.0
        frames.append(Frame(V, F, W, Pose(np.array([0.0, 0, z]), np.zeros((4, 3)))))
    video = Video3D(tuple(frames), sk, fps=10.0)
    lateral = np.array([0.0, 1.0, 0.0])
    named = build_mhv(video, Interest(("forearm", "hand", "finger"), palm_bone="hand"))
    assert named.hand_bones == (2, 3) and named.palm is None
    side = contact_points(named, "0", lateral=lateral).points
    np.testing.assert_allclose(side[:, 1], 0.02, atol=1e-9)  # the palm's side, not the forearm's
    assert np.all((side[:, 0] >= 0.25 - 1e-9) & (side[:, 0] <= 0.39 + 1e-9))
    whole = build_mhv(video, Interest(("forearm", "hand", "finger")))
    assert whole.hand_bones == ()
    np.testing.assert_allclose(contact_points(whole, "0", lateral=lateral).points[:, 1], 0.07,
                               atol=1e-9)
    # the leading face is the whole volume's, palm bone named or not
    np.testing.assert_allclose(contact_points(named, "+").points,
                               contact_points(whole, "+").points, atol=1e-12)


def _exact_envelope_mesh(mhv, spacing, near=None):
    """The envelope's marching cubes on the exact field everywhere: every grid point's
    distance to every frame's volume (signed by its winding number), no narrow band, no
    point left out; with ``near = (points, pad)`` only the grid points within ``pad`` of
    the points, the others outside, as ``envelope_near`` documents."""
    import igl
    from scipy.spatial import cKDTree

    from mhvlib._arrays import bounds
    from mhvlib.meshing import Grid, contour

    margin = 4 * spacing
    lo, hi = bounds(np.concatenate(mhv.volumes))
    lo, hi = lo - margin, hi + margin
    if near is not None:
        P, pad = near
        lo, hi = np.maximum(lo, P.min(axis=0) - pad), np.minimum(hi, P.max(axis=0) + pad)
    grid = Grid(lo, hi, spacing, 4 * margin)
    for V, F in zip(mhv.volumes, mhv.volume_faces):
        vlo, vhi = bounds(V)
        sl, Q = grid.block(vlo - margin, vhi + margin)
        u = np.sqrt(igl.point_mesh_squared_distance(Q, V, F)[0])
        d = np.where(igl.fast_winding_number(V, F, Q) > 0.5, -u, u)
        if near is not None:
            d = np.where(np.isfinite(cKDTree(P).query(Q, distance_upper_bound=pad)[0]), d,
                         4 * margin)
        grid.combine(sl, np.clip(d, -4 * margin, 4 * margin), np.minimum)
    return contour(grid, level=spacing, orient=near is None)


def test_the_envelope_of_a_slow_sweep_is_the_exact_fields_whole_and_near_points():
    """Eight frames 1 cm apart (each mostly inside the one before: the points the earlier
    frames settle below δ - s are skipped) and the envelope near a few points: both the
    exact field's mesh, vertex for vertex."""
    from mhvlib.mhv import _envelope_mesh

    m = build_mhv(moving_hand(line([0.0, 0, 1.0], [0.06, 0.03, 1.03], 8), body=False),
                  INTEREST)
    V, F = _envelope_mesh(m, 0.006, None)
    V0, F0 = _exact_envelope_mesh(m, 0.006)
    assert len(F) > 1000
    np.testing.assert_array_equal(V, V0)
    np.testing.assert_array_equal(F, F0)
    P = np.array([[0.1, 0.0, 1.0], [0.16, 0.03, 1.03]])
    V, F = _envelope_mesh(m, 0.006, None, near=(P, 0.03))
    V0, F0 = _exact_envelope_mesh(m, 0.006, near=(P, 0.03))
    assert len(F) > 200
    np.testing.assert_array_equal(V, V0)
    np.testing.assert_array_equal(F, F0)


@pytest.mark.parametrize("subdivisions", [0, 2])
def test_the_narrow_band_envelope_is_the_exact_fields_on_coarse_triangles(subdivisions):
    """A hand of 12 triangles (sides up to 18 cells of 6 mm, no vertex near most of their
    points) and one of 192: the band grown from surface samples holds every grid point
    the level set's cells read, so the mesh is the exact field's, vertex for vertex.  The
    band grown from the vertices alone missed most of the 12-triangle box's faces."""
    from mhvlib.mhv import _envelope_mesh

    m = build_mhv(moving_hand(line([0.0, 0, 1.0], [0.05, 0.02, 1.12], 4), body=False,
                              subdivisions=subdivisions), INTEREST)
    assert len(m.volume_faces[0]) == (12 if subdivisions == 0 else 192)
    V, F = _envelope_mesh(m, 0.006, None)
    V0, F0 = _exact_envelope_mesh(m, 0.006)
    assert len(F) > 1000
    np.testing.assert_array_equal(V, V0)
    np.testing.assert_array_equal(F, F0)

