"""The compiled kernels (mhvlib._kernels) against independent numpy expressions."""

import numpy as np
import pytest
import scipy.sparse as sp

from mhvlib import _kernels as K
from mhvlib.ik import solve_ik
from mhvlib.transforms import r_to_R


def _reference_skin(V, W, M):
    """The blend written out: per vertex, the weighted sum of the joints' 3 x 4 rows."""
    A = np.einsum("nj,jab->nab", W, M[:, :3, :])
    return np.einsum("nab,nb->na", A[:, :, :3], V) + A[:, :, 3]


@pytest.fixture
def blend():
    rng = np.random.default_rng(0)
    n, J = 500, 7
    V = rng.normal(size=(n, 3))
    W = np.zeros((n, J))
    for i in range(n):  # up to 4 influences, rows summing to 1
        k = rng.choice(J, size=rng.integers(1, 5), replace=False)
        W[i, k] = rng.random(len(k))
    W /= W.sum(axis=1, keepdims=True)
    M = np.tile(np.eye(4), (J, 1, 1))
    M[:, :3, :3] = r_to_R(rng.normal(size=(J, 3)))
    M[:, :3, 3] = rng.normal(size=(J, 3))
    return V, W, M


def test_skinning_kernels_equal_the_written_out_blend(blend):
    V, W, M = blend
    rows = np.ascontiguousarray(M[:, :3, :].reshape(-1, 12))
    ref = _reference_skin(V, W, M)
    np.testing.assert_allclose(K.skin_dense(W, rows, V), ref, atol=1e-12)
    C = sp.csr_array(W)
    np.testing.assert_allclose(K.skin_csr(C.indptr, C.indices, C.data, rows, V), ref,
                               atol=1e-12)


def test_skinning_by_identity_transforms_keeps_the_mesh(blend):
    from mhvlib.skinning import skin

    V, W, M = blend
    np.testing.assert_allclose(skin(V, W, np.tile(np.eye(4), (W.shape[1], 1, 1))), V,
                               atol=1e-14)
    np.testing.assert_allclose(skin(V, W, M), skin(V, sp.csr_array(W), M), atol=1e-15)


def test_chain_point_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    offsets = np.array([[0.0, 0.0, 1.0], [0.3, 0.0, 0.0], [0.0, 0.25, 0.0], [0.0, 0.0, 0.1]])
    rots = rng.normal(scale=0.7, size=(4, 3))
    root, local = rng.normal(size=3), np.array([0.02, -0.01, 0.05])
    cols = np.array([1, 3, -1, 2], dtype=np.int64)  # -1: a joint off the chain
    J = np.empty((3, 15))
    p = K.chain_point_jacobian(root, offsets, rots, local, cols, J)
    # the point by plain forward kinematics
    R, t = np.eye(3), root + offsets[0]
    for i in range(4):
        if i:
            t = t + R @ offsets[i]
        R = R @ r_to_R(rots[i])
    np.testing.assert_allclose(p, R @ local + t, atol=1e-14)
    h = 1e-6
    for k, c in enumerate(cols):
        for m in range(3):
            if c < 0:
                assert np.all(J[:, 3 * k + m] == 0)
                continue
            d = np.zeros_like(rots)
            d[c, m] = h
            plus = K.chain_point_jacobian(root, offsets, rots + d, local, cols, np.empty_like(J))
            minus = K.chain_point_jacobian(root, offsets, rots - d, local, cols, np.empty_like(J))
            np.testing.assert_allclose(J[:, 3 * k + m], (plus - minus) / (2 * h), atol=1e-8)
    np.testing.assert_array_equal(J[:, -3:], np.eye(3))


def test_compiled_ik_reaches_a_reachable_target_within_its_limits(chain, random_pose):
    """A target the arm can reach is met to 1e-7 m and no joint leaves its limits."""
    wrt = [0, 1, 2]
    goal = chain.fk_pose(random_pose)[chain.n_joints - 1, :3, 3]
    start = random_pose.replace(rotations=chain.clip(random_pose.rotations * 0.3))
    res = solve_ik(chain, start, chain.n_joints - 1, goal, wrt)
    assert res.converged and res.residual <= 1e-7
    q = res.pose.rotations
    assert np.all(q >= chain.lower - 1e-12) and np.all(q <= chain.upper + 1e-12)
    reached = chain.fk_pose(res.pose)[chain.n_joints - 1, :3, 3]
    assert np.linalg.norm(reached - goal) == pytest.approx(res.residual, abs=1e-12)


