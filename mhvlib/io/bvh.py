"""BVH motion capture: read into a :class:`~mhvlib.skeleton.Skeleton` and poses, write back.

Our own small parser: the PyPI readers do not all keep end sites and
per-joint channel orders, and this one is strict where a file is broken
(every malformed file is a :class:`FormatError` naming the line) and lenient
where common exporters differ.  What it reads:

* any channel order per joint; rotation channels are intrinsic, applied in the
  order listed (the BVH convention);
* position channels on the root: its position (absolute, as Blender and the
  other common readers take it); a root without them stands at its OFFSET;
* position channels on other joints (Bandai Namco, Axis Neuron, many game
  rigs write six channels everywhere): the joint's local translation, which
  replaces its OFFSET; channels constant over the take fold into the OFFSET,
  channels that vary (a joint that slides) are refused, naming the joint;
* ``End Site`` blocks become joints named ``<parent>_end`` (they carry the
  finger and head tips), with no channels;
* zero-length bones (CMU's dropped wrist) are kept as they are;
* units: ``scale`` metres per file unit, or inferred from the legs when
  ``None``: the candidate among m, cm, mm, inch and the CMU unit 0.056444 m
  that makes hips to feet (from the joint where the legs branch) nearest an
  adult's 0.86 m (decimetres too: MakeHuman writes them);
* the up axis: ``up="y"`` or ``"z"``, or inferred when ``None`` from how the
  take stands (the axis from the feet to the head over a few frames; some
  exporters write a y-up skeleton turned to z up by the root's rotation, so
  the rest pose alone can mislead); y-up files are turned to this
  project's z-up by conjugating every frame with the quarter turn about x
  (``x' = x, y' = -z, z' = y``), local frames included;
* the floor: this project stands takes on ``z = 0``.  A file whose lowest
  joint (the median over frames of each frame's lowest, so that a calibration
  frame does not count) is more than 5 cm below it or 20 cm above it (a root with rotation
  channels only hangs from the origin: three.js's pirouette, MakeHuman's
  walks) is moved up or down onto it, and the reader says so;
  ``floor="file"`` keeps the file's heights;
* leniencies of real files: a UTF-8 byte-order mark, Latin-1 joint names,
  ``Frames:75`` without a space, ``End Site`` followed by a name, a take of 0
  frames, and a frame count that disagrees with the data (read as the data
  says, with a warning).

Whatever it infers (unit, up axis) or repairs it says with an
:class:`~mhvlib.errors.MHVWarning` naming the assumption and the argument
that states it; :attr:`BVHMotion.assumed` keeps it.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from mhvlib.errors import FormatError, MHVError, MHVWarning, ParameterError
from mhvlib.io.atomic import write_text_atomic
from mhvlib.skeleton import Skeleton

__all__ = ["BVHMotion", "read_bvh", "write_bvh"]

UNITS = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "cmu": 0.056444}
LEG_M = 0.86
"""Hip-to-ankle length of an adult, metres (Winter: 0.491 x stature, for 1.75 m)."""

FLOOR_BELOW_M = 0.05
"""How far below ``z = 0`` a take's lowest joint may be before the reader lifts it."""
FLOOR_ABOVE_M = 0.20
"""How far above ``z = 0`` it may float (an ankle without a toe joint stands ~8 cm up)."""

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
    up : str
        The file's up axis (``"y"`` or ``"z"``) that was applied.
    assumed : dict of str -> str
        What was inferred rather than given (``"scale"``, ``"up"``) or
        repaired (``"frames"``), and how.
    """

    skeleton: Skeleton
    root_positions: np.ndarray
    rotations: np.ndarray
    fps: float
    scale: float
    channels: tuple[tuple[str, ...], ...]
    up: str = "y"
    assumed: dict = field(default_factory=dict)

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
            line = line.replace("{", " { ").replace("}", " } ")
            for word in ("Frames:", "Time:"):  # "Frames:75" -> "Frames:" "75"
                line = line.replace(word, f"{word} ")
            self.items += [(t, n) for t in line.split()]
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
            site = tk.next("'Site'")
            if not site.upper().startswith("SITE"):  # "End Site", "End Site4", "End Sitename"
                tk.i -= 1
                raise tk.error(f"expected 'Site' after 'End', found {site!r}")
            if tk.i < len(tk.items) and tk.items[tk.i][0] != "{":
                tk.next()  # a name after "End Site"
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


def _rest_positions(parents: list[int], offsets: np.ndarray) -> np.ndarray:
    P = np.zeros_like(offsets)
    for j, p in enumerate(parents):
        P[j] = offsets[j] + (P[p] if p >= 0 else 0.0)
    return P


def _named(names: list[str], words: tuple[str, ...]) -> list[int]:
    return [j for j, n in enumerate(names)
            if any(w in n.lower() for w in words) and not n.endswith("_end")]


def _ancestors(parents: list[int], j: int) -> list[int]:
    out = []
    while j >= 0:
        out.append(j)
        j = parents[j]
    return out


def _legs(names: list[str], parents: list[int], offsets: np.ndarray) -> float | None:
    """Hips-to-feet length in file units: from the joint where the legs branch to the feet."""
    feet = _named(names, ("foot", "ankle"))
    if not feet:
        return None
    common = set(_ancestors(parents, feet[0]))
    for f in feet[1:]:
        common &= set(_ancestors(parents, f))
    common -= set(feet)  # a foot below a foot (ankle, then foot) does not branch
    # one leg only: from the root; otherwise from the deepest joint above every foot
    hips = max(common, key=lambda j: len(_ancestors(parents, j))) \
        if common and len(feet) > 1 else 0
    lengths = []
    for f in feet:
        chain = _ancestors(parents, f)
        path = chain[:chain.index(hips)] if hips in chain else chain
        lengths.append(sum(float(np.linalg.norm(offsets[j])) for j in path))
    return max(lengths)


def _infer_scale(names: list[str], parents: list[int], offsets: np.ndarray, up: int
                 ) -> tuple[float, str]:
    """The unit whose hips-to-feet length is nearest an adult's (see module doc), and why."""
    leg = _legs(names, parents, offsets)
    how = "hips to feet"
    if not leg:
        leg = 0.5 * float(np.ptp(_rest_positions(parents, offsets)[:, up])) or 1.0
        how = "half the rest pose's height (no foot or ankle joint named)"
    unit = min(UNITS, key=lambda u: abs(math.log(leg * UNITS[u] / LEG_M)))
    return UNITS[unit], f"{unit} ({how} {leg * UNITS[unit]:.2f} m)"


