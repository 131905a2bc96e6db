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

from mhvlib.interest import find_hand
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


FILES = sorted(DATA.glob("*.bvh")) + sorted(CMU.glob("*.bvh"))

# What each file is, as measured by hand on it (tests/data/bvh/README.md says where each
# comes from): the exporter, its up axis and unit, and its right forearm and hand joints.
FACTS = {
    "assimp_01_01": ("CMU conversion (cgspeed), assimp's copy", "y", 0.056444,
                     "RightForeArm", "RightHand"),
    "axisneuron_goldnotch": ("Axis Neuron (CRLF, a blank line after MOTION)", "y", 0.01,
                             "RightForeArm", "RightHand"),
    "makehuman_cs_10_01": ("3ds Max Character Studio (CS_BVH, root OFFSET, e-014)", "y",
                           0.0254, "RightElbow", "RightWrist"),
    "makehuman_daz_02_02": ("Daz / Poser (rShldr, rForeArm, rHand, fingers)", "y", 0.01,
                            "rForeArm", "rHand"),
    "makehuman_daz_03_03": ("Daz / Poser, tab-separated frames, E-015", "y", 0.01,
                            "rForeArm", "rHand"),
    "assimp_01_03": ("CMU conversion (cgspeed); a root turning through 180 degrees", "y",
                     0.056444, "RightForeArm", "RightHand"),
    "makehuman_cs_debug": ("3ds Max Character Studio; the hips at the origin", "y", 0.0254,
                           "RightElbow", "RightWrist"),
    "makehuman_dance1": ("MakeHuman rig (ZYX), decimetres, z up", "z", 0.1, "LoArm_R", "Hand_R"),
    "makehuman_zombiewalk1": ("MakeHuman rig, decimetres, z up, on the floor", "z", 0.1,
                              "LoArm_R", "Hand_R"),
    "mixamo_bvhpython_freebvh": ("Mixamo (mixamorig: namespace, HeadTop_End)", "y", 0.01,
                                 "mixamorig:RightForeArm", "mixamorig:RightHand"),
    "pybvh_example": ("z up, inches, ZYX", "z", 0.0254, "RightForeArm", "RightHand"),
    "pybvh_test1": ("y up, inches, the hips at the origin", "y", 0.0254,
                    "RightForeArm", "RightHand"),
    "pybvh_test2": ("Chest2..Chest4, cm, 1-space indentation", "y", 0.01,
                    "RightElbow", "RightWrist"),
    "assimp_boxing_toes": ("Character Studio-style (Ab, LeftWrist)", "y", 0.01,
                           "RightElbow", "RightWrist"),
    "biovision_example1": ("Biovision Example1 (MakeHuman's copy)", "y", 0.0254,
                           "RightLowArm", "RightHand"),
    "bvhio_example": ("Biovision names", "y", 0.0254, "RightLowArm", "RightHand"),
    "bvhpython_mocapbank": ("mocapbank", "y", 0.01, "RightElbow", "RightWrist"),
    "makehuman_cmu_12_03": ("CMU conversion, MakeHuman's copy", "y", 0.056444,
                            "RightForeArm", "RightHand"),
    "makehuman_walk1": ("MakeHuman rig, decimetres, z up", "z", 0.1, "LoArm_R", "Hand_R"),
    "pybvh_standard_skeleton": ("z-up rest skeleton, inches", "z", 0.0254,
                                "RightForeArm", "RightHand"),
    "pybvh_test4": ("z-up, inches, a rotation order per joint", "z", 0.0254,
                    "RightForeArm", "RightHand"),
    "threejs_pirouette": ("Poser (rforearm, rhand), root rotation only", "y", 0.01,
                          "rforearm", "rhand"),
    "18_01": ("CMU (cgspeed)", "y", 0.056444, "RightForeArm", "RightHand"),
    "19_01": ("CMU (cgspeed)", "y", 0.056444, "RightForeArm", "RightHand"),
    "20_11": ("CMU (cgspeed)", "y", 0.056444, "RightForeArm", "RightHand"),
    "21_11": ("CMU (cgspeed)", "y", 0.056444, "RightForeArm", "RightHand"),
    "22_09": ("CMU (cgspeed)", "y", 0.056444, "RightForeArm", "RightHand"),
    "23_09": ("CMU (cgspeed)", "y", 0.056444, "RightForeArm", "RightHand"),
}
NOT_PEOPLE = {"pybvh_full_precision_frame_time", "pybvh_rotation_first_root"}  # writer fixtures


def test_every_corpus_file_has_its_facts():
    assert {p.stem for p in FILES} == set(FACTS) | NOT_PEOPLE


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
    low = np.median(world[..., 2].min(axis=1))
    if "floor" in m.assumed:  # stood on z = 0, and only when the file was off it
        assert low < -0.05 or low > 0.20
        world[..., 2] -= low
    else:
        assert path.stem in NOT_PEOPLE or -0.05 <= low <= 0.20
    np.testing.assert_allclose(ours, world, atol=1e-9)
    if path.stem in NOT_PEOPLE:
        return
    _, up, unit, fore, hand = FACTS[path.stem]
    assert (m.up, m.scale) == (up, unit)
    top = ours[..., 2].max(axis=1)
    assert 1.1 < np.median(top) < 2.1  # an adult standing on the floor (23_09 sits: 1.2 m)
    interest = find_hand(m.skeleton)
    assert interest.bones[:2] == (fore, hand) and interest.palm_bone == hand


def test_frame_rates_and_root_channel_orders_of_real_files():
    m = read_bvh(DATA / "pybvh_full_precision_frame_time.bvh", scale=1.0, up="y")
    assert m.fps == pytest.approx(1 / 0.0417083750417, rel=1e-12)  # 23.976 fps
    r = read_bvh(DATA / "pybvh_rotation_first_root.bvh", scale=1.0, up="y")
    # root channels: Zrotation Xrotation Yrotation Xposition Yposition Zposition
    np.testing.assert_allclose(r.joint_positions()[0, 0], [10.0, 20.0, 50.0])  # z up
