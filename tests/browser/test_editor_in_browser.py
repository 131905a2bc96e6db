"""The editor widget driven in a real browser: JupyterLab, notebook 04, headless Chromium.

What a learner does: open notebook 04, run every cell, move an ``N_i`` slider and
a contact-face dropdown.  What is asserted is what they would see: the panel's
text names the new ``N_i`` and the new frame count ``Σ N_i − shared frames``, the
3D frame image and the gap plot change, a refused face change is said and the
views are marked stale, and no cell output or browser console shows an error.

Needs Debian's ``chromium`` and playwright's Python package (pointed at that
executable: playwright never downloads a browser here).  Skipped, with the
reason, only where chromium is absent outside CI; under ``CI`` (set by
``.ci/run``) a missing browser is a failure.  Screenshots go to
``artifacts/browser/`` (or ``$MHV_ARTIFACTS``).
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # the benchmarks' browser helpers, shared with this test
from benchmarks.browser import (  # noqa: E402
    cell_errors,
    jupyterlab,
    missing,
    notebook_page,
    panel_text,
    select_face,
    set_slider,
    wait_image_change,
    wait_text_change,
)

if missing() is not None:
    if os.environ.get("CI"):
        raise RuntimeError(f"the browser test cannot run in CI: {missing()}")
    pytest.skip(f"browser test skipped: {missing()}", allow_module_level=True)


@pytest.fixture(scope="module")
def artifacts() -> Path:
    out = Path(os.environ.get("MHV_ARTIFACTS", ROOT / "artifacts")) / "browser"
    out.mkdir(parents=True, exist_ok=True)
    return out


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """JupyterLab on a free localhost port, serving a copy of notebook 04."""
    with jupyterlab(tmp_path_factory.mktemp("lab")) as served:
        yield served


def test_editor_panel_in_jupyterlab(lab, artifacts):
    url, token = lab
    console_errors: list[str] = []
    with notebook_page(url, token, console_errors) as page:  # every cell run, none failed
        try:
            assert not cell_errors(page)
            page.screenshot(path=str(artifacts / "01_all_cells_run.png"), full_page=False)

            panel = page.locator(".widget-vbox").filter(has=page.locator(".mhv-panel-text")).last
            panel.scroll_into_view_if_needed()
            before = panel_text(page)
            assert "N = 13" in before and "23 frames (Σ N_i − 1 shared)" in before, before

            # a frame in the middle, where N_1 changes the pose
            set_slider(page, "frame", 10)
            view, gap_plot = panel.locator(".mhv-frame-view"), panel.locator(".mhv-gap-plot")
            page.wait_for_timeout(3000)
            view_before, gap_before = view.screenshot(), gap_plot.screenshot()
            shown = panel.locator(".mhv-frame-text").inner_text()
            assert "frame 10:" in shown and "mm into each other" in shown, shown
            panel.screenshot(path=str(artifacts / "02_panel_before.png"))

            # N_1: 13 -> 14; the text says it, the frame count is Σ N_i − shared
            set_slider(page, "N_1", 14)
            after = wait_text_change(page, before)
            assert "N = 14" in after and "24 frames (Σ N_i − 1 shared)" in after, after
            assert "re-ran:" in after and "cannot edit" not in after
            wait_image_change(page, view, view_before)  # the images arrive after the text
            wait_image_change(page, gap_plot, gap_before)
            gap_before = gap_plot.screenshot()
            panel.screenshot(path=str(artifacts / "03_panel_n1_14.png"))

            # keys on a slider: three quick steps of N_1 (14 -> 13 -> 12 -> 13) make at most two
            # edits (the first step's at once, one of the last value), not one per step
            edits = int(re.search(r"edits run: (\d+)", after).group(1))
            handle = panel.locator(".widget-slider").filter(
                has=page.locator(".widget-label", has_text="N_1")).first.locator(".noUi-handle")
            handle.focus()
            for key in ("ArrowLeft", "ArrowLeft", "ArrowRight"):
                page.keyboard.press(key)
            stepped = wait_text_change(page, after)
            page.wait_for_timeout(2500)  # a further edit, if one were queued, would show by now
            stepped = panel_text(page)
            assert "segment 1: C0,0 (continuous), N = 13" in stepped, stepped
            ran = int(re.search(r"edits run: (\d+)", stepped).group(1)) - edits
            assert 1 <= ran <= 2, f"three key steps made {ran} edits, not one or two:\n{stepped}"
            after = stepped
            gap_before = gap_plot.screenshot()
            panel.screenshot(path=str(artifacts / "03b_panel_keys.png"))

            # a face change: B's leading face meets A's palm, an instantaneous contact
            select_face(page, panel, "B face 1", "+")
            accepted = wait_text_change(page, after)
            assert "segment 1: C0,+ (instantaneous)" in accepted, accepted
            assert "re-ran: position" in accepted, accepted  # a first face moves A again
            wait_image_change(page, gap_plot, gap_before)
            panel.screenshot(path=str(artifacts / "04_panel_face_changed.png"))

            # faces that cannot touch: refused, said in red, the views marked stale
            select_face(page, panel, "B face 2", "-")
            both_minus = wait_text_change(page, accepted)
            select_face(page, panel, "A face 2", "-")
            refused = wait_text_change(page, both_minus)
            assert "cannot edit" in refused and "point the same way" in refused, refused
            assert "last edit that ran" in refused, refused
            for img in (view, gap_plot):
                style = img.evaluate("e => getComputedStyle(e).borderTopStyle")
                assert style == "dashed", f"refused change, but a view is not marked: {style}"
            red = panel.locator(".mhv-panel-text span[style*='c62828']").all_inner_texts()
            assert any("cannot edit" in t for t in red), red
            panel.screenshot(path=str(artifacts / "05_panel_refused.png"))
        finally:
            page.screenshot(path=str(artifacts / "06_end.png"))
    assert not console_errors, "browser console errors:\n" + "\n".join(console_errors[:20])
