"""The procedural body's compiled loops (data_synth/_kernels.py) against the numpy
expressions they replaced, on every kind of primitive of a performer, posed."""

import numpy as np
import pytest

from data_synth import make_performer
from data_synth._kernels import BOX, CAPSULE, ELLIPSOID
from data_synth.body import primitive_distances, skin_weights


def _numpy_sdf(prim, q):
    """The signed distance of points ``q (n, 3)`` in the primitive's joint frame, as numpy
    computed it before the compiled loop."""
    a = np.asarray(prim.a)
    if prim.kind == CAPSULE:
        ba = np.asarray(prim.b) - a
        qa = q - a
        h = np.clip(qa @ ba / max(ba @ ba, 1e-18), 0.0, 1.0)
        return np.linalg.norm(qa - h[:, None] * ba, axis=1) - prim.radius
    if prim.kind == ELLIPSOID:
        r = np.asarray(prim.b)
        p = q - a
        k0 = np.linalg.norm(p / r, axis=1)
        k1 = np.maximum(np.linalg.norm(p / (r * r), axis=1), 1e-12)
        return k0 * (k0 - 1.0) / k1
    p = np.abs((q - a) @ np.asarray(prim.rotation)) - np.asarray(prim.b)
    outside = np.linalg.norm(np.maximum(p, 0.0), axis=1)
    return outside + np.minimum(p.max(axis=1), 0.0) - prim.radius


@pytest.fixture(scope="module")
def posed():
    perf = make_performer(1.7)
    sk = perf.skeleton
    rng = np.random.default_rng(3)
    pose = sk.rest_pose()
    pose = type(pose)(pose.root_translation, rng.normal(0, 0.3, pose.rotations.shape))
    points = rng.normal(0, 0.4, (3000, 3)) + [0.0, 0.0, 1.0]
    return perf, pose, points


def test_primitive_distances_equal_numpys_to_rounding(posed):
    perf, pose, points = posed
    assert {p.kind for p in perf.body.primitives} == {CAPSULE, ELLIPSOID, BOX}
    T = perf.skeleton.fk_pose(pose)
    want = np.column_stack([_numpy_sdf(p, (points - T[p.joint][:3, 3]) @ T[p.joint][:3, :3])
                            for p in perf.body.primitives])
    got = primitive_distances(perf.body, perf.skeleton, pose, points)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-14)


def test_skin_weights_are_the_largest_four_of_the_exponential_falloff(posed):
    perf, pose, points = posed
    body, sk = perf.body, perf.skeleton
    D = primitive_distances(body, sk, pose, points)
    per_joint = np.full((len(points), sk.n_joints), np.inf)
    for k, prim in enumerate(body.primitives):
        per_joint[:, prim.joint] = np.minimum(per_joint[:, prim.joint], D[:, k])
    W = np.exp(-(per_joint - per_joint.min(axis=1, keepdims=True)) / body.weight_falloff)
    for m in (1, 4, sk.n_joints):
        got = skin_weights(body, sk, pose, points, max_influences=m)
        want = W.copy()
        if m < sk.n_joints:
            cut = np.partition(want, sk.n_joints - m, axis=1)[:, sk.n_joints - m][:, None]
            want = np.where(want >= cut, want, 0.0)
        want /= want.sum(axis=1, keepdims=True)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-14)
        assert ((got > 0).sum(axis=1) <= m).all()  # no ties among real distances
        np.testing.assert_allclose(got.sum(axis=1), 1.0, rtol=0, atol=1e-12)


def test_skin_weights_need_an_influence(posed):
    from mhvlib.errors import ParameterError

    perf, pose, points = posed
    with pytest.raises(ParameterError, match="max_influences"):
        skin_weights(perf.body, perf.skeleton, pose, points[:5], max_influences=0)


def test_smooth_union_blocks_are_numpys_to_the_bit(posed):
    """Each primitive blended into the grid in place on its block equals the numpy
    expression it replaced: the block's points, their distances, then the smooth minimum."""
    from data_synth._kernels import primitive_distance, smooth_union_block
    from data_synth.body import _packed
    from mhvlib.meshing import Grid

    perf, pose, _ = posed
    T = perf.skeleton.fk_pose(pose)
    kinds, A, B, radii, Rs, joints = _packed(perf.body)
    blend, far = float(perf.body.blend), 0.1
    lo, hi = np.array([-0.4, -0.4, 0.6]), np.array([0.4, 0.4, 1.6])
    mine = Grid(lo, hi, 0.02, far, np.array([0.3, 0.6, 0.1]))
    ref = Grid(lo, hi, 0.02, far, np.array([0.3, 0.6, 0.1]))
    for k in range(len(kinds)):
        blo = T[joints[k]][:3, 3] - 0.15
        bhi = T[joints[k]][:3, 3] + 0.15
        i0, i1 = mine.index_box(blo, bhi)
        smooth_union_block(mine.S, i0, i1, mine.origin, mine.spacing, kinds[k], A[k], B[k],
                           radii[k], Rs[k], T[joints[k]], far, blend)
        sl, pts = ref.block(blo, bhi)
        d = primitive_distance(kinds[k], A[k], B[k], radii[k], Rs[k], T[joints[k]], pts, far)

        def smin(a, b):
            h = np.maximum(blend - np.abs(a - b), 0.0) / blend
            return np.minimum(a, b) - h * h * blend * 0.25

        ref.combine(sl, d, smin)
    assert (mine.S < far).sum() > 1000  # the blocks met the body
    np.testing.assert_array_equal(mine.S, ref.S)
