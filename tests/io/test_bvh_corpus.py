"""Real BVH files (tests/data/bvh and data/cmu) against an independent forward kinematics.

The reference below shares no code with mhvlib: its own tokenizer, its own
elementary rotation matrices composed in each joint's channel order, world
positions in the file's own units and axes.  mhvlib's result must equal it
once scaled to metres and turned to z up, and stand upright on the floor.
"""

import re
from pathlib import Path

import numpy as np
import pytest

from mhvlib.io import read_bvh

DATA = Path(__file__).resolve().parents[1] / "data" / "bvh"
CMU = Path(__file__).resolve().parents[2] / "data" / "cmu"


def _rot(axis: str, deg: float) -> np.ndarray:
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return {"X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def reference_fk(path: Path) -> tuple[list[str], np.ndarray]:
    """Joint (and end-site) world positions per frame, file units and axes: ``(F, J, 3)``."""
    words = re.findall(r"[{}]|[^\s{}]+", path.read_text(encoding="utf-8-sig"))
    i = 0
    joints = []  # (name, parent, offset, channels)

    def block(name: str, parent: int) -> None:
        nonlocal i
        assert words[i] == "{"
        i += 1
        assert words[i].upper() == "OFFSET"
        off = np.array([float(w) for w in words[i + 1:i + 4]])
        i += 4
        chans: list[str] = []
        if words[i].upper() == "CHANNELS":
            n = int(words[i + 1])
            chans = words[i + 2:i + 2 + n]
            i += 2 + n
        me = len(joints)
        joints.append((name, parent, off, chans))
        while words[i] != "}":
            if words[i].upper() == "JOINT":
                i += 2
                block(words[i - 1], me)
            else:  # End Site
                i += 2
                assert words[i] == "{" and words[i + 1].upper() == "OFFSET"
                joints.append((f"{name}_end", me, np.array([float(w) for w in
                                                            words[i + 2:i + 5]]), []))
                i += 6
        i += 1

    assert words[0] == "HIERARCHY" and words[1] == "ROOT"
    i = 3
    block(words[2], -1)
    assert words[i] == "MOTION"
    n_frames = int(words[i + 2])
    values = np.array([float(w) for w in words[i + 6:]]).reshape(n_frames, -1)
    out = np.zeros((n_frames, len(joints), 3))
    for f in range(n_frames):
        col = 0
        G, P = [], []
        for _name, parent, off, chans in joints:
            R = np.eye(3)
            pos = off.copy()
            for c in chans:
                v = values[f, col]
                col += 1
                if c.endswith("rotation"):
                    R = R @ _rot(c[0].upper(), v)
                else:
                    pos["XYZ".index(c[0].upper())] = v  # a position channel replaces the offset
            if parent < 0:
                G.append(R)
                P.append(pos)
            else:
                G.append(G[parent] @ R)
                P.append(P[parent] + G[parent] @ pos)
        out[f] = P
    return [j[0] for j in joints], out


FILES = sorted(DATA.glob("*.bvh")) + [CMU / "18_01.bvh", CMU / "20_11.bvh"]
UP = {"pybvh_standard_skeleton": "z"}
UNIT = {"pybvh_standard_skeleton": 0.0254, "bvhio_example": 0.0254, "18_01": 0.056444,
        "20_11": 0.056444}


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_real_files_read_as_an_independent_reader_reads_them(path):
    with pytest.warns(Warning):  # unit and up axis are inferred, and said
        m = read_bvh(path)
    names, ref = reference_fk(path)
    drop = len(names) - len(m.names)  # still roots above a moving one are dropped (Bandai)
    assert list(m.names) == names[drop:] and (drop == 0 or "root" in m.assumed)
    ours = m.joint_positions()
    world = ref[:, drop:] * m.scale
    if m.up == "y":
        world = np.stack([world[..., 0], -world[..., 2], world[..., 1]], axis=-1)
    np.testing.assert_allclose(ours, world, atol=1e-9)
    assert m.up == UP.get(path.stem, "y")
    if path.stem in UNIT:
        assert m.scale == UNIT[path.stem]
    names = names[drop:]
    if "head" in " ".join(names).lower() and any("foot" in n.lower() for n in names):
        head = max(j for j, n in enumerate(names) if n.lower().startswith("head"))
        foot = [j for j, n in enumerate(names) if "foot" in n.lower()]
        assert np.all(ours[:, head, 2] > ours[:, foot, 2].max(axis=1) + 0.5)  # upright


def test_frame_rates_and_root_channel_orders_of_real_files():
    m = read_bvh(DATA / "pybvh_full_precision_frame_time.bvh", scale=1.0, up="y")
    assert m.fps == pytest.approx(1 / 0.0417083750417, rel=1e-12)  # 23.976 fps
    r = read_bvh(DATA / "pybvh_rotation_first_root.bvh", scale=1.0, up="y")
    # root channels: Zrotation Xrotation Yrotation Xposition Yposition Zposition
    np.testing.assert_allclose(r.joint_positions()[0, 0], [10.0, 20.0, 50.0])  # z up
