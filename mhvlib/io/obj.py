"""Wavefront OBJ geometry: vertices and faces, as every exporter writes them.

Only the geometry is read: ``v`` lines (the first three numbers; a ``w`` or
per-vertex colours after them are ignored) and ``f`` lines, whose corners may
be ``i``, ``i/t``, ``i//n`` or ``i/t/n``, with **negative indices** counted
back from the vertices read so far (the OBJ rule, which holds per position in
the file, across ``o`` and ``g`` blocks).  Polygons are fan-triangulated;
texture coordinates, normals, groups, materials, lines and points are
skipped.  A face of fewer than three corners (a line written as ``f``, as in
trimesh's ``notenoughindices.obj``) is skipped with an
:class:`~mhvlib.errors.MHVWarning` naming the lines, as trimesh and Blender
skip it.  Every other malformed line is a :class:`~mhvlib.errors.FormatError`
naming the file and the line.

Why our own reader: trimesh 5.2 resolves negative indices against the wrong
vertices when a file has several ``o`` blocks (``tests/io/test_meshes.py``
shows it), which silently joins one object's faces to another's vertices.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from mhvlib.errors import FormatError, MHVWarning

__all__ = ["read_obj"]


def _index(token: str, n_vertices: int, path: Path, lineno: int) -> int:
    head = token.split("/", 1)[0]
    try:
        i = int(head)
    except ValueError:
        raise FormatError(f"{path}, line {lineno}: face corner {token!r} is not an index"
                          ) from None
    k = i - 1 if i > 0 else n_vertices + i  # 1-based; negative counts back from here
    if i == 0 or not 0 <= k < n_vertices:
        raise FormatError(f"{path}, line {lineno}: face corner {token!r} refers to vertex "
                          f"{i}, but {n_vertices} vertices are defined before it")
    return k


def read_obj(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(n, 3) float64`` and triangles ``(m, 3) int64`` of an OBJ file.

    Raises
    ------
    FormatError
        The file is missing, a line is malformed (named), or it has no face.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise FormatError(f"cannot read OBJ file {path}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    vertices: list[list[float]] = []
    tris: list[tuple[int, int, int]] = []
    degenerate: list[int] = []
    pending = ""
    for lineno, line in enumerate(text.splitlines(), start=1):
        line = pending + line.split("#", 1)[0]
        if line.endswith("\\"):  # a continued line
            pending = line[:-1] + " "
            continue
        pending = ""
        words = line.split()
        if not words:
            continue
        if words[0] == "v":
            try:
                xyz = [float(w) for w in words[1:4]]
            except ValueError:
                raise FormatError(f"{path}, line {lineno}: vertex {line.strip()!r} is not "
                                  "three numbers") from None
            if len(xyz) != 3 or not all(np.isfinite(xyz)):
                raise FormatError(f"{path}, line {lineno}: vertex {line.strip()!r} is not "
                                  "three finite numbers")
            vertices.append(xyz)
        elif words[0] == "f":
            corners = [_index(w, len(vertices), path, lineno) for w in words[1:]]
            if len(corners) < 3:
                degenerate.append(lineno)
                continue
            tris += [(corners[0], corners[i], corners[i + 1]) for i in range(1, len(corners) - 1)]
    if degenerate:
        lines = ", ".join(map(str, degenerate[:5])) + (" …" if len(degenerate) > 5 else "")
        warnings.warn(f"{path.name}: {len(degenerate)} face(s) of fewer than 3 corners skipped "
                      f"(line {lines})", MHVWarning, stacklevel=2)
    if not tris:
        raise FormatError(f"{path} has no faces")
    return np.array(vertices, dtype=np.float64), np.array(tris, dtype=np.int64)
