"""A humanoid skeleton whose segment lengths follow anthropometric proportions.

Proportions are the segment lengths and landmark heights as fractions of
stature ``H`` of Drillis & Contini (1966), as tabulated in D. A. Winter,
*Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley 2009,
figure 4.1: shoulder height 0.818 H, chest 0.720 H, hip (greater trochanter)
0.530 H, knee 0.285 H, ankle 0.039 H, chin 0.870 H, shoulder width 0.259 H,
hip width 0.191 H, upper arm 0.186 H, forearm 0.146 H, hand 0.108 H,
foot length 0.152 H.  Axes: x forward, y to the performer's left, z up;
metres.  The rest pose (all rotations zero) stands with the feet on the
floor ``z = 0`` and the arms hanging, abducted by :data:`ARM_ABDUCTION`.
"""

from __future__ import annotations

import numpy as np

from mhvlib.skeleton import Skeleton

__all__ = ["ARM_ABDUCTION", "JOINTS", "WINTER", "humanoid_skeleton", "rest_joint_positions"]

WINTER = {
    "top": 1.000, "chin": 0.870, "shoulder_height": 0.818, "chest_height": 0.720,
    "hip_height": 0.530, "knee_height": 0.285, "ankle_height": 0.039,
    "shoulder_width": 0.259, "hip_width": 0.191,
    "upper_arm": 0.186, "forearm": 0.146, "hand": 0.108, "foot_length": 0.152,
}
"""Fractions of stature (Winter 2009, fig. 4.1, after Drillis & Contini 1966)."""

ARM_ABDUCTION = np.deg2rad(12.0)
"""Rest-pose arm abduction, so that hanging arms stay clear of the torso."""

HIP_JOINT_SPACING = 0.104
"""Distance between the hip joint centres as a fraction of stature (about 0.55 of
the hip width, a common estimate of the inter-ASIS proportion)."""

# name, parent
JOINTS: tuple[tuple[str, str | None], ...] = (
    ("pelvis", None), ("spine", "pelvis"), ("chest", "spine"), ("neck", "chest"),
    ("head", "neck"), ("head_top", "head"),
    ("r_shoulder", "chest"), ("r_elbow", "r_shoulder"), ("r_wrist", "r_elbow"),
    ("r_hand_end", "r_wrist"),
    ("l_shoulder", "chest"), ("l_elbow", "l_shoulder"), ("l_wrist", "l_elbow"),
    ("l_hand_end", "l_wrist"),
    ("r_hip", "pelvis"), ("r_knee", "r_hip"), ("r_ankle", "r_knee"), ("r_toe", "r_ankle"),
    ("l_hip", "pelvis"), ("l_knee", "l_hip"), ("l_ankle", "l_knee"), ("l_toe", "l_ankle"),
)

_DEG = np.pi / 180.0
# rotation-vector component limits (x, y, z), degrees; y is the flexion axis.
_LIMITS = {
    "pelvis": ((-180, -180, -180), (180, 180, 180)),
    "spine": ((-30, -30, -30), (30, 30, 30)),
    "chest": ((-30, -30, -30), (30, 30, 30)),
    "neck": ((-40, -40, -60), (40, 40, 60)),
    "head": ((-40, -40, -60), (40, 40, 60)),
    "shoulder": ((-90, -178, -90), (90, 60, 90)),
    "elbow": ((-5, -150, -5), (5, 0, 5)),
    "wrist": ((-40, -70, -100), (40, 70, 100)),
    "hip": ((-45, -120, -45), (45, 30, 45)),
    "knee": ((-3, 0, -3), (3, 150, 3)),
    "ankle": ((-20, -40, -20), (20, 40, 20)),
}


def rest_joint_positions(height: float) -> dict[str, np.ndarray]:
    """World positions of every joint in the rest pose of a performer of stature ``height``."""
    H = float(height)
    w = {k: v * H for k, v in WINTER.items()}
    p: dict[str, np.ndarray] = {}
    p["pelvis"] = np.array([0.0, 0.0, w["hip_height"]])
    p["spine"] = np.array([0.0, 0.0, 0.63 * H])
    p["chest"] = np.array([0.0, 0.0, w["chest_height"]])
    p["neck"] = np.array([0.0, 0.0, w["shoulder_height"]])
    p["head"] = np.array([0.0, 0.0, w["chin"]])
    p["head_top"] = np.array([0.0, 0.0, w["top"]])
    down = np.array([0.0, np.sin(ARM_ABDUCTION), -np.cos(ARM_ABDUCTION)])
    for side, s in (("r", -1.0), ("l", 1.0)):
        d = down * np.array([1.0, s, 1.0])
        sh = np.array([0.0, s * w["shoulder_width"] / 2, w["shoulder_height"]])
        p[f"{side}_shoulder"] = sh
        p[f"{side}_elbow"] = sh + d * w["upper_arm"]
        p[f"{side}_wrist"] = p[f"{side}_elbow"] + d * w["forearm"]
        p[f"{side}_hand_end"] = p[f"{side}_wrist"] + d * w["hand"]
        y = s * HIP_JOINT_SPACING * H / 2
        p[f"{side}_hip"] = np.array([0.0, y, w["hip_height"]])
        p[f"{side}_knee"] = np.array([0.0, y, w["knee_height"]])
        p[f"{side}_ankle"] = np.array([0.0, y, w["ankle_height"]])
        p[f"{side}_toe"] = np.array([0.75 * w["foot_length"], y, 0.02 * H])
    return p


def humanoid_skeleton(height: float) -> Skeleton:
    """A 22-joint humanoid of the given stature, in the rest pose described above.

    Parameters
    ----------
    height : float
        Stature in metres (floor to top of the head), in ``(0.3, 3.0)``.

    Returns
    -------
    Skeleton
        Joints :data:`JOINTS`; limits on rotation-vector components of a
        typical adult's range of motion (end sites are fixed).

    Examples
    --------
    >>> sk = humanoid_skeleton(1.80)
    >>> round(float(sk.joint_positions(np.zeros(3), np.zeros((22, 3)))[5, 2]), 3)
    1.8
    """
    from mhvlib.errors import ParameterError

    if not 0.3 < float(height) < 3.0:
        raise ParameterError(f"height must be in metres within (0.3, 3.0), got {height!r}")
    pos = rest_joint_positions(height)
    names = [n for n, _ in JOINTS]
    parents = [-1 if p is None else names.index(p) for _, p in JOINTS]
    offsets = np.array([pos[n] - (pos[p] if p is not None else 0.0) for n, p in JOINTS])
    lower = np.zeros((len(names), 3))
    upper = np.zeros((len(names), 3))
    for j, n in enumerate(names):
        key = n.split("_", 1)[1] if n[:2] in ("r_", "l_") else n
        if key in _LIMITS:
            lo, hi = _LIMITS[key]
            lower[j], upper[j] = np.array(lo) * _DEG, np.array(hi) * _DEG
    return Skeleton(tuple(names), np.array(parents), offsets, lower, upper)
