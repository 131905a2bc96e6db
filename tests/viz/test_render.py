import numpy as np
import pytest
from helpers import INTEREST, line, moving_hand

from mhvlib.errors import ParameterError
from mhvlib.mhv import build_mhv, contact_points, envelope
from mhvlib.viz import frame_strip, plot_disc_spacing, render_frames, render_mhv
from mhvlib.viz.widgets import command_text, contact_picker


def _mhv():
    return build_mhv(moving_hand(line([0, 0, 1.0], [0, 0, 1.3], 6)), INTEREST)


def test_render_mhv_draws_something():
    m = _mhv()
    img = render_mhv(m, envelope(m, spacing=0.01), [contact_points(m, "+")], size=(200, 160))
    assert img.shape == (160, 200, 3) and img.dtype == np.uint8
    assert (img < 250).any(axis=2).mean() > 0.02  # not a blank picture


def test_frame_strip_has_one_picture_per_pick(high_five_low):
    img = frame_strip([high_five_low.a, high_five_low.b], n=3, size=(120, 160))
    assert img.shape == (160, 360, 3)
    # the performers fill part of every picture
    for k in range(3):
        assert (img[:, 120 * k:120 * (k + 1)] < 240).any(axis=2).mean() > 0.03


def test_bone_colouring_renders(high_five_low):
    img = render_frames([high_five_low.a], [0], colour_by_bone=True, show_skeleton=True,
                        size=(100, 120))
    assert img.shape == (120, 100, 3)


def test_disc_spacing_plot_has_a_row_per_mhv():
    fig = plot_disc_spacing([_mhv(), _mhv()], ["a", "b"])
    ax = fig.axes[0]
    assert len(ax.collections) == 2 and all(len(c.get_offsets()) == 6 for c in ax.collections)


def test_command_text_and_picker():
    assert command_text("+", "+").startswith("C+,+ · instantaneous")
    assert "swapped" in command_text("-", "+")
    box = contact_picker()
    a, b = box.children[0].children
    out = box.children[1]
    for fa in ("+", "-", "0"):
        for fb in ("+", "-", "0"):
            a.value, b.value = fa, fb
            assert out.value == command_text(fa, fb)


def test_strip_captions_name_the_frame_each_video_shows(handshake_low):
    from mhvlib.viz.render import strip_label

    a, b = handshake_low.a, handshake_low.b  # 22 and 27 frames
    assert strip_label([a, b], [26, 26]) == "frame 21 / 26"  # A holds its last frame
    assert strip_label([a, b], [3, 3]) == "frame 3 / 3"


def test_strips_show_the_touching_frame_of_an_instantaneous_contact():
    from data_synth import scenarios
    from mhvlib.editing import edit_pair
    from mhvlib.viz.edit_view import strip_frames

    sc = scenarios.punch(seed=0, resolution=35)  # C+,0 then C0,−: touching at frame 6
    r = edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, *sc.interests, sc.lateral)
    touch = r.segments[0].stop
    picks = strip_frames(r, 4)
    assert touch in picks.tolist() and len(picks) == 4
    assert picks[0] == 0 and picks[-1] == r.n_output_frames - 1


def test_the_side_view_looks_across_the_pair_towards_the_hands():
    from data_synth.toy import ARM, arm_swing
    from mhvlib.transforms import Rt_to_T, rotation_z
    from mhvlib.viz import side_view

    a = arm_swing([30.0, 40.0])
    b = arm_swing([30.0, 40.0]).transformed(Rt_to_T(np.eye(3), np.array([1.2, 0.0, 0.0])))
    hands = [[ARM.vertex_mask(f, v.skeleton) for f in v.frames] for v in (a, b)]
    view = side_view([a, b], [[0, 0], [1, 1]], hands)  # the hands hang at y = -0.2
    np.testing.assert_allclose(view, (0.0, -1.0, 0.3), atol=1e-12)
    turned = [x.transformed(Rt_to_T(rotation_z(np.pi), np.zeros(3))) for x in (a, b)]
    hands = [[ARM.vertex_mask(f, x.skeleton) for f in x.frames] for x in turned]
    np.testing.assert_allclose(side_view(turned, [[0, 0]], hands), (0.0, 1.0, 0.3), atol=1e-9)
    assert side_view([a]) == (0.35, -1.0, 0.3)  # one video: the default view


