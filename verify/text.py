"""Output in any locale: where stdout or stderr cannot encode a character, it is written in ASCII.

The reports use a few non-ASCII characters (an em dash, an ellipsis, ``≤``, Greek letters).  Under
``LC_ALL=C`` (``PYTHONUTF8=0``, no ``PYTHONIOENCODING``) Python's stdout is ASCII and strict, so one of
them would end the command with ``UnicodeEncodeError``.  :func:`ascii_fallback` gives such a stream the
error handler ``"verify-ascii"``: each character it cannot encode is written as its ASCII spelling
(:func:`ascii_spelling`: ``—`` as ``--``, ``≤`` as ``<=``, ``θ`` as ``theta``, ``x²`` as ``x^2``), or
as a ``\\uXXXX`` escape when it has none.

>>> ascii_spelling("dim g₁ ≤ 3 — θ²…")
'dim g_1 <= 3 -- theta^2...'
"""

from __future__ import annotations

import codecs
import unicodedata

__all__ = ["ascii_fallback", "ascii_spelling", "ERRORS"]

#: The codec error handler :func:`ascii_fallback` installs.
ERRORS = "verify-ascii"

_SPELLINGS = {
    "\u2014": "--",
    "\u2013": "-",
    "\u2212": "-",
    "\u2026": "...",
    "\u2264": "<=",
    "\u2265": ">=",
    "\u2260": "!=",
    "\u00b1": "+-",
    "\u00d7": "x",
    "\u00b7": "*",
    "\u2192": "->",
    "\u2190": "<-",
    "\u21a6": "|->",
    "\u2016": "||",
    "\u2202": "d",
    "\u221a": "sqrt",
    "\u221e": "inf",
    "\u2248": "~",
    "\u2208": " in ",
    "\u2282": " subset ",
    "\u2200": "for all ",
    "\u2203": "exists ",
    "\u2211": "sum",
    "\u2018": "'",
    "\u2019": "'",
    "\u201c": '"',
    "\u201d": '"',
    "\u00a0": " ",
    "\u2009": " ",
    "\u2207": "grad",
    "\u2218": "o",
    "\u22c5": "*",
}


def _spell(ch: str) -> str:
    if ch in _SPELLINGS:
        return _SPELLINGS[ch]
    name = unicodedata.name(ch, "")
    if name.startswith("GREEK SMALL LETTER ") and " WITH " not in name:
        return name.rsplit(" ", 1)[-1].lower()
    if name.startswith("GREEK CAPITAL LETTER ") and " WITH " not in name:
        return name.rsplit(" ", 1)[-1].capitalize()
    plain = unicodedata.normalize("NFKD", ch)
    plain = "".join(c for c in plain if not unicodedata.combining(c))
    if plain and plain.isascii():
        if name.startswith("SUPERSCRIPT"):
            return "^" + plain
        if name.startswith("SUBSCRIPT"):
            return "_" + plain
        return plain
    return ch.encode("ascii", "backslashreplace").decode("ascii") if not 0xD800 <= ord(ch) <= 0xDFFF else "?"


def ascii_spelling(text: str) -> str:
    """``text`` with every non-ASCII character replaced by its ASCII spelling (see the module)."""
    return "".join(ch if ch.isascii() else _spell(ch) for ch in text)


def _handler(error: UnicodeError):
    if not isinstance(error, UnicodeEncodeError):
        raise error
    text = error.object[error.start : error.end]
    if all(0xDC80 <= ord(ch) <= 0xDCFF for ch in text):  # bytes of a file name that were not text: as they were
        return bytes(ord(ch) - 0xDC00 for ch in text), error.end
    return ascii_spelling(text), error.end


codecs.register_error(ERRORS, _handler)

#: A sample of what the reports print: a stream that cannot encode it gets the fallback.
_SAMPLE = "\u2014\u2026\u2264\u03b8\u2081\u00b2\u2016"


def ascii_fallback(*streams) -> None:
    """Give each text stream that cannot encode the reports' characters the ``"verify-ascii"`` handler.

    A stream without an encoding or without ``reconfigure`` (a ``StringIO``, a test's capture) is left
    alone, as is one that encodes them (UTF-8)."""
    for stream in streams:
        encoding = getattr(stream, "encoding", None)
        if not encoding or not hasattr(stream, "reconfigure"):
            continue
        try:
            _SAMPLE.encode(encoding)
            continue
        except UnicodeEncodeError:
            pass
        except LookupError:
            continue
        try:
            stream.reconfigure(errors=ERRORS)
        except (ValueError, OSError, AttributeError):
            pass