def test_signed_volume_is_six_times_the_enclosed_volume_with_its_orientation():
    from data_synth.toy import box

    V, F = box((0.3, -0.2, 0.1), (0.2, 0.3, 0.4), subdivisions=2)
    expected = np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])).sum()
    assert K.signed_volume(V, F) == pytest.approx(expected, rel=1e-12)
    assert K.signed_volume(V, F) == pytest.approx(6 * 0.2 * 0.3 * 0.4, rel=1e-9)
    assert K.signed_volume(V, F[:, ::-1].copy()) == pytest.approx(-expected, rel=1e-12)


def test_box_and_face_masks_equal_numpys():
    rng = np.random.default_rng(1)
    V = rng.uniform(-1, 1, size=(2000, 3))
    lo, hi = np.array([-0.3, -0.5, 0.0]), np.array([0.4, 0.2, 0.9])
    inside = K.in_box(V, lo, hi)
    np.testing.assert_array_equal(inside, np.all((V >= lo) & (V <= hi), axis=1))
    assert 0 < inside.sum() < len(V)
    F = rng.integers(0, len(V), size=(3000, 3))
    np.testing.assert_array_equal(K.faces_touching(F, inside), inside[F].any(axis=1))
    corner = np.array([[-0.3, -0.5, 0.0], [0.4, 0.2, 0.9]])  # on the box: inside
    assert K.in_box(corner, lo, hi).all()


def test_min_segment_distance_is_the_least_of_segment_distances():
    """The compiled minimum equals the numpy pairwise table's minimum, also with segments
    shrunk to points and parallel ones (the special cases of the closest-points formula)."""
    from mhvlib._kernels import min_segment_distance
    from mhvlib.metrics import segment_distances

    rng = np.random.default_rng(11)
    for trial in range(30):
        p0, q0 = rng.normal(size=(7, 3)), rng.normal(size=(5, 3)) + 0.5
        p1, q1 = p0 + rng.normal(size=(7, 3)) * 0.3, q0 + rng.normal(size=(5, 3)) * 0.3
        if trial % 3 == 1:
            p1[:3] = p0[:3]  # points
            q1[:2] = q0[:2]
        if trial % 3 == 2:
            q1[:] = q0 + (p1[0] - p0[0])  # every q parallel to the first p
        want = float(segment_distances(p0, p1, q0, q1).min())
        assert min_segment_distance(p0, p1, q0, q1) == pytest.approx(want, rel=1e-12, abs=1e-15)
    # two crossing segments 0.5 apart (the docstring's), and no segments at all
    assert min_segment_distance(np.array([[-1.0, 0, 0]]), np.array([[1.0, 0, 0]]),
                                np.array([[0.0, -1, 0.5]]), np.array([[0.0, 1, 0.5]])) == 0.5
    assert min_segment_distance(np.zeros((0, 3)), np.zeros((0, 3)), np.ones((1, 3)),
                                np.ones((1, 3))) == np.inf


def _bridges_by_sparse_products(F, W, skeleton, region, hops=3, significant=0.1):
    """The fused-bridge test written with sparse products (the code before the kernel)."""
    from mhvlib._kernels import faces_touching
    from mhvlib.bridges import tree_hops

    W = sp.csr_array(W)
    J = W.shape[1]
    inside = np.zeros(J, dtype=bool)
    inside[np.asarray(region)] = True
    S = sp.csr_array(W >= significant, dtype=np.float64)
    touches_in, touches_out = (S @ inside.astype(float)) > 0, (S @ (~inside).astype(float)) > 0
    candidate = np.flatnonzero(faces_touching(F, touches_in) & faces_touching(F, touches_out))
    if not len(candidate):
        return np.zeros(0, dtype=np.int64)
    near = (tree_hops(skeleton)[np.ix_(inside, ~inside)] < hops).astype(np.float64)
    Fc = F[candidate]
    P = sp.csr_array((np.ones(Fc.size), (np.repeat(np.arange(len(candidate)), 3), Fc.ravel())),
                     shape=(len(candidate), W.shape[0]))
    joints = ((P @ S) > 0).toarray()
    j_in, j_out = joints[:, inside].astype(float), joints[:, ~inside].astype(float)
    close = ((j_in @ near) * j_out).sum(axis=1)
    return candidate[(close == 0) & j_in.any(axis=1) & j_out.any(axis=1)]


