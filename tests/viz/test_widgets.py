"""The editor panel's update logic, driven through every control without a browser."""

import io

import numpy as np
import pytest

from mhvlib.editing import Editor
from mhvlib.viz.widgets import Controls, EditorPanel, apply_controls, controls_for


@pytest.fixture(scope="module")
def editor(handshake_low):
    sc = handshake_low
    return Editor.from_videos(sc.videos, sc.interests, sc.lateral)


def test_kept_captured_contact_points_give_the_same_gaps(handshake_low):
    from mhvlib.metrics import contact_gaps

    sc = handshake_low
    editor = Editor.from_videos(sc.videos, sc.interests, sc.lateral)  # its own cache
    kept = {}
    for ns in ((13, 11), (13, 12), (14, 12)):  # N_i changes: the captured points stay
        st = apply_controls(editor, Controls(ns, (("0", "0"), ("0", "0"))), originals=kept)
        fresh = contact_gaps(st.result)
        for mode, gaps in fresh.items():
            np.testing.assert_array_equal(st.gaps[mode], gaps)
    assert len(kept) == 1
    st = apply_controls(editor, Controls((13, 12), (("0", "+"), ("0", "-"))), originals=kept)
    assert len(kept) == 2  # other faces, other contact points
    np.testing.assert_array_equal(st.gaps["simultaneous"],
                                  contact_gaps(st.result)["simultaneous"])


def test_apply_controls_through_every_control(editor, handshake_low):
    c = controls_for(handshake_low.commands, handshake_low.disc_counts)
    assert c == Controls((13, 11), (("0", "0"), ("0", "0")))
    st = apply_controls(editor, c)
    assert len(st.result.a) == 13 + 11 - 1 and "C0,0 (continuous)" in st.text
    assert st.gaps["after"].max() < 0.005 and st.gaps["simultaneous"].max() > 0.05
    # N_2: only segment 2's motion and surface re-run
    st = apply_controls(editor, Controls((13, 12), (("0", "0"), ("0", "0"))))
    assert st.ran == ("motion 2", "surface 2") and len(st.result.a) == 13 + 12 - 1
    # N_1
    st = apply_controls(editor, Controls((15, 12), (("0", "0"), ("0", "0"))))
    assert st.ran == ("motion 1", "surface 1") and len(st.result.a) == 15 + 12 - 1
    # a face of segment 2: posture, motion and surface of segment 2
    st = apply_controls(editor, Controls((15, 12), (("0", "+"), ("0", "-"))))
    assert st.ran == ("posture 2", "motion 2", "surface 2")  # A presses B's hand down: C+,−
    assert "C+,− (continuous)" in st.text and len(st.result.a) == 15 + 12 - 1
    assert st.gaps["after"].max() < 0.005
    # weights
    st = apply_controls(editor, Controls((15, 12), (("0", "0"), ("0", "0")), motion_lambda=0.1))
    assert set(st.ran) == {"motion 1", "surface 1", "motion 2", "surface 2"}
    st = apply_controls(editor, Controls((15, 12), (("0", "0"), ("0", "0")),
                                         lambdas=(1.0, 2.0, 10.0, 10.0)))
    assert "posture 1" in st.ran and "position" not in st.ran
    st = apply_controls(editor, Controls((15, 12), (("0", "0"), ("0", "0")), skip_posture=True))
    assert "posture 1" in st.ran
    # facing and clearance reach the edit: posture onwards runs again, position does not
    st = apply_controls(editor, Controls((15, 12), (("0", "0"), ("0", "0")), facing=10.0,
                                         clearance_iter=3))
    assert st.result.params.posture.facing == 10.0 and st.result.params.clearance_iter == 3
    assert "posture 1" in st.ran and "position" not in st.ran
    back = controls_for(handshake_low.commands, (15, 12), st.result.params)
    assert (back.facing, back.clearance_iter) == (10.0, 3)
    # choices that cannot be edited are reported, not raised
    st = apply_controls(editor, Controls((20, 12), (("0", "0"), ("0", "0"))))
    assert st.result is None and "[12, 16]" in st.error
    st = apply_controls(editor, Controls((15, 12), (("0", "-"), ("0", "-"))))  # both tops face up
    assert st.result is None and "point the same way" in st.error


