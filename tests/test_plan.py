"""Plans: two takes' phases paired into segments, commands and N_i (mhvlib.plan)."""

import itertools
import json

import numpy as np
import pytest

from data_synth.toy import ARM, arm_swing
from mhvlib.errors import FormatError, ParameterError, VideoError
from mhvlib.plan import (
    Plan,
    PlanStep,
    common_rate,
    edit_plan,
    load_plan,
    make_plan,
    part_interest,
    save_plan,
)
from mhvlib.segmentation import Segment
from mhvlib.transforms import Rt_to_T, rotation_z


def _lengths(plan, k):
    return [s.n_frames for s in plan.segments[k]]


def test_the_paper_handshake_plan_is_found_from_the_takes_alone(handshake_low):
    sc = handshake_low
    plan = make_plan(sc.videos, "handshake", interests=sc.interests)
    assert [str(c) for c in plan.commands] == ["C0,0", "C0,0"]
    assert (_lengths(plan, 0), _lengths(plan, 1)) == ([12, 11], [16, 12])
    assert plan.disc_counts == (12, 11)  # A's tempo by default
    assert {s.phase for s in plan.steps} == {"shake"}
    assert plan.lateral == ("palm", "palm")


def test_the_paper_high_five_plan_is_one_reach(high_five_low):
    sc = high_five_low
    plan = make_plan(sc.videos, "high five", interests=sc.interests)
    assert [str(c) for c in plan.commands] == ["C+,+"]
    assert (_lengths(plan, 0), _lengths(plan, 1)) == ([8], [13])
    assert make_plan(sc.videos, "high five", interests=sc.interests, tempo="b").disc_counts == (13,)
    assert make_plan(sc.videos, "high five", interests=sc.interests,
                     tempo="mean").disc_counts == (10,)  # round(10.5) to even


def test_a_plan_edit_brings_the_hands_together(high_five_low):
    sc = high_five_low
    plan = make_plan(sc.videos, "high five", interests=sc.interests)
    result = edit_plan(sc.videos, plan)
    assert result.contact_gap.max() < 2e-3
    assert result.disc_counts == plan.disc_counts


def _pumps(n_pumps, fps=30.0):
    """A reach, ``n_pumps`` pumps down and up, a release (degrees, from 5 to 55)."""
    t = np.arange(0.0, 1.2 + 0.5 * n_pumps + 0.8, 1 / fps)
    e = 1.2 + 0.5 * n_pumps
    rise = 5 + 50 * np.clip((t - 0.6) / 0.6, 0, 1) ** 2 * (3 - 2 * np.clip((t - 0.6) / 0.6, 0, 1))
    shake = 55 - 6 * (1 - np.cos(2 * np.pi * (t - 1.2) / 0.5))
    x = np.clip((t - e) / 0.5, 0, 1)
    fall = 55 - 50 * x * x * (3 - 2 * x)
    return np.where(t < 1.2, rise, np.where(t < e, shake, fall))


def _pair(pumps_a, pumps_b, fps_b=30.0):
    a = arm_swing(_pumps(pumps_a), 30.0, name="A")
    b = arm_swing(_pumps(pumps_b, fps_b), fps_b, name="B")
    b = b.transformed(Rt_to_T(rotation_z(np.pi), np.array([1.2, -0.4, 0.0])))
    return a, b


def test_unequal_shakes_are_merged_to_the_smaller_count_and_said():
    a, b = _pair(2, 3)
    plan = make_plan([a, b], "handshake", interests=[ARM, ARM])
    phases = [s.phase for s in plan.steps]
    assert phases[0] == "reach" and phases[-1] == "release"
    n_shake = phases.count("shake")
    assert n_shake >= 2
    assert any("merged" in n for n in plan.notes)
    for segs in plan.segments:  # consecutive, sharing boundaries
        assert all(x.stop == y.start for x, y in itertools.pairwise(segs))
    # no palm on the toy arm: the 0 faces look towards the partner (B stands at +x of A)
    assert plan.lateral[0][0] > 0.9 and plan.lateral[1][0] < -0.9


