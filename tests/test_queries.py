"""Mesh queries with a kept search tree (mhvlib.queries) against libigl's one-shot answers."""

import numpy as np
import pytest
import trimesh

from mhvlib.errors import GeometryError, ParameterError
from mhvlib.queries import MeshQuery, QueryCache
from mhvlib.skeleton import Pose
from mhvlib.video import Frame


def _frame(mesh: trimesh.Trimesh) -> Frame:
    V = np.asarray(mesh.vertices, dtype=np.float64)
    return Frame(V, np.asarray(mesh.faces, dtype=np.int64), np.ones((len(V), 1)),
                 Pose(np.zeros(3), np.zeros((1, 3))))


def test_signed_distance_of_a_sphere_is_the_radius_minus_the_distance():
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.1)
    q = MeshQuery(sphere.vertices, sphere.faces)
    rng = np.random.default_rng(0)
    P = rng.normal(size=(400, 3))
    P *= (rng.uniform(0.0, 0.2, size=400) / np.linalg.norm(P, axis=1))[:, None]
    s = q.signed_distance(P)
    exact = np.linalg.norm(P, axis=1) - 0.1  # the polyhedron lies within 0.2 mm of the sphere
    np.testing.assert_allclose(s, exact, atol=3e-4)
    far = np.abs(exact) > 1e-3
    assert np.all(np.sign(s[far]) == np.sign(exact[far]))


def test_inside_an_inward_facing_mesh_is_still_inside():
    box = trimesh.creation.box((0.2, 0.2, 0.2))
    flipped = MeshQuery(box.vertices, box.faces[:, ::-1])
    assert flipped.orientation == -1.0
    assert flipped.inside(np.array([[0.0, 0, 0], [0.5, 0, 0]])).tolist() == [True, False]


def test_two_boxes_overlapping_by_a_centimetre_and_the_cache():
    a = _frame(trimesh.creation.box((0.2, 0.2, 0.2)))
    b = _frame(trimesh.creation.box((0.2, 0.3, 0.3)).apply_translation([0.19, 0, 0]))
    cache = QueryCache()
    inside = cache(b).vertices_inside(a)
    assert inside.sum() == 4  # a's four corners at x = +0.1 are 1 cm inside b
    assert cache(b) is cache(b) and cache(b).vertices_inside(a) is inside  # kept, not redone
    d, _, _ = cache(b).squared_distance(a.vertices[inside])
    np.testing.assert_allclose(np.sqrt(d), 0.01, atol=1e-12)


def test_the_cache_keeps_the_frames_met_last_and_answers_the_same_again():
    frames = [_frame(trimesh.creation.box((0.2, 0.2, 0.2)).apply_translation([0.05 * k, 0, 0]))
              for k in range(4)]
    cache = QueryCache(capacity=2)
    q0 = cache(frames[0])
    first = q0.vertices_inside(frames[1]).copy()
    cache(frames[1])
    assert cache(frames[0]) is q0  # met again: now the most recent
    cache(frames[2])  # frames[1], the least recent, is dropped
    assert len(cache) == 2 and cache(frames[0]) is q0
    cache(frames[3])  # drops frames[2]
    cache(frames[1])  # made again, drops frames[0]
    assert len(cache) == 2 and cache(frames[0]) is not q0
    np.testing.assert_array_equal(cache(frames[0]).vertices_inside(frames[1]), first)
    with pytest.raises(ParameterError, match="at least 1"):
        QueryCache(capacity=0)


def test_a_mesh_without_faces_is_refused():
    with pytest.raises(GeometryError, match="at least one face"):
        MeshQuery(np.zeros((3, 3)), np.zeros((0, 3), dtype=np.int64))


def test_the_closest_point_of_one_query_is_the_whole_trees():
    """meshing.closest_point searches only the faces within d + L of the point: on a
    subdivided box turned at random, for points inside, near and far, it finds the distance
    and the point the full libigl query finds."""
    import igl

    from data_synth.toy import box
    from mhvlib.meshing import closest_point
    from mhvlib.transforms import r_to_R

    rng = np.random.default_rng(5)
    V, F = box((0.1, -0.2, 0.3), (0.3, 0.2, 0.5), subdivisions=3)
    V = V @ r_to_R(np.array([0.4, -0.3, 0.9])).T
    points = np.concatenate([V.mean(0) + rng.normal(scale=s, size=(40, 3))
                             for s in (0.02, 0.2, 2.0)])
    d2, _, C = igl.point_mesh_squared_distance(points, V, F)
    for p, d, c in zip(points, d2, C):
        dd, f, cc = closest_point(V, F, p)
        assert dd == pytest.approx(d, rel=1e-12, abs=1e-18)
        np.testing.assert_allclose(cc, c, atol=1e-12)
        T = V[F[f]]  # the face returned holds the point
        n = np.cross(T[1] - T[0], T[2] - T[0])
        assert abs((cc - T[0]) @ n) <= 1e-12 * np.linalg.norm(n)