def test_panel_widgets_update_in_place(handshake_low):
    sc = handshake_low
    editor = Editor.from_videos(sc.videos, sc.interests, sc.lateral)  # a fresh cache
    panel = EditorPanel(editor, controls_for(handshake_low.commands, handshake_low.disc_counts),
                        size=(160, 140))
    assert panel.frame.max == 22 and len(panel.view.value) > 1000
    assert len(panel.gap_plot.value) > 1000 and len(panel.disc_plot.value) > 1000
    before = panel.view.value
    panel.sliders[1].value = 12  # as a user dragging N_2
    assert panel.state.ran == ("motion 2", "surface 2") and panel.frame.max == 23
    panel.frame.value = 20
    assert panel.view.value != before
    panel.faces[0][1].value = "+"
    assert "C+,0 (instantaneous)" in panel.text.value  # A's moving hand meets B's palm
    panel.faces[1][1].value = "-"
    assert "C+,− (continuous)" in panel.text.value
    panel.lambdas[0].value = 2.0
    assert "posture 1" in panel.state.ran
    panel.facing.value = 10.0  # the palms turned to face (§5.6)
    assert panel.state.result.params.posture.facing == 10.0 and "posture 1" in panel.state.ran
    panel.clearance.value = 2
    assert panel.state.result.params.clearance_iter == 2
    # a refused change leaves the views marked as the last good edit's, until one runs again
    from mhvlib.viz.widgets import STALE

    assert panel.faces[1][1].value == "-"
    panel.faces[0][1].value = "-"  # C−,−: both trailing faces point the same way, refused
    assert panel.state.error and "point the same way" in panel.state.error
    assert panel.view.layout.border == STALE and "still show" in panel.text.value
    panel.faces[0][1].value = "+"
    assert panel.state.result is not None and panel.view.layout.border is None
    assert panel.sliders[0].min == 12 and panel.sliders[0].max == 16


def test_the_panel_colours_what_fails(editor, handshake_low):
    from mhvlib.viz.widgets import text_html

    st = apply_controls(editor, controls_for(handshake_low.commands, handshake_low.disc_counts))
    assert st.verdict is not None and "verdict:" in st.text
    html = text_html("verdict: NOT GOOD\n  FAIL  contact gap: 56 mm\n  pass  joint change: 3 deg")
    lines = html.split("<br>")
    assert "#c62828" in lines[0] and "#c62828" in lines[1] and "#2e7d32" in lines[2]
    bad = apply_controls(editor, Controls((15, 12), (("0", "0"), ("-", "0"))))  # C0,−; C0,0
    assert bad.verdict is not None and bad.verdict.warnings  # C0,− then C0,0: apart at frame 14
    assert "WARNING" in bad.text and "#c62828" in text_html(bad.text)


def test_the_panel_says_what_the_shown_frame_measures(handshake_low):
    """Under the 3D view: the frame's penetration, judged against 5 mm, and on a contact frame
    the contact gap and the angle between the contact normals; it follows the frame slider."""
    from mhvlib.physical import penetration
    from mhvlib.viz.widgets import frame_text

    sc = handshake_low
    editor = Editor.from_videos(sc.videos, sc.interests, sc.lateral)
    panel = EditorPanel(editor, controls_for(sc.commands, sc.disc_counts), size=(120, 100))
    r = panel.state.result
    assert "frame 0:" in panel.frame_text.value and "contact frame" in panel.frame_text.value
    depths = [penetration(r.a.frames[k], r.b.frames[k])[0] for k in range(len(r.a))]
    deep = int(np.argmax(depths))
    assert depths[deep] > 0.005  # the test resolution's two-cell-thick hands
    panel.frame.value = deep
    assert f"frame {deep}:" in panel.frame_text.value and "c62828" in panel.frame_text.value
    text = frame_text(r, deep)
    assert text.startswith("FAIL") and f"{depths[deep] * 1000:.1f} mm" in text
    gap = float(r.contact_gap[list(r.contact_frames).index(deep)]) * 1000
    assert f"{gap:.2f} mm apart" in text and "° from facing squarely" in text


def test_quick_changes_in_a_running_kernel_make_one_edit(handshake_low):
    """A key held on a slider: in an event loop, the first change edits at once, the changes
    closer than debounce_s after it make one more edit, of the last value."""
    import asyncio

    sc = handshake_low
    editor = Editor.from_videos(sc.videos, sc.interests, sc.lateral)
    panel = EditorPanel(editor, controls_for(sc.commands, sc.disc_counts), size=(120, 100),
                        debounce_s=0.2)
    assert panel.edits == 1 and "edits run: 1" in panel.text.value

    async def hold_key():
        panel.sliders[0].value = 14  # on its own: edits now
        assert panel.edits == 2 and panel.state.controls.disc_counts[0] == 14
        panel.sliders[0].value = 15  # the burst goes on: these two wait for its end
        panel.sliders[0].value = 16
        await asyncio.sleep(0.05)
        assert panel.edits == 2
        await asyncio.sleep(0.6)

    asyncio.run(hold_key())
    assert panel.edits == 3 and panel.state.controls.disc_counts[0] == 16
    assert len(panel.state.result.a) == 16 + 11 - 1 and "edits run: 3" in panel.text.value


