"""Animated glTF binary (``.glb``) of played videos: opens in Blender and web viewers.

A 3D video has its own topology in every frame, so it cannot be one skinned
mesh with morph targets.  Each frame of each video is its own mesh and node;
an animation with ``STEP`` interpolation scales the node of the current frame
to 1 and every other to 0, so a player shows one frame per video at a time
at the videos' frame rate (Blender imports it as an action on those nodes;
three.js, Babylon.js and the glTF viewers play it).  Before the animation
starts, frame 0 is shown.

Axes: glTF is y up, this project z up: a point ``(x, y, z)`` is written as
``(x, z, −y)``.  Positions are float32 (0.1 µm at 2 m), indices uint32.
"""

from __future__ import annotations

import json
import os
import struct
from collections.abc import Sequence

import numpy as np

from mhvlib.errors import ParameterError
from mhvlib.io.atomic import write_bytes_atomic
from mhvlib.video import Video3D

__all__ = ["glb_bytes", "to_gltf_axes", "write_glb"]

COLOURS = ((0.30, 0.55, 0.90, 1.0), (0.95, 0.55, 0.25, 1.0), (0.45, 0.75, 0.40, 1.0),
           (0.75, 0.45, 0.80, 1.0))
"""Base colours of the performers, in order (A blue, B orange, ...)."""

_FLOAT, _UINT = 5126, 5125
_ARRAY, _ELEMENTS = 34962, 34963


def to_gltf_axes(points: np.ndarray) -> np.ndarray:
    """``(x, y, z)`` z up → ``(x, z, −y)`` y up, ``(n, 3)``."""
    P = np.asarray(points, dtype=np.float64)
    return np.stack([P[:, 0], P[:, 2], -P[:, 1]], axis=1)


class _Buffer:
    def __init__(self) -> None:
        self.data = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def add(self, array: np.ndarray, component: int, kind: str, target: int | None = None,
            bounds: bool = False) -> int:
        raw = np.ascontiguousarray(array).tobytes()
        while len(self.data) % 4:
            self.data.append(0)
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)}
        if target is not None:
            view["target"] = target
        self.data += raw
        self.views.append(view)
        acc = {"bufferView": len(self.views) - 1, "componentType": component,
               "count": int(array.shape[0]), "type": kind}
        if bounds:
            a = array.reshape(len(array), -1)
            acc["min"] = [float(x) for x in a.min(axis=0)]
            acc["max"] = [float(x) for x in a.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1


def glb_bytes(videos: Sequence[Video3D], fps: float | None = None,
              names: Sequence[str] | None = None) -> bytes:
    """The ``.glb`` of videos played together (see the module doc).

    Parameters
    ----------
    videos : sequence of Video3D
        Played from frame 0; a shorter one holds its last frame.
    fps : float, optional
        Default: the first video's.
    names : sequence of str, optional
        Node name prefixes; default: the videos' names.
    """
    if not videos:
        raise ParameterError("give at least one video to export")
    rate = float(videos[0].fps if fps is None else fps)
    if not rate > 0:
        raise ParameterError(f"fps must be positive, got {fps!r}")
    n = max(len(v) for v in videos)
    labels = [v.name for v in videos] if names is None else list(names)
    buf = _Buffer()
    meshes, nodes, roots, channels, samplers = [], [], [], [], []
    materials = [{"name": f"performer {k}", "doubleSided": True,
                  "pbrMetallicRoughness": {"baseColorFactor": list(COLOURS[k % len(COLOURS)]),
                                           "metallicFactor": 0.0, "roughnessFactor": 0.8}}
                 for k in range(len(videos))]
    for k, video in enumerate(videos):
        children = []
        for f in range(len(video)):
            frame = video.frames[f]
            pos = buf.add(to_gltf_axes(frame.vertices).astype(np.float32), _FLOAT, "VEC3",
                          _ARRAY, bounds=True)
            idx = buf.add(frame.faces.astype(np.uint32).ravel(), _UINT, "SCALAR", _ELEMENTS)
            meshes.append({"name": f"{labels[k]} {f}", "primitives": [
                {"attributes": {"POSITION": pos}, "indices": idx, "material": k, "mode": 4}]})
            last = f == len(video) - 1
            visible = [f / rate, (f + 1) / rate] if not last else [f / rate]
            times = ([0.0] if f > 0 else []) + visible
            scales = ([0.0] if f > 0 else []) + [1.0] + ([] if last else [0.0])
            t_acc = buf.add(np.array(times, np.float32), _FLOAT, "SCALAR", bounds=True)
            s_acc = buf.add(np.repeat(np.array(scales, np.float32)[:, None], 3, axis=1),
                            _FLOAT, "VEC3")
            nodes.append({"name": f"{labels[k]} frame {f:04d}", "mesh": len(meshes) - 1,
                          "scale": [1.0, 1.0, 1.0] if f == 0 else [0.0, 0.0, 0.0]})
            samplers.append({"input": t_acc, "output": s_acc, "interpolation": "STEP"})
            channels.append({"sampler": len(samplers) - 1,
                             "target": {"node": len(nodes) - 1, "path": "scale"}})
            children.append(len(nodes) - 1)
        nodes.append({"name": labels[k], "children": children})
        roots.append(len(nodes) - 1)
    doc = {
        "asset": {"version": "2.0", "generator": "mhvlib"},
        "scene": 0, "scenes": [{"name": "edit", "nodes": roots}],
        "nodes": nodes, "meshes": meshes, "materials": materials,
        "animations": [{"name": f"played at {rate:g} fps, {n} frames",
                        "samplers": samplers, "channels": channels}],
        "buffers": [{"byteLength": len(buf.data)}],
        "bufferViews": buf.views, "accessors": buf.accessors,
        "extras": {"fps": rate, "frames": n, "up": "y (the project's z)"},
    }
    js = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    js += b" " * (-len(js) % 4)
    bin_ = bytes(buf.data) + b"\x00" * (-len(buf.data) % 4)
    total = 12 + 8 + len(js) + 8 + len(bin_)
    return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(js), b"JSON") + js
            + struct.pack("<I4s", len(bin_), b"BIN\x00") + bin_)


def write_glb(path: str | os.PathLike, videos: Sequence[Video3D], fps: float | None = None,
              names: Sequence[str] | None = None) -> None:
    """Write :func:`glb_bytes` to ``path``, atomically."""
    write_bytes_atomic(path, glb_bytes(videos, fps, names))
