"""Whether an edit is good: a pass or fail per check, with thresholds a user can change.

An edit can bring the contact points together and still be a bad result:
bodies passing through each other, an arm bent far from how it was captured,
a surface stretched past the distortion threshold, the touch on the wrong
frame, feet that skate more than the capture's, a jerk where segments meet,
or a command sequence that asks two hands to touch at a frame where the
previous segment left them apart.  :func:`verdict` measures each and
says which fail; the CLI prints it (``--strict`` exits non-zero on a fail),
``report.json`` stores it and the editor widget colours it.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np

from mhvlib.contact import Command, parse_commands
from mhvlib.editing.result import EditResult
from mhvlib.errors import ParameterError
from mhvlib.metrics import joint_change_deg, motion_report, pair_metrics

__all__ = ["Check", "Thresholds", "Verdict", "boundary_warnings", "contact_timing", "verdict"]


@dataclass(frozen=True)
class Thresholds:
    """What a good edit keeps under (defaults: what the paper's figures show, in numbers).

    Attributes
    ----------
    contact_gap_mm : float, default: 5
        Between the contact points, on every contact frame.
    surface_gap_mm : float, default: 5
        Between the two interest volumes' surfaces (vertex to triangle).
    penetration_mm : float, default: 5
        Deepest vertex of either whole body inside the other.
    joint_change_deg : float, default: 25
        Largest joint rotation away from the original at the same disc position.
    frames_over_distortion : int, default: 0
        Output frames whose surface is over the distortion threshold.
    timing_frames : int, default: 1
        How far the closest approach of an instantaneous contact may be from its frame.
    foot_skate_extra : float, default: 0
        How much the edit's foot-skate ratio may exceed the input's own.
    below_floor_mm : float, default: 10
        How far a foot of the edit may go under the input's floor (its lowest foot).
    boundary_jerk_ratio : float, default: 1
        The interest point's largest acceleration change at a segment boundary
        over the largest inside the segments; or the input's own ratio at its segment
        boundaries where that is larger (a capture that stops hard where a hand lands:
        the edit keeps what the performer did, it does not add it).
    """

    contact_gap_mm: float = 5.0
    surface_gap_mm: float = 5.0
    penetration_mm: float = 5.0
    joint_change_deg: float = 25.0
    frames_over_distortion: int = 0
    timing_frames: int = 1
    foot_skate_extra: float = 0.0
    below_floor_mm: float = 10.0
    boundary_jerk_ratio: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v >= 0):
                raise ParameterError(f"threshold {f.name} must be a number >= 0, got {v!r}")


@dataclass(frozen=True)
class Check:
    """One measure of an edit against its threshold."""

    name: str
    value: float
    threshold: float
    unit: str
    passed: bool
    detail: str = ""

    def __str__(self) -> str:
        mark = "pass" if self.passed else "FAIL"
        text = f"{mark}  {self.name}: {self.value:.4g} {self.unit} (at most {self.threshold:g})"
        return text + (f" - {self.detail}" if self.detail else "")


@dataclass(frozen=True)
class Verdict:
    """Every check of an edit, and the warnings about its commands.

    Attributes
    ----------
    checks : tuple of Check
    warnings : tuple of str
        Command sequences that cannot be in contact where they ask to be.
    notes : tuple of str
        What a user should know that is not a failure (contact points that clearance
        moved apart while the surfaces touch).
    """

    checks: tuple[Check, ...]
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        """Every check passes and no warning stands."""
        return all(c.passed for c in self.checks) and not self.warnings

    @property
    def failed(self) -> tuple[Check, ...]:
        return tuple(c for c in self.checks if not c.passed)

    def as_dict(self) -> dict:
        return {"passed": self.passed,
                "checks": [{"name": c.name, "value": round(float(c.value), 4),
                            "threshold": c.threshold, "unit": c.unit, "passed": c.passed,
                            "detail": c.detail} for c in self.checks],
                "warnings": list(self.warnings), "notes": list(self.notes)}

    def __str__(self) -> str:
        head = "verdict: good" if self.passed else "verdict: NOT GOOD"
        return "\n".join([head, *(f"  {c}" for c in self.checks),
                          *(f"  WARNING  {w}" for w in self.warnings),
                          *(f"  note  {n}" for n in self.notes)])


def boundary_warnings(commands: Sequence[str | Command] | str) -> tuple[str, ...]:
    """Consecutive commands that ask for contact at a shared frame one of them leaves apart.

    Segment ``i`` and ``i + 1`` share a frame; if ``i + 1`` must touch at its
    start (``C0,0``, ``C+,−``, ``C−,·``) while ``i`` touches only at its own
    start (``C0,−``, ``C−,−``), the hands arrive at the shared frame apart and
    must jump into contact.

    Examples
    --------
    >>> boundary_warnings(["C0,-", "C0,0"])[0][:53]
    'segment 1 (C0,−) touches only at its start, so it end'
    >>> boundary_warnings(["C+,+", "C0,0", "C-,-"])
    ()
    """
    cmds = parse_commands(commands)
    out = []
    for i, (a, b) in enumerate(itertools.pairwise(cmds)):
        if b.uses_start and not a.uses_end:
            out.append(f"segment {i + 1} ({a}) touches only at its start, so it ends apart, "
                       f"but segment {i + 2} ({b}) must touch at the frame they share; "
                       f"choose a command for segment {i + 1} that touches at its end "
                       "(C+,+, C+,0, C0,0) or one for segment "
                       f"{i + 2} that does not touch at its start (C+,+, C+,0)")
    return tuple(out)


def contact_timing(result: EditResult) -> int:
    """Largest distance, in output frames, from an instantaneous contact's frame to the
    frame where its contact points come closest (0 for continuous contact)."""
    worst = 0
    gaps = np.linalg.norm(result.points[0] - result.points[1], axis=1)
    for seg, cmd in zip(result.segments, result.commands):
        if cmd.is_continuous:
            continue
        frames = np.arange(seg.start, seg.stop + 1)
        closest = int(frames[np.argmin(gaps[frames])])
        worst = max(worst, abs(closest - int(seg.start + cmd.touching_disc(seg.n_frames))))
    return worst


def verdict(result: EditResult, report: dict | None = None,
            thresholds: Thresholds | None = None, surfaces: bool = True) -> Verdict:
    """Check an edit against ``thresholds``.

    Parameters
    ----------
    result : EditResult
    report : dict, optional
        :func:`mhvlib.metrics.edit_report` of it, whose surface measures are reused.
    thresholds : Thresholds, optional
    surfaces : bool, default: True
        Measure the surface gap and the penetration (the slower checks) when
        ``report`` does not hold them; False leaves them out (an interactive view).
    """
    t = Thresholds() if thresholds is None else thresholds
    checks, notes = [], []
    gap = float(result.contact_gap.max()) * 1e3
    if result.contact.slides:  # the points slide along each other: the surfaces say contact
        notes.append(f"a sliding contact (docs/method.md §5.7): its contact points move along "
                     f"each other by design ({gap:.3g} mm apart at most); the surface gap says "
                     "whether the two touch")
    elif result.params.clearance_iter > 0 and gap > t.contact_gap_mm:
        # clearance moved overlapping hands apart: the surfaces, not the points, say contact
        notes.append(f"the contact points end {gap:.3g} mm apart: clearance moved hands that "
                     "overlapped apart until their surfaces touch (the surface gap says how "
                     "close they are); the hands' shapes do not fit at the chosen points")
    else:
        checks.append(Check("contact gap", gap, t.contact_gap_mm, "mm", gap <= t.contact_gap_mm,
                            "between the contact points, on the contact frames"))
    after = None if report is None else report.get("after")
    if after is None and surfaces:
        ea, eb = result.edited
        m = pair_metrics(list(ea.frames), list(eb.frames), result.points[0], result.points[1],
                         result.contact_frames, *result.interests, ea, eb)
        after = m.as_dict()
    if after is not None:
        sg = float(after["max_surface_gap_mm"])
        checks.append(Check("surface gap", sg, t.surface_gap_mm, "mm", sg <= t.surface_gap_mm,
                            "between the interest volumes' surfaces, on the contact frames"))
        pen = float(after["max_penetration_mm"])
        checks.append(Check("penetration", pen, t.penetration_mm, "mm",
                            pen <= t.penetration_mm, "deepest vertex of a body inside the other"))
    jc = (float(report["max_joint_change_deg"]) if report and "max_joint_change_deg" in report
          else joint_change_deg(result))
    checks.append(Check("joint change", jc, t.joint_change_deg, "deg", jc <= t.joint_change_deg,
                        "from the original at the same place along the axis"))
    over = sum(int(x.over_threshold.sum()) for e in result.segment_edits for x in e.ends)
    checks.append(Check("distorted frames", over, t.frames_over_distortion, "frames",
                        over <= t.frames_over_distortion,
                        "surface over the distortion threshold "
                        f"{result.params.distortion_threshold}"))
    timing = contact_timing(result)
    checks.append(Check("contact timing", timing, t.timing_frames, "frames",
                        timing <= t.timing_frames,
                        "closest approach against the instantaneous contact's frame"))
    phys = None if report is None else report.get("physical")
    phys = phys or motion_report(result)
    skate, jerk = phys["foot_skate"], phys["boundary_jerk_mm_per_frame2"]
    def own(s: dict) -> float:  # what the capture does, at its tempo or at the edit's
        return max(s["input_ratio"], s.get("retimed_input_ratio", 0.0))

    worst = max(skate, key=lambda s: s["edited_ratio"] - own(s))
    limit = own(worst) + t.foot_skate_extra
    checks.append(Check("foot skating", worst["edited_ratio"], limit, "of the steps",
                        worst["edited_ratio"] <= limit + 1e-12,
                        f"{worst['performer']}: a foot near the floor slides > 2.5 cm in a "
                        f"step; the input's own ratio is {worst['input_ratio']:.3g}, "
                        f"{worst.get('retimed_input_ratio', 0.0):.3g} retimed as the edit"))
    low = max(skate, key=lambda s: s.get("edited_below_floor_mm", 0.0))
    depth = low.get("edited_below_floor_mm", 0.0)
    checks.append(Check("feet above floor", depth, t.below_floor_mm, "mm",
                        depth <= t.below_floor_mm,
                        f"{low['performer']}: the lowest foot against the input's floor"))
    def ratio(j: dict, prefix: str = "") -> float:
        return j["interest"][f"{prefix}at_boundaries_mm"] / max(
            j["interest"][f"{prefix}inside_mm"], 1e-9)

    # per performer, its limit: the threshold, or what its own capture does at its boundaries
    limits = [max(t.boundary_jerk_ratio, ratio(j, "input_")) if "input_inside_mm" in
              j["interest"] else t.boundary_jerk_ratio for j in jerk]
    worst = max(range(len(jerk)), key=lambda k: ratio(jerk[k]) - limits[k], default=None)
    value = 0.0 if worst is None else ratio(jerk[worst])
    limit = t.boundary_jerk_ratio if worst is None else limits[worst]
    own = "" if worst is None or limit <= t.boundary_jerk_ratio else (
        f"; {jerk[worst]['performer']}'s input itself does {limit:.3g}x at its boundaries")
    checks.append(Check("boundary jerk", value, limit, "x inside", value <= limit + 1e-12,
                        "acceleration change where segments meet, against inside them" + own))
    return Verdict(tuple(checks), boundary_warnings(result.commands), tuple(notes))
