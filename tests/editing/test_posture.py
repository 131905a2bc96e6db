"""Posture editing: the energy of eq. 6-12 and its minimisation (docs/method.md §5.2)."""

import numpy as np
import pytest

from mhvlib.contact import Command
from mhvlib.editing import PostureWeights
from mhvlib.editing.posture import edit_posture, make_side, pose_change
from mhvlib.editing.track import contact_track
from mhvlib.errors import ParameterError


def _sides(parts, command="C0,0", vary_start=True):
    cmd = Command.parse(command)
    sides = []
    for v, it, segs, mhvs in parts:
        poses = [v.frames[f].pose for f in segs[0].frames]
        tr = contact_track(v.skeleton, poses, mhvs[0], cmd.a, "palm")
        sides.append(make_side(v.skeleton, poses[0], poses[-1], tr,
                               it.main_indices(v.skeleton), PostureWeights(),
                               vary_start, True, True))
    return sides



def test_posture_gradient_matches_finite_differences(handshake_parts):
    a, _ = _sides(handshake_parts)
    rng = np.random.default_rng(0)
    x = a.x0() + rng.normal(scale=0.05, size=a.n_vars)
    for which in ("start", "end"):
        _p, J = a.contact(x, which)
        h = 1e-6
        num = np.stack([(a.contact(x + h * e, which)[0] - a.contact(x - h * e, which)[0]) / (2 * h)
                        for e in np.eye(a.n_vars)], axis=1)
        np.testing.assert_allclose(J, num, atol=1e-6)
    _e, g = pose_change(a, x, 1.0, 2.0)
    num = np.array([(pose_change(a, x + 1e-6 * u, 1.0, 2.0)[0]
                     - pose_change(a, x - 1e-6 * u, 1.0, 2.0)[0]) / 2e-6 for u in np.eye(a.n_vars)])
    np.testing.assert_allclose(g, num, atol=1e-6)


def test_posture_editing_brings_the_contact_points_together(handshake_parts):
    a, b = _sides(handshake_parts)
    res = edit_posture([a, b], "C0,0")
    assert res.gap_start_before > 0.1 and res.gap_end_before > 0.1  # not placed yet
    assert res.gap_start < 0.002 and res.gap_end < 0.002
    assert res.history[-1] < res.history[0]
    for side, pose in ((a, res.starts[0]), (a, res.ends[0]), (b, res.starts[1])):
        sk = side.skeleton
        assert np.all(pose.rotations >= sk.lower - 1e-12)
        assert np.all(pose.rotations <= sk.upper + 1e-12)
    # legs and root height stay: the feet keep to the floor
    legs = a.skeleton.indices(["r_hip", "r_knee", "l_hip", "l_knee"])
    np.testing.assert_array_equal(res.starts[0].rotations[legs], a.start.rotations[legs])
    assert res.starts[0].root_translation[2] == a.start.root_translation[2]


