"""Motion editing: disc counts, disc positions (eq. 14-19), targets (docs/method.md §5.3)."""

import numpy as np
import pytest

from mhvlib.editing.motion import (
    check_disc_count,
    contact_targets,
    optimise_discs,
    resample,
)
from mhvlib.editing.track import contact_track
from mhvlib.errors import ParameterError


# --------------------------------------------------------------------------- motion: discs
def test_disc_count_range_is_checked_with_a_message_naming_it():
    assert check_disc_count(13, 12, 16) == 13
    assert check_disc_count(12, 16, 12) == 12
    with pytest.raises(ParameterError, match=r"\[12, 16\]"):
        check_disc_count(17, 12, 16, segment=0)
    with pytest.raises(ParameterError, match="segment 2"):
        check_disc_count(11, 12, 16, segment=1)


@pytest.mark.parametrize("lam", [0.0, 0.01, 1.0])
def test_own_disc_count_reproduces_the_original_spacing(lam):
    s = np.array([0.0, 0.02, 0.09, 0.2, 0.36, 0.55, 0.74, 0.9, 0.98, 1.0])
    res = optimise_discs(len(s), [s], lam)
    np.testing.assert_allclose(res.s, s, atol=1e-9)


@pytest.mark.parametrize("n", [2, 5, 13, 20])
def test_discs_keep_ends_order_and_count(n):
    rng = np.random.default_rng(n)
    originals = [np.r_[0, np.sort(rng.uniform(size=k)), 1] for k in (9, 14)]
    res = optimise_discs(n, originals)
    assert len(res.s) == n and res.s[0] == 0.0 and res.s[-1] == 1.0
    assert np.all(np.diff(res.s) >= 0)


def test_discs_sit_between_the_two_originals_replayed():
    a = resample(np.linspace(0, 1, 12) ** 2, 12)  # slow start
    b = np.linspace(0, 1, 16) ** 0.5  # fast start
    s = optimise_discs(13, [a, b]).s
    ra, rb = resample(a, 13), resample(b, 13)
    inner = slice(2, -2)
    assert np.all(s[inner] > np.minimum(ra, rb)[inner] - 0.02)
    assert np.all(s[inner] < np.maximum(ra, rb)[inner] + 0.02)


def test_bad_disc_inputs_raise():
    with pytest.raises(ParameterError):
        optimise_discs(1, [np.array([0.0, 1.0])])
    with pytest.raises(ParameterError):
        optimise_discs(4, [])
    with pytest.raises(ParameterError):
        optimise_discs(4, [np.array([0.0, 1.0])], lam=-1)



def test_contact_targets_end_on_the_edited_points(handshake_parts):
    v, _it, segs, mhvs = handshake_parts[0]
    tr = contact_track(v.skeleton, [v.frames[f].pose for f in segs[0].frames], mhvs[0], "0",
                       "palm")
    s = np.linspace(0, 1, 9)
    p0, p1 = np.array([0.1, 0.2, 0.9]), np.array([0.15, 0.2, 0.7])
    (t,) = contact_targets([tr], s, [p0], [p1], continuous=False)
    np.testing.assert_allclose(t[0], p0, atol=1e-12)
    np.testing.assert_allclose(t[-1], p1, atol=1e-12)