def test_bridge_mask_finds_the_faces_the_sparse_products_find(handshake_low):
    """bridges.bridge_faces (the compiled bridge_mask) against the sparse-product version, on
    the synthetic performers' frames (the arm's region and the leg's) and on random weights
    over a random mesh, where many faces are candidates."""
    from mhvlib.bridges import bridge_faces
    from mhvlib.editing.surface import region_joints

    sc = handshake_low
    sk = sc.a.skeleton
    regions = [region_joints(sk, sc.interests[0].main_indices(sk)), np.array([1, 2, 3])]
    found = 0
    for f in (*sc.a.frames[::5], *sc.b.frames[::7]):
        for region in regions:
            got = bridge_faces(f.faces, f.weights, sk, region)
            np.testing.assert_array_equal(got, _bridges_by_sparse_products(f.faces, f.weights,
                                                                           sk, region))
            found += len(got)
    rng = np.random.default_rng(5)
    n, J = 300, sk.n_joints
    W = np.zeros((n, J))
    for i in range(n):
        k = rng.choice(J, size=rng.integers(1, 4), replace=False)
        W[i, k] = rng.random(len(k)) + 0.05
    W /= W.sum(axis=1, keepdims=True)
    F = np.array([rng.choice(n, 3, replace=False) for _ in range(600)])
    for region in (*regions, np.arange(J // 2)):
        want = _bridges_by_sparse_products(F, W, sk, region)
        got = bridge_faces(F, sp.csr_array(W), sk, region)
        np.testing.assert_array_equal(got, want)
        found += len(got)
    assert found > 20  # the comparison saw bridges, not only empty answers


def test_longest_edge_is_the_longest_side_of_any_face():
    rng = np.random.default_rng(2)
    V = rng.normal(size=(30, 3))
    F = rng.integers(0, 30, size=(50, 3))
    sides = [np.linalg.norm(V[F[:, i]] - V[F[:, (i + 1) % 3]], axis=1) for i in range(3)]
    assert K.longest_edge_squared(V, F) == pytest.approx(np.max(sides) ** 2, rel=1e-15)
    assert K.longest_edge_squared(V, F[:0]) == 0.0


def test_rotation_vectors_become_scipys_matrices_to_the_bit():
    """rotvec_matrix repeats scipy's quaternion route, small angles (its series) included."""
    rng = np.random.default_rng(3)
    r = np.concatenate([rng.normal(size=(3000, 3)), 1e-3 * rng.normal(size=(2000, 3)),
                        1e-7 * rng.normal(size=(200, 3)), np.zeros((1, 3)),
                        [[np.pi, 0, 0], [0, -2 * np.pi, 0]]])
    R = np.empty((3, 3))
    expected = r_to_R(r)
    for k in range(len(r)):
        K.rotvec_matrix(r[k], R)
        np.testing.assert_array_equal(R, expected[k])


def test_one_poses_forward_kinematics_is_the_numpy_products_to_the_bit():
    """fk_one against the transforms built and multiplied down the tree in numpy (the code
    it replaced), on random poses of the synthetic performer's skeleton."""
    from data_synth.performer import make_performer

    sk = make_performer(1.75).skeleton
    rng = np.random.default_rng(4)
    for _ in range(20):
        t, rots = rng.normal(size=3), rng.normal(scale=0.8, size=(sk.n_joints, 3))
        local = np.tile(np.eye(4), (sk.n_joints, 1, 1))
        local[:, :3, :3] = r_to_R(rots)
        local[:, :3, 3] = sk.offsets
        local[0, :3, 3] += t
        world = np.empty_like(local)
        world[0] = local[0]
        for j in range(1, sk.n_joints):
            world[j] = world[sk.parents[j]] @ local[j]
        np.testing.assert_array_equal(K.fk_one(t, rots, sk.offsets, sk.parents), world)
        np.testing.assert_array_equal(sk.fk(t, rots), world)


def test_edge_lengths_are_row_norms_to_the_bit_and_bad_edges_are_refused():
    from mhvlib._arrays import row_norms
    from mhvlib.errors import GeometryError
    from mhvlib.skinning import edge_lengths

    rng = np.random.default_rng(6)
    V = rng.normal(size=(40, 3))
    E = rng.integers(0, 40, size=(100, 2))
    np.testing.assert_array_equal(edge_lengths(V, E), row_norms(V[E[:, 0]] - V[E[:, 1]]))
    assert edge_lengths(V, E[:0]).shape == (0,)
    for bad in (E + 40, E - 41, E[:, :1]):
        with pytest.raises(GeometryError):
            edge_lengths(V, bad)


def test_submesh_keeps_the_faces_numpys_masks_keep_and_refuses_bad_masks():
    from mhvlib.errors import GeometryError
    from mhvlib.meshing import submesh

    rng = np.random.default_rng(7)
    V = rng.normal(size=(60, 3))
    F = rng.integers(0, 60, size=(200, 3))
    mask = rng.random(60) < 0.6
    keep = mask[F].all(axis=1)
    remap = np.cumsum(mask) - 1
    Vs, Fs = submesh(V, F, mask)
    np.testing.assert_array_equal(Vs, V[mask])
    np.testing.assert_array_equal(Fs, remap[F[keep]])
    assert submesh(V, F, np.zeros(60, bool))[1].shape == (0, 3)
    with pytest.raises(GeometryError, match="mask"):
        submesh(V, F, mask[:-1])
    with pytest.raises(GeometryError, match="index"):
        submesh(V, F + 1, mask)


def test_longest_sides_and_the_nearest_centres_in_a_ball_against_numpy_and_scipy():
    rng = np.random.default_rng(8)
    V = rng.normal(size=(30, 3))
    F = rng.integers(0, 30, size=(50, 3))
    sides = np.max([np.linalg.norm(V[F[:, i]] - V[F[:, (i + 1) % 3]], axis=1)
                    for i in range(3)], axis=0)
    np.testing.assert_allclose(K.longest_sides(V, F), sides, rtol=1e-15)
    shape = np.array([17, 12, 9])
    centres = rng.uniform(-6, 20, size=(40, 3))  # some outside the grid, some out of reach
    grid = np.indices(tuple(shape)).reshape(3, -1).T
    for radius in (0.0, 1.0, 2.5, 4.02):
        d2 = ((grid[:, None, :] - centres[None]) ** 2).sum(axis=2).min(axis=1)
        within = d2 <= radius * radius
        want = np.where(within, d2, np.inf).reshape(tuple(shape))
        got = K.ball_nearest(centres, radius, shape)
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=0)  # inf where out of reach
        np.testing.assert_array_equal(got <= radius * radius, within.reshape(tuple(shape)))
        assert within.any() or radius == 0.0
    on_points = np.array([[3.0, 4.0, 5.0]])  # a centre on a grid point: itself at radius 0
    assert (K.ball_nearest(on_points, 0.0, shape) == 0).sum() == 1
    assert np.isinf(K.ball_nearest(centres[:0], 3.0, shape)).all()


def test_faces_near_a_point_are_those_whose_box_comes_that_near():
    rng = np.random.default_rng(9)
    V = rng.normal(size=(50, 3))
    F = rng.integers(0, 50, size=(300, 3))
    p = rng.normal(size=3)
    T = V[F]
    gap = np.maximum(np.maximum(T.min(axis=1) - p, p - T.max(axis=1)), 0.0)
    for r in (0.0, 0.3, 1.0, 5.0):
        want = (gap ** 2).sum(axis=1) <= r * r
        np.testing.assert_array_equal(K.faces_near_point(V, F, p, r), want)
    inside = T.mean(axis=1)[0]  # a face's centroid is in its box: near at any radius
    assert K.faces_near_point(V, F, inside, 0.0)[0]


def test_faces_meeting_a_box_are_those_whose_bounding_box_meets_it():
    rng = np.random.default_rng(10)
    V = rng.normal(size=(60, 3))
    F = rng.integers(0, 60, size=(120, 3))
    lo, hi = np.array([-0.3, -0.5, -0.2]), np.array([0.4, 0.2, 0.6])
    flo, fhi = V[F].min(axis=1), V[F].max(axis=1)
    want = np.all((flo <= hi) & (fhi >= lo), axis=1)
    got = K.faces_meeting_box(V, F, lo, hi)
    np.testing.assert_array_equal(got, want)
    assert 0 < want.sum() < len(F)
    inside = K.in_box(V, lo, hi)  # a face with a corner in the box always meets it
    assert got[K.faces_touching(F, inside)].all()


def test_column_bins_hold_every_face_whose_xy_box_meets_the_cell():
    """Against a plain loop: each cell's list is the faces whose projected box meets it, in
    increasing order; a face beyond the grid's edge is held by the edge cells."""
    rng = np.random.default_rng(4)
    V = rng.random((60, 3))
    F = rng.integers(0, 60, (80, 3))
    lo, cell, nx, ny = np.array([0.1, 0.05]), 0.2, 4, 5
    start, faces = K.column_bins(V, F, lo, cell, nx, ny)
    assert start[0] == 0 and start[-1] == len(faces)
    for i in range(nx):
        for j in range(ny):
            got = faces[start[i * ny + j]:start[i * ny + j + 1]]
            xlo, xhi = V[F, 0].min(1), V[F, 0].max(1)
            ylo, yhi = V[F, 1].min(1), V[F, 1].max(1)
            ci0 = np.clip(((xlo - lo[0]) / cell).astype(int), 0, nx - 1)
            ci1 = np.clip(((xhi - lo[0]) / cell).astype(int), 0, nx - 1)
            cj0 = np.clip(((ylo - lo[1]) / cell).astype(int), 0, ny - 1)
            cj1 = np.clip(((yhi - lo[1]) / cell).astype(int), 0, ny - 1)
            want = np.flatnonzero((ci0 <= i) & (i <= ci1) & (cj0 <= j) & (j <= cj1))
            np.testing.assert_array_equal(got, want)


def test_ray_winding_counts_a_cube_through_its_own_vertices_and_edges():
    """The unit cube (12 triangles, outward): 1 inside, 0 outside, 0 beside its columns,
    counted up and down, for points straight under and over its vertices, its edges'
    midpoints and its diagonals' midpoints (rays through a vertex or an edge: counted
    once), and -1 with every face reversed; with its top removed (a hole over the
    points), the ray up misses and the ray down still counts."""
    V = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
    F = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    assert K.signed_volume(V, F) > 0
    start, faces = K.column_bins(V, F, np.zeros(2), 0.5, 2, 2)
    xy = np.array([[x, y] for x in (0.0, 0.5, 1.0) for y in (0.0, 0.5, 1.0)]
                  + [[0.25, 0.25], [0.3, 0.7], [2.0, 0.5], [-0.1, 0.5]])
    # on the box's side walls (x or y at 0 or 1) a point is on the surface: either side
    interior = (xy > 0).all(1) & (xy < 1).all(1)
    beside = ((xy < 0) | (xy > 1)).any(1)
    for z, want in ((0.5, 1), (-0.5, 0), (1.5, 0)):
        P = np.column_stack([xy, np.full(len(xy), z)])
        up, down = K.ray_winding(V, F, start, faces, np.zeros(2), 0.5, 2, 2, P)
        for w in (up, down):
            assert (w[interior] == want).all() and (w[beside] == 0).all()
        rev = K.ray_winding(V, F[:, ::-1].copy(), start, faces, np.zeros(2), 0.5, 2, 2, P)
        np.testing.assert_array_equal(rev[0], -up)
        np.testing.assert_array_equal(rev[1], -down)
    top = np.flatnonzero((V[F, 2] == 1.0).all(axis=1))  # the two faces at z = 1
    open_box = np.delete(F, top, axis=0)
    start, faces = K.column_bins(V, open_box, np.zeros(2), 0.5, 2, 2)
    P = np.column_stack([xy, np.full(len(xy), 0.5)])
    up, down = K.ray_winding(V, open_box, start, faces, np.zeros(2), 0.5, 2, 2, P)
    assert (up[interior] == 0).all() and (down[interior] == 1).all()


def test_dense_order_is_nonzero_sorted_in_the_x_fastest_order():
    rng = np.random.default_rng(9)
    mask = rng.random((7, 5, 6)) < 0.3
    nx, ny = 8, 6  # the grid's points: one more than its cells each way
    x, y, z = np.nonzero(mask)
    np.testing.assert_array_equal(K.dense_order(mask, nx, ny), np.sort(x + nx * (y + ny * z)))
    assert len(K.dense_order(np.zeros((2, 2, 2), bool), 3, 3)) == 0
