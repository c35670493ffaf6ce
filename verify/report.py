"""Plain-text tables and JSON for the command line (formatting only, no mathematics)."""

from __future__ import annotations

import contextlib
import json
import sys
from collections.abc import Iterable, Sequence

#: Where ``write_json("-", ...)`` writes (``None``: the current ``sys.stdout``); see :func:`json_stream`.
_JSON_STREAM = None


@contextlib.contextmanager
def json_stream(stream):
    """Within the block, ``write_json("-", ...)`` writes to ``stream`` even if ``sys.stdout`` is redirected."""
    global _JSON_STREAM
    previous, _JSON_STREAM = _JSON_STREAM, stream
    try:
        yield stream
    finally:
        _JSON_STREAM = previous


def format_sizes(sizes: dict) -> str:
    """``{"n": 5, "Nc": [3, 4, 5]}`` -> ``n=5 Nc=3..5``."""
    parts = []
    for key, value in sizes.items():
        if isinstance(value, (list, tuple)) and value and all(isinstance(v, int) for v in value):
            if list(value) == list(range(value[0], value[0] + len(value))) and len(value) > 2:
                value = f"{value[0]}..{value[-1]}"
            else:
                value = ",".join(map(str, value))
        parts.append(f"{key}={value}")
    return " ".join(parts)


def verdict_summary(claims) -> str:
    """``"33 holds (12 exact, 15 probabilistic, 6 numerical), 3 corrected (3 exact), 0 fails, 1 unresolved"``.

    Each verdict is followed by the strengths it rests on (strongest first); a claim with no
    strength (a crashed check) counts as ``none``.
    """
    from paper_checks.claim import STATUSES, STRENGTHS

    parts = []
    for status in STATUSES:
        group = [c for c in claims if c.status == status]
        text = f"{len(group)} {status}"
        if group and status != "unresolved":
            by = [(s, sum(c.strength == s for c in group)) for s in STRENGTHS + (None,)]
            text += " (" + ", ".join(f"{k} {s or 'none'}" for s, k in by if k) + ")"
        parts.append(text)
    return ", ".join(parts)


def table(headers: Sequence[str], rows: Iterable[Sequence], max_width: int | Sequence[int] = 60) -> str:
    """A left-aligned text table; cells longer than ``max_width`` (one per column, or one for all)
    are cut with an ellipsis (``--json`` and ``-v`` give the full text)."""
    cells = [[str(h) for h in headers]]
    limits = [max_width] * len(headers) if isinstance(max_width, int) else list(max_width)
    for row in rows:
        out = []
        for value, limit in zip(row, limits):
            text = str(value)
            out.append(text if len(text) <= limit else text[: limit - 1] + "…")
        cells.append(out)
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = []
    for k, row in enumerate(cells):
        lines.append("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def write_json(path: str, payload: dict) -> None:
    """Write ``payload`` as indented JSON (``-`` writes to stdout); the file is written completely or not at
    all (:func:`verify.paths.replacing`), and a failed write is a one-line error."""
    from .paths import replacing

    text = json.dumps(payload, indent=2, default=str)
    if path == "-":
        print(text, file=_JSON_STREAM or sys.stdout, flush=True)
        return
    with replacing(path, "--json") as tmp, open(tmp, "w", encoding="utf-8") as handle:
        handle.write(text + "\n")