def test_continuous_targets_follow_the_end_that_stays(handshake_parts):
    """Shared targets of continuous contact: the mean of the two curves by default, B's own
    curve when A does all the closing (shares (1, 0)), A's when B does, a quarter in between."""
    tracks = []
    for v, _it, segs, mhvs in handshake_parts:
        tracks.append(contact_track(v.skeleton, [v.frames[f].pose for f in segs[0].frames],
                                    mhvs[0], "0", "palm"))
    s = np.linspace(0, 1, 7)
    ends = [[tr.curve(np.array([x]))[0] for tr in tracks] for x in (0.0, 1.0)]
    own = [tr.curve(s) for tr in tracks]
    mean, _ = contact_targets(tracks, s, ends[0], ends[1], True)
    np.testing.assert_allclose(mean, 0.5 * (own[0] + own[1]), atol=1e-12)
    onto_b, also = contact_targets(tracks, s, ends[0], ends[1], True, shares=(1.0, 0.0))
    np.testing.assert_allclose(onto_b, own[1], atol=1e-12)
    np.testing.assert_array_equal(onto_b, also)
    onto_a, _ = contact_targets(tracks, s, ends[0], ends[1], True, shares=(0.0, 1.0))
    np.testing.assert_allclose(onto_a, own[0], atol=1e-12)
    quarter, _ = contact_targets(tracks, s, ends[0], ends[1], True, shares=(0.75, 0.25))
    np.testing.assert_allclose(quarter, 0.25 * own[0] + 0.75 * own[1], atol=1e-12)


# --------------------------------------------------------------------------- the disc energy
def test_disc_energy_by_hand():
    """N = 3, one original (0, 0.5, 1), s = (0, 0.4, 1): E = 0.1² + λ (4 · 0.2 − 0)²."""
    from mhvlib.editing.motion import disc_energy

    E, g = disc_energy(np.array([0.0, 0.4, 1.0]), [np.array([0.0, 0.5, 1.0])], lam=0.01)
    assert E == pytest.approx(0.01 + 0.01 * 0.8**2, rel=1e-12)
    # dE/ds1 = 2 (0.4 - 0.5) + 2 λ a (da/ds1), a = 4 (s2 - 2 s1 + s0) = 0.8, da/ds1 = -8
    assert g.shape == (1,) and g[0] == pytest.approx(-0.2 + 2 * 0.01 * 0.8 * -8, rel=1e-12)


def test_disc_energy_gradient_matches_finite_differences():
    from mhvlib.editing.motion import disc_energy, nearest_discs

    rng = np.random.default_rng(3)
    orig = [np.r_[0, np.sort(rng.uniform(size=10)), 1], np.r_[0, np.sort(rng.uniform(size=13)), 1]]
    s = np.r_[0, np.sort(rng.uniform(size=11)), 1]
    m = [nearest_discs(s, o) for o in orig]  # hold the correspondence (piecewise constant)
    _E, g = disc_energy(s, orig, 0.05, (1.0, 2.0), correspondence=m)
    h = 1e-7
    num = []
    for k in range(1, len(s) - 1):
        e = np.zeros_like(s)
        e[k] = h
        num.append((disc_energy(s + e, orig, 0.05, (1.0, 2.0), correspondence=m)[0]
                    - disc_energy(s - e, orig, 0.05, (1.0, 2.0), correspondence=m)[0]) / (2 * h))
    np.testing.assert_allclose(g, num, rtol=1e-6, atol=1e-8)


def test_optimised_discs_are_a_minimum_of_the_disc_energy():
    from mhvlib.editing.motion import disc_energy

    a = np.array([0.0, 0.1, 0.25, 0.45, 0.65, 0.85, 1.0])
    b = np.array([0.0, 0.15, 0.3, 0.5, 0.62, 0.8, 0.88, 0.95, 1.0])
    res = optimise_discs(8, [a, b], lam=0.01)
    assert res.settled
    E, g = disc_energy(res.s, [a, b], 0.01, correspondence=res.correspondence)
    assert E == pytest.approx(res.objective, rel=1e-12)
    assert np.abs(g).max() < 1e-9  # stationary for its correspondences
    rng = np.random.default_rng(0)
    for _ in range(20):  # and no nearby order-keeping move does better
        s = res.s.copy()
        s[1:-1] = np.sort(s[1:-1] + rng.normal(scale=0.01, size=6))
        assert disc_energy(s, [a, b], 0.01, correspondence=res.correspondence)[0] >= E - 1e-12


