"""The built documentation, opened as a reader would: headless Chromium, offline, 1280 px wide.

Each page of ``docs/_build/html`` is loaded from disk in headless Chromium with the network
unused; the test fails on any request that fails (a console "Failed to load resource"), on any
resource that is not served by the site itself (a CDN), and on any formula left as raw TeX after
MathJax has run.  A copy of the page with ``page_measure.js`` added measures it once MathJax has
typeset it, and the test also fails on

* a page taller than :data:`HEIGHT_LIMIT` (folded blocks closed, as a reader first sees them; the
  few exceptions in :data:`HEIGHT_LIMITS` say why);
* a table wider than the content column, or a code block whose lines are wider than its box;
* raw JSON in a table cell (a cell, or a code block in a cell, whose text parses as a JSON
  array or object: evidence is typeset, its JSON is a download or a folded block);
* an image shown below 80 % of its natural size (its text would be unreadable);
* a heading with an internal reference (``issue 10``).

A screenshot of each site page is saved under ``docs/_build/screenshots`` (a build artefact).  Without
Chromium or without a built site the test skips and says why (``.ci/run`` installs Chromium and
builds the docs before the tests).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "docs" / "_build" / "html"
SHOTS = ROOT / "docs" / "_build" / "screenshots"
BROWSER = next((shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)), None)
#: Every page a reader opens: the site's pages and the API's module pages (not the highlighted sources).
PAGES = sorted(
    p.relative_to(SITE).as_posix()
    for p in SITE.rglob("*.html")
    if p.name not in ("genindex.html", "search.html", "py-modindex.html")
    and not p.name.startswith("_measure-")
    and p.relative_to(SITE).parts[0] in (p.name, "_generated")
)
MEASURE = Path(__file__).with_name("page_measure.js")
#: The tallest page allowed, in CSS pixels at 1280 px wide with folded blocks closed.
HEIGHT_LIMIT = 20_000
#: Pages allowed to be taller, and why: the claims' records are split by part of the paper, and the
#: Appendix's page holds the records of its 27 equations and identities (each for two sizes, its
#: evidence folded), which belong together.
HEIGHT_LIMITS = {"_generated/claims/appendix.html": 40_000}
#: The smallest scale at which an image may be shown (of its natural size).
IMAGE_SCALE_MIN = 0.8

pytestmark = [
    pytest.mark.skipif(BROWSER is None, reason="headless Chromium is not installed (Debian: apt-get install chromium)"),
    pytest.mark.skipif(not PAGES, reason="the docs are not built (sphinx-build -W -b html docs docs/_build/html)"),
]

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
    "--allow-file-access-from-files",
    "--virtual-time-budget=20000",
]


def _chromium(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [BROWSER, *FLAGS, "--enable-logging=stderr", "--v=0", *args], capture_output=True, text=True, timeout=timeout
    )


def measure(page: str) -> tuple[dict, str, str]:
    """Load an instrumented copy of ``page`` (beside it, so relative links work); its measurements,
    its DOM after the scripts ran, and Chromium's log."""
    source = SITE / page
    copy = source.with_name("_measure-" + source.name)
    script = f"<script>{MEASURE.read_text(encoding='utf-8')}</script>"
    copy.write_text(source.read_text(encoding="utf-8").replace("</body>", script + "</body>"), encoding="utf-8")
    try:
        result = _chromium("--window-size=1280,1600", "--dump-dom", copy.as_uri())
    finally:
        copy.unlink()
    found = re.findall(r'<pre id="page-measure">(.*?)</pre>', result.stdout, re.S)
    data = (
        json.loads(
            found[-1].replace("&lt;", "<").replace("&gt;", ">").replace("&nbsp;", "\u00a0").replace("&amp;", "&")
        )
        if found
        else {}
    )
    return data, result.stdout, result.stderr


@pytest.mark.parametrize("page", PAGES)
def test_page_loads_offline_with_every_formula_typeset_and_fits_its_column(page):
    url = (SITE / page).as_uri()
    sizes, dom, log = measure(page)
    assert "</html>" in dom, f"{page}: Chromium returned no page ({log[-300:]})"
    failed = [line for line in log.splitlines() if "Failed to load resource" in line or "ERR_" in line]
    assert not failed, f"{page}: failed requests: {failed[:3]}"
    remote = re.findall(r'(?:src|href)="(https?://[^"]+\.(?:js|css|woff2?))"', dom)
    assert not remote, f"{page}: resources from outside the site: {remote[:3]}"
    # MathJax replaces each \( ... \) / \[ ... \] span by an <mjx-container>; raw TeX left in a
    # math span means the formula was not typeset.
    raw = re.findall(r'<span class="math[^"]*">\s*\\[(\[]', dom) + re.findall(
        r'<div class="math[^"]*">\s*<p>\s*\\\[', dom
    )
    assert not raw, f"{page}: {len(raw)} formula(s) left as raw TeX"
    errors = re.findall(r'<mjx-merror[^>]*data-mjx-error="([^"]*)"', dom)
    assert not errors and "<mjx-merror" not in dom, f"{page}: MathJax could not typeset: {errors[:3]}"
    if '<span class="math' in (SITE / page).read_text(encoding="utf-8"):
        assert "<mjx-container" in dom, f"{page}: MathJax did not run"
    assert sizes, f"{page}: the measuring script did not report ({log[-300:]})"
    limit = HEIGHT_LIMITS.get(page, HEIGHT_LIMIT)
    assert sizes["height"] <= limit, f"{page}: {sizes['height']} px tall (limit {limit})"
    assert not sizes["wide_tables"], (
        f"{page}: tables wider than the {sizes['column']:.0f}-px column (section, px): {sizes['wide_tables'][:3]}"
    )
    assert not sizes["wide_code"], (
        f"{page}: code blocks wider than their box (section, px, box): {sizes['wide_code'][:3]}"
    )
    assert not sizes["json_cells"], f"{page}: raw JSON in table cells (section, text): {sizes['json_cells'][:3]}"
    small = [(src, pct) for src, pct in sizes["small_images"] if pct < 100 * IMAGE_SCALE_MIN]
    assert not small, f"{page}: images shown below {IMAGE_SCALE_MIN:.0%} of their size (src, %): {small[:3]}"
    internal = [h for h in sizes.get("headings", []) if re.search(r"\bissues? \d+", h)]
    assert not internal, f"{page}: headings with internal references: {internal[:3]}"
    if "/" not in page:  # a screenshot of each site page (the API's module pages are many and alike)
        SHOTS.mkdir(parents=True, exist_ok=True)
        _chromium(f"--screenshot={SHOTS / page.replace('.html', '.png')}", "--window-size=1280,1600", url)