def test_plot_mhv_shows_the_volumes_and_the_faces_apart_with_a_legend():
    import matplotlib.pyplot as plt

    from mhvlib.viz import plot_mhv

    m = _mhv()
    fig = plot_mhv(m, envelope(m, spacing=0.01), [contact_points(m, "0", lateral="palm")],
                   size=200)
    left, right = (ax.images[0].get_array() for ax in fig.axes[:2])
    assert left.shape == right.shape and min(left.shape[:2]) < 200  # one crop of the margin
    for img in (left, right):
        assert (np.asarray(img) < 245).any(axis=2).mean() > 0.05
    assert len(fig.axes[2].lines) >= m.n_discs  # every disc's outline, looking down the axis
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[:2] == ["frame 0 (first)", "frame 5 (last)"]
    assert {"+ face", "\u2212 face", "0 face", "contact points (0 face)"} <= set(labels)
    plt.close(fig)


def test_plot_ik_disc_puts_the_solved_contact_point_on_its_target(handshake_low):
    import matplotlib.pyplot as plt

    from mhvlib.editing import Editor
    from mhvlib.viz import plot_ik_disc

    sc = handshake_low
    ed = Editor.from_videos(sc.videos, sc.interests, sc.lateral)
    st, mo = ed.posture(0, sc.commands), ed.motion(0, sc.commands, 13)
    dp = mo.poses[0][6]
    assert dp.start is not None and dp.residual < 1e-6
    fig = plot_ik_disc(sc.a.skeleton, dp.start, dp.pose, st.tracks[0], dp.source,
                       mo.targets[0][6], sc.interests[0].main_indices(sc.a.skeleton))
    lines = {ln.get_label(): ln for ln in fig.axes[0].lines}
    star = np.array(lines["contact target"].get_xydata())[0]
    squares = [np.array(ln.get_xydata())[0] for ln in fig.axes[0].lines
               if ln.get_marker() == "s" and len(ln.get_xdata())]
    assert len(squares) == 2
    np.testing.assert_allclose(squares[1], star, atol=1e-6)  # after IK: on the target
    assert np.linalg.norm(squares[0] - star) > 1e-3  # where it started: elsewhere
    plt.close(fig)


def test_contact_closeups_frame_the_hands_at_contact_frames(handshake_edit):
    from mhvlib.viz import contact_closeups

    img = contact_closeups(handshake_edit, n=3, size=(120, 100))
    assert img.shape == (100, 360, 3)
    for k in range(3):  # the highlighted hands fill a good part of every close view
        pic = img[:, 120 * k:120 * (k + 1)].astype(int)
        red = (pic[..., 0] > pic[..., 1] + 50) & (pic[..., 0] > pic[..., 2] + 50)  # shaded red
        assert red.mean() > 0.05


def test_surface_source_view_shows_the_source_beside_the_generated_mesh(handshake_low):
    from mhvlib.editing import Editor
    from mhvlib.viz import surface_source_view

    sc = handshake_low
    ed = Editor.from_videos(sc.videos, sc.interests, sc.lateral)
    made = ed.surface(0, sc.commands, 13).frames[1][6]
    img = surface_source_view(ed.position(sc.commands).videos[1], made, sc.interests[1],
                              size=(120, 100))
    assert img.shape == (100, 240, 3)
    for pic in (img[:, :120], img[:, 120:]):  # the highlighted arm in both
        pic = pic.astype(int)
        assert ((pic[..., 0] > pic[..., 1] + 50) & (pic[..., 0] > pic[..., 2] + 50)).mean() > 0.01
    assert np.abs(img[:, :120].astype(int) - img[:, 120:]).mean() > 1  # another pose


