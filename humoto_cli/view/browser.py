"""Headless screenshots of the viewer with Debian's Chromium through playwright (never a
downloaded browser), with every request outside loopback (and ``file:``/``data:``/``blob:``)
refused and recorded."""

from __future__ import annotations

import os
import shutil
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlparse

from ..outputs import atomic_output

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]
LOCAL_SCHEMES = ("data:", "blob:", "file:")


def chromium_path() -> str | None:
    """``$HMT_CHROMIUM``, or Debian's chromium."""
    for candidate in (os.environ.get("HMT_CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium")):
        if candidate and Path(candidate).is_file():
            return candidate
    return None


@contextmanager
def local_page(width: int = 1400, height: int = 900):
    """``(page, external)``: a page whose requests outside loopback are aborted and listed in
    ``external``.  Raises ``RuntimeError`` when playwright or chromium is missing."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise RuntimeError("screenshots need playwright: pip install 'humoto-cli[screenshot]'") from None
    exe = chromium_path()
    if exe is None:
        raise RuntimeError("screenshots need Chromium (Debian: apt-get install chromium; or set HMT_CHROMIUM)")
    external: list[str] = []

    def route(r) -> None:
        url = r.request.url
        if url.startswith(LOCAL_SCHEMES) or urlparse(url).hostname in ("127.0.0.1", "localhost", "::1"):
            r.continue_()
        else:
            external.append(url)
            r.abort()

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": width, "height": height})
            page.route("**/*", route)
            yield page, external
        finally:
            browser.close()


def dismiss_notifications(page, wait_ms: int = 4000) -> None:
    """viser's "software WebGL" toast (headless Chromium renders with SwiftShader) covers the
    scene: wait for it a little, close it."""
    close = page.locator(".mantine-Notification-closeButton")
    try:
        close.first.wait_for(timeout=wait_ms)
    except Exception:  # noqa: BLE001  (no toast: hardware rendering)
        return
    for button in close.all():
        try:
            button.click(timeout=1000)
        except Exception:  # noqa: BLE001  (a toast that went away by itself)
            pass
    page.wait_for_timeout(600)  # its exit animation


def screenshot_viewer(url: str, output: Path, step_label: str, timeout_ms: int = 30000) -> list[str]:
    """Open the viewer at ``url``, wait for the scene and the GUI (``step_label`` visible),
    take a screenshot (written atomically); the refused external requests."""
    with local_page() as (page, external):
        page.goto(url)
        page.wait_for_selector("canvas", timeout=timeout_ms)
        page.get_by_text(step_label).first.wait_for(timeout=timeout_ms)
        dismiss_notifications(page)
        png = page.screenshot()
    with atomic_output(output) as tmp:
        tmp.write_bytes(png)
    return external
