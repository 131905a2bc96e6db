import numpy as np
import pytest

from mhvlib.errors import GeometryError, ParameterError, VideoError
from mhvlib.skeleton import Pose
from mhvlib.transforms import Rt_to_T, rotation_z
from mhvlib.video import Frame, Video3D, concatenate

V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def _frame(chain, shift=0.0, **kw):
    W = np.zeros((4, 4))
    W[:, 1] = 1.0
    args = {"vertices": V + shift, "faces": F, "weights": W,
            "pose": Pose(np.array([shift, 0, 0]), np.zeros((4, 3)))}
    args.update(kw)
    return Frame(**args)


def test_frame_rejects_non_finite_vertices(chain):
    bad = V.copy()
    bad[2, 1] = np.nan
    with pytest.raises(GeometryError, match="vertex 2"):
        _frame(chain, vertices=bad)


def test_a_moved_frame_shares_its_topology_and_checks_its_vertices(chain):
    f = _frame(chain)
    pose = Pose(np.array([0.5, 0, 0]), np.zeros((4, 3)))
    g = f.moved(V + 0.5, pose)
    assert g.faces is f.faces and g.weights is f.weights and g.pose is pose
    np.testing.assert_array_equal(g.vertices, V + 0.5)
    assert not g.vertices.flags.writeable
    bad = V.copy()
    bad[1, 0] = np.inf
    with pytest.raises(GeometryError, match="finite"):
        f.moved(bad, pose)
    with pytest.raises(GeometryError):
        f.moved(V[:3], pose)
    with pytest.raises(VideoError, match="same skeleton"):
        f.moved(V, Pose(np.zeros(3), np.zeros((5, 3))))
    T = Rt_to_T(rotation_z(0.3), np.array([0.2, 0.0, 0.0]))  # a rigid motion moves the frames
    video = Video3D((f, _frame(chain, 0.1)), chain, 10.0)
    moved = video.transformed(T)
    assert all(a.faces is b.faces for a, b in zip(video.frames, moved.frames))


def test_a_frame_like_another_shares_equal_faces_and_weights_only(chain):
    f = _frame(chain)
    pose = Pose(np.array([0.5, 0, 0]), np.zeros((4, 3)))
    same = f.like(V + 0.5, F.copy(), f.weights.toarray(), pose)  # equal, not the same arrays
    assert same.faces is f.faces and same.weights is f.weights
    np.testing.assert_array_equal(same.vertices, V + 0.5)
    assert f.like(V, F.copy(), f.weights.copy(), pose).weights is f.weights  # sparse too
    other = f.like(V, F[:, [0, 2, 1]], f.weights, pose)  # the faces turned: its own, checked
    assert other.faces is not f.faces
    np.testing.assert_array_equal(other.faces, F[:, [0, 2, 1]])
    W = np.zeros((4, 4))
    W[:, 2] = 1.0
    assert f.like(V, F, W, pose).weights is not f.weights
    with pytest.raises(GeometryError, match="sum to"):
        f.like(V, F, W * 0.5, pose)  # not equal: checked as a new frame


def test_frame_rejects_faces_out_of_range_and_degenerate(chain):
    with pytest.raises(GeometryError, match="outside"):
        _frame(chain, faces=np.array([[0, 1, 7]]))
    with pytest.raises(GeometryError, match="repeats a vertex"):
        _frame(chain, faces=np.array([[0, 1, 1]]))


def test_frame_rejects_bad_weights(chain):
    W = np.full((4, 4), 0.2)
    with pytest.raises(GeometryError, match="sum to 0.8"):
        _frame(chain, weights=W)
    W = np.zeros((4, 4))
    W[:, 0] = 1.5
    W[:, 1] = -0.5
    with pytest.raises(GeometryError, match="negative"):
        _frame(chain, weights=W)
    with pytest.raises(GeometryError, match="shape"):
        _frame(chain, weights=np.ones((3, 4)) / 4)


def test_video_needs_frames_of_its_skeleton(chain):
    with pytest.raises(VideoError, match="no frames"):
        Video3D((), chain)
    bad = Frame(V, F, np.ones((4, 2)) / 2, Pose(np.zeros(3), np.zeros((2, 3))))
    with pytest.raises(VideoError, match="2 joints"):
        Video3D((bad,), chain)


def test_slicing_and_concatenation(chain):
    v = Video3D(tuple(_frame(chain, s) for s in range(5)), chain, fps=10.0, name="v")
    assert len(v) == 5
    assert isinstance(v[2], Frame) and v[2].vertices[0, 0] == 2.0
    part = v[1:4]
    assert isinstance(part, Video3D) and len(part) == 3 and part.fps == 10.0
    joined = concatenate([v[0:3], v[2:5]], shared_boundary=True)
    assert len(joined) == 5
    np.testing.assert_array_equal(joined.root_translations, v.root_translations)
    assert len(concatenate([v, v])) == 10
    with pytest.raises(VideoError, match="empty"):
        v[3:3]
    with pytest.raises(VideoError, match="out of range"):
        v[9]


def test_transformed_moves_meshes_and_skeleton_together(chain):
    rng = np.random.default_rng(0)
    frames = tuple(_frame(chain, 0.0, pose=Pose(rng.normal(size=3), rng.normal(size=(4, 3))))
                   for _ in range(3))
    v = Video3D(frames, chain)
    T = Rt_to_T(rotation_z(0.7), np.array([1.0, -2.0, 0.3]))
    w = v.transformed(T)
    np.testing.assert_allclose(w.frames[1].vertices, V @ T[:3, :3].T + T[:3, 3], atol=1e-12)
    P0 = v.joint_positions()
    P1 = w.joint_positions()
    np.testing.assert_allclose(P1, P0 @ T[:3, :3].T + T[:3, 3], atol=1e-12)


