"""Joints found by name, across the naming conventions of common rigs and exporters.

A joint name is normalised — namespace dropped (``mixamorig:RightHand`` →
``RightHand``), lower case, separators removed (``Bip01 R Hand`` →
``bip01rhand``), a rig prefix of letters and digits dropped (``bip01``,
``bip001``, ``character1``) — and then matches a *role* (``"hand"``,
``"forearm"`` …) on a *side* when it is exactly a side word and one of the
role's words, in either order: ``right`` / ``r`` before (``RightHand``,
``rHand``, ``r_wrist``, ``rradius``) or after (``HandRight``, ``Hand_R``,
``lowerarm_r``).  Exact matching is what keeps fingers (``RightHandIndex1``)
and twist helpers out.

Conventions recognised (see ``tests/test_naming.py``): CMU, Mixamo, this
project's, LAFAN1 / Ubisoft, Bandai Namco, Axis Neuron, 3ds Max Biped
(``Bip01 R Hand``, ``Bip001_R_Hand``), Kinect (``HandRight``), Daz
(``rForearmBend``, ``rHand``), Poser (``rForeArm``), MakeHuman (``LoArm_R``), OptiTrack / Motive
(``RFArm``, ``RHand``), Biovision (``RightLowArm``), ASF/AMC (``rradius``,
``rwrist``, ``rhand``), SMPL (``right_wrist``), mocapbank (``RightElbow``),
Unreal (``lowerarm_r``).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from mhvlib.errors import ParameterError

__all__ = ["ROLES", "SIDES", "find_joint", "joint_role", "normalise"]

ROLES: dict[str, tuple[str, ...]] = {
    "forearm": ("forearm", "forearmbend", "lowerarm", "lowarm", "loarm", "farm", "radius",
                "elbow"),
    "hand": ("wrist", "hand"),
    "upperarm": ("upperarm", "uparm", "uarm", "arm", "humerus", "shoulder"),
    "shoulder": ("shoulder", "collar", "clavicle", "clav"),
    "foot": ("foot", "ankle"),
}
"""Per role, the words a joint's normalised name may hold (besides its side)."""

SIDES = {"right": ("right", "r"), "left": ("left", "l")}

_PREFIX = re.compile(r"^[a-z]+\d+")  # bip01, bip001, character1 ...


def normalise(name: str) -> str:
    """``"mixamorig:Right_Hand"`` → ``"righthand"``; ``"Bip01 R Hand"`` → ``"bip01rhand"``."""
    n = re.split(r"[:|]", name)[-1].lower()
    return re.sub(r"[^a-z0-9]", "", n)


def joint_role(name: str, role: str, side: str) -> bool:
    """Whether a joint name is ``role`` (a key of :data:`ROLES`) on ``side``."""
    if role not in ROLES:
        raise ParameterError(f"unknown role {role!r}; one of {sorted(ROLES)}")
    if side not in SIDES:
        raise ParameterError(f"side must be 'right' or 'left', got {side!r}")
    n = normalise(name)
    candidates = {n, _PREFIX.sub("", n)}
    for word in ROLES[role]:
        for s in SIDES[side]:
            if {s + word, word + s} & candidates:
                return True
    return False


def find_joint(names: Sequence[str], role: str, side: str,
               among: Sequence[int] | None = None) -> int | None:
    """The first joint (in ``among`` order, default file order) that is ``role`` on ``side``."""
    order = range(len(names)) if among is None else among
    for j in order:
        if joint_role(names[j], role, side):
            return int(j)
    return None
