"""Save and load a :class:`~mhvlib.video.Video3D` as a folder (format in docs/format.md).

::

    VIDEO/
      video.json     metadata: format, version, units, up axis, fps, name, skeleton names/parents
      arrays.npz     skeleton offsets and limits, root translations, rotations
      weights.npz    sparse skinning weights, per frame its CSR arrays:
                     w000000_data, w000000_indices, w000000_indptr, ...
      frames/000000.ply, 000001.ply, ...   one binary PLY mesh per held frame
      bases/000000.ply, ...                the meshes lazy frames are made from

Every array is stored bit for bit (weights float64, their indices int64), so a
round trip is exact.  Format version 3 (this one) stores a lazy frame
(:meth:`mhvlib.video.Frame.skinned`, a rigged take and its edit) as its recipe: the
mesh it is made from, once for all the frames made from it, and its steps' transforms,
a few kB a frame instead of its positions; it loads lazy again.  Version 2 stored
every frame's positions, version 1 dense ``(n_i, J)`` weights (``w000000`` …); this
module reads both.  The folder is written atomically (see :mod:`mhvlib.io.atomic`).
"""

from __future__ import annotations

import json
import os
import zipfile
import zlib
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from mhvlib.errors import FormatError, GeometryError, MHVError
from mhvlib.io.atomic import atomic_folder
from mhvlib.io.ply import read_ply, write_ply
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.video import Frame, Video3D, from_recipe

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "load_video", "save_video"]

FORMAT_NAME = "mhvlib-video"
FORMAT_VERSION = 3
READS = (1, 2, 3)
"""Format versions :func:`load_video` reads (1: dense weights; 2: every frame held)."""


def _frame_name(i: int) -> str:
    return f"{i:06d}"


def save_video(video: Video3D, folder: str | os.PathLike, overwrite: bool = False) -> Path:
    """Write a video to ``folder`` atomically.

    Parameters
    ----------
    video : Video3D
    folder : path
        Destination; must not exist unless ``overwrite``.
    overwrite : bool, default: False
        Replace an existing destination (only once the new folder is complete).

    Returns
    -------
    Path
        The folder written.
    """
    if not isinstance(video, Video3D):
        raise FormatError(f"save_video needs a Video3D, got {type(video).__name__}")
    sk = video.skeleton
    entries: list[str | dict] = []
    recipes: dict[str, np.ndarray] = {}  # the steps' arrays, and the bases' poses
    bases: dict[int, tuple[int, Frame]] = {}  # id -> (index, the base, kept so its id stays)
    for i, f in enumerate(video.frames):
        recipe = f.recipe()
        if recipe is None:
            entries.append(f"frames/{_frame_name(i)}.ply")
            continue
        base, chain = recipe
        b = bases.setdefault(id(base), (len(bases), base))[0]
        entries.append({"base": b, "steps": [kind for kind, _ in chain]})
        for k, (_, A) in enumerate(chain):
            recipes[f"s{_frame_name(i)}_{k}"] = A
    base_frames = [bf for _, bf in bases.values()]  # in the order of their indices
    meta = {
        "format": FORMAT_NAME,
        "format_version": FORMAT_VERSION,
        "units": "m",
        "up": "z",
        "fps": video.fps,
        "name": video.name,
        "n_frames": len(video),
        "skeleton": {"names": list(sk.names), "parents": sk.parents.tolist()},
        "frames": entries,
        "bases": [f"bases/{_frame_name(b)}.ply" for b in range(len(base_frames))],
    }
    with atomic_folder(folder, overwrite=overwrite) as tmp:
        (tmp / "frames").mkdir()
        w = {}
        for i, f in enumerate(video.frames):
            if isinstance(entries[i], str):
                write_ply(tmp / entries[i], f.vertices, f.faces)
                w.update(_csr_arrays(f"w{_frame_name(i)}", f.weights))
        if base_frames:
            (tmp / "bases").mkdir()
            for b, bf in enumerate(base_frames):
                write_ply(tmp / meta["bases"][b], bf.vertices, bf.faces)
                w.update(_csr_arrays(f"b{_frame_name(b)}", bf.weights))
            recipes["base_root_translations"] = np.array([bf.pose.root_translation
                                                          for bf in base_frames])
            recipes["base_rotations"] = np.array([bf.pose.rotations for bf in base_frames])
        np.savez(tmp / "arrays.npz", offsets=sk.offsets, lower=sk.lower, upper=sk.upper,
                 root_translations=video.root_translations, rotations=video.rotations,
                 **recipes)
        np.savez(tmp / "weights.npz", **w)
        (tmp / "video.json").write_text(json.dumps(meta, indent=1), encoding="utf-8")
    return Path(folder)