def _posed(parents: list[int], offsets: np.ndarray, root: np.ndarray, R: np.ndarray
           ) -> np.ndarray:
    """World joint positions in the file's own axes, ``(F, J, 3)``, for a few frames."""
    F, J = R.shape[:2]
    G = np.zeros((F, J, 3, 3))
    P = np.zeros((F, J, 3))
    for j, p in enumerate(parents):
        if p < 0:
            G[:, j], P[:, j] = R[:, j], root
        else:
            G[:, j] = G[:, p] @ R[:, j]
            P[:, j] = P[:, p] + G[:, p] @ offsets[j]
    return P


def _infer_up(names: list[str], parents: list[int], offsets: np.ndarray, root: np.ndarray,
              R: np.ndarray) -> tuple[str, str]:
    """The file's up axis, feet to head as the take stands (the rest pose for 0 frames)."""
    if len(R):
        pick = np.unique(np.linspace(0, len(R) - 1, min(len(R), 9)).astype(int))
        P, where = _posed(parents, offsets, root[pick], R[pick]), "in the take"
    else:
        P, where = _rest_positions(parents, offsets)[None], "in the rest pose"
    feet = _named(names, ("foot", "ankle", "toe"))
    top, word = _named(names, ("head",)), "head"
    if not top:  # Poser-style rigs end the spine at the neck
        top, word = _named(names, ("neck",)), "neck"
    if top and feet:
        v = (P[:, top].mean(axis=1) - P[:, feet].mean(axis=1)).mean(axis=0)
        k = int(np.argmax(np.abs(v)))
        if k in (1, 2) and v[k] > 0.8 * np.linalg.norm(v):
            axis = "yz"[k - 1]
            return axis, f"{axis} (the {word} is above the feet along +{axis} {where})"
    ext = np.ptp(_rest_positions(parents, offsets), axis=0)
    if ext[2] > 1.5 * ext[1]:
        return "z", "z (a guess: no head above the feet; the rest pose is longest along z)"
    return "y", "y (a guess, the BVH convention: no head and feet joints to tell)"


def _read_text(path: Path) -> str:
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise FormatError(f"{path} does not exist") from None
    except OSError as exc:
        raise FormatError(f"{path} is not a readable file: {exc}") from None
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")  # joint names written by Windows tools