def test_an_oscillating_correspondence_is_reported_not_hidden():
    from mhvlib.editing.motion import disc_energy

    a = np.array([0.0, 0.05, 0.2, 0.45, 0.7, 0.9, 1.0])
    b = np.array([0.0, 0.15, 0.3, 0.5, 0.62, 0.8, 0.88, 0.95, 1.0])
    res = optimise_discs(8, [a, b], lam=0.01, max_rounds=10)
    assert not res.settled and res.rounds == 10
    assert res.objective == pytest.approx(
        disc_energy(res.s, [a, b], 0.01, correspondence=res.correspondence)[0], rel=1e-12)


def test_disc_counts_must_be_whole_numbers_and_the_checked_value_is_used():
    from mhvlib.editing.motion import check_disc_counts

    assert check_disc_counts([13.0, np.int64(11)], [(12, 16), (11, 12)]) == (13, 11)
    with pytest.raises(ParameterError, match=r"integers.*13\.7.*\[12, 16\]"):
        check_disc_counts([13.7, 11], [(12, 16), (11, 12)])
    with pytest.raises(ParameterError, match="integers"):
        check_disc_counts([True, 11], [(1, 16), (11, 12)])
    with pytest.raises(ParameterError, match="one N_i per segment"):
        check_disc_counts([13], [(12, 16), (11, 12)])
    with pytest.raises(ParameterError, match=r"outside \[12, 16\]"):
        check_disc_count(17, 12, 16)


# --------------------------------------------------------------------------- motion: IK
def test_a_disc_that_cannot_reach_goes_as_far_as_it_reaches(chain):
    """The chain's tip (3 m of bone from the root) aimed 5 m away along a line from where it
    starts: IK alone ends stretched, off the way; reachable_disc stops on the way, at the
    farthest point it reaches (to IK's tolerance), and reports the miss from the target."""
    from mhvlib.editing.motion import REACH_STEPS, reachable_disc, solve_disc
    from mhvlib.editing.track import ContactTrack, attached_point
    from mhvlib.mhv import Face
    from mhvlib.skeleton import Pose

    tip = chain.index("tip")
    track = ContactTrack(Face.ZERO, np.zeros((2, 3)), np.array([0.0, 1.0]), np.full(2, tip),
                         np.zeros((2, 3)), np.arange(2), np.zeros((2, 3)), None)
    rot = np.zeros((chain.n_joints, 3))
    rot[1] = [0.0, 0.0, 1.2]  # bent: the tip starts at 2.2 m or so from the root, off the x axis
    init = Pose(np.zeros(3), rot)
    main = np.array([1, 2])
    p0 = attached_point(chain, init, tip, np.zeros(3))
    target = p0 + 5.0 * (np.array([4.0, 0.0, 0.0]) - p0) / np.linalg.norm([4.0, 0.0, 0.0] - p0)
    whole = solve_disc(chain, init, track, 0, target, main)
    assert whole.residual > 1.0  # out of reach
    dp = reachable_disc(chain, init, track, whole, target, main)
    q = attached_point(chain, dp.pose, tip, np.zeros(3))
    way = (target - p0) / np.linalg.norm(target - p0)
    along = float((q - p0) @ way)
    assert np.linalg.norm((q - p0) - along * way) < 1e-4  # on the way
    step = np.linalg.norm(target - p0) / 2 ** REACH_STEPS
    reach = 1.0 + 1.0  # j1 and j2 turn: the tip's distance from j1 is at most 2 m
    j1 = chain.fk_pose(init)[1, :3, 3]
    assert np.linalg.norm(q - j1) <= reach + 1e-6
    assert np.linalg.norm(p0 + (along + step) * way - j1) > reach - step  # about the farthest
    assert dp.residual == pytest.approx(np.linalg.norm(q - target))
    # nothing on the way reachable (no joint may turn): the first try is given back
    stuck = reachable_disc(chain, init, track, whole, target, np.array([3]))
    assert stuck is whole
