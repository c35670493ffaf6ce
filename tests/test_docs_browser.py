"""The built documentation, opened as a reader would: headless Chromium, offline (issue 12).

Each page of ``docs/_build/html`` is loaded from disk in headless Chromium with the network
unused; the test fails on any request that fails (a console "Failed to load resource"), on any
resource that is not served by the site itself (a CDN), and on any formula left as raw TeX after
MathJax has run.  A screenshot of each page is saved under ``docs/_build/screenshots`` (a build
artefact).  Without Chromium or without a built site the test skips and says why (``.ci/run``
installs Chromium and builds the docs before the tests).
"""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "docs" / "_build" / "html"
SHOTS = ROOT / "docs" / "_build" / "screenshots"
BROWSER = next((shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)), None)
PAGES = sorted(p.name for p in SITE.glob("*.html") if p.name not in ("genindex.html", "search.html", "py-modindex.html"))

pytestmark = [
    pytest.mark.skipif(BROWSER is None, reason="headless Chromium is not installed (Debian: apt-get install chromium)"),
    pytest.mark.skipif(not PAGES, reason="the docs are not built (sphinx-build -W -b html docs docs/_build/html)"),
]

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage", "--hide-scrollbars",
         "--allow-file-access-from-files", "--virtual-time-budget=20000"]


def _chromium(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([BROWSER, *FLAGS, "--enable-logging=stderr", "--v=0", *args],
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("page", PAGES)
def test_page_loads_offline_with_every_formula_typeset(page):
    url = (SITE / page).as_uri()
    result = _chromium("--dump-dom", url)
    dom = result.stdout
    assert "</html>" in dom, f"{page}: Chromium returned no page ({result.stderr[-300:]})"
    failed = [line for line in result.stderr.splitlines() if "Failed to load resource" in line or "ERR_" in line]
    assert not failed, f"{page}: failed requests: {failed[:3]}"
    remote = re.findall(r'(?:src|href)="(https?://[^"]+\.(?:js|css|woff2?))"', dom)
    assert not remote, f"{page}: resources from outside the site: {remote[:3]}"
    # MathJax replaces each \( ... \) / \[ ... \] span by an <mjx-container>; raw TeX left in a
    # math span means the formula was not typeset.
    raw = re.findall(r'<span class="math[^"]*">\s*\\[(\[]', dom) + re.findall(r'<div class="math[^"]*">\s*<p>\s*\\\[', dom)
    assert not raw, f"{page}: {len(raw)} formula(s) left as raw TeX"
    if '<span class="math' in (SITE / page).read_text(encoding="utf-8"):
        assert "<mjx-container" in dom, f"{page}: MathJax did not run"
    SHOTS.mkdir(parents=True, exist_ok=True)
    _chromium(f"--screenshot={SHOTS / page.replace('.html', '.png')}", "--window-size=1280,1600", url)