def _frames(tk: _Tokens, path: Path, declared: int, width: int, assumed: dict) -> np.ndarray:
    """The MOTION block as ``(F, width)``: one frame per line, or a flat run of numbers."""
    rest = tk.items[tk.i:]
    lines: dict[int, list[str]] = {}
    for t, line in rest:
        lines.setdefault(line, []).append(t)
    rows = list(lines.items())
    if width == 0:
        data_tokens = []
    elif all(len(v) == width for _, v in rows[:-1]) and rows and len(rows[-1][1]) < width:
        assumed["frames"] = (f"the last line ({rows[-1][0]}) holds {len(rows[-1][1])} of "
                             f"{width} values: a cut frame, dropped")
        rows = rows[:-1]
        data_tokens = [(t, n) for n, v in rows for t in v]
    elif all(len(v) == width for _, v in rows):
        data_tokens = rest
    elif len(rest) == declared * width:  # frames wrapped over several lines
        data_tokens = rest
    else:
        bad = next(n for n, v in rows if len(v) != width)
        raise FormatError(f"{path}, line {bad}: a frame has {len(lines[bad])} values; the "
                          f"channels need {width} per frame (MOTION holds {len(rest)} numbers; "
                          f"{declared} frames of {width} channels need {declared * width})")
    values = []
    for t, line in data_tokens:
        try:
            values.append(float(t))
        except ValueError:
            raise FormatError(f"{path}, line {line}: MOTION value {t!r} is not a number"
                              ) from None
    n = len(values) // width if width else declared
    if n != declared:
        said = f"the header says {declared} frames, the data holds {n}: read {n}"
        assumed["frames"] = f"{assumed['frames']}; {said}" if "frames" in assumed else said
    data = np.array(values, dtype=np.float64).reshape(n, width)
    if not np.all(np.isfinite(data)):
        bad = int(np.argwhere(~np.isfinite(data))[0, 0])
        raise FormatError(f"{path}, line {data_tokens[bad * width][1]}: frame {bad} has a "
                          "value that is not finite")
    return data


def _local_translations(path: Path, names: list[str], parents: list[int], channels: list,
                        data: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, int | None]:
    """Offsets with the non-root joints' constant position channels folded in.

    Returns the offsets and the joint that really translates, if one does and
    may become the root (see :func:`_drop_still_roots`); any other translating
    joint is refused.
    """
    off = np.array(offsets, dtype=np.float64)
    size = max(float(np.linalg.norm(offsets, axis=1).max()), 1e-12)
    tol = 1e-4 * size
    cols, col = [], 0
    for chans in channels:
        cols.append(col)
        col += len(chans)
    static = [bool(len(data) == 0 or all(float(np.ptp(data[:, cols[j] + k])) <= tol
                                         for k in range(len(c)))) for j, c in enumerate(channels)]
    kids = [sum(1 for q in parents if q == j) for j in range(len(names))]
    moving = []
    for j, chans in enumerate(channels):
        pos = [(k, c) for k, c in enumerate(chans) if c.endswith("position")]
        if j == 0 or not pos or not len(data):  # the root's are its position; 0 frames: OFFSET
            continue
        v = np.stack([data[:, cols[j] + k] for k, _ in pos], axis=1)
        mid = np.median(v, axis=0)
        if float(np.max(np.abs(v - mid))) <= tol:
            for (_, c), m in zip(pos, mid):
                off[j, "XYZ".index(c[0])] = float(m)
        else:
            moving.append((j, pos, v))
    for j, pos, v in moving:
        chain = _ancestors(parents, parents[j])
        if (len(moving) > 1 or sorted(chain) != list(range(len(chain)))
                or not all(static[a] and kids[a] == 1 for a in chain)):
            k = int(np.argmax(np.ptp(v, axis=0)))
            raise FormatError(
                f"{path}: joint {names[j]!r} translates during the take (its {pos[k][1]} "
                f"varies over {float(np.ptp(v[:, k])):.4g} file units) below joints that move "
                "or carry other limbs; this reader keeps bone lengths fixed: remove that "
                "joint's position channels, or the joint, and read again")
        return off, j
    return off, None


