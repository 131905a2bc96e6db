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
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = "04_handshake_C00.ipynb"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
RUN_TIMEOUT_MS = 300_000  # the whole notebook (about 25 s here) on a slow, busy machine
EDIT_TIMEOUT_MS = 120_000


def _missing() -> str | None:
    if CHROMIUM is None:
        return "Debian's chromium is not installed (apt-get install chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright's Python package is not installed (pip install playwright)"
    return None


if _missing() is not None:
    if os.environ.get("CI"):
        raise RuntimeError(f"the browser test cannot run in CI: {_missing()}")
    pytest.skip(f"browser test skipped: {_missing()}", allow_module_level=True)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def artifacts() -> Path:
    out = Path(os.environ.get("MHV_ARTIFACTS", ROOT / "artifacts")) / "browser"
    out.mkdir(parents=True, exist_ok=True)
    return out


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """JupyterLab on a free localhost port, serving a copy of notebook 04 (the repository's
    file is never written: JupyterLab would save outputs into it)."""
    work = tmp_path_factory.mktemp("lab")
    shutil.copy(ROOT / "notebooks" / NOTEBOOK, work / NOTEBOOK)
    port, token = _free_port(), "mhvlib-browser-test"
    # user settings of this run only: every cell in the page (no windowing), no news toast
    settings = work / "settings"
    for plugin, value in (("notebook-extension/tracker", '{"windowingMode": "none"}'),
                          ("apputils-extension/notification", '{"fetchNews": "false"}')):
        f = settings / "@jupyterlab" / f"{plugin}.jupyterlab-settings"
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(value)
    env = dict(os.environ, MPLBACKEND="Agg", JUPYTERLAB_SETTINGS_DIR=str(settings),
               JUPYTERLAB_WORKSPACES_DIR=str(work / "workspaces"),
               VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow",
               JUPYTER_CONFIG_DIR=str(work / "config"), JUPYTER_RUNTIME_DIR=str(work / "rt"))
    log = open(work / "lab.log", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", f"--port={port}",
         "--ServerApp.ip=127.0.0.1", "--allow-root", f"--IdentityProvider.token={token}",
         f"--ServerApp.root_dir={work}", "--LabApp.news_url=",
         "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"],
        cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(120):
            try:
                urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=2)
                break
            except OSError:
                if proc.poll() is not None:
                    raise RuntimeError("JupyterLab exited: "
                                       + (work / "lab.log").read_text()[-2000:]) from None
                time.sleep(0.5)
        else:
            raise RuntimeError("JupyterLab did not answer in 60 s: "
                               + (work / "lab.log").read_text()[-2000:])
        yield url, token
    finally:
        proc.terminate()
        try:
            proc.wait(20)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


def _panel_text(page) -> str:
    return page.locator(".mhv-panel-text").first.inner_text()


def _wait_text_change(page, old: str, timeout_ms: int = EDIT_TIMEOUT_MS) -> str:
    deadline = time.monotonic() + timeout_ms / 1000
    while time.monotonic() < deadline:
        text = _panel_text(page)
        if text != old:
            return text
        page.wait_for_timeout(250)
    raise AssertionError(f"the panel's text did not change in {timeout_ms / 1000:.0f} s:\n{old}")


def _set_slider(page, label: str, value: int) -> None:
    """Type ``value`` into the slider's readout, as a learner may (one change, one edit)."""
    slider = page.locator(".widget-slider").filter(
        has=page.locator(".widget-label", has_text=label)).first
    readout = slider.locator(".widget-readout")
    readout.click()
    page.keyboard.press("Control+A")
    page.keyboard.type(str(value))
    page.keyboard.press("Enter")


def _select_face(page, panel, label: str, face: str) -> None:
    select = panel.locator(".widget-dropdown").filter(
        has=page.locator(".widget-label", has_text=label)).first.locator("select")
    start = {"+": "+", "-": "−", "0": "0"}[face]  # the dropdown shows the paper's minus
    label = next(t for t in select.locator("option").all_inner_texts() if t.startswith(start))
    select.select_option(label=label)


def _wait_image_change(page, image, old: bytes, timeout_ms: int = EDIT_TIMEOUT_MS) -> None:
    deadline = time.monotonic() + timeout_ms / 1000
    while time.monotonic() < deadline:
        if image.screenshot() != old:
            return
        page.wait_for_timeout(500)
    raise AssertionError(f"the image did not change in {timeout_ms / 1000:.0f} s")


def _cell_errors(page) -> list[str]:
    texts = page.locator(".jp-OutputArea-output[data-mime-type="
                         "'application/vnd.jupyter.stderr']").all_inner_texts()
    return [t for t in texts if "Traceback" in t or "Error" in t]


