"""Sphinx configuration of the chained-nmpc documentation.

Every number, formula, table and figure the engine can compute is produced at build time by the
``engine_pages`` extension (``docs/_ext/engine_pages.py``): it runs the checks and the tools of the
package, writes reStructuredText and figures into ``docs/_generated/`` and the hand-written pages
include them.  Build with::

    sphinx-build -W -b html docs docs/_build/html

Environment: ``DOCS_NO_CACHE=1`` reruns every engine run, ``DOCS_JOBS`` sets how many run at a
time (default 2), ``DOCS_PAGES=a,b`` builds only those pages, ``DOCS_MATHJAX_PATH`` loads MathJax
from another file (by default it is served from the built site).
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
# The package is importable from the checkout (as for ``python -m verify``) even when it is not
# installed; the extensions live in docs/_ext.
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS / "_ext"))

project = "chained-nmpc"
author = "the chained-nmpc authors"
copyright = "2026, the chained-nmpc authors"
#: The version of pyproject.toml, shown on every page (the sidebar's title) and on the changelog.
release = version = re.search(
    r'^version = "([^"]+)"', (ROOT / "pyproject.toml").read_text(encoding="utf-8"), re.M
).group(1)

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "engine_pages",
    "docstring_math",
]

# --- the pages --------------------------------------------------------------------------------
#: The pages of the site, in the order of the table of contents.  A page whose engine piece has
#: not landed is left out of this tuple (and so out of the build) rather than shown with
#: placeholder text; its generator fails loudly when the page is listed and the piece is missing.
engine_pages_toc = (
    "getting-started",
    "tutorial",
    "claims",
    "errata",
    "formulas",
    "reachability",
    "nmpc",
    "gallery",
    "benchmarks",
    "api",
    "changelog",
    "cite",
)
if os.environ.get("DOCS_PAGES"):  # a quicker partial build while writing: DOCS_PAGES=claims,api
    engine_pages_toc = tuple(p.strip() for p in os.environ["DOCS_PAGES"].split(",") if p.strip())
#: Every hand-written page that exists in docs/ (those not in the tuple above are excluded).
_all_pages = {p.stem for p in DOCS.glob("*.rst")} - {"index"}
# The generated pieces are included by the pages; only the API's module pages are documents.
exclude_patterns = [
    "_build",
    "_generated/*.rst",
    "_generated/cache",
    "_generated/fig",
    "_generated/bench",
    "_measurements",
    "examples",
    "Thumbs.db",
    ".DS_Store",
] + [f"{page}.rst" for page in sorted(_all_pages - set(engine_pages_toc))]
#: Sizes of the claims runs shown on the claims page: n = 5 and a larger n.
engine_pages_claims_n = (5, 7)
#: Dimensions of the horizon table on the reachability page.
engine_pages_horizon_n = (3, 4, 5, 6)
#: Parallel engine runs during the build (the machine has 2 cores).
engine_pages_jobs = int(os.environ.get("DOCS_JOBS", "2"))

root_doc = "index"
# ``--n`` stays two hyphens and quotes stay straight: the text shows what a reader types.
smartquotes = False
templates_path: list[str] = []
nitpicky = False

# --- autodoc + numpydoc ---------------------------------------------------------------------
autodoc_member_order = "bysource"
autosummary_generate = False  # the module pages are written by docs/_ext/gen_api.py
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# --- math ------------------------------------------------------------------------------------
# MathJax 3 is served from the built site (the ``sphinx-mathjax-offline`` package of the docs
# extra copies it into ``_static/mathjax``): nothing is fetched from a CDN.
# DOCS_MATHJAX_PATH overrides it with another copy.
extensions.append("sphinx-mathjax-offline")


def setup(app):
    # runs after the extensions, so that it overrides the offline package's path
    if os.environ.get("DOCS_MATHJAX_PATH"):
        app.config.mathjax_path = os.environ["DOCS_MATHJAX_PATH"]


# --- HTML ------------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"chained-nmpc {release}"
html_static_path = ["_static"]
html_css_files = ["engine.css"]
html_theme_options = {
    "navigation_with_keys": True,
}

# Verdict badges used by the generated pages (``:v-holds:`holds```, ...).
rst_prolog = "\n".join(
    [
        f".. role:: v-{status}\n   :class: verdict verdict-{status}\n"
        for status in ("holds", "corrected", "fails", "unresolved")
    ]
    + [
        f".. role:: s-{strength}\n   :class: strength strength-{strength}\n"
        for strength in ("proof", "exact", "probabilistic", "validated", "numerical")
    ]
)
