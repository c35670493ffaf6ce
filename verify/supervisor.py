"""The hard wall clock of ``python -m verify``: the command runs in a child process that its parent can kill.

A :class:`~verify.budget.Deadline` (``SIGALRM``) stops Python code, but not a long call into C (one
python-flint operation, an integrator step inside an extension) nor a process the command started (a
Dask worker).  So :func:`program` forks: the child runs :func:`verify.cli.main` in a process group of
its own; once it knows its budget it tells the parent when it must end (:func:`verify.budget.announce`,
one JSON line on a pipe), and when it is done, its exit status (:func:`verify.budget.report_exit`).

The parent only waits.  If the child is still running :func:`verify.budget.hard_grace` seconds after
the end of its budget, the parent kills the child's process group (workers included), prints the
command's one line (:func:`verify.budget.stop_message`) on stderr and exits 2; otherwise it exits with
the child's status (``128 + N`` when signal ``N`` ended it).  It forwards ``SIGINT``, ``SIGTERM``,
``SIGHUP`` and ``SIGQUIT`` to the child's group (and stops and continues it with the parent on
``SIGTSTP``/``SIGCONT``), and whatever the child left running in its group when it ended is killed.  Without ``os.fork``
(Windows) the command runs in this process, with the soft stop only.  The parent imports nothing heavy: it forks before
numpy, sympy or any thread exists.
"""

from __future__ import annotations

import json
import os
import select
import signal
import sys
import time

__all__ = ["program"]

#: Signals the parent passes on to the child's process group.
FORWARDED = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT") if hasattr(signal, name))
#: How often the parent looks at a child it cannot watch with a pidfd (seconds).
POLL = 0.05
#: Longest single wait (``select`` overflows past about 1e9 s; a longer budget is waited in pieces).
LONGEST = 3600.0


def program(argv: list | None = None) -> int:
    """``python -m verify ARGV``: :func:`verify.cli.main` under a supervising parent; returns the exit status."""
    start = time.monotonic()
    from . import budget
    from .cli import main

    if not hasattr(os, "fork") or not hasattr(os, "setpgid"):
        return main(argv, start=start)
    read_end, write_end = os.pipe()
    parent = os.getpid()
    for stream in (sys.stdout, sys.stderr):  # nothing buffered twice (None: the descriptor is closed)
        if stream is not None:
            stream.flush()
    pid = os.fork()
    if pid == 0:  # the child: the command itself
        os.close(read_end)
        try:
            os.setpgid(0, 0)
        except OSError:
            pass
        _die_with(parent)
        budget.connect_supervisor(write_end)
        code = main(argv, start=start)
        budget.report_exit(code)
        return code
    os.close(write_end)
    try:
        os.setpgid(pid, pid)  # also here: no race with the child's own call
    except OSError:
        pass
    return _supervise(pid, read_end)


def _die_with(parent: int) -> None:
    """Linux: the child is killed if the parent dies (e.g. ``kill -9`` of the parent)."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError, ImportError):
        return
    if os.getppid() != parent:  # it died before prctl
        os._exit(1)


def _exited(pid: int) -> bool:
    """Whether the child has ended, without reaping it (its process group id stays reserved)."""
    try:
        return os.waitid(os.P_PID, pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None
    except ChildProcessError:
        return True


def _status(pid: int) -> int:
    """Reap the child; its exit status the way a shell reports it."""
    try:
        _, status = os.waitpid(pid, 0)
    except ChildProcessError:
        return 1
    if os.WIFSIGNALED(status):
        return 128 + os.WTERMSIG(status)
    return os.WEXITSTATUS(status) if os.WIFEXITED(status) else 1


def _kill_group(pid: int, sig: int = signal.SIGKILL) -> None:
    try:
        os.killpg(pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def _suspend(pid: int) -> None:
    """Ctrl-Z: stop the child's group with this process, as the shell expects of a job."""
    _kill_group(pid, signal.SIGSTOP)
    os.kill(os.getpid(), signal.SIGSTOP)


def _supervise(pid: int, read_end: int | None) -> int:
    for sig in FORWARDED:
        signal.signal(sig, lambda signum, frame: _kill_group(pid, signum))
    if hasattr(signal, "SIGTSTP"):
        signal.signal(signal.SIGTSTP, lambda signum, frame: _suspend(pid))
        signal.signal(signal.SIGCONT, lambda signum, frame: _kill_group(pid, signal.SIGCONT))
    try:
        watch = os.pidfd_open(pid)  # readable once the child has ended (Linux >= 5.3)
    except (AttributeError, OSError):
        watch = None
    kill_at: float | None = None
    plan: dict | None = None
    code: int | None = None
    pending = b""
    while True:
        if _exited(pid):
            _kill_group(pid)  # what the child left running (its workers)
            return _status(pid)
        now = time.monotonic()
        if kill_at is not None and now >= kill_at:
            _kill_group(pid)
            _status(pid)
            if code is not None:  # it had answered and was only slow to exit
                return code
            from .budget import stop_message

            assert plan is not None  # the child's plan came with its kill time
            print(
                f"error: {stop_message(plan['what'], now - plan['start'], plan['budget'], plan['flag'])}",
                file=sys.stderr,
                flush=True,
            )
            return 2
        wait = LONGEST if kill_at is None else min(max(kill_at - now, 0.0), LONGEST)
        fds = [fd for fd in (read_end, watch) if fd is not None]
        if watch is None:
            wait = min(wait, POLL)
        ready, _, _ = select.select(fds, [], [], wait)
        if read_end in ready:
            data = os.read(read_end, 65536)
            if not data:  # the child closed its end: watch it end
                read_end = None
                continue
            pending += data
            *lines, pending = pending.split(b"\n")
            for line in lines:
                message = json.loads(line)
                if "exit" in message:
                    code = message["exit"]
                elif "kill_at" in message:
                    kill_at, plan = message["kill_at"], message