def test_inside_closeups_mark_the_vertices_inside_the_other_body(handshake_edit):
    from mhvlib.metrics import penetration_depth
    from mhvlib.viz import contact_closeups

    img = contact_closeups(handshake_edit, n=2, size=(160, 140), show="inside")
    assert img.shape == (140, 320, 3)
    deep = [penetration_depth(handshake_edit.a.frames[k], handshake_edit.b.frames[k])
            for k in handshake_edit.contact_frames]
    assert max(deep) > 0.005  # the coarse test hands pass into each other...
    pic = img.astype(int)
    red = (pic[..., 0] > 180) & (pic[..., 1] < 80) & (pic[..., 2] < 80)
    assert red.sum() > 20  # ...and the dots show where
    with pytest.raises(ParameterError, match="show"):
        contact_closeups(handshake_edit, show="everything")


def test_the_feet_seen_from_above_follow_the_edit(handshake_edit):
    import matplotlib.pyplot as plt

    from mhvlib.physical import foot_joints
    from mhvlib.viz import plot_feet

    fig = plot_feet(handshake_edit, 1)
    ax = fig.axes[0]
    feet = foot_joints(handshake_edit.b.skeleton)
    P = handshake_edit.b.joint_positions()[:, feet]
    drawn = [ln.get_xydata() for ln in ax.lines if len(ln.get_xydata()) == len(P)]
    assert any(np.allclose(d, P[:, 0, :2]) for d in drawn)  # the edit's right foot path
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("edit: skates 0%") for t in labels), labels
    with pytest.raises(ParameterError):
        plot_feet(handshake_edit, 2)
    plt.close(fig)


def test_the_jerk_plot_draws_each_performers_acceleration_change(handshake_edit):
    import matplotlib.pyplot as plt

    from mhvlib.physical import acceleration_change
    from mhvlib.segmentation import interest_trajectory
    from mhvlib.viz import plot_boundary_jerk

    fig = plot_boundary_jerk(handshake_edit)
    ax = fig.axes[0]
    for video, interest in zip(handshake_edit.edited, handshake_edit.interests):
        frames, change = acceleration_change(interest_trajectory(video, interest))
        curve = np.stack([frames, change * 1e3], 1)
        assert any(ln.get_xydata().shape == curve.shape and np.allclose(ln.get_xydata(), curve)
                   for ln in ax.lines)
    bounds = [s.start for s in handshake_edit.segments[1:]]
    verticals = [ln for ln in ax.lines if np.ptp(ln.get_xdata()) == 0 and len(ln.get_xdata())]
    assert sorted({float(ln.get_xdata()[0]) for ln in verticals}) == [float(b) for b in bounds]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(labels) == 2 and all("x the largest inside" in t for t in labels)
    plt.close(fig)


def test_a_kept_window_renders_each_picture_anew_and_as_a_new_window_would(handshake_low):
    from mhvlib.viz import FrameRenderer

    videos = [handshake_low.a, handshake_low.b]
    with FrameRenderer((120, 100)) as window:
        first = window.render(videos, [0, 0], title="frame 0")
        later = window.render(videos, [10, 10], title="frame 10")
        again = window.render(videos, [0, 0], title="frame 0")
    assert np.abs(later.astype(int) - first).mean() > 1.0  # not the last picture again
    np.testing.assert_array_equal(again, first)
    alone = render_frames(videos, [10, 10], size=(120, 100), title="frame 10")
    assert np.abs(alone.astype(int) - later).mean() < 0.5


