"""Mesh files as exporters write them: PLY with extra face properties, both byte orders; OBJ
with negative indices, texture and normal indices, several objects."""

from pathlib import Path

import numpy as np
import pytest

from mhvlib.errors import FormatError, MHVWarning
from mhvlib.io import read_mesh, read_obj, read_ply

QUAD = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
TRIS = [[0, 1, 2], [0, 2, 3]]


def _ply_with_texcoords(fmt: str) -> bytes:
    """Like MeshLab's textured meshes: faces carry a texcoord list and a flags scalar."""
    head = (f"ply\nformat {fmt} 1.0\ncomment TextureFile fuze.png\nelement vertex 4\n"
            "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
            "element face 2\nproperty list uchar int vertex_indices\n"
            "property list uchar float texcoord\nproperty int flags\nend_header\n")
    if fmt == "ascii":
        body = "".join(f"{x} {y} {z} 200\n" for x, y, z in QUAD)
        body += "3 0 1 2 6 0 0 1 0 1 1 0\n3 0 2 3 6 0 0 1 1 0 1 0\n"
        return (head + body).encode()
    e = "<" if fmt == "binary_little_endian" else ">"
    out = bytearray(head.encode())
    for v in QUAD:
        out += np.array(v, dtype=e + "f4").tobytes() + bytes([200])
    for f in TRIS:
        out += bytes([3]) + np.array(f, dtype=e + "i4").tobytes()
        out += bytes([6]) + np.arange(6, dtype=e + "f4").tobytes()
        out += np.array([7], dtype=e + "i4").tobytes()
    return bytes(out)


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
def test_ply_faces_with_texture_coordinates_are_two_triangles(tmp_path, fmt):
    """Silent error (b): the texcoord list of an ASCII PLY was read as more triangles."""
    path = tmp_path / f"fuze_{fmt}.ply"
    path.write_bytes(_ply_with_texcoords(fmt))
    V, F = read_ply(path)
    np.testing.assert_allclose(V, QUAD)
    assert F.tolist() == TRIS
    assert read_mesh(path)[1].tolist() == TRIS


def test_integer_texcoords_are_not_indices(tmp_path):
    text = _ply_with_texcoords("ascii").decode().replace("list uchar float texcoord",
                                                         "list uchar int texcoord")
    path = tmp_path / "int_tex.ply"
    path.write_text(text)
    assert read_ply(path)[1].tolist() == TRIS


def test_a_ply_without_vertex_indices_is_refused(tmp_path):
    text = _ply_with_texcoords("ascii").decode().replace("vertex_indices", "corners")
    path = tmp_path / "no_idx.ply"
    path.write_text(text)
    with pytest.raises(FormatError, match="vertex_indices"):
        read_ply(path)


OBJ = """# two objects, negative indices counting back from each point of the file
mtllib scene.mtl
o first
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0 1.0
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
usemtl skin
s 1
f -4/-3/-1 -3/-2/-1 -2/-1/-1
f -4//-1 -2//-1 -1//-1
o second
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f -4 -3 -2 -1
l 1 2
f 5/1 6/2 7/3
"""


def test_obj_negative_indices_count_back_from_where_they_stand(tmp_path):
    """trimesh 5.2 resolves these against the last object's vertices; read_obj does not."""
    path = tmp_path / "scene.obj"
    path.write_text(OBJ)
    V, F = read_obj(path)
    assert V.shape == (8, 3)
    assert F.tolist() == [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7], [4, 5, 6]]
    assert read_mesh(path)[1].shape == (5, 3)


@pytest.mark.parametrize(("text", "words"), [
    ("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "line 3: face corner '3' refers to vertex 3, but 2"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", "refers to vertex -4"),
    ("v 0 0\n", "line 1: vertex"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "has no faces"),  # its one face skipped
    ("v 0 0 0\n", "no faces"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 2\n", "'x' is not an index"),
])
def test_broken_obj_files_name_the_line(tmp_path, text, words):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(FormatError, match=words):
        read_obj(path)


DATA = Path(__file__).resolve().parents[1] / "data" / "meshes"
# file: (vertices, triangles, enclosed volume or None for an open surface)
REAL = {
    "box.obj": (8, 12, 8.0),
    "negative_indices.obj": (8, 12, 8.0),
    "cube.OBJ": (8, 12, 1.0),
    "cubevt.obj": (24, 12, None),  # every face its own vertices: closed in shape, not topology
    "two_objects.obj": (12, 16, 1.0 + 1.0 / 6.0),
    "joined_tetrahedra.obj": (5, 8, None),
    "textured_tetrahedron.obj": (4, 4, None),
    "polygonfaces.obj": (5, 3, None),
    "singlevn.obj": (4, 2, None),
    "plane.ply": (4, 2, None),
    "plane_tri.ply": (4, 2, None),
    "cube_blender_uv.ply": (24, 12, None),
    "BoxTextured.ply": (24, 12, None),
    "obj_with_no_face_in_chunk.obj": (3, 1, None),
    "notenoughindices.obj": (3, 1, None),
}


@pytest.mark.parametrize("name", sorted(REAL))
def test_real_meshes_read_with_their_counts_and_volumes(name):
    import trimesh

    V, F = read_mesh(DATA / name)
    n_v, n_f, volume = REAL[name]
    assert V.shape == (n_v, 3) and F.shape == (n_f, 3)
    assert F.min() >= 0 and F.max() < n_v
    if volume is not None:  # the faces enclose the solid they should, consistently wound
        assert abs(trimesh.Trimesh(V, F, process=False).volume) == pytest.approx(volume)
    # an independent reader finds the same surface (area), whatever its vertex order
    other = trimesh.load(DATA / name, force="mesh", process=False)
    if name != "negative_indices.obj":
        assert trimesh.Trimesh(V, F, process=False).area == pytest.approx(other.area)


def test_a_two_corner_face_is_skipped_and_said():
    """trimesh's notenoughindices.obj: ``f 1// 2//`` is a line, not a face."""
    with pytest.warns(MHVWarning, match=r"1 face\(s\) of fewer than 3 corners skipped \(line 9\)"):
        V, F = read_obj(DATA / "notenoughindices.obj")
    assert F.tolist() == [[0, 1, 2]] and V[2].tolist() == [500.0, 500.0, 500.0]


def test_negative_indices_are_the_same_box():
    V1, F1 = read_mesh(DATA / "box.obj")
    V2, F2 = read_mesh(DATA / "negative_indices.obj")
    np.testing.assert_array_equal(V1, V2)
    np.testing.assert_array_equal(F1, F2)


def test_a_file_whose_only_f_is_in_a_group_name_has_no_faces():
    with pytest.raises(FormatError, match="has no faces"):
        read_mesh(DATA / "face_in_group_name.obj")