def _inside_folder(rel: object, meta_path: Path, what: str) -> None:
    """Refuse a listed file that is not a relative path inside the folder."""
    if not isinstance(rel, str) or Path(rel).is_absolute() or ".." in Path(rel).parts:
        raise FormatError(f"{meta_path}: {what} path {rel!r} is not inside the folder")


def _csr_arrays(key: str, W: sp.csr_array) -> dict[str, np.ndarray]:
    return {f"{key}_data": W.data, f"{key}_indices": W.indices.astype(np.int64),
            f"{key}_indptr": W.indptr.astype(np.int64)}


def _load_npz(path: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise FormatError(f"{path} is missing; the saved video is incomplete") from None
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, zlib.error,
            NotImplementedError) as exc:  # zlib: damaged deflate stream; NotImplemented: method
        raise FormatError(f"{path} is damaged ({type(exc).__name__}: {exc})") from None


def _csr(weights: dict[str, np.ndarray], key: str, n: int, n_joints: int) -> sp.csr_array:
    data, indices, indptr = (weights[f"{key}_{p}"] for p in ("data", "indices", "indptr"))
    if (indptr.ndim != 1 or len(indptr) != n + 1 or indptr[0] != 0 or indptr[-1] != len(data)
            or len(indices) != len(data) or np.any(np.diff(indptr) < 0)
            or (len(indices) and (indices.min() < 0 or indices.max() >= n_joints))):
        raise GeometryError(f"the sparse weights {key} do not describe {n} vertices x "
                            f"{n_joints} joints")
    return sp.csr_array((data, indices, indptr), shape=(n, n_joints))


def load_video(folder: str | os.PathLike) -> Video3D:
    """Load a video saved by :func:`save_video`.

    Raises
    ------
    FormatError
        The folder is not a saved video, has an unknown format version, or a
        file is missing or damaged; the message names the file.
    """
    folder = Path(folder)
    meta_path = folder / "video.json"
    if not folder.is_dir():
        raise FormatError(f"{folder} is not a folder")
    if not meta_path.is_file():
        raise FormatError(f"{folder} is not a saved video: it has no video.json")
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FormatError(f"{meta_path} is not valid JSON: {exc}") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT_NAME:
        raise FormatError(f"{meta_path} is not an mhvlib video (format {FORMAT_NAME!r} expected)")
    version = meta.get("format_version")
    if version not in READS:
        raise FormatError(f"{meta_path} has format version {version!r}; this mhvlib reads "
                          f"versions {', '.join(map(str, READS))} (upgrade mhvlib to read "
                          "newer folders)")
    try:
        if meta.get("units") != "m" or meta.get("up") != "z":
            raise FormatError(f"{meta_path}: units must be 'm' and up 'z'")
        names = meta["skeleton"]["names"]
        parents = meta["skeleton"]["parents"]
        frame_files = meta["frames"]
        n_frames = int(meta["n_frames"])
        fps = meta["fps"]
        name = meta.get("name", folder.name)
        if not isinstance(frame_files, list) or len(frame_files) != n_frames:
            raise FormatError(f"{meta_path}: 'frames' must list n_frames={n_frames} files")
    except (KeyError, TypeError, ValueError) as exc:
        raise FormatError(f"{meta_path} lacks or garbles a field: {exc}") from None
    arrays = _load_npz(folder / "arrays.npz")
    weights = _load_npz(folder / "weights.npz")
    try:
        skeleton = Skeleton(names, parents, arrays["offsets"], arrays["lower"], arrays["upper"])
        t, r = arrays["root_translations"], arrays["rotations"]
        if len(t) != n_frames or len(r) != n_frames:
            raise FormatError(f"{folder / 'arrays.npz'} holds {len(t)} poses for "
                              f"{n_frames} frames")
        base_frames = _bases(folder, meta, arrays, weights, skeleton) if version >= 3 else []
        frames = []
        for i, rel in enumerate(frame_files):
            if isinstance(rel, dict):
                frames.append(_lazy_frame(folder, meta_path, i, rel, base_frames, arrays,
                                          Pose(t[i], r[i])))
                continue
            key = f"w{_frame_name(i)}"
            parts = [key] if version == 1 else [f"{key}_{p}" for p in ("data", "indices", "indptr")]
            if any(p not in weights for p in parts):
                raise FormatError(f"{folder / 'weights.npz'} lacks the weights of frame {i}")
            _inside_folder(rel, meta_path, f"frame {i}")
            V, F = read_ply(folder / rel)
            try:
                W = weights[key] if version == 1 else _csr(weights, key, len(V),
                                                               len(skeleton.names))
                pose = Pose(t[i], r[i])  # a take of one topology keeps one copy of it
                frames.append(frames[-1].like(V, F, W, pose) if frames else Frame(V, F, W, pose))
            except MHVError as exc:
                raise FormatError(f"frame {i} ({folder / rel}): {exc}") from None
        return Video3D(tuple(frames), skeleton, fps, name)
    except KeyError as exc:
        raise FormatError(f"{folder / 'arrays.npz'} lacks array {exc}") from None
    except FormatError:
        raise
    except MHVError as exc:
        raise FormatError(f"{folder}: {exc}") from None