def test_a_kept_windows_bodies_skeletons_and_marks_do_not_outlive_their_picture(handshake_low):
    """The window keeps each body's actor and hands it the next mesh: after pictures of two
    bodies with skeletons and marks, a picture of one body alone is a new window's (the
    second body hidden, the skeleton and the marks gone), and two bodies again are too."""
    from mhvlib.viz import FrameRenderer

    a, b = handshake_low.a, handshake_low.b
    with FrameRenderer((120, 100)) as window:
        window.render([a, b], [3, 3], show_skeleton=True, marks=a.frames[3].vertices[:5])
        one = window.render([a], [5], title="one")
        two = window.render([a, b], [7, 7], title="two")
        assert len(window._bodies) == 2
    for got, videos, idx, title in ((one, [a], [5], "one"), (two, [a, b], [7, 7], "two")):
        alone = render_frames(videos, idx, size=(120, 100), title=title)
        assert np.abs(alone.astype(int) - got).mean() < 0.05
        assert (np.abs(alone.astype(int) - got).max(axis=2) > 0).mean() < 0.002


def test_strips_and_pictures_drawn_in_one_kept_window_of_changing_size(handshake_low):
    """A caller's window (``window=``, as mhv reproduce passes one) is resized for each use,
    left open, and draws what new windows draw."""
    from mhvlib.viz import FrameRenderer

    videos = [handshake_low.a, handshake_low.b]
    with FrameRenderer((90, 80)) as window:
        strip = frame_strip(videos, n=2, size=(120, 100), window=window)
        bones = render_frames([videos[0]], [0], colour_by_bone=True, size=(70, 90),
                              window=window)
        assert window._pl is not None and window.size == (70, 90)  # still open
    assert strip.shape == (100, 240, 3) and bones.shape == (90, 70, 3)
    alone = frame_strip(videos, n=2, size=(120, 100))
    assert np.abs(alone.astype(int) - strip).mean() < 0.5
    alone = render_frames([videos[0]], [0], colour_by_bone=True, size=(70, 90))
    assert np.abs(alone.astype(int) - bones).mean() < 0.5


def test_the_normals_plot_draws_each_edits_angles_per_contact_frame(handshake_edit):
    import matplotlib.pyplot as plt

    from mhvlib.metrics import contact_normal_angles, edit_report
    from mhvlib.viz import plot_contact_normals

    angles = contact_normal_angles(handshake_edit)
    report = edit_report(handshake_edit)["physical"]["contact_normal_angle_deg"]
    np.testing.assert_allclose(angles, report, atol=0.005)  # the report rounds to 0.01
    fig = plot_contact_normals({"one": handshake_edit, "again": handshake_edit}, limit=25)
    ax = fig.axes[0]
    curves = [ln for ln in ax.lines if len(ln.get_xdata()) == len(angles)]
    assert len(curves) == 2
    np.testing.assert_allclose(curves[0].get_xydata(),
                               np.stack([handshake_edit.contact_frames, angles], 1))
    assert any(np.allclose(ln.get_ydata(), 25) for ln in ax.lines)  # the dashed limit
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0].startswith("one: median") and f"max {angles.max():.1f}°" in labels[0]
    plt.close(fig)
    with pytest.raises(ParameterError, match="at least one"):
        plot_contact_normals({})


def test_the_gap_plot_has_minor_grid_lines_unless_asked_not_to():
    """The report's gap figure has grid lines between the decades; the editor panel's leaves
    them out (minor=False), which halves its drawing time; the data drawn is the same."""
    import matplotlib.ticker as mt

    from mhvlib.viz.edit_view import plot_contact_gap

    rep = {"commands": ["C0,0"],
           "after": {"frames": [0, 1, 2], "contact_gap_mm": [0.1, 0.2, 3.0],
                     "max_contact_gap_mm": 3.0}}
    full, light = plot_contact_gap(rep), plot_contact_gap(rep, minor=False)
    for fig in (full, light):
        fig.canvas.draw()
    ax_f, ax_l = full.axes[0], light.axes[0]
    assert ax_f.get_yscale() == ax_l.get_yscale() == "log"
    minor_f = [t for t in ax_f.yaxis.get_minor_ticks() if t.gridline.get_visible()]
    assert len(minor_f) >= 8  # 2..9 in a decade at least
    assert isinstance(ax_l.yaxis.get_minor_locator(), mt.NullLocator)
    assert not [t for t in ax_l.yaxis.get_minor_ticks() if t.gridline.get_visible()
                and ax_l.get_ylim()[0] <= t.get_loc() <= ax_l.get_ylim()[1]]
    np.testing.assert_array_equal(ax_f.lines[0].get_ydata(), ax_l.lines[0].get_ydata())


