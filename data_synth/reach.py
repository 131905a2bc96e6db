"""How far a second hand's edit carries: the two-handed handshake over captured left arms.

``python -m data_synth.reach [--resolution 100] [--arm-alone] [--json FILE]`` edits
:func:`data_synth.groups.two_handed_handshake` once per captured left-arm key pose of a grid
(:data:`LEFT_ARMS`: shoulder flexion 30-60°, elbow 40-80°, adduction 50 or 65°, twist 90°)
and prints, per pose, how far the posture edit had to bring the covering hand, how much the
torso leaned for it, both contacts' surface gap and penetration on the final videos, and
both verdicts (docs/method.md §5.7); ``--arm-alone`` edits the covering arm without the torso
(``PostureWeights(timed_torso=False)``), to compare.  The arm is the performer's: a user's own
take has some arm, not the one the shipped scene was tuned on, so this says how often the edit
is good for an arm it was not made for.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from data_synth.groups import two_handed_handshake
from mhvlib.editing.group import group_report, group_verdicts
from mhvlib.editing.result import physical_params

__all__ = ["LEFT_ARMS", "reach_row", "reach_sweep"]

LEFT_ARMS = tuple((float(f), float(e), float(a), 90.0)
                  for f, e, a in itertools.product((30, 40, 50, 60), (40, 60, 80), (50, 65)))
"""The captured left-arm key poses swept, (flexion, elbow, adduction, twist) degrees."""


def reach_row(left_arm: Sequence[float], resolution: float = 100.0, seed: int = 0,
              torso: bool = True) -> dict:
    """One captured left arm's edit, measured: ``left_arm``, ``posture_gap_mm`` (the cover's
    end gap before and after posture editing), ``torso_deg`` (the largest torso joint
    change), ``surface_gap_mm`` and ``penetration_mm`` per contact, ``verdicts`` (True per
    contact when every check passes) and ``failed`` (the failed checks' names and values).
    ``torso=False``: the covering arm alone moves (``PostureWeights(timed_torso=False)``)."""
    p = physical_params()
    if not torso:
        p = replace(p, posture=replace(p.posture, timed_torso=False))
    result = two_handed_handshake(seed=seed, resolution=resolution,
                                  left_arm=tuple(left_arm)).edit(p)
    report = group_report(result)
    verdicts = group_verdicts(result, report)
    posture = result.steps[1].segment_edits[0].posture
    torso = posture.sub_deltas[0][1]
    return {"left_arm": [float(x) for x in left_arm],
            "posture_gap_mm": [round(posture.gap_end_before * 1e3, 1),
                               round(posture.gap_end * 1e3, 1)],
            "torso_deg": round(float(np.degrees(np.linalg.norm(torso, axis=1).max())), 1),
            "surface_gap_mm": [c["max_surface_gap_mm"] for c in report["contacts"]],
            "penetration_mm": [c["max_penetration_mm"] for c in report["contacts"]],
            "verdicts": [v.passed for v in verdicts],
            "failed": [[f"{c.name} {float(c.value):.3g}" for c in v.failed] for v in verdicts]}


def reach_sweep(arms: Sequence[Sequence[float]] = LEFT_ARMS, resolution: float = 100.0,
                seed: int = 0, progress: Callable[[dict], None] | None = None,
                torso: bool = True) -> list[dict]:
    """:func:`reach_row` of every arm in ``arms`` (``progress`` is called with each row)."""
    rows = []
    for arm in arms:
        rows.append(reach_row(arm, resolution, seed, torso))
        if progress is not None:
            progress(rows[-1])
    return rows


def _line(row: dict) -> str:
    arm = ",".join(f"{x:g}" for x in row["left_arm"])
    gaps = " / ".join(f"{g:.2f}" for g in row["surface_gap_mm"])
    good = " / ".join("good" if v else "NOT GOOD" for v in row["verdicts"])
    why = "; ".join(", ".join(f) for f in row["failed"] if f)
    return (f"{arm:>14}  {row['posture_gap_mm'][0]:6.1f} -> {row['posture_gap_mm'][1]:5.1f} mm"
            f"  torso {row['torso_deg']:5.1f} deg  surface gap {gaps} mm"
            f"  pen {max(row['penetration_mm']):.2f} mm  {good}  {why}")


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m data_synth.reach", description=__doc__)
    ap.add_argument("--resolution", type=float, default=100.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None, help="write the rows to this file")
    ap.add_argument("--arm-alone", action="store_true",
                    help="the covering arm alone moves, the torso stays (timed_torso=False)")
    args = ap.parse_args(argv)
    print(f"{'left arm':>14}  cover's end gap (posture)  ...", flush=True)
    rows = reach_sweep(resolution=args.resolution, seed=args.seed,
                       progress=lambda r: print(_line(r), flush=True),
                       torso=not args.arm_alone)
    good = sum(all(r["verdicts"]) for r in rows)
    touch = sum(max(r["surface_gap_mm"]) <= 5.0 for r in rows)
    print(f"both verdicts good: {good} of {len(rows)}; both contacts within 5 mm: {touch} of "
          f"{len(rows)}; worst surface gap {max(max(r['surface_gap_mm']) for r in rows):.2f} mm")
    if args.json:
        from mhvlib.io import write_text_atomic

        write_text_atomic(args.json, json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
