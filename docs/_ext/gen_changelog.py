"""The changelog page: ``CHANGELOG.md`` of the checkout, its Markdown subset turned into
reStructuredText (``##`` headings, ``-`` items with their continuation lines, inline code)."""

from __future__ import annotations

import re

from engine_pages import ROOT
from render import heading


def to_rst(markdown: str) -> str:
    """The changelog's Markdown as reStructuredText.

    >>> print(to_rst("# Changelog\\n\\nIntro `x`.\\n\\n## [0.1.0]\\n\\n- one `a`\\n  two\\n"))
    Intro ``x``.
    <BLANKLINE>
    0.1.0
    -----
    <BLANKLINE>
    - one ``a``
      two
    """
    out = []
    for line in markdown.splitlines():
        if line.startswith("# "):
            continue  # the page has its own title
        if line.startswith("## "):
            out.append(heading(line[3:].replace("[", "").replace("]", "").strip(), "-").rstrip("\n"))
            continue
        out.append(re.sub(r"(?<!`)`([^`]+)`(?!`)", r"``\1``", line))
    return "\n".join(out).strip("\n") + "\n"


def render(config, context):
    return {"changelog.rst": to_rst((ROOT / "CHANGELOG.md").read_text(encoding="utf-8"))}
