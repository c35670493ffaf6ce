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

__all__ = ["integer", "real", "vector", "bounds", "SEED_LIMIT", "MAGNITUDE"]

#: Seeds are integers in ``[0, SEED_LIMIT)`` (numpy's generators refuse negative seeds).
SEED_LIMIT = 2 ** 63
#: Largest magnitude of a state, bound or tolerance given on the command line.
MAGNITUDE = 1e6


def integer(name: str, low: int | None = None, high: int | None = None):
    """An integer in ``[low, high]`` (either end may be open)."""

    def parse(text: str) -> int:
        try:
            value = int(text.strip())
        except (ValueError, AttributeError):
            raise argparse.ArgumentTypeError(f"{name} must be an integer, got {text!r}") from None
        if low is not None and value < low:
            raise argparse.ArgumentTypeError(f"{name} must be >= {low}, got {value}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"{name} must be <= {high}, got {value}")
        return value

    return parse


def _float(name: str, text: str) -> float:
    try:
        if len(text) > 64:
            raise ValueError
        value = float(text)
    except (ValueError, TypeError):
        raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{name} must be a finite number, got {text!r}")
    return value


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