def _drop_still_roots(j: int, channels: list, data: np.ndarray, off: np.ndarray,
                      root: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                np.ndarray]:
    """Joint ``j``, which translates below roots that stand still, as the new root.

    Bandai Namco writes a ground ``joint_Root`` that never moves and a ``Hips``
    that does: the still joints above ``j`` are dropped and their constant
    transform folded into ``j``'s motion, so every remaining joint is exactly
    where the file puts it.  Returns ``j``'s world position per frame
    ``(F, 3)`` and world rotation ``(F, 3, 3)`` (file units and axes), and its
    new offset.
    """
    G = R[0, 0] if len(R) else np.eye(3)
    P = root[0] if len(root) else off[0]
    for a in range(1, j):  # the still chain below the root, in order
        P = P + G @ off[a]
        G = G @ R[0, a]
    local = np.tile(off[j], (len(data), 1))
    col = sum(len(c) for c in channels[:j])
    for k, c in enumerate(channels[j]):
        if c.endswith("position"):
            local[:, "XYZ".index(c[0])] = data[:, col + k]
    world = P + local @ G.T
    return world, G @ R[:, j], world[0] if len(world) else P + G @ off[j]


CALIBRATION_JUMP_DEG = 30.0
"""A first frame whose pose jumps more than this to the next may be a calibration pose."""


def calibration_jump(rotations: np.ndarray) -> tuple[float, float]:
    """Largest joint turn from frame 0 to 1, and the median of that over later steps (degrees).

    Parameters
    ----------
    rotations : (F, J, 3) float
        Rotation vectors.

    Returns
    -------
    (float, float)
        ``(0, 0)`` for a take of fewer than 4 frames.
    """
    r = np.asarray(rotations, dtype=np.float64)
    if len(r) < 4:
        return 0.0, 0.0
    a = Rotation.from_rotvec(r[:-1].reshape(-1, 3))
    b = Rotation.from_rotvec(r[1:].reshape(-1, 3))
    step = np.degrees((a.inv() * b).magnitude()).reshape(len(r) - 1, -1).max(axis=1)
    return float(step[0]), float(np.median(step[1:]))


