"""Output paths, checked once and up front for every command (before any computation).

:func:`check_output` is called by each command on ``--json`` and ``--plot`` right after parsing its
arguments, so a bad path is one line on stderr and exit 2 *before* the work, never a traceback after it.
"""
from __future__ import annotations

import os
import stat

from .errors import UsageError

__all__ = ["check_output", "PLOT_SUFFIXES"]

#: Figure formats ``--plot`` writes (matplotlib's Agg backend writes each of them without extra software).
PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def check_output(path: str | None, flag: str, kind: str = "json") -> str | None:
    """Validate an output path; return the exact name that will be written (``None`` if not asked).

    Parameters
    ----------
    path : str or None
        The path given on the command line (``None``: the option was not given).
    flag : str
        The option, for the message (``"--json"``, ``"--plot"``).
    kind : {"json", "plot"}
        ``"json"`` accepts ``-`` (standard output); ``"plot"`` needs a suffix in :data:`PLOT_SUFFIXES`.

    Raises
    ------
    verify.errors.UsageError
        Empty path, a directory, a missing or unwritable parent folder, an existing file that is not a
        regular file (``/proc/...``, a device, a fifo) or not writable, an unknown figure suffix.

    Examples
    --------
    >>> check_output("-", "--json")
    '-'
    >>> check_output("", "--json")
    Traceback (most recent call last):
    ...
    verify.errors.UsageError: --json: empty path (use - for standard output)
    """
    if path is None:
        return None
    if not isinstance(path, str) or path == "" or not path.strip():
        raise UsageError(f"{flag}: empty path" + (" (use - for standard output)" if kind == "json" else ""))
    if path == "-":
        if kind == "json":
            return path
        raise UsageError(f"{flag}: cannot write a figure to standard output; give a file name")
    if "\x00" in path:
        raise UsageError(f"{flag}: the path contains a NUL character")
    if path.endswith(os.sep) or os.path.isdir(path):
        raise UsageError(f"{flag}: {path!r} is a directory; give a file name")
    if kind == "plot":
        suffix = os.path.splitext(path)[1].lower()
        if suffix not in PLOT_SUFFIXES:
            raise UsageError(f"{flag}: {path!r}: unknown figure suffix {suffix or '(none)'!r}; "
                             f"use one of {', '.join(PLOT_SUFFIXES)}")
    real = os.path.realpath(path)
    if real == "/proc" or real.startswith(("/proc/", "/sys/", "/dev/")):
        raise UsageError(f"{flag}: {path!r}: refusing to write under {real.split('/')[1] and '/' + real.split('/')[1]}")
    parent = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(parent):
        raise UsageError(f"{flag}: {path!r}: the folder {parent!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{flag}: {path!r}: the folder {parent!r} is not writable")
    try:
        info = os.stat(path)
    except FileNotFoundError:
        return path
    except OSError as exc:
        raise UsageError(f"{flag}: {path!r}: {exc.strerror or type(exc).__name__}") from None
    if not stat.S_ISREG(info.st_mode):
        raise UsageError(f"{flag}: {path!r} exists and is not a regular file")
    if not os.access(path, os.W_OK):
        raise UsageError(f"{flag}: {path!r} is not writable")
    return path