def test_plot_lean_draws_the_torso_and_the_held_bones():
    from mhvlib.viz import plot_lean

    lean = {"torso_deg": np.full(5, 4.0), "held_mm": np.array([[0.0], [1e-4], [2e-4], [0], [0]]),
            "held_deg": np.zeros((5, 1)), "bones": ["r_wrist"]}
    fig = plot_lean(lean, gaps_mm=[50.0, 10.0, 1.0, 0.0, 0.0])
    left, right = fig.axes
    np.testing.assert_allclose(left.lines[0].get_ydata(), 4.0)
    assert right.get_yscale() == "log" and len(right.lines) == 2
    assert "max 2.0e-04 mm" in right.lines[0].get_label()
    assert right.lines[1].get_ydata()[-1] == 1e-6  # 0 drawn at the floor


def test_downsample_is_the_rounded_mean_of_each_block():
    from mhvlib.viz.render import downsample

    rng = np.random.default_rng(8)
    img = rng.integers(0, 256, size=(12, 9, 3), dtype=np.uint8)
    for f in (1, 2, 3):
        h, w = 12 // f, 9 // f
        mean = img[:h * f, :w * f].reshape(h, f, w, f, 3).astype(float).mean(axis=(1, 3))
        np.testing.assert_array_equal(downsample(img, f), np.floor(mean + 0.5))
    assert downsample(np.full((4, 4, 3), 255, np.uint8), 2).max() == 255  # no overflow


def test_supersampled_pictures_match_single_sampled_ones_but_for_their_edges(high_five_low):
    """The default (SUPERSAMPLE x SUPERSAMPLE samples a pixel) against one sample a pixel:
    the same picture, the difference only where edges are smoothed; a caption the same size
    either way; supersample 0 refused."""
    from mhvlib.viz import FrameRenderer

    videos = [high_five_low.a, high_five_low.b]
    with FrameRenderer((120, 160)) as fine, FrameRenderer((120, 160), supersample=1) as coarse:
        a = fine.render(videos, [0, 0], title="frame 0")
        b = coarse.render(videos, [0, 0], title="frame 0")
    assert a.shape == b.shape == (160, 120, 3)
    diff = np.abs(a.astype(int) - b).max(axis=2)
    assert np.mean(diff > 40) < 0.03  # edges only
    ink = [np.nonzero(im[:20].min(axis=2) < 128) for im in (a, b)]  # the caption's pixels
    assert abs(np.ptp(ink[0][1]) - np.ptp(ink[1][1])) <= 2
    with pytest.raises(ParameterError, match="supersample"):
        FrameRenderer(supersample=0)


def test_save_image_writes_the_pixels_and_refuses_what_is_not_a_picture(tmp_path):
    from PIL import Image

    from mhvlib.viz import save_image

    img = np.random.default_rng(9).integers(0, 256, size=(20, 30, 3), dtype=np.uint8)
    save_image(img, tmp_path / "a.png")
    np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "a.png")), img)
    save_image(img / 255.0, tmp_path / "b.png")
    np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "b.png")), img)
    for bad in (img[..., 0], img * 2.0, img.astype(np.int32)):
        with pytest.raises(ParameterError):
            save_image(bad, tmp_path / "c.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.png"]