def read_bvh(path: str | os.PathLike, scale: float | str | None = None, up: str | None = None,
             drop_tpose: bool | None = False, floor: str | None = None) -> BVHMotion:
    """Read a BVH file.

    Parameters
    ----------
    path : path
    scale : float, unit name or None, default: None
        Metres per file unit (a number, or one of ``m, cm, mm, inch, cmu``);
        ``None`` infers it from the legs (see module doc) and says so with an
        :class:`~mhvlib.errors.MHVWarning`.
    up : {"y", "z"} or None, default: None
        The file's up axis; ``None`` infers it from the rest pose (the feet
        to the head) and says so.  The result is always z up.
    drop_tpose : bool or None, default: False
        Drop frame 0 (a T-pose calibration frame in CMU and many exporters'
        files).  ``None`` drops it when it is one (:func:`calibration_jump`:
        some joint turns over 30° to frame 1, over ten times the take's median
        step) and says so in ``assumed``.
    floor : {None, "file", "lowest"}, default: None
        ``None`` puts the take's lowest joint (its median over frames) on
        ``z = 0`` when the skeleton has feet (a foot or ankle joint) and it is
        more than :data:`FLOOR_BELOW_M` below or :data:`FLOOR_ABOVE_M` above
        it, and says so; ``"lowest"`` always does; ``"file"``
        keeps the file's heights.

    Raises
    ------
    FormatError
        Missing file, malformed hierarchy or motion (naming the line), a
        joint whose position channels vary.
    """
    path = Path(path)
    if floor not in (None, "file", "lowest"):
        raise ParameterError(f"floor must be None (infer), 'file' or 'lowest', got {floor!r}")
    if up not in (None, "y", "z"):
        raise ParameterError(f"up must be 'y', 'z' or None (infer), got {up!r}")
    tk = _Tokens(_read_text(path), path)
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
    if n != int(n) or n < 0:
        raise tk.error(f"the frame count must be a whole number, got {n:g}")
    tk.expect("Frame")
    tk.expect("Time:")
    dt = tk.number("the frame time")
    if not dt > 0:
        raise tk.error(f"the frame time must be positive, got {dt:g}")
    if len(set(names)) != len(names):
        dup = sorted({x for x in names if names.count(x) > 1})
        raise FormatError(f"{path}: joint names repeat: {dup}")
    assumed: dict[str, str] = {}
    data = _frames(tk, path, int(n), sum(len(c) for c in channels), assumed)
    F, J = len(data), len(names)
    root = np.tile(np.asarray(offsets, float)[0], (F, 1))  # without position channels: OFFSET
    R = np.tile(np.eye(3), (F, J, 1, 1))
    col = 0
    for j, chans in enumerate(channels):
        rot_axes = "".join(c[0] for c in chans if c.endswith("rotation"))
        rot_cols = [col + k for k, c in enumerate(chans) if c.endswith("rotation")]
        if j == 0:
            for k, c in enumerate(chans):
                if c.endswith("position"):
                    root[:, "XYZ".index(c[0])] = data[:, col + k]
        if rot_axes and F:
            R[:, j] = Rotation.from_euler(rot_axes.upper(), data[:, rot_cols],
                                          degrees=True).as_matrix()
        col += len(chans)
    off_file, mover = _local_translations(path, names, parents, channels, data,
                                          np.asarray(offsets, float))
    if mover is not None:
        dropped = names[:mover]
        root, R_new, off_new = _drop_still_roots(mover, channels, data, off_file, root, R)
        names, channels = names[mover:], channels[mover:]
        parents = [p - mover for p in parents[mover:]]
        off_file = off_file[mover:].copy()
        off_file[0] = off_new
        R = R[:, mover:].copy()
        R[:, 0] = R_new
        J = len(names)
        assumed["root"] = (f"{', '.join(dropped)} stand(s) still and only carry {names[0]!r}, "
                           f"which moves: {names[0]!r} is the root")
    if up is None:
        up, assumed["up"] = _infer_up(names, parents, off_file, root, R)
    if isinstance(scale, str):
        if scale not in UNITS:
            raise ParameterError(f"unknown unit {scale!r}; one of {sorted(UNITS)} or a number")
        s = UNITS[scale]
    elif scale is None:
        s, assumed["scale"] = _infer_scale(names, parents, off_file, "yz".index(up) + 1)
    else:
        s = float(scale)
        if not (math.isfinite(s) and s > 0):
            raise ParameterError(f"scale must be a positive number of metres, got {scale!r}")
    off = off_file * s
    root = root * s
    if up == "y":  # conjugate every frame by C: world z up, and each local frame too
        C = _Y_TO_Z
        R = C @ R @ C.T
        off = off @ C.T
        root = root @ C.T
    rot = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_rotvec().reshape(F, J, 3) if F else \
        np.zeros((0, J, 3))
    if drop_tpose is None:
        jump, median = calibration_jump(rot)
        drop_tpose = jump > CALIBRATION_JUMP_DEG and jump > 10 * median
        if drop_tpose:
            assumed["first frame"] = (f"a calibration pose, dropped (a joint turns {jump:.0f}° "
                                      f"to frame 1, the take's median step is {median:.1f}°)")
    if drop_tpose:
        if F < 2:
            raise FormatError(f"{path}: {F} frame(s) only; there is no T-pose to drop")
        root, rot = root[1:], rot[1:]
    try:
        sk = Skeleton(tuple(names), np.array(parents), off)
    except MHVError as exc:
        raise FormatError(f"{path}: {exc}") from None
    root = root - off[0]
    person = bool(_named(names, ("foot", "ankle")))  # no feet: no floor to stand on
    if (floor == "lowest" or (floor is None and person)) and len(root):
        # the median over frames of the lowest joint: a calibration frame does not move it
        low = float(np.median(sk.joint_positions(root, rot)[..., 2].min(axis=1)))
        if floor == "lowest" or low < -FLOOR_BELOW_M or low > FLOOR_ABOVE_M:
            root = root - np.array([0.0, 0.0, low])
            if floor is None:
                where = "below" if low < 0 else "above"
                assumed["floor"] = (f"the take's lowest joint is {abs(low):.2f} m {where} z = 0 "
                                    "in the file (median over frames): moved onto the floor")
    if assumed:
        said = "; ".join(f"{k}: {v}" for k, v in assumed.items())
        warnings.warn(f"{path.name}: {said}. Pass scale=, up= (and drop_tpose=, floor=) to "
                      "read_bvh to state the unit, the up axis (the calibration frame, the "
                      "floor)", MHVWarning, stacklevel=2)
    return BVHMotion(sk, root, rot, 1.0 / dt, s, tuple(channels), up, assumed)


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
    r = np.array(rotations, dtype=np.float64)  # a copy: scipy's Rotation refuses read-only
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
