"""argparse types for numeric options: finite, in range, or a one-line error (never NaN, inf, a traceback).

Each factory returns a function ``text -> value`` for ``add_argument(type=...)``; argparse turns its
``ArgumentTypeError`` into the one-line usage error of :mod:`verify.cli`.

>>> real(">= 1", low=1.0)("5")
5.0
>>> real("--alpha", low=1.0)("inf")
Traceback (most recent call last):
...
argparse.ArgumentTypeError: --alpha must be a finite number, got 'inf'
"""

from __future__ import annotations

import argparse
import math
import sys

__all__ = ["integer", "real", "finite", "vector", "bounds", "SEED_LIMIT", "MAGNITUDE"]

#: Seeds are integers in ``[0, SEED_LIMIT)`` (numpy's generators refuse negative seeds).
SEED_LIMIT = 2**63
#: Largest magnitude of a state, bound or tolerance given on the command line.
MAGNITUDE = 1e6


def integer(name: str, low: int | None = None, high: int | None = None):
    """An integer in ``[low, high]`` (either end may be open)."""

    def parse(text: str) -> int:
        try:
            if len(text) > 64 or not text.isascii():  # int() also reads other scripts' digits
                raise ValueError
            value = int(text.strip())
        except (ValueError, AttributeError, TypeError):
            raise argparse.ArgumentTypeError(f"{name} must be an integer, got {text!r}") from None
        if low is not None and value < low:
            raise argparse.ArgumentTypeError(f"{name} must be >= {low}, got {value}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"{name} must be <= {high}, got {value}")
        return value

    return parse


def _float(name: str, text: str) -> float:
    try:
        if len(text) > 64 or not text.isascii():  # float() also reads other scripts' digits
            raise ValueError
        value = float(text)
    except (ValueError, TypeError, AttributeError):
        raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{name} must be a finite number, got {text!r}")
    if value == 0 and _nonzero_digits(text) or 0 < abs(value) < sys.float_info.min:
        raise argparse.ArgumentTypeError(
            f"{name}: {text!r} underflows double precision "
            f"(nonzero numbers must be at least {sys.float_info.min:.1e} in size)"
        )
    return value


def _nonzero_digits(text: str) -> bool:
    """Whether a float literal's significand has a nonzero digit (``1e-400`` does, though it reads as 0)."""
    significand = text.strip().lower().split("e")[0]
    return any(c in "123456789" for c in significand)


def finite(text: str, name: str) -> float:
    """A finite float that does not underflow, or an ``ArgumentTypeError`` naming ``name``.

    >>> finite("2.5", "--x"), finite("-0", "--x")
    (2.5, -0.0)
    >>> finite("1e-400", "--x")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: --x: '1e-400' underflows double precision (nonzero numbers must be at least 2.2e-308 in
    size)
    """
    return _float(name, text)


def real(name: str, low: float | None = None, high: float | None = None, strict_low: bool = False):
    """A finite float in ``[low, high]`` (``(low, high]`` with ``strict_low``)."""

    def parse(text: str) -> float:
        value = _float(name, text)
        if low is not None and (value <= low if strict_low else value < low):
            raise argparse.ArgumentTypeError(f"{name} must be {'>' if strict_low else '>='} {low:g}, got {text}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"{name} must be <= {high:g}, got {text}")
        return value

    return parse


def vector(name: str, bound: float = MAGNITUDE, max_length: int = 1000):
    """Comma-separated finite numbers, each ``|x| <= bound``: ``"1,0.5,-2"`` -> ``(1.0, 0.5, -2.0)``."""

    def parse(text: str) -> tuple:
        items = [t.strip() for t in text.replace(";", ",").split(",")]
        if not text.strip() or any(t == "" for t in items):
            raise argparse.ArgumentTypeError(f"{name}: expected comma-separated numbers, got {text!r}")
        if len(items) > max_length:
            raise argparse.ArgumentTypeError(f"{name}: more than {max_length} numbers")
        values = []
        for k, t in enumerate(items, 1):
            value = _float(f"{name} component {k}", t)
            if abs(value) > bound:
                raise argparse.ArgumentTypeError(f"{name} component {k} must be within +-{bound:g}, got {t}")
            values.append(value)
        return tuple(values)

    return parse


def bounds(name: str, named: bool = False):
    """argparse type: one positive number, one per component (comma-separated), or, with ``named``,
    ``NAME=VALUE`` pairs; each finite, ``0 < value <= MAGNITUDE``.  Returns a tuple of floats or a
    dict ``{name: float}``."""
    one = real(name, 0.0, MAGNITUDE, strict_low=True)

    def parse(text: str):
        items = [t.strip() for t in text.split(",")]
        if not text.strip() or any(t == "" for t in items) or len(items) > 1000:
            raise argparse.ArgumentTypeError(f"{name}: expected a number, numbers or NAME=VALUE pairs, got {text!r}")
        if named and any("=" in t for t in items):
            out = {}
            for t in items:
                key, eq, value = (u.strip() for u in t.partition("="))
                if not eq or not key.isidentifier():
                    raise argparse.ArgumentTypeError(f"{name}: expected NAME=VALUE pairs, got {t!r}")
                if key in out:
                    raise argparse.ArgumentTypeError(f"{name}: {key!r} is given twice")
                out[key] = one(value)
            return out
        return tuple(one(t) for t in items)

    return parse
