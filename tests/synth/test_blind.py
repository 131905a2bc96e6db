"""The blind experiment's perturbations and one blind edit (data_synth.blind)."""

import numpy as np

from data_synth.blind import Perturbation, run_blind


def test_perturbations_stay_in_their_ranges_and_warp_time_monotonically():
    seen = set()
    for seed in range(20):
        p = Perturbation.random(seed)
        assert abs(p.turn_deg) <= 45 and np.hypot(*p.shift) <= 0.5
        assert 0.85 <= p.scale <= 1.15 and abs(p.tempo) <= 0.2 and p.fps in (24.0, 30.0, 60.0)
        t = p.source_times(2.5)
        assert t[0] == 0.0 and t[-1] <= 2.5 and np.all(np.diff(t) > 0)
        step = np.diff(t) * p.fps  # capture seconds per output frame: the speed, 1 ± tempo
        assert step.min() >= 1 - abs(p.tempo) - 1e-3 and step.max() <= 1 + abs(p.tempo) + 1e-3
        seen.add(p.fps)
    assert seen == {24.0, 30.0, 60.0}
    assert Perturbation.random(3) == Perturbation.random(3)


def test_a_blind_high_five_is_edited_back_and_beats_the_baseline():
    row = run_blind("cmu_high_five", 0, resolution=30)
    assert row["plan"][0].startswith("reach C+,+")
    assert row["surface_gap_mm"] <= 5 and row["contact_gap_mm"] <= 5
    assert row["joint_change_deg"] <= 25 and row["timing_frames"] <= 1
    assert row["baseline_surface_gap_mm"] >= 3 * max(row["surface_gap_mm"], 1.0)