def test_an_edit_renders_the_3d_view_once(handshake_low, monkeypatch):
    """The frame scrubber moving with a shorter edit does not draw the view a second time."""
    import mhvlib.viz.render as render

    sc = handshake_low
    editor = Editor.from_videos(sc.videos, sc.interests, sc.lateral)
    panel = EditorPanel(editor, controls_for(sc.commands, sc.disc_counts), size=(120, 100))
    panel.frame.value = panel.frame.max  # the last frame: a shorter edit moves the scrubber
    calls = []
    real = render.FrameRenderer.render
    monkeypatch.setattr(render.FrameRenderer, "render",
                        lambda *a, **k: calls.append(1) or real(*a, **k))
    panel.sliders[0].value = 12  # 23 -> 22 frames
    assert panel.frame.max == 21 and panel.frame.value == 21 and len(calls) == 1


def test_a_kept_figure_redraws_as_a_new_one(handshake_low):
    """The panel empties its kept figures instead of clearing them (ticks are kept): after
    N_2 and a face changed and changed back, its pictures are pixel for pixel those of a new
    panel showing the same edit."""
    sc = handshake_low
    editor = Editor.from_videos(sc.videos, sc.interests, sc.lateral)
    panel = EditorPanel(editor, controls_for(sc.commands, sc.disc_counts), size=(120, 100))
    panel.sliders[1].value = 12
    panel.faces[0][1].value = "+"  # an instantaneous segment: other lines, other limits
    panel.faces[0][1].value = "0"
    fresh = EditorPanel(editor, panel.controls(), size=(120, 100))
    from PIL import Image

    for a, b in ((panel.gap_plot, fresh.gap_plot), (panel.disc_plot, fresh.disc_plot)):
        pa, pb = (np.asarray(Image.open(io.BytesIO(x.value)).convert("RGB")) for x in (a, b))
        assert pa.shape == pb.shape and np.array_equal(pa, pb)


def test_a_frame_the_edit_kept_is_not_drawn_or_measured_again(handshake_low, monkeypatch):
    """An N_2 change redoes segment 2 only; the frame shown from segment 1 is the same frame
    object, so under the same camera its picture and depth are kept: no render, no query.
    A frame of segment 2 is drawn and measured again."""
    import mhvlib.physical as physical
    import mhvlib.viz.edit_view as edit_view
    import mhvlib.viz.render as render

    sc = handshake_low
    editor = Editor.from_videos(sc.videos, sc.interests, sc.lateral)
    panel = EditorPanel(editor, controls_for(sc.commands, sc.disc_counts), size=(120, 100))
    renders, depths, disc_rows = [], [], []
    real_rows = edit_view.plot_disc_positions
    monkeypatch.setattr(edit_view, "plot_disc_positions",
                        lambda r, i, **k: disc_rows.append(i) or real_rows(r, i, **k))
    real_render, real_depth = render.FrameRenderer.render, physical.penetration
    monkeypatch.setattr(render.FrameRenderer, "render",
                        lambda *a, **k: renders.append(1) or real_render(*a, **k))
    monkeypatch.setattr(physical, "penetration", lambda *a, **k: depths.append(1)
                        or real_depth(*a, **k))
    shown, text = panel.view.value, panel.frame_text.value
    lo, hi = editor.disc_ranges()[1]
    other = hi if sc.disc_counts[1] != hi else lo
    assert other != sc.disc_counts[1]
    panel.sliders[1].value = other
    assert len(panel.state.result.a) == sc.disc_counts[0] + other - 1
    assert renders == [] and depths == []  # frame 0 is segment 1's: kept
    assert disc_rows == [1]  # segment 1's disc positions kept too, segment 2's drawn
    assert panel.view.value == shown and "frame 0" in panel.frame_text.value
    assert panel.frame_text.value == text
    k = panel.frame.max - 2  # a frame inside segment 2 (its last does not depend on N_2)
    panel.frame.value = k
    assert len(renders) == 1 and len(depths) == 1
    panel.sliders[1].value = sc.disc_counts[1]  # segment 2 made again: its frames are new
    assert len(renders) == 2 and len(depths) == 2
    assert panel.frame.value == k and f"frame {k}" in panel.frame_text.value