def _bases(folder: Path, meta: dict, arrays: dict, weights: dict, skeleton: Skeleton
           ) -> list[Frame]:
    """The meshes a version-3 folder's lazy frames are made from."""
    files = meta.get("bases", [])
    if not isinstance(files, list):
        raise FormatError(f"{folder / 'video.json'}: 'bases' must be a list of files")
    if files and ("base_root_translations" not in arrays or "base_rotations" not in arrays
                  or len(arrays["base_root_translations"]) != len(files)
                  or len(arrays["base_rotations"]) != len(files)):
        raise FormatError(f"{folder / 'arrays.npz'} lacks the poses of the {len(files)} bases")
    out: list[Frame] = []
    for b, rel in enumerate(files):
        _inside_folder(rel, folder / "video.json", f"base {b}")
        key = f"b{_frame_name(b)}"
        if any(f"{key}_{p}" not in weights for p in ("data", "indices", "indptr")):
            raise FormatError(f"{folder / 'weights.npz'} lacks the weights of base {b}")
        V, F = read_ply(folder / rel)
        try:
            W = _csr(weights, key, len(V), len(skeleton.names))
            pose = Pose(arrays["base_root_translations"][b], arrays["base_rotations"][b])
            out.append(Frame(V, F, W, pose))
        except MHVError as exc:
            raise FormatError(f"base {b} ({folder / rel}): {exc}") from None
    return out


def _lazy_frame(folder: Path, meta_path: Path, i: int, entry: dict, bases: list[Frame],
                arrays: dict, pose: Pose) -> Frame:
    """Frame ``i`` of a version-3 folder, stored as its recipe: its base and steps."""
    b, kinds = entry.get("base"), entry.get("steps")
    if not isinstance(b, int) or not 0 <= b < len(bases) or not isinstance(kinds, list):
        raise FormatError(f"{meta_path}: frame {i} names base {b!r} of {len(bases)} and steps "
                          f"{kinds!r}; a lazy frame needs a base index and a list of steps")
    keys = [f"s{_frame_name(i)}_{k}" for k in range(len(kinds))]
    missing = [k for k in keys if k not in arrays]
    if missing:
        raise FormatError(f"{folder / 'arrays.npz'} lacks the steps of frame {i}: {missing}")
    try:
        return from_recipe(bases[b], [(kind, arrays[k]) for kind, k in zip(kinds, keys)], pose)
    except MHVError as exc:
        raise FormatError(f"frame {i} ({meta_path}): {exc}") from None
