"""BVH motion capture: read into a :class:`~mhvlib.skeleton.Skeleton` and poses, write back.

Our own small parser (about 200 lines): the PyPI readers do not all keep end
sites and per-joint channel orders, and this one is strict in the way the
fuzzing of issue 8 asks (every malformed file is a :class:`FormatError` naming
the line).  What it reads:

* any channel order per joint; rotation channels are intrinsic, applied in the
  order listed (the BVH convention), positions only on the root;
* ``End Site`` blocks become joints named ``<parent>_end`` (they carry the
  finger and head tips), with no channels;
* zero-length bones (CMU's dropped wrist) are kept as they are;
* units: ``scale`` metres per file unit, or inferred from the legs when
  ``None`` (the candidate among m, cm, mm, inch and the CMU unit 0.056444 m that
  makes hip-to-ankle nearest 0.86 m, an adult's);
* ``up="y"`` files are turned to this project's z-up by conjugating every
  frame with the quarter turn about x (``x' = x, y' = -z, z' = y``), local
  frames included, so the rest pose stands upright along z.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from mhvlib.errors import FormatError, MHVError, ParameterError
from mhvlib.io.atomic import write_text_atomic
from mhvlib.skeleton import Skeleton

__all__ = ["BVHMotion", "read_bvh", "write_bvh"]

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "cmu": 0.056444}
LEG_M = 0.86
"""Hip-to-ankle length of an adult, metres (Winter: 0.491 x stature, for 1.75 m)."""

_Y_TO_Z = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])  # x' = x, y' = -z, z' = y


@dataclass(frozen=True, eq=False)
class BVHMotion:
    """A BVH file in this project's conventions (metres, z up).

    Attributes
    ----------
    skeleton : Skeleton
        Joints in file order, end sites included (``<parent>_end``).
    root_positions : (F, 3) float64
        Root translation per frame (added to the root offset), metres.
    rotations : (F, J, 3) float64
        Rotation vector of every joint per frame (zero for end sites).
    fps : float
    scale : float
        Metres per file unit that were applied.
    channels : tuple of tuple of str
        The file's channels per joint (empty for end sites).
    """

    skeleton: Skeleton
    root_positions: np.ndarray
    rotations: np.ndarray
    fps: float
    scale: float
    channels: tuple[tuple[str, ...], ...]

    @property
    def names(self) -> tuple[str, ...]:
        return self.skeleton.names

    @property
    def n_frames(self) -> int:
        return len(self.root_positions)

    def joint_positions(self) -> np.ndarray:
        """World joint positions, ``(F, J, 3)``."""
        return self.skeleton.joint_positions(self.root_positions, self.rotations)


class _Tokens:
    def __init__(self, text: str, path: Path) -> None:
        self.path = path
        self.items: list[tuple[str, int]] = []
        for n, line in enumerate(text.splitlines(), start=1):
            self.items += [(t, n) for t in line.replace("{", " { ").replace("}", " } ").split()]
        self.i = 0

    def error(self, what: str) -> FormatError:
        line = self.items[min(self.i, len(self.items) - 1)][1] if self.items else 1
        return FormatError(f"{self.path}, line {line}: {what}")

    def next(self, what: str = "a token") -> str:
        if self.i >= len(self.items):
            raise self.error(f"the file ends where {what} was expected")
        self.i += 1
        return self.items[self.i - 1][0]

    def expect(self, word: str) -> None:
        got = self.next(repr(word))
        if got.upper() != word.upper():
            self.i -= 1
            raise self.error(f"expected {word!r}, found {got!r}")

    def number(self, what: str) -> float:
        tok = self.next(what)
        try:
            v = float(tok)
        except ValueError:
            self.i -= 1
            raise self.error(f"{what} must be a number, found {tok!r}") from None
        if not math.isfinite(v):
            self.i -= 1
            raise self.error(f"{what} is not finite ({tok})")
        return v


def _parse_joint(tk: _Tokens, name: str, parent: int, names: list, parents: list,
                 offsets: list, channels: list, depth: int) -> None:
    if depth > 256:
        raise tk.error("the hierarchy is nested more than 256 deep")
    tk.expect("{")
    tk.expect("OFFSET")
    off = [tk.number("OFFSET x"), tk.number("OFFSET y"), tk.number("OFFSET z")]
    me = len(names)
    names.append(name)
    parents.append(parent)
    offsets.append(off)
    chans: tuple[str, ...] = ()
    if tk.items[tk.i][0].upper() == "CHANNELS" if tk.i < len(tk.items) else False:
        tk.next()
        count = tk.number("the channel count")
        if count != int(count) or not 0 <= count <= 6:
            raise tk.error(f"a joint has 0 to 6 channels, not {count:g}")
        chans = tuple(tk.next("a channel name") for _ in range(int(count)))
        valid = {f"{a}{k}" for a in "XYZ" for k in ("position", "rotation")}
        for c in chans:
            if c not in valid:
                raise tk.error(f"unknown channel {c!r} (expected e.g. Xposition, Zrotation)")
        if len(set(chans)) != len(chans):
            raise tk.error(f"joint {name!r} repeats a channel: {chans}")
        if parent >= 0 and any(c.endswith("position") for c in chans):
            raise tk.error(f"joint {name!r} has position channels; only the root may move "
                           "(this reader has no translating joints)")
    channels.append(chans)
    while True:
        word = tk.next("JOINT, End Site or '}'")
        up = word.upper()
        if up == "}":
            return
        if up == "JOINT":
            _parse_joint(tk, tk.next("a joint name"), me, names, parents, offsets, channels,
                         depth + 1)
        elif up == "END":
            tk.expect("Site")
            tk.expect("{")
            tk.expect("OFFSET")
            end = [tk.number("OFFSET x"), tk.number("OFFSET y"), tk.number("OFFSET z")]
            tk.expect("}")
            names.append(f"{name}_end")
            parents.append(me)
            offsets.append(end)
            channels.append(())
        else:
            tk.i -= 1
            raise tk.error(f"expected JOINT, End Site or '}}', found {word!r}")


def _infer_scale(names, parents, offsets) -> float:
    """The unit whose hip-to-ankle length is nearest an adult's (see module doc)."""
    off = np.asarray(offsets)
    depth_len = np.zeros(len(names))  # path length from the root
    for j in range(1, len(names)):
        depth_len[j] = depth_len[parents[j]] + np.linalg.norm(off[j])
    low = [j for j, n in enumerate(names) if any(k in n.lower() for k in ("foot", "ankle"))]
    if low:
        leg = float(np.max(depth_len[low]))
    else:  # no named ankle: half the height of the rest pose
        leg = 0.5 * float(np.ptp(np.cumsum(off, axis=0)[:, 1])) or 1.0
    if leg <= 0:
        return 1.0
    return min(UNITS.values(), key=lambda u: abs(math.log(leg * u / LEG_M)))