def test_the_objective_splits_into_its_terms_along_the_iterations(handshake_parts):
    """posture_terms: at every iterate the terms sum to the objective at the final smoothing
    (the second pass's history exactly); the contact terms fall to nearly nothing."""
    from mhvlib.editing.posture import posture_energy, posture_terms

    a, b = _sides(handshake_parts)
    w = PostureWeights()
    res = edit_posture([a, b], "C0,0", w)
    assert res.path.shape == (len(res.history), a.n_vars + b.n_vars)
    terms = posture_terms(res, [a, b], "C0,0", w)
    assert set(terms) == {"pose 0", "pose 1", "limits", "contact start", "contact end"}
    total = sum(terms.values())
    for k in (0, len(total) // 2, len(total) - 1):
        np.testing.assert_allclose(total[k], posture_energy(res.path[k], [a, b], "C0,0", w)[0])
    np.testing.assert_allclose(total[-1], res.history[-1], rtol=1e-9)  # the last pass's ε
    assert terms["contact start"][-1] < 1e-3 * terms["contact start"][0]
    assert terms["pose 0"][0] == 0.0 and terms["pose 0"][-1] > 0  # poses change to meet


def test_instantaneous_posture_leaves_the_start_alone(handshake_parts):
    a, b = _sides(handshake_parts, "C+,+", vary_start=False)
    res = edit_posture([a, b], "C+,+")
    assert res.gap_end < 0.002
    main = a.main
    np.testing.assert_array_equal(res.starts[0].rotations[main], a.start.rotations[main])


def test_posture_weights_are_validated():
    with pytest.raises(ParameterError):
        PostureWeights(lambdas=(1, 1, -1, 1))
    with pytest.raises(ParameterError):
        PostureWeights(root_axes="xw")


# --------------------------------------------------------------------------- the named energies
def _tip_side(chain, root, vary_end, normal=None):
    """A PostureSide of the 3-bone chain whose contact point is the tip joint (with a surface
    normal ``normal`` in the tip's frame, when given)."""
    from mhvlib.editing.posture import PostureSide
    from mhvlib.editing.track import ContactTrack
    from mhvlib.mhv import Face
    from mhvlib.skeleton import Pose

    tip = chain.index("tip")
    track = ContactTrack(Face.ZERO, np.zeros((2, 3)), np.array([0.0, 1.0]), np.full(2, tip),
                         np.zeros((2, 3)), np.arange(2), np.zeros((2, 3)),
                         None if normal is None else np.tile(np.asarray(normal, float), (2, 1)))
    pose = Pose(np.asarray(root, float), np.zeros((chain.n_joints, 3)))
    return PostureSide(chain, pose, pose, track, np.array([1, 2]), np.zeros(0, np.int64),
                       np.zeros(0, np.int64), False, vary_end, False)


def test_smoothed_norm_is_the_norm_away_from_zero_and_smooth_at_it():
    from mhvlib.editing.posture import smoothed_norm

    v, g = smoothed_norm(np.array([3.0, 4.0, 0.0]), 1e-3, weight=2.0)
    assert v == pytest.approx(2 * (np.sqrt(25 + 1e-6) - 1e-3), rel=1e-15)
    np.testing.assert_allclose(g, 2 * np.array([3, 4, 0]) / np.sqrt(25 + 1e-6))
    v0, g0 = smoothed_norm(np.zeros(3), 1e-3)
    assert v0 == 0.0 and np.all(g0 == 0)


def test_posture_energy_by_hand_on_a_chain(chain):
    """Two chains whose tips are 5 m apart: E = λ1 e_A + (λ3 + λ4) ρ(d), worked out by hand."""
    from mhvlib.editing.posture import posture_energy

    w = PostureWeights(lambdas=(2.0, 1.0, 10.0, 7.0), w_main=3.0, epsilon=1e-3)
    a, b = _tip_side(chain, (0, 0, 0), True), _tip_side(chain, (3, 4, 0), False)
    rho = np.sqrt(25 + 1e-6) - 1e-3
    E, _ = posture_energy(np.concatenate([a.x0(), b.x0()]), [a, b], "C0,0", w)
    assert E == pytest.approx((10 + 7) * rho, rel=1e-12)
    # turn j2 by 0.1 rad about z at the end: e_A = w_main 0.1², the end tip moves on a circle
    x = a.x0().copy()
    x[5] = 0.1
    tip_end = np.array([2 + np.cos(0.1), np.sin(0.1), 0.0])
    d_end = tip_end - np.array([6.0, 4.0, 0.0])
    expected = 2.0 * 3.0 * 0.01 + 10 * rho + 7 * (np.sqrt(d_end @ d_end + 1e-6) - 1e-3)
    E, _g = posture_energy(x, [a, b], "C0,0", w)
    assert E == pytest.approx(expected, rel=1e-12)
    # instantaneous C+,+ keeps only the end term (eq. 11-12)
    E_end, _ = posture_energy(x, [a, b], "C+,+", w)
    assert E_end == pytest.approx(expected - 10 * rho, rel=1e-12)
    with pytest.raises(ParameterError, match="two ends"):
        posture_energy(x, [a], "C0,0", w)


def test_posture_energy_gradient_matches_finite_differences(handshake_parts):
    from mhvlib.editing.posture import posture_energy

    sides = _sides(handshake_parts)
    w = PostureWeights()
    rng = np.random.default_rng(1)
    x = np.concatenate([s.x0() for s in sides])
    x = x + rng.normal(scale=0.05, size=len(x))
    for eps in (1e-3, 1e-2):
        _E, g = posture_energy(x, sides, "C0,0", w, eps)
        h = 1e-6
        num = np.array([(posture_energy(x + h * u, sides, "C0,0", w, eps)[0]
                         - posture_energy(x - h * u, sides, "C0,0", w, eps)[0]) / (2 * h)
                        for u in np.eye(len(x))])
        np.testing.assert_allclose(g, num, rtol=1e-5, atol=1e-5)


def test_limit_penalty_counts_only_the_violation(chain):
    from mhvlib.editing.posture import limit_penalty
    from mhvlib.skeleton import Skeleton

    lower = np.full((chain.n_joints, 3), -1.0)
    upper = np.full((chain.n_joints, 3), 1.0)
    sk = Skeleton(chain.names, chain.parents, chain.offsets, lower, upper)
    side = _tip_side(sk, (0, 0, 0), True)
    inside = side.x0() + 0.5
    assert limit_penalty(side, inside, 10.0)[0] == 0.0
    over = side.x0().copy()
    over[0] = 1.25  # 0.25 beyond the upper limit
    pen, g = limit_penalty(side, over, 10.0)
    assert pen == pytest.approx(10 * 0.25**2) and g[0] == pytest.approx(2 * 10 * 0.25)


# --------------------------------------------------------------------------- facing (§5.6)
def test_facing_energy_is_one_minus_the_cosine_to_the_aim():
    from mhvlib.editing.posture import facing_energy

    u = np.array([0.0, 1.0, 0.0])
    assert facing_energy(u, u, 3.0)[0] == pytest.approx(0.0, abs=1e-15)
    assert facing_energy(u, -u, 3.0)[0] == pytest.approx(6.0)
    t = np.radians(20.0)
    aim = np.array([np.sin(t), np.cos(t), 0.0])
    e, g = facing_energy(u, aim, 2.0)
    assert e == pytest.approx(2.0 * (1 - np.cos(t)), rel=1e-12)  # about λ θ²/2: 0.1206
    np.testing.assert_allclose(g, -2.0 * aim)


def test_facing_term_by_hand_on_a_chain(chain):
    """Both tips' normals point along +y; A is aimed along +x (90 degrees off: λ_f), B along
    +y (met: 0).  Turning A's j2 by 0.1 rad about z turns its normal to (-sin, cos): the term
    becomes λ_f (1 + sin 0.1).  The gradient with the term (the normal's Jacobian) matches
    finite differences; no aim, no term."""
    from dataclasses import replace

    from mhvlib.editing.posture import posture_energy

    w = PostureWeights(lambdas=(0.0, 0.0, 0.0, 0.0), facing=4.0)
    a = replace(_tip_side(chain, (0, 0, 0), True, normal=(0, 1, 0)),
                aims=(None, np.array([1.0, 0, 0])))
    b = replace(_tip_side(chain, (3, 4, 0), False, normal=(0, 1, 0)),
                aims=(None, np.array([0.0, 1, 0])))
    terms: dict = {}
    E, _ = posture_energy(np.concatenate([a.x0(), b.x0()]), [a, b], "C+,+", w, terms=terms)
    assert E == pytest.approx(4.0, rel=1e-12) and terms["facing end"] == pytest.approx(4.0)
    x = a.x0().copy()
    x[5] = 0.1
    E, _ = posture_energy(np.concatenate([x, b.x0()]), [a, b], "C+,+", w)
    assert E == pytest.approx(4.0 * (1 + np.sin(0.1)), rel=1e-12)
    w = PostureWeights(facing=4.0)
    rng = np.random.default_rng(1)
    z = np.concatenate([x + rng.normal(scale=0.1, size=len(x)), b.x0()])
    _, g = posture_energy(z, [a, b], "C+,+", w)
    num = np.array([(posture_energy(z + 1e-6 * e, [a, b], "C+,+", w)[0]
                     - posture_energy(z - 1e-6 * e, [a, b], "C+,+", w)[0]) / 2e-6
                    for e in np.eye(len(z))])
    np.testing.assert_allclose(g, num, atol=1e-6)
    unaimed: dict = {}
    posture_energy(z, [replace(a, aims=(None, None)), b], "C+,+", w, terms=unaimed)
    assert unaimed["facing end"] == pytest.approx(0.0, abs=1e-12)  # B alone, on its aim
    with pytest.raises(ParameterError, match="facing"):
        PostureWeights(facing=-1)


def test_posture_editing_turns_each_palm_onto_its_aim(handshake_parts):
    """The synthetic handshake's palms, aimed half way to facing (by FACING_TURN_DEG at most):
    posture editing with facing brings every normal within 1.5 degrees of its aim (10 or more
    off without), and the contact points still meet."""
    from dataclasses import replace

    from mhvlib.editing.track import attached_normal, facing_directions

    a, b = _sides(handshake_parts)
    assert a.track.normals.shape == (a.track.n_discs, 3)
    np.testing.assert_allclose(np.linalg.norm(a.track.normals, axis=1), 1.0)
    aims = [[None, None], [None, None]]
    for w, name, d in ((0, "start", 0), (1, "end", -1)):
        for k, t in enumerate(facing_directions(
                [attached_normal(s.skeleton, getattr(s, name), s.track, d % s.track.n_discs)
                 for s in (a, b)])):
            aims[k][w] = t
    a, b = replace(a, aims=tuple(aims[0])), replace(b, aims=tuple(aims[1]))

    def misses(res):
        return [np.degrees(np.arccos(np.clip(
            attached_normal(s.skeleton, pose, s.track, d % s.track.n_discs) @ s.aims[w], -1, 1)))
            for s, poses in ((a, (res.starts[0], res.ends[0])), (b, (res.starts[1], res.ends[1])))
            for w, (pose, d) in enumerate(zip(poses, (0, -1)))]

    plain = edit_posture([a, b], "C0,0")
    faced = edit_posture([a, b], "C0,0", PostureWeights(facing=10.0))
    assert max(misses(plain)) > 10
    assert max(misses(faced)) < 1.5
    assert faced.gap_start < 0.002 and faced.gap_end < 0.002
