"""Phases found in one take's own motion (mhvlib.phases, docs/method.md §7.2)."""

import itertools

import numpy as np
import pytest

from data_synth.toy import ARM, arm_swing
from mhvlib.errors import ParameterError, VideoError
from mhvlib.phases import CONTACT_LEVEL, arm_raise, find_phases, merge_pieces, phase_role
from mhvlib.segmentation import Segment
from mhvlib.templates import template
from mhvlib.transforms import Rt_to_T, rotation_z

REACH_END, RELEASE_START = 1.1, 2.1


def _ease(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def handshake_angle(t):
    """Degrees: a walk's swing, a reach to 55° ending at 1.1 s, two pumps down and back up
    (the hands stop as they meet and before they part), a drop at 2.1 s."""
    t = np.asarray(t, dtype=np.float64)
    swing = 5 + 6 * np.sin(2 * np.pi * t)
    rise = 5 + 50 * _ease((t - 0.6) / 0.5)
    shake = 55 - 6 * (1 - np.cos(2 * np.pi * (t - REACH_END) / 0.5))
    fall = 55 - 50 * _ease((t - RELEASE_START) / 0.5)
    return np.where(t < 0.6, swing, np.where(t < REACH_END, rise,
                    np.where(t < RELEASE_START, shake, np.where(t < 2.6, fall, 5.0))))


def _take(fps=30.0, tempo=1.0, scale=1.0, moved=False, duration=3.1):
    t = np.arange(0.0, duration * tempo, 1.0 / fps) / tempo
    v = arm_swing(handshake_angle(t), fps, scale)
    if moved:
        v = v.transformed(Rt_to_T(rotation_z(np.deg2rad(40.0)), np.array([0.4, -0.3, 0.0])))
    return v


def test_arm_raise_is_one_minus_cos_of_the_arm_angle():
    angles = np.array([0.0, 30, 60, 90, 135, 180])
    np.testing.assert_allclose(arm_raise(arm_swing(angles), ARM), 1 - np.cos(np.deg2rad(angles)),
                               atol=1e-12)


def test_arm_raise_ignores_size_place_and_facing():
    v = _take()
    r = arm_raise(v, ARM)
    np.testing.assert_allclose(arm_raise(_take(scale=0.85), ARM), r, atol=1e-12)
    np.testing.assert_allclose(arm_raise(_take(moved=True), ARM), r, atol=1e-12)


def test_roles_follow_where_each_command_touches():
    roles = {name: [phase_role(p) for p in template(name).phases]
             for name in ("handshake", "high five", "push", "punch", "hand on shoulder")}
    assert roles == {"handshake": ["approach", "hold", "leave"],
                     "high five": ["approach", "leave"], "push": ["hold"],
                     "punch": ["approach", "leave"],
                     "hand on shoulder": ["approach", "hold", "leave"]}


def test_handshake_phases_fall_where_the_motion_changes():
    v = _take()
    ph = find_phases(v, ARM, template("handshake"))
    reach, = ph.phases["reach"]
    release, = ph.phases["release"]
    shake = ph.phases["shake"]
    fps = v.fps
    assert abs(reach.stop / fps - REACH_END) <= 0.1
    assert abs(release.start / fps - RELEASE_START) <= 0.1
    assert 0.55 <= reach.start / fps <= 0.8  # where the hand leaves the rest band
    assert release.stop / fps >= 2.4  # where the hand is back in the rest band
    # two shakes up and down: at least one piece per half cycle, consecutive
    assert len(shake) >= 3
    assert shake[0].start == reach.stop and shake[-1].stop == release.start
    assert all(x.stop == y.start for x, y in itertools.pairwise(shake))
    assert ph.segments[0] == reach and ph.segments[-1] == release


@pytest.mark.parametrize("variant", [dict(fps=24.0), dict(fps=60.0), dict(tempo=1.2),
                                     dict(tempo=0.8), dict(scale=0.85), dict(scale=1.15),
                                     dict(moved=True)])
def test_phase_times_survive_rate_tempo_size_and_placement(variant):
    base = find_phases(_take(), ARM, template("handshake"))
    v = _take(**variant)
    ph = find_phases(v, ARM, template("handshake"))
    tempo = variant.get("tempo", 1.0)

    def seconds(p, fps, k):
        return np.array([p.phases["reach"][0].stop, p.phases["release"][0].start,
                         p.contact[0], p.contact[1]]) / fps / k

    np.testing.assert_allclose(seconds(ph, v.fps, tempo), seconds(base, 30.0, 1.0), atol=0.07)


def test_a_take_that_starts_and_ends_holding_has_no_reach_or_release():
    t = np.linspace(0.0, 1.0, 31)  # two pumps, starting and ending at 55° (well up)
    v = arm_swing(55 + 12 * np.sin(2 * np.pi * t / 0.5), 30.0)
    ph = find_phases(v, ARM, template("handshake"))
    assert set(ph.phases) == {"shake"}
    assert ph.phases["shake"][0].start == 0 and ph.phases["shake"][-1].stop == len(v) - 1


def test_a_high_five_touches_on_the_way_up_near_the_top():
    t = np.arange(0.0, 2.0, 1 / 30)
    angle = 5 + 160 * np.exp(-((t - 1.0) / 0.3) ** 2)
    ph = find_phases(arm_swing(angle, 30.0), ARM, template("high five"))
    r = 1 - np.cos(np.deg2rad(angle))
    level = r.min() + CONTACT_LEVEL * (r.max() - r.min())
    expected = int(np.flatnonzero(r >= level)[0])  # 0.9 of the way up: frame 25 of the 30
    assert abs(ph.contact[0] - expected) <= 1 and ph.contact[0] == ph.contact[1] < 30
    assert ph.phases["reach"][0].stop == ph.contact[0] == ph.phases["withdraw"][0].start
    assert ph.phases["reach"][0].start <= 18 and ph.phases["withdraw"][0].stop >= 42
    # a take cut at the top of the reach touches at its last frame (the paper's high five)
    cut = find_phases(arm_swing(angle[:31], 30.0), ARM, template("high five"))
    assert cut.contact == (30, 30) and set(cut.phases) == {"reach"}


def test_the_search_range_limits_the_phases():
    v = _take()
    ph = find_phases(v, ARM, template("handshake"), frames=(30, 70))
    assert all(30 <= s.start and s.stop <= 70 for s in ph.segments)


def test_a_hand_that_never_rises_is_a_clear_error():
    v = arm_swing(5 + 3 * np.sin(np.arange(40) / 5), 30.0, name="walk")
    with pytest.raises(VideoError, match="walk.*rises only"):
        find_phases(v, ARM, template("handshake"))


def test_a_required_phase_missing_is_a_clear_error():
    t = np.arange(0.0, 1.0, 1 / 30)  # the arm starts up: a high five needs its reach
    v = arm_swing(120 - 100 * t, 30.0, name="late")
    with pytest.raises(ParameterError, match="late.*reach"):
        find_phases(v, ARM, template("high five"))


def test_merge_joins_the_straightest_neighbours_first():
    # a line out along x (frames 0-10), a near-still pause (10-13), then back (13-20)
    x = np.r_[np.linspace(0, 1, 11), 1 + 0.002 * np.arange(1, 4), np.linspace(1.006, 0.3, 7)]
    P = np.c_[x, np.zeros_like(x), np.zeros_like(x)]
    pieces = (Segment(0, 10), Segment(10, 13), Segment(13, 20))
    merged = merge_pieces(P, pieces, 2)
    assert merged == (Segment(0, 13), Segment(13, 20))  # the pause joins the outward line
    assert merge_pieces(P, pieces, 3) == pieces
    with pytest.raises(ParameterError):
        merge_pieces(P, pieces, 0)


def test_the_template_picks_its_gesture_among_others():
    """A wave over the head, then a handshake: each template finds its own gesture."""
    t = np.arange(0.0, 5.0, 1 / 30)
    wave = 5 + 150 * np.exp(-((t - 0.8) / 0.25) ** 2)
    shake = np.where((t > 2.6) & (t < 4.4), 50.0, 5.0)
    angle = np.maximum(wave, 5 + (shake - 5) * np.clip(np.minimum(t - 2.6, 4.4 - t) / 0.4, 0, 1))
    v = arm_swing(angle, 30.0)
    hs = find_phases(v, ARM, template("handshake"))
    assert 2.6 <= hs.contact[0] / 30 and hs.contact[1] / 30 <= 4.4  # the handshake, not the wave
    hf = find_phases(v, ARM, template("high five"))
    assert abs(hf.contact[0] / 30 - 0.8) < 0.2  # the high five is the wave
    from mhvlib.templates import Template

    with pytest.raises(ParameterError, match="raise_range"):
        Template("x", template("handshake").phases, raise_range=(1.0, 0.5))
    assert Template.from_dict(template("handshake").as_dict()).raise_range == (0.2, 1.2)
