"""A headless Chromium for the viewer, driven through Playwright (recording clips, and the tests).

The browser is the system's Chromium (Debian: ``apt-get install chromium``; another one can be
named with ``MMET_CHROMIUM``); Playwright's own browser download is never used. WebGL runs in
software (SwiftShader) when there is no GPU, so these flags ask for it explicitly instead of
relying on Chromium's deprecated automatic fallback.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

CHROME_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def chromium_path() -> str | None:
    """The Chromium executable: $MMET_CHROMIUM, /usr/bin/chromium, or ``chromium`` on the PATH."""
    for candidate in (os.environ.get("MMET_CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium")):
        if candidate and Path(candidate).exists():
            return candidate
    return None


def launch(playwright, profile_dir: str | Path, viewport: dict):
    """A persistent-profile headless Chromium context (a fresh ``profile_dir`` gives a clean one)."""
    executable = chromium_path()
    if executable is None:
        raise FileNotFoundError("no Chromium found (install Debian's chromium or set MMET_CHROMIUM)")
    return playwright.chromium.launch_persistent_context(str(profile_dir), executable_path=executable, headless=True,
                                                         args=CHROME_ARGS, viewport=viewport)
