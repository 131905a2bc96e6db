"""The blind experiment: a real pair taken apart, B perturbed, edited back by the plan alone.

For a real two-person take (data/cmu), A is played as captured at 30 fps and B
is *perturbed* as if captured alone by someone else on another day
(:class:`Perturbation`): turned up to 45° and moved up to 0.5 m in the floor
plane, scaled 0.85-1.15 (body and motion), replayed with a smooth tempo that
speeds up and slows down by up to ±20 % (a monotone time warp), and at 24, 30
or 60 fps.  Nothing of that is told to the library: :func:`run_blind` resamples
B to A's rate (:func:`mhvlib.plan.common_rate`), finds the plan
(:func:`mhvlib.plan.make_plan`), edits, and judges the result
(:func:`mhvlib.verdict.verdict`); the DTW baseline
(:func:`mhvlib.baseline.dtw_baseline`) is measured on the same takes with the
same code.  ``python -m data_synth.blind --seeds 5`` prints the table and the
worst seed of each measure.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from data_synth.scenarios import CMU
from mhvlib.video import Video3D

__all__ = ["PAIRS", "Perturbation", "blind_pair", "run_blind"]

PAIRS = {"cmu_handshake": (("18_01", "19_01"), "handshake", None),
         "cmu_high_five": (("20_11", "21_11"), "high five", ("reach",))}
"""Per real pair: its files, the interaction, the phases edited (None: all found)."""


@dataclass(frozen=True)
class Perturbation:
    """How B is changed.

    Attributes
    ----------
    turn_deg : float
        About B's own vertical axis (its mean root position).
    shift : (float, float)
        Metres, in the floor plane.
    scale : float
        Of the skeleton and the root motion (a taller or shorter performer).
    tempo : float
        Speed ``1 + tempo · sin(2π t / period + phase)``: smooth, monotone for ``tempo < 1``.
    period, phase : float
        Seconds and radians of the tempo change.
    fps : float
        B's frame rate.
    """

    turn_deg: float
    shift: tuple[float, float]
    scale: float
    tempo: float
    period: float
    phase: float
    fps: float

    @classmethod
    def random(cls, seed: int, max_turn: float = 45.0, max_shift: float = 0.5,
               max_tempo: float = 0.2, scales: tuple[float, float] = (0.85, 1.15),
               rates: Sequence[float] = (24.0, 30.0, 60.0)) -> Perturbation:
        """A perturbation drawn from ``seed``: every quantity uniform in its range."""
        rng = np.random.default_rng(seed)
        turn = float(rng.uniform(-max_turn, max_turn))
        r, ang = max_shift * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi)
        return cls(turn, (float(r * np.cos(ang)), float(r * np.sin(ang))),
                   float(rng.uniform(*scales)), float(rng.uniform(-max_tempo, max_tempo)),
                   float(rng.uniform(1.0, 2.5)), float(rng.uniform(0, 2 * np.pi)),
                   float(rng.choice(rates)))

    def source_times(self, duration: float) -> np.ndarray:
        """Capture time (s) of each of B's new frames, increasing, within ``duration``."""
        fine = np.arange(0.0, 2 * duration, 1e-3)
        speed = 1.0 + self.tempo * np.sin(2 * np.pi * fine / self.period + self.phase)
        src = np.concatenate([[0.0], np.cumsum(speed[:-1]) * 1e-3])
        out = np.interp(np.arange(0.0, 2 * duration, 1.0 / self.fps), fine, src)
        return out[out <= duration]


def _dressed(files: str, fps: float, resolution: float, seed: int,
             p: Perturbation | None) -> Video3D:
    from data_synth.dress import dress
    from mhvlib.io import read_bvh
    from mhvlib.resample import resample_poses, resample_times
    from mhvlib.transforms import Rt_to_T, rotation_z

    m = read_bvh(CMU / f"{files}.bvh", scale="cmu", up="y", drop_tpose=True)
    duration = (m.n_frames - 1) / m.fps
    if p is None:
        times, scale = resample_times(m.n_frames, m.fps, fps), 1.0
    else:
        times, scale, fps = p.source_times(duration), p.scale, p.fps
    root, rot = resample_poses(m.root_positions, m.rotations, m.fps, times)
    v = dress(m.skeleton.scaled(scale), root * scale, rot, fps, seed=seed, resolution=resolution,
              name=files)
    if p is None:
        return v
    c = v.joint_positions()[:, 0].mean(axis=0)
    c[2] = 0.0
    R = rotation_z(np.deg2rad(p.turn_deg))
    return v.transformed(Rt_to_T(R, c - R @ c + np.array([*p.shift, 0.0])))


def blind_pair(name: str, seed: int, resolution: float = 60.0
               ) -> tuple[Video3D, Video3D, Perturbation]:
    """A (as captured, 30 fps) and B (perturbed by ``Perturbation.random(seed)``)."""
    files = PAIRS[name][0]
    p = Perturbation.random(seed)
    return (_dressed(files[0], 30.0, resolution, seed, None),
            _dressed(files[1], 30.0, resolution, seed + 1, p), p)