def test_takes_at_two_rates_are_refused_until_resampled():
    a, b = _pair(2, 2, fps_b=60.0)
    with pytest.raises(VideoError, match="common_rate"):
        make_plan([a, b], "handshake", interests=[ARM, ARM])
    same = common_rate([a, b])
    assert [v.fps for v in same] == [30.0, 30.0]
    assert same[0] is a
    plan = make_plan(same, "handshake", interests=[ARM, ARM])
    # the same motion at the same rate: the same phases
    assert _lengths(plan, 0) == _lengths(plan, 1)


def test_plan_json_round_trip(tmp_path, high_five_low):
    sc = high_five_low
    plan = make_plan(sc.videos, "high five", interests=sc.interests)
    path = tmp_path / "plan.json"
    save_plan(plan, path)
    back = load_plan(path)
    assert back.as_dict() == plan.as_dict()
    assert back.interests == plan.interests
    data = json.loads(path.read_text())
    assert data["steps"][0]["segments"] == [[0, 7], [0, 12]]


def test_a_plan_is_changed_step_by_step(handshake_low):
    sc = handshake_low
    plan = make_plan(sc.videos, "handshake", interests=sc.interests)
    p2 = plan.with_step(0, disc_count=16, command="C+,+")
    assert p2.disc_counts == (16, 11) and str(p2.commands[0]) == "C+,+"
    assert plan.disc_counts == (12, 11)  # the original is unchanged
    with pytest.raises(ParameterError, match=r"outside \[12, 16\]"):
        plan.with_step(0, disc_count=17)
    with pytest.raises(ParameterError, match="steps 0..1"):
        plan.with_step(2, disc_count=12)
    assert "shake" in str(plan) and "12 (12-16)" in str(plan)


def test_bad_plans_say_what_is_wrong(tmp_path, handshake_low):
    sc = handshake_low
    plan = make_plan(sc.videos, "handshake", interests=sc.interests)
    s1, s2 = plan.steps
    gap = PlanStep(s2.phase, s2.command, (Segment(12, 21), s2.segments[1]), 11)
    with pytest.raises(ParameterError, match="share their boundary"):
        Plan(plan.interaction, (s1, gap), plan.takes, plan.fps, plan.interests, plan.lateral)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(FormatError, match="not JSON"):
        load_plan(bad)
    bad.write_text(json.dumps({"steps": []}))
    with pytest.raises(ParameterError, match="not a plan"):
        load_plan(bad)
    with pytest.raises(FormatError, match="no such plan"):
        load_plan(tmp_path / "missing.json")
    with pytest.raises(VideoError, match="22 frames.*has 10.*cut it as when planning"):
        edit_plan([sc.a[:10], sc.b], plan)
    longer = Plan(plan.interaction, plan.steps, plan.takes, plan.fps, plan.interests,
                  plan.lateral, lengths=(30, 27))  # frames fit, but not the take planned
    with pytest.raises(VideoError, match="30 frames"):
        edit_plan(sc.videos, longer)


def test_a_templates_parts_are_found_by_name(handshake_low):
    assert part_interest(handshake_low.a, "left shoulder").point == "l_shoulder"
    with pytest.raises(ParameterError, match="no body part 'left knee'"):
        part_interest(handshake_low.a, "left knee")


def test_a_phase_one_take_lacks_is_left_out_of_both_and_said():
    a = arm_swing(_pumps(2), 30.0, name="A")
    angles = _pumps(2)
    start = int(1.2 * 30)  # B starts with the hands already joined: no reach of its own
    b = arm_swing(angles[start:], 30.0, name="B").transformed(
        Rt_to_T(rotation_z(np.pi), np.array([1.2, -0.4, 0.0])))
    plan = make_plan([a, b], "handshake", interests=[ARM, ARM])
    assert plan.steps[0].phase == "shake"  # the reach is in A only
    assert any(n.startswith("reach left out: not in B") for n in plan.notes)
    assert plan.frames[0][0] > 0 and plan.frames[1][0] == 0  # A's plan starts at its shake