def read_bvh(path: str | os.PathLike, scale: float | str | None = None, up: str = "y",
             drop_tpose: bool = False) -> BVHMotion:
    """Read a BVH file.

    Parameters
    ----------
    path : path
    scale : float, unit name or None, default: None
        Metres per file unit (a number, or one of ``m, cm, mm, inch, cmu``);
        ``None`` infers it from the legs (see module doc).
    up : {"y", "z"}, default: "y"
        The file's up axis; the result is always z up.
    drop_tpose : bool, default: False
        Drop frame 0 (a T-pose calibration frame in CMU files).

    Raises
    ------
    FormatError
        Missing file, malformed hierarchy or motion, naming the line.
    """
    path = Path(path)
    if up not in ("y", "z"):
        raise ParameterError(f"up must be 'y' or 'z', got {up!r}")
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise FormatError(f"{path} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FormatError(f"{path} is not a readable text file: {exc}") from None
    tk = _Tokens(text, path)
    tk.expect("HIERARCHY")
    tk.expect("ROOT")
    names: list[str] = []
    parents: list[int] = []
    offsets: list[list[float]] = []
    channels: list[tuple[str, ...]] = []
    _parse_joint(tk, tk.next("the root's name"), -1, names, parents, offsets, channels, 0)
    tk.expect("MOTION")
    tk.expect("Frames:")
    n = tk.number("the frame count")
    if n != int(n) or n < 1:
        raise tk.error(f"the frame count must be a positive integer, got {n:g}")
    tk.expect("Frame")
    tk.expect("Time:")
    dt = tk.number("the frame time")
    if not dt > 0:
        raise tk.error(f"the frame time must be positive, got {dt:g}")
    width = sum(len(c) for c in channels)
    rest = tk.items[tk.i:]
    if len(rest) != int(n) * width:
        last = rest[-1][1] if rest else tk.items[-1][1]
        raise FormatError(f"{path}, line {last}: MOTION holds {len(rest)} numbers; {int(n)} "
                          f"frames of {width} channels need {int(n) * width}")
    values = []
    for t, line in rest:
        try:
            values.append(float(t))
        except ValueError:
            raise FormatError(f"{path}, line {line}: MOTION value {t!r} is not a number"
                              ) from None
    data = np.array(values, dtype=np.float64).reshape(int(n), width)
    if not np.all(np.isfinite(data)):
        bad = int(np.argwhere(~np.isfinite(data))[0, 0])
        line = rest[bad * width][1]
        raise FormatError(f"{path}, line {line}: frame {bad} has a value that is not finite")
    if len(set(names)) != len(names):
        dup = sorted({x for x in names if names.count(x) > 1})
        raise FormatError(f"{path}: joint names repeat: {dup}")
    if isinstance(scale, str):
        if scale not in UNITS:
            raise ParameterError(f"unknown unit {scale!r}; one of {sorted(UNITS)} or a number")
        s = UNITS[scale]
    elif scale is None:
        s = _infer_scale(names, parents, offsets)
    else:
        s = float(scale)
        if not (math.isfinite(s) and s > 0):
            raise ParameterError(f"scale must be a positive number of metres, got {scale!r}")
    F, J = int(n), len(names)
    root = np.zeros((F, 3))
    R = np.tile(np.eye(3), (F, J, 1, 1))
    col = 0
    for j, chans in enumerate(channels):
        rot_axes = "".join(c[0] for c in chans if c.endswith("rotation"))
        rot_cols = [col + k for k, c in enumerate(chans) if c.endswith("rotation")]
        for k, c in enumerate(chans):
            if c.endswith("position"):
                root[:, "XYZ".index(c[0])] = data[:, col + k]
        if rot_axes:
            R[:, j] = Rotation.from_euler(rot_axes.upper(), data[:, rot_cols],
                                          degrees=True).as_matrix()
        col += len(chans)
    off = np.asarray(offsets) * s
    root *= s
    if up == "y":  # conjugate every frame by C: world z up, and each local frame too
        C = _Y_TO_Z
        R = C @ R @ C.T
        off = off @ C.T
        root = root @ C.T
    rot = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_rotvec().reshape(F, J, 3)
    if drop_tpose:
        if F < 2:
            raise FormatError(f"{path}: one frame only; there is no T-pose to drop")
        root, rot = root[1:], rot[1:]
    try:
        sk = Skeleton(tuple(names), np.array(parents), off)
    except MHVError as exc:
        raise FormatError(f"{path}: {exc}") from None
    return BVHMotion(sk, root - off[0], rot, 1.0 / dt, s, tuple(channels))


def write_bvh(path: str | os.PathLike, skeleton: Skeleton, root_positions: np.ndarray,
              rotations: np.ndarray, fps: float, scale: float = 1.0, up: str = "y") -> None:
    """Write poses as BVH (``Zrotation Yrotation Xrotation`` on every joint), atomically.

    Parameters
    ----------
    path : path
    skeleton : Skeleton
        Joints named ``<parent>_end`` with no children are written as end sites.
    root_positions : (F, 3) float
        Root translations (as in :class:`BVHMotion`), metres, z up.
    rotations : (F, J, 3) float
    fps : float
    scale : float, default: 1.0
        Metres per file unit.
    up : {"y", "z"}, default: "y"
    """
    if up not in ("y", "z"):
        raise ParameterError(f"up must be 'y' or 'z', got {up!r}")
    t = np.asarray(root_positions, dtype=np.float64)
    r = np.asarray(rotations, dtype=np.float64)
    J = skeleton.n_joints
    if t.ndim != 2 or t.shape[1] != 3 or r.shape != (len(t), J, 3):
        raise ParameterError(f"root_positions (F, 3) and rotations (F, {J}, 3) expected, got "
                             f"{t.shape} and {r.shape}")
    R = Rotation.from_rotvec(r.reshape(-1, 3)).as_matrix().reshape(len(t), J, 3, 3)
    off = np.array(skeleton.offsets)
    root = t + off[0]
    if up == "y":  # the inverse of read_bvh's change of frame
        C = _Y_TO_Z
        R = C.T @ R @ C
        root = root @ C
        off = off @ C
    off, root = off / scale, root / scale
    children = [[] for _ in range(J)]
    for j in range(1, J):
        children[int(skeleton.parents[j])].append(j)
    end = [not children[j] and skeleton.names[j].endswith("_end") and j > 0 for j in range(J)]
    lines = ["HIERARCHY"]
    order: list[int] = []

    def emit(j: int, indent: str) -> None:
        if end[j]:
            lines.extend([f"{indent}End Site", f"{indent}{{",
                          f"{indent}\tOFFSET {off[j, 0]:.6f} {off[j, 1]:.6f} {off[j, 2]:.6f}",
                          f"{indent}}}"])
            return
        head = "ROOT" if j == 0 else "JOINT"
        lines.append(f"{indent}{head} {skeleton.names[j]}")
        lines.append(f"{indent}{{")
        o = np.zeros(3) if j == 0 else off[j]
        lines.append(f"{indent}\tOFFSET {o[0]:.6f} {o[1]:.6f} {o[2]:.6f}")
        pos = "Xposition Yposition Zposition " if j == 0 else ""
        lines.append(f"{indent}\tCHANNELS {6 if j == 0 else 3} {pos}Zrotation Yrotation "
                     "Xrotation")
        order.append(j)
        for c in children[j]:
            emit(c, indent + "\t")
        lines.append(f"{indent}}}")

    emit(0, "")
    euler = Rotation.from_matrix(R[:, order].reshape(-1, 3, 3)).as_euler(
        "ZYX", degrees=True).reshape(len(t), len(order), 3)
    lines += ["MOTION", f"Frames: {len(t)}", f"Frame Time: {1.0 / float(fps):.8f}"]
    for f in range(len(t)):
        vals = [*root[f], *euler[f].ravel()]
        lines.append(" ".join(f"{v:.6f}" for v in vals))
    write_text_atomic(path, "\n".join(lines) + "\n")