def run_blind(name: str, seed: int, resolution: float = 60.0) -> dict:
    """One blind edit of a real pair and its baseline; every measure the issue asks for."""
    from mhvlib.baseline import dtw_baseline
    from mhvlib.metrics import edit_report
    from mhvlib.plan import common_rate, edit_plan, make_plan
    from mhvlib.verdict import verdict

    a, b, p = blind_pair(name, seed, resolution)
    videos = common_rate([a, b])
    _, interaction, phases = PAIRS[name]
    plan = make_plan(videos, interaction, phases=phases)
    result = edit_plan(videos, plan)
    report = edit_report(result)
    v = verdict(result, report)
    checks = {c.name: c.value for c in v.checks}
    # A's own contact frames (the plan's, in A's frames) against where the output touches
    start_a = plan.frames[0][0]
    own = [s.segments[0].start - start_a + s.command.touching_disc(s.segments[0].n_frames)
           for s in plan.steps if not s.command.is_continuous]
    out = [seg.start + c.touching_disc(seg.n_frames)
           for seg, c in zip(result.segments, result.commands) if not c.is_continuous]
    contact_a = sorted({f for s in plan.steps for f in
                        (s.segments[0].frames if s.command.is_continuous else
                         [s.segments[0].start + s.command.touching_disc(s.segments[0].n_frames)])})
    base = dtw_baseline(videos, plan.interests, contact_a, plan.frames)
    return {
        "pair": name, "seed": seed, "perturbation": asdict(p),
        "plan": [f"{s.phase} {s.command} A {s.segments[0].start}-{s.segments[0].stop} "
                 f"B {s.segments[1].start}-{s.segments[1].stop} N {s.disc_count}"
                 for s in plan.steps],
        "passed": v.passed, "failed": [c.name for c in v.failed],
        "surface_gap_mm": checks.get("surface gap"),
        "contact_gap_mm": round(float(result.contact_gap.max()) * 1e3, 3),
        "penetration_mm": checks.get("penetration"), "joint_change_deg": checks["joint change"],
        "distorted_frames": checks["distorted frames"],
        "boundary_jerk": round(checks["boundary jerk"], 3),
        "timing_frames": max((abs(x - y) for x, y in zip(out, own)), default=0),
        "baseline_surface_gap_mm": round(float(base.metrics.surface_gap.max()) * 1e3, 3),
        "baseline_contact_gap_mm": round(float(base.metrics.contact_gap.max()) * 1e3, 3),
        "baseline_penetration_mm": round(float(base.metrics.penetration.max()) * 1e3, 3),
        "frames": report["total_frames"],
    }


COLUMNS = ("surface_gap_mm", "penetration_mm", "joint_change_deg", "distorted_frames",
           "timing_frames", "boundary_jerk", "baseline_surface_gap_mm", "baseline_penetration_mm")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m data_synth.blind [--pairs ...] [--seeds N] [--out FILE]``."""
    ap = argparse.ArgumentParser(prog="python -m data_synth.blind", description=__doc__.split(
        "\n\n")[0])
    ap.add_argument("--pairs", nargs="+", default=list(PAIRS), choices=list(PAIRS))
    ap.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 (default: 5)")
    ap.add_argument("--resolution", type=float, default=60.0,
                    help="cells per stature of the dressed meshes (default: 60, as in the CMU "
                    "scenarios)")
    ap.add_argument("--out", default=None, help="write every row as JSON")
    args = ap.parse_args(argv)
    rows = []
    for name in args.pairs:
        for seed in range(args.seeds):
            row = run_blind(name, seed, args.resolution)
            rows.append(row)
            p = row["perturbation"]
            print(f"{name} seed {seed}: turn {p['turn_deg']:+.0f}°, shift "
                  f"{np.hypot(*p['shift']):.2f} m, scale {p['scale']:.2f}, tempo "
                  f"{p['tempo']:+.2f}, {p['fps']:g} fps -> "
                  + ", ".join(f"{c} {row[c]:.3g}" for c in COLUMNS)
                  + ("" if row["passed"] else f"  FAILED {row['failed']}"), flush=True)
    for name in args.pairs:
        mine = [r for r in rows if r["pair"] == name]
        worst = {c: max(r[c] for r in mine) for c in COLUMNS}
        ratio = worst["baseline_surface_gap_mm"] / max(worst["surface_gap_mm"], 0.01)
        # a gap of 0 may be surfaces passing through each other: the contact error counts both
        err = [max(r["surface_gap_mm"], r["penetration_mm"]) for r in mine]
        base = [max(r["baseline_surface_gap_mm"], r["baseline_penetration_mm"]) for r in mine]
        print(f"{name} worst of {len(mine)} seeds: "
              + ", ".join(f"{c} {v:.3g}" for c, v in worst.items())
              + f"; baseline / edit worst surface gap {ratio:.1f}x; worst contact error (gap or "
              f"penetration) edit {max(err):.3g} mm, baseline {max(base):.3g} mm")
    if args.out:
        from mhvlib.io import write_text_atomic

        write_text_atomic(args.out, json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