def test_inputs_are_not_modified_and_arrays_are_read_only(chain):
    verts = V.copy()
    f = _frame(chain, vertices=verts)
    verts[0, 0] = 99.0
    assert f.vertices[0, 0] == 0.0
    assert not f.vertices.flags.writeable


def _lazy_take(chain, n=4, seed=3):
    """A rest frame skinned lazily to ``n`` random poses of the chain, and the same eagerly."""
    from mhvlib.skinning import relative_transforms

    rng = np.random.default_rng(seed)
    W = rng.random((4, 4)) * (rng.random((4, 4)) < 0.6) + np.eye(4)
    rest = _frame(chain, weights=W / W.sum(1, keepdims=True), pose=chain.rest_pose())
    poses = [Pose(rng.normal(size=3), rng.normal(scale=0.5, size=(4, 3))) for _ in range(n)]
    M = [relative_transforms(chain, rest.pose, p) for p in poses]
    lazy = [rest.skinned(m, p, lazy=True) for m, p in zip(M, poses)]
    eager = [rest.skinned(m, p) for m, p in zip(M, poses)]
    return rest, lazy, eager


def test_a_lazy_frame_is_the_eager_skinning_bit_for_bit_and_holds_no_vertices(chain):
    from mhvlib.skinning import skin_between

    rest, lazy, eager = _lazy_take(chain)
    for f, g in zip(lazy, eager):
        assert f.lazy and not g.lazy and not rest.lazy
        assert f.faces is rest.faces and f.weights is rest.weights
        np.testing.assert_array_equal(f.vertices, g.vertices)
        np.testing.assert_array_equal(
            g.vertices, skin_between(chain, rest.vertices, rest.weights, rest.pose, g.pose))
        assert not f.vertices.flags.writeable and f.n_vertices == 4
        held = [a for a in f.__dict__.values() if isinstance(a, np.ndarray)]
        assert all(a is f.faces for a in held)  # its (shared) faces only: no positions kept
    # reading some vertices computes the same rows; a submesh, the eager one's
    mask = np.array([True, False, True, True])
    for f, g in zip(lazy, eager):
        np.testing.assert_array_equal(f.vertices_at(mask), g.vertices[mask])
        np.testing.assert_array_equal(f.vertices_at(np.array([3, 0])), g.vertices[[3, 0]])
        for a, b in zip(f.submesh(mask), g.submesh(mask)):
            np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(eager[0].submesh(mask)[1], [[0, 2, 1]])
    with pytest.raises(GeometryError, match=r"\(4,\) bool mask"):
        lazy[0].submesh(np.array([1, 0, 1, 1]))
    with pytest.raises(GeometryError, match="outside"):
        lazy[0].vertices_at(np.array([0, 4]))
    with pytest.raises(GeometryError, match="shape"):
        eager[0].vertices_at(np.ones(3, bool))
    with pytest.raises(ParameterError, match=r"transforms must have shape \(4, 4, 4\)"):
        rest.skinned(np.eye(4)[None], rest.pose)
    with pytest.raises(VideoError, match="same skeleton"):
        rest.skinned(np.tile(np.eye(4), (4, 1, 1)), Pose(np.zeros(3), np.zeros((5, 3))))


def test_lazy_frames_stay_lazy_when_moved_and_pickle_as_their_recipe(chain):
    import pickle

    rest, lazy, eager = _lazy_take(chain)
    T = Rt_to_T(rotation_z(0.7), np.array([1.0, -2.0, 0.3]))
    moved_lazy = Video3D(tuple(lazy), chain).transformed(T)
    moved_eager = Video3D(tuple(eager), chain).transformed(T)
    for f, g in zip(moved_lazy, moved_eager):
        assert f.lazy and not g.lazy and f.faces is rest.faces
        np.testing.assert_array_equal(f.vertices, g.vertices)
        np.testing.assert_array_equal(f.vertices_at(np.array([2, 1])), g.vertices[[2, 1]])
        assert f.pose.root_translation.tolist() == g.pose.root_translation.tolist()
    # a lazy frame skinned again (surface generation's) is lazy; forced eager it is not
    M = np.tile(Rt_to_T(rotation_z(0.2), np.zeros(3)), (4, 1, 1))
    again = moved_lazy[1].skinned(M, rest.pose)
    assert again.lazy and not moved_lazy[1].skinned(M, rest.pose, lazy=False).lazy
    np.testing.assert_array_equal(again.vertices, moved_eager[1].skinned(M, rest.pose).vertices)
    import copy
    import dataclasses

    other = dataclasses.replace(again, pose=moved_lazy[0].pose)  # a frame of those fields
    assert not other.lazy and other.pose is moved_lazy[0].pose
    np.testing.assert_array_equal(other.vertices, again.vertices)
    assert copy.deepcopy(again).lazy
    back = pickle.loads(pickle.dumps(again))
    assert back.lazy
    np.testing.assert_array_equal(back.vertices, again.vertices)
    np.testing.assert_array_equal(back.faces, again.faces)
    with pytest.raises(VideoError, match="rigid"):
        again.rigidly_moved(np.diag([2.0, 1, 1, 1]), rest.pose)
    Mc = M.copy()
    rest.skinned(Mc, rest.pose, lazy=True)
    assert Mc.flags.writeable  # the caller's transforms are copied, not frozen under them