def _run_all_cells(page) -> None:
    """Run > Run All Cells once the kernel is idle, and wait until every cell has run.

    A click while the kernel is still connecting can be dropped without a word, so the
    click is repeated (3 times at most) until the first code cell shows it ran or runs.
    """
    page.get_by_text("Python 3 (ipykernel) | Idle").first.wait_for(timeout=180_000)
    prompts = page.locator(".jp-CodeCell .jp-InputPrompt")
    for _ in range(3):
        page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
        page.locator(".lm-Menu-itemLabel").get_by_text("Run All Cells", exact=True).click()
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not re.search(r"\[(\*|\d+)\]",
                                                             prompts.first.inner_text()):
            page.wait_for_timeout(250)
        if re.search(r"\[(\*|\d+)\]", prompts.first.inner_text()):
            break
    else:
        raise AssertionError("Run All Cells did not start the notebook (3 tries)")
    deadline = time.monotonic() + RUN_TIMEOUT_MS / 1000
    while time.monotonic() < deadline:
        assert not _cell_errors(page), f"a cell failed:\n{_cell_errors(page)[0][-3000:]}"
        texts = prompts.all_inner_texts()
        if all(re.search(r"\[\d+\]", t) for t in texts):
            return
        page.wait_for_timeout(500)
    raise AssertionError(f"the notebook did not finish in {RUN_TIMEOUT_MS / 1000:.0f} s")


def test_editor_panel_in_jupyterlab(lab, artifacts):
    from playwright.sync_api import sync_playwright

    url, token = lab
    console_errors: list[str] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM,
                                     args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.on("console", lambda m: console_errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: console_errors.append(f"page error: {e}"))
        try:
            page.goto(f"{url}/lab/tree/{NOTEBOOK}?token={token}")
            page.locator(".jp-NotebookPanel").first.wait_for(timeout=120_000)
            _run_all_cells(page)
            page.screenshot(path=str(artifacts / "01_all_cells_run.png"), full_page=False)

            panel = page.locator(".widget-vbox").filter(has=page.locator(".mhv-panel-text")).last
            panel.scroll_into_view_if_needed()
            before = _panel_text(page)
            assert "N = 13" in before and "23 frames (Σ N_i − 1 shared)" in before, before

            # a frame in the middle, where N_1 changes the pose
            _set_slider(page, "frame", 10)
            view, gap_plot = panel.locator(".mhv-frame-view"), panel.locator(".mhv-gap-plot")
            page.wait_for_timeout(3000)
            view_before, gap_before = view.screenshot(), gap_plot.screenshot()
            shown = panel.locator(".mhv-frame-text").inner_text()
            assert "frame 10:" in shown and "mm into each other" in shown, shown
            panel.screenshot(path=str(artifacts / "02_panel_before.png"))

            # N_1: 13 -> 14; the text says it, the frame count is Σ N_i − shared
            _set_slider(page, "N_1", 14)
            after = _wait_text_change(page, before)
            assert "N = 14" in after and "24 frames (Σ N_i − 1 shared)" in after, after
            assert "re-ran:" in after and "cannot edit" not in after
            _wait_image_change(page, view, view_before)  # the images arrive after the text
            _wait_image_change(page, gap_plot, gap_before)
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
            stepped = _wait_text_change(page, after)
            page.wait_for_timeout(2500)  # a further edit, if one were queued, would show by now
            stepped = _panel_text(page)
            assert "segment 1: C0,0 (continuous), N = 13" in stepped, stepped
            ran = int(re.search(r"edits run: (\d+)", stepped).group(1)) - edits
            assert 1 <= ran <= 2, f"three key steps made {ran} edits, not one or two:\n{stepped}"
            after = stepped
            gap_before = gap_plot.screenshot()
            panel.screenshot(path=str(artifacts / "03b_panel_keys.png"))

            # a face change: B's leading face meets A's palm, an instantaneous contact
            _select_face(page, panel, "B face 1", "+")
            accepted = _wait_text_change(page, after)
            assert "segment 1: C0,+ (instantaneous)" in accepted, accepted
            assert "re-ran: position" in accepted, accepted  # a first face moves A again
            _wait_image_change(page, gap_plot, gap_before)
            panel.screenshot(path=str(artifacts / "04_panel_face_changed.png"))

            # faces that cannot touch: refused, said in red, the views marked stale
            _select_face(page, panel, "B face 2", "-")
            both_minus = _wait_text_change(page, accepted)
            _select_face(page, panel, "A face 2", "-")
            refused = _wait_text_change(page, both_minus)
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
            browser.close()
    assert not console_errors, "browser console errors:\n" + "\n".join(console_errors[:20])