def test_a_few_points_are_measured_on_the_faces_near_them_as_on_the_whole_tree():
    """MeshQuery.squared_distance of fewer points than a tenth of the vertices searches only
    the faces near them (no tree built): the same distances, faces' points and closest points
    as libigl's whole-mesh query, for points inside, on and well outside a sphere."""
    import igl

    sphere = trimesh.creation.icosphere(subdivisions=5, radius=0.1)  # 10k vertices
    V, F = np.asarray(sphere.vertices), np.asarray(sphere.faces, dtype=np.int64)
    rng = np.random.default_rng(3)
    P = rng.normal(size=(300, 3))
    P *= (rng.uniform(0.0, 0.3, size=300) / np.linalg.norm(P, axis=1))[:, None]
    q = MeshQuery(V, F)
    d2, face, c = q.squared_distance(P)
    assert "tree" not in q.__dict__  # the few-points path ran
    d2_all, _, c_all = igl.point_mesh_squared_distance(P, V, F)
    np.testing.assert_allclose(d2, d2_all, rtol=0, atol=1e-15)
    np.testing.assert_allclose(c, c_all, atol=1e-12)
    # each reported face holds its closest point
    on_face = [igl.point_mesh_squared_distance(c[i:i + 1], V, F[face[i]:face[i] + 1])[0][0]
               for i in range(len(P))]
    assert max(on_face) < 1e-24
    many = rng.normal(size=(2000, 3)) * 0.05
    np.testing.assert_allclose(q.squared_distance(many)[0],
                               igl.point_mesh_squared_distance(many, V, F)[0], atol=1e-15)
    assert "tree" in q.__dict__  # many points: the tree, built once and kept


def _spheres(centre, radius, subdivisions=3):
    return _frame(trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
                  .apply_translation(centre))


def test_bodies_apart_are_answered_without_the_winding_numbers():
    """A closed mesh's inside among another frame's vertices in its box: two spheres apart
    (one reaching into the other's box), and a small sphere wholly inside a big one (no
    vertex near the big one's surface, but every vertex in its box): the same answers as
    the winding number of every vertex, and the hierarchy built only where it must be."""
    big = _spheres((0, 0, 0), 0.3)
    apart = _spheres((0.42, 0.2, 0.0), 0.1)  # its box overlaps big's box, 2 cm clear
    within = _spheres((0.05, 0, 0), 0.1)
    touching = _spheres((0.35, 0, 0), 0.1)  # 5 cm inside
    for other, inside, built in ((apart, 0, False), (within, len(within.vertices), True),
                                 (touching, None, True)):
        q = MeshQuery.of(big)
        got = q.vertices_inside(other)
        assert ("columns" in q.__dict__) is built  # the faces binned for the rays
        every = MeshQuery.of(big).inside(other.vertices)
        np.testing.assert_array_equal(got, every)
        if inside is not None:
            assert got.sum() == inside
    assert 0 < MeshQuery.of(big).vertices_inside(touching).sum() < len(touching.vertices)


def test_an_open_mesh_is_always_asked_for_its_winding_numbers():
    """Without a closed surface the winding number varies off the surface (near a hole), so
    the shortcut for bodies apart does not apply."""
    from mhvlib.meshing import is_closed

    bowl = trimesh.creation.icosphere(subdivisions=3, radius=0.3)
    bowl = _frame(trimesh.Trimesh(bowl.vertices, bowl.faces[bowl.triangles_center[:, 2] < 0.2]))
    assert not is_closed(bowl.faces)
    q = MeshQuery.of(bowl)
    q.vertices_inside(_spheres((0.0, 0.0, 0.1), 0.05))
    assert "winding" in q.__dict__


def test_mesh_topology_helpers():
    """is_closed and vertex_components on two boxes, one with a face removed."""
    from mhvlib.meshing import is_closed, vertex_components

    box = trimesh.creation.box((0.1, 0.1, 0.1))
    F = np.concatenate([box.faces, box.faces + len(box.vertices)])
    assert is_closed(F) and not is_closed(F[1:]) and not is_closed(F[:0])
    labels = vertex_components(F, 2 * len(box.vertices) + 1)
    assert len(set(labels[:8])) == 1 and len(set(labels[8:16])) == 1
    assert len(set(labels.tolist())) == 3  # the two boxes and the unused vertex


def test_winding_numbers_of_a_closed_mesh_are_counted_exactly_along_rays():
    """Two spheres overlapping as one closed self-intersecting mesh: 2 in the overlap, 1 in
    one sphere, 0 outside, as libigl's fast winding number rounds to, at random points and
    at points straight above and below every vertex and edge midpoint (rays through them)
    off the surface (a point on it is either side); a mesh with a face reversed, not
    oriented, is asked libigl's fast winding number."""
    import igl
    from scipy.spatial.transform import Rotation

    a = trimesh.creation.icosphere(subdivisions=3, radius=0.1)
    b = trimesh.creation.icosphere(subdivisions=3, radius=0.08).apply_translation((0.1, 0.02, 0))
    tilt = Rotation.from_rotvec([0.3, -0.2, 0.1]).as_matrix()  # no face exactly vertical
    V = np.concatenate([a.vertices, b.vertices]) @ tilt.T
    F = np.concatenate([a.faces, b.faces + len(a.vertices)])
    q = MeshQuery(V, F)
    assert q.oriented_closed
    rng = np.random.default_rng(1)
    lo, hi = q.box
    E = F[:, :2]
    P = np.concatenate([lo - 0.02 + rng.random((4000, 3)) * (hi - lo + 0.04),
                        V + [0, 0, 0.004], V - [0, 0, 0.004],
                        0.5 * (V[E[:, 0]] + V[E[:, 1]]) + [0, 0, 0.003]])
    P = P[np.sqrt(q.squared_distance(P)[0]) > 1e-4]
    assert len(P) > 8000
    w = q.winding_numbers(P)
    fwn = igl.fast_winding_number(V, F, P)
    np.testing.assert_array_equal(w, np.round(fwn))
    assert set(np.unique(w)) == {0.0, 1.0, 2.0}
    np.testing.assert_array_equal(q.inside(P), fwn > 0.5)
    assert "winding" not in q.__dict__  # libigl's hierarchy not built
    flipped = F.copy()
    flipped[0] = flipped[0, ::-1]
    q2 = MeshQuery(V, flipped)
    assert q2.closed and not q2.oriented_closed
    q2.winding_numbers(P[:10])
    assert "winding" in q2.__dict__ and "columns" not in q2.__dict__
