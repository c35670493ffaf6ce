"""Output paths: checked once and up front for every command, written where the user said and nowhere else.

:func:`check_output` is called by the command line on ``--json``, ``--plot`` (and ``--parquet``) right
after parsing, so a bad path is one line on stderr and exit 2 *before* the work, never a traceback after
it.  :func:`replacing` writes a file: into a temporary file in the target's folder, renamed onto the
target once complete, so an interrupted run leaves no half-written file and a write error (a full disk)
is one line.

The rules: a path whose last component is a symbolic link is refused (the folder may be reached through
links; it is resolved and checked); the folder must exist and be writable and not lie under ``/proc`` or
``/sys``; an existing target must be a writable regular file (``/dev/shm/x.json`` is fine, ``/dev/null``
is not).  Renaming replaces the directory entry itself, so even a link created after the check is
replaced, never followed.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile

from .errors import UsageError

__all__ = ["check_output", "replacing", "same_file", "PLOT_SUFFIXES"]

#: Figure formats ``--plot`` writes (matplotlib's Agg backend writes each of them without extra software).
PLOT_SUFFIXES = (".png", ".pdf", ".svg")
#: Folders of kernel interfaces, whose "regular files" are not files (refused, however reached).
PSEUDO_FILESYSTEMS = ("/proc", "/sys")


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
        Empty path, a directory, a symbolic link, a missing or unwritable parent folder, a folder under
        ``/proc`` or ``/sys``, an existing file that is not a regular file (a device, a fifo) or not
        writable, an unknown figure suffix.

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
    if os.path.islink(path):
        raise UsageError(
            f"{flag}: {path!r} is a symbolic link; give the path of the file itself "
            f"(output is never written through a link)"
        )
    if path.endswith(os.sep) or os.path.isdir(path):
        raise UsageError(f"{flag}: {path!r} is a directory; give a file name")
    if kind == "plot":
        suffix = os.path.splitext(path)[1].lower()
        if suffix not in PLOT_SUFFIXES:
            raise UsageError(
                f"{flag}: {path!r}: unknown figure suffix {suffix or '(none)'!r}; use one of {', '.join(PLOT_SUFFIXES)}"
            )
    parent = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(parent):
        raise UsageError(f"{flag}: {path!r}: the folder {parent!r} does not exist")
    real = os.path.realpath(parent)
    for pseudo in PSEUDO_FILESYSTEMS:
        if real == pseudo or real.startswith(pseudo + "/"):
            raise UsageError(f"{flag}: {path!r}: refusing to write under {pseudo}")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{flag}: {path!r}: the folder {parent!r} is not writable")
    try:
        longest = os.pathconf(parent, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        longest = 255
    if len(os.fsencode(os.path.basename(path))) > longest:
        raise UsageError(f"{flag}: the file name is longer than {longest} bytes")
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return path
    except OSError as exc:
        raise UsageError(f"{flag}: {path!r}: {exc.strerror or type(exc).__name__}") from None
    if not stat.S_ISREG(info.st_mode):
        raise UsageError(f"{flag}: {path!r} exists and is not a regular file")
    if not os.access(path, os.W_OK):
        raise UsageError(f"{flag}: {path!r} is not writable")
    return path


def same_file(a: str, b: str) -> bool:
    """Whether two output paths name one file (after resolving the folders).

    >>> same_file("out/a.json", "./out/../out/a.json"), same_file("a.json", "b.json")
    (True, False)
    """

    def where(p: str) -> str:
        return os.path.join(os.path.realpath(os.path.dirname(os.path.abspath(p))), os.path.basename(p))

    if where(a) == where(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


@contextlib.contextmanager
def replacing(path: str, flag: str):
    """``with replacing(path, "--json") as tmp: write(tmp)``: the file ``path``, written completely or not at all.

    Yields the name of a new temporary file in ``path``'s folder (ending ``.part``: give writers the format
    explicitly); when the block ends normally the file is flushed to disk and renamed onto ``path``
    (atomically: ``os.replace``), with the permissions a new file gets (or those of the file it replaces).
    If the block fails, the temporary file is removed; an ``OSError`` (a full disk, permissions) becomes a
    one-line :class:`~verify.errors.UsageError`.
    """
    from .budget import cleanup

    folder = os.path.dirname(os.path.abspath(path))
    base = os.path.basename(path)
    fd: int | None
    tmp: str | None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{base[:40]}.", suffix=".part", dir=folder)
    except OSError as exc:
        raise UsageError(f"{flag}: cannot write {path!r}: {exc.strerror or type(exc).__name__}") from None
    try:
        try:
            mode = stat.S_IMODE(os.stat(path).st_mode)
        except OSError:
            mask = os.umask(0)
            os.umask(mask)
            mode = 0o666 & ~mask
        os.fchmod(fd, mode)
        os.close(fd)
        fd = None
        yield tmp
        done = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(done)
        finally:
            os.close(done)
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise UsageError(f"{flag}: cannot write {path!r}: {exc.strerror or type(exc).__name__}") from None
    finally:
        with cleanup():
            if fd is not None:
                os.close(fd)
            if tmp is not None:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
