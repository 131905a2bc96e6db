"""The editor panel in a real browser: JupyterLab serving notebook 04, headless Chromium.

Shared by the browser test (``tests/browser``), which asserts what a learner sees, and by
the benchmark (:func:`time_panel`), which times an ``N_2`` change until the page shows it.
Needs Debian's ``chromium`` and playwright's Python package, pointed at that executable
(playwright never downloads a browser here).
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = "04_handshake_C00.ipynb"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
RUN_TIMEOUT_MS = 300_000  # the whole notebook (about 25 s here) on a slow, busy machine
EDIT_TIMEOUT_MS = 120_000


def missing() -> str | None:
    """Why the browser cannot run here, or None."""
    if CHROMIUM is None:
        return "Debian's chromium is not installed (apt-get install chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright's Python package is not installed (pip install playwright)"
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def jupyterlab(work: Path) -> Iterator[tuple[str, str]]:
    """JupyterLab on a free localhost port serving a copy of notebook 04 in ``work`` (the
    repository's file is never written: JupyterLab would save outputs into it); yields its
    URL and token."""
    work = Path(work)
    shutil.copy(ROOT / "notebooks" / NOTEBOOK, work / NOTEBOOK)
    port, token = _free_port(), "mhvlib-browser"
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


@contextlib.contextmanager
def notebook_page(url: str, token: str, console_errors: list[str] | None = None):
    """Chromium showing notebook 04 with every cell run; yields the playwright page."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM,
                                     args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        if console_errors is not None:
            page.on("console",
                    lambda m: console_errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: console_errors.append(f"page error: {e}"))
        try:
            page.goto(f"{url}/lab/tree/{NOTEBOOK}?token={token}")
            page.locator(".jp-NotebookPanel").first.wait_for(timeout=120_000)
            run_all_cells(page)
            yield page
        finally:
            browser.close()


def panel_text(page) -> str:
    return page.locator(".mhv-panel-text").first.inner_text()


def wait_text_change(page, old: str, timeout_ms: int = EDIT_TIMEOUT_MS) -> str:
    deadline = time.monotonic() + timeout_ms / 1000
    while time.monotonic() < deadline:
        text = panel_text(page)
        if text != old:
            return text
        page.wait_for_timeout(250)
    raise AssertionError(f"the panel's text did not change in {timeout_ms / 1000:.0f} s:\n{old}")


def set_slider(page, label: str, value: int) -> None:
    """Type ``value`` into the slider's readout, as a learner may (one change, one edit)."""
    slider = page.locator(".widget-slider").filter(
        has=page.locator(".widget-label", has_text=label)).first
    readout = slider.locator(".widget-readout")
    readout.click()
    page.keyboard.press("Control+A")
    page.keyboard.type(str(value))
    page.keyboard.press("Enter")


def select_face(page, panel, label: str, face: str) -> None:
    select = panel.locator(".widget-dropdown").filter(
        has=page.locator(".widget-label", has_text=label)).first.locator("select")
    start = {"+": "+", "-": "−", "0": "0"}[face]  # the dropdown shows the paper's minus
    label = next(t for t in select.locator("option").all_inner_texts() if t.startswith(start))
    select.select_option(label=label)


def wait_image_change(page, image, old: bytes, timeout_ms: int = EDIT_TIMEOUT_MS) -> None:
    deadline = time.monotonic() + timeout_ms / 1000
    while time.monotonic() < deadline:
        if image.screenshot() != old:
            return
        page.wait_for_timeout(500)
    raise AssertionError(f"the image did not change in {timeout_ms / 1000:.0f} s")


def cell_errors(page) -> list[str]:
    texts = page.locator(".jp-OutputArea-output[data-mime-type="
                         "'application/vnd.jupyter.stderr']").all_inner_texts()
    return [t for t in texts if "Traceback" in t or "Error" in t]


def run_all_cells(page) -> None:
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
        assert not cell_errors(page), f"a cell failed:\n{cell_errors(page)[0][-3000:]}"
        texts = prompts.all_inner_texts()
        if all(re.search(r"\[\d+\]", t) for t in texts):
            return
        page.wait_for_timeout(500)
    raise AssertionError(f"the notebook did not finish in {RUN_TIMEOUT_MS / 1000:.0f} s")


_SHOWN = """(sels) => [document.querySelector('.mhv-panel-text').innerText,
                     ...sels.map(sel => [...document.querySelectorAll(sel + ' img, img' + sel)]
                                       .map(e => e.getAttribute('src')).pop())]"""


def time_panel(work: Path, values: tuple[int, ...] = (12, 11), frame: int | None = None,
               repeat: int = 6) -> list[float]:
    """Seconds from setting ``N_2`` in the browser until the panel shows the new edit: its
    text and the gap and disc plots changed (and the 3D view, when ``frame`` is a frame of
    segment 2), one per change, alternating ``values``, a second apart.

    The text and the images' ``src`` (a new PNG is a new blob URL) are read in one call
    every 5 ms or so, which costs the page next to nothing; the time includes the kernel's
    edit, drawing, the messages to the browser and its decoding of the PNGs.
    """
    out: list[float] = []
    with jupyterlab(work) as (url, token), notebook_page(url, token) as page:
        panel = page.locator(".widget-vbox").filter(has=page.locator(".mhv-panel-text")).last
        panel.scroll_into_view_if_needed()
        if frame is not None:
            set_slider(page, "frame", frame)
            page.wait_for_timeout(3000)
        watched = [".mhv-gap-plot", ".mhv-disc-plot"]
        if frame is not None:  # a frame of segment 2: its 3D view changes too
            watched.append(".mhv-frame-view")
        for k in range(repeat + 1):  # the first change is a warm-up (its edit is not cached)
            # a second to look at the result first: a change within the panel's debounce
            # time (0.3 s) of the last edit waits for it, as part of a burst of changes
            page.wait_for_timeout(1000)
            before = page.evaluate(_SHOWN, watched)
            slider = page.locator(".widget-slider").filter(
                has=page.locator(".widget-label", has_text="N_2")).first
            slider.locator(".widget-readout").click()  # typed in, as set_slider does ...
            page.keyboard.press("Control+A")
            page.keyboard.type(str(values[k % len(values)]))
            t0 = time.perf_counter()
            page.keyboard.press("Enter")  # ... and timed from the key that sends it
            deadline = t0 + EDIT_TIMEOUT_MS / 1000
            while time.perf_counter() < deadline:  # one call a look: text and sources
                now = page.evaluate(_SHOWN, watched)
                if all(a != b for a, b in zip(now, before)):
                    break
                page.wait_for_timeout(5)
            else:
                raise AssertionError("the panel did not show the N_2 change in "
                                     f"{EDIT_TIMEOUT_MS / 1000:.0f} s")
            if k:
                out.append(time.perf_counter() - t0)
    return out
