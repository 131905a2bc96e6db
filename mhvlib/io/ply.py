"""Minimal, strict PLY triangle-mesh reader and writer.

The writer produces binary little-endian PLY with ``double`` vertex
coordinates (exact float64 round trip) and ``uchar``/``int`` face lists,
which MeshLab, Blender and trimesh open as a plain mesh.  The reader accepts
ASCII, binary little- and big-endian PLY with any scalar vertex properties
(only ``x y z`` are kept), any other elements (skipped), and faces whose
``vertex_indices`` (or ``vertex_index``) list sits among other scalar or list
properties (MeshLab's ``texcoord``, colours, flags); polygons are
fan-triangulated.  Every malformed input raises
:class:`~mhvlib.errors.FormatError`.

Why our own reader rather than trimesh's: it is the folder format's reader,
where a damaged file must end in a :class:`FormatError` naming the file (it is
fuzzed) and where float64 vertices must come back bit for bit.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from mhvlib.errors import FormatError
from mhvlib.io.atomic import write_bytes_atomic

__all__ = ["ply_bytes", "read_ply", "write_ply"]

_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}
_MAX_HEADER = 1 << 16


def ply_bytes(vertices: np.ndarray, faces: np.ndarray) -> bytes:
    """Encode a triangle mesh as binary little-endian PLY.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    """
    V = np.ascontiguousarray(vertices, dtype="<f8")
    F = np.asarray(faces, dtype=np.int64)
    if F.size and F.max() > np.iinfo(np.int32).max:
        raise FormatError("PLY int face indices cannot hold more than 2**31 vertices")
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment written by mhvlib\n"
        f"element vertex {len(V)}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n"
    ).encode("ascii")
    face_rec = np.empty(len(F), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    face_rec["n"] = 3
    face_rec["i"] = F
    return header + V.tobytes() + face_rec.tobytes()


def write_ply(path: str | os.PathLike, vertices: np.ndarray, faces: np.ndarray) -> None:
    """Write a triangle mesh as binary PLY, atomically."""
    write_bytes_atomic(path, ply_bytes(vertices, faces))


def read_ply(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a PLY triangle mesh.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise FormatError(f"cannot read PLY file {path}: {exc.strerror or exc}") from None
    try:
        return _parse(data)
    except FormatError as exc:
        raise FormatError(f"{path}: {exc}") from None


def _parse(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    end = data.find(b"end_header", 0, _MAX_HEADER)
    if not data.startswith(b"ply") or end < 0:
        raise FormatError("not a PLY file (no 'ply' magic or no 'end_header')")
    nl = data.find(b"\n", end)
    if nl < 0:
        raise FormatError("header is not terminated by a newline")
    try:
        header = data[:end].decode("ascii").splitlines()
    except UnicodeDecodeError:
        raise FormatError("header is not ASCII") from None
    body = data[nl + 1:]
    fmt = None
    elements: list[dict] = []
    for lineno, line in enumerate(header, start=1):
        words = line.split()
        if not words or words[0] in ("ply", "comment", "obj_info"):
            continue
        if words[0] == "format":
            if len(words) < 2 or words[1] not in ("ascii", "binary_little_endian",
                                                  "binary_big_endian"):
                raise FormatError(f"header line {lineno}: unknown format {line!r}")
            fmt = words[1]
        elif words[0] == "element":
            if len(words) != 3 or not words[2].isdigit():
                raise FormatError(f"header line {lineno}: bad element line {line!r}")
            elements.append({"name": words[1], "count": int(words[2]), "props": []})
        elif words[0] == "property":
            if not elements:
                raise FormatError(f"header line {lineno}: property before any element")
            if len(words) == 5 and words[1] == "list":
                if words[2] not in _TYPES or words[3] not in _TYPES:
                    raise FormatError(f"header line {lineno}: unknown type in {line!r}")
                elements[-1]["props"].append((words[4], "list", words[2], words[3]))
            elif len(words) == 3 and words[1] in _TYPES:
                elements[-1]["props"].append((words[2], "scalar", words[1], None))
            else:
                raise FormatError(f"header line {lineno}: bad property line {line!r}")
        else:
            raise FormatError(f"header line {lineno}: unexpected {line!r}")
    if fmt is None:
        raise FormatError("header has no format line")
    names = [e["name"] for e in elements]
    if "vertex" not in names:
        raise FormatError("no vertex element")
    if fmt == "ascii":
        return _parse_ascii(body, elements)
    endian = "<" if fmt == "binary_little_endian" else ">"
    return _parse_binary(body, elements, endian)


def _scalar_dtype(props: list, endian: str) -> np.dtype:
    return np.dtype([(f"p{i}_{name}", endian + _TYPES[t]) for i, (name, _, t, _) in
                     enumerate(props)])


def _vertex_xyz(props: list, table: np.ndarray) -> np.ndarray:
    cols = {}
    for i, (name, kind, _, _) in enumerate(props):
        if kind == "scalar":
            cols[name] = table[:, i] if table.dtype.names is None else table[f"p{i}_{name}"]
    missing = [c for c in "xyz" if c not in cols]
    if missing:
        raise FormatError(f"vertex element lacks properties {missing}")
    return np.stack([cols["x"], cols["y"], cols["z"]], axis=1).astype(np.float64)


def _triangulate(polys: list[np.ndarray], n_vertices: int) -> np.ndarray:
    tris = []
    for k, p in enumerate(polys):
        if len(p) < 3:
            raise FormatError(f"face {k} has {len(p)} vertices; a face needs at least 3")
        for i in range(1, len(p) - 1):
            tris.append((p[0], p[i], p[i + 1]))
    F = np.array(tris, dtype=np.int64).reshape(-1, 3)
    if F.size and (F.min() < 0 or F.max() >= n_vertices):
        raise FormatError(f"a face indexes a vertex outside [0, {n_vertices})")
    return F


_INDEX_NAMES = ("vertex_indices", "vertex_index")


def _face_list(props: list) -> int:
    """Which property of the face element holds the vertex indices."""
    for i, (name, kind, _, _) in enumerate(props):
        if kind == "list" and name in _INDEX_NAMES:
            return i
    raise FormatError("the face element has no 'vertex_indices' list property")


def _parse_binary(body: bytes, elements: list[dict], endian: str) -> tuple[np.ndarray, np.ndarray]:
    pos = 0
    V = F = None
    for e in elements:
        props = e["props"]
        if all(kind == "scalar" for _, kind, _, _ in props):
            dt = _scalar_dtype(props, endian)
            need = dt.itemsize * e["count"]
            if pos + need > len(body):
                raise FormatError(f"file is truncated inside element {e['name']!r}")
            table = np.frombuffer(body, dtype=dt, count=e["count"], offset=pos)
            pos += need
            if e["name"] == "vertex":
                V = _vertex_xyz(props, table)
            continue
        if e["name"] == "vertex":
            raise FormatError("vertex elements with list properties are not supported")
        which = _face_list(props) if e["name"] == "face" else -1
        if e["name"] == "face" and V is None:
            raise FormatError("face element comes before the vertex element")
        if which == 0 and len(props) == 1:  # fast path: only the index list, all triangles
            _, _, count_t, index_t = props[0]
            rec = np.dtype([("n", endian + _TYPES[count_t]), ("i", endian + _TYPES[index_t],
                                                              (3,))])
            need = rec.itemsize * e["count"]
            if pos + need <= len(body):
                table = np.frombuffer(body, dtype=rec, count=e["count"], offset=pos)
                if np.all(table["n"] == 3):
                    F = table["i"].astype(np.int64)
                    if F.size and (F.min() < 0 or F.max() >= len(V)):
                        raise FormatError(f"a face indexes a vertex outside [0, {len(V)})")
                    pos += need
                    continue
        polys = []
        for k in range(e["count"]):
            for i, (_, kind, t0, t1) in enumerate(props):
                if kind == "scalar":
                    pos += np.dtype(_TYPES[t0]).itemsize
                    if pos > len(body):
                        raise FormatError(f"file is truncated in element {e['name']!r} {k}")
                    continue
                ct, it = np.dtype(endian + _TYPES[t0]), np.dtype(endian + _TYPES[t1])
                if pos + ct.itemsize > len(body):
                    raise FormatError(f"file is truncated in element {e['name']!r} {k}")
                n = int(np.frombuffer(body, dtype=ct, count=1, offset=pos)[0])
                pos += ct.itemsize
                if n < 0 or pos + n * it.itemsize > len(body):
                    raise FormatError(f"file is truncated in element {e['name']!r} {k}")
                if i == which:
                    polys.append(np.frombuffer(body, dtype=it, count=n, offset=pos)
                                 .astype(np.int64))
                pos += n * it.itemsize
        if which >= 0:
            F = _triangulate(polys, len(V))
    if V is None:
        raise FormatError("no vertex element")
    return V, (np.zeros((0, 3), np.int64) if F is None else F)


def _parse_ascii(body: bytes, elements: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    try:
        tokens = body.decode("ascii").split()
    except UnicodeDecodeError:
        raise FormatError("ASCII body holds non-ASCII bytes") from None
    pos = 0
    V = F = None

    def take(k: int) -> list[str]:
        nonlocal pos
        if pos + k > len(tokens):
            raise FormatError("file is truncated")
        out = tokens[pos:pos + k]
        pos += k
        return out

    for e in elements:
        props = e["props"]
        which = _face_list(props) if e["name"] == "face" else -1
        if e["name"] == "vertex" and any(kind == "list" for _, kind, _, _ in props):
            raise FormatError("vertex elements with list properties are not supported")
        rows = []
        polys = []
        for _ in range(e["count"]):
            row = []
            for i, (_, kind, _, _) in enumerate(props):
                if kind == "scalar":
                    row.append(take(1)[0])
                    continue
                n = take(1)[0]
                if not n.isdigit():
                    raise FormatError(f"bad list length {n!r} in element {e['name']!r}")
                items = take(int(n))
                if i == which:  # the indices; other lists (texcoord, ...) are skipped
                    polys.append(items)
            rows.append(row)
        try:
            if e["name"] == "vertex":
                table = np.array(rows, dtype=np.float64).reshape(e["count"], -1)
                V = _vertex_xyz(props, table)
            elif e["name"] == "face":
                F = _triangulate([np.array(p, dtype=np.int64) for p in polys],
                                 0 if V is None else len(V))
        except ValueError as exc:
            raise FormatError(f"non-numeric value in element {e['name']!r}: {exc}") from None
    if V is None:
        raise FormatError("no vertex element")
    return V, (np.zeros((0, 3), np.int64) if F is None else F)
