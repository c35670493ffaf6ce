"""One budget for every long computation of the command line: ``--budget SECONDS``.

Each command

1. validates the budget (:func:`check_budget`: finite and positive, else a usage error);
2. estimates its cost *before* starting, from its sizes (the main run: the estimate of each check,
   :func:`paper_checks.claim.plan`, and :data:`MAIN_N_LIMIT`; :func:`horizon_estimate`,
   :func:`nmpc_estimate`; ``growth`` by the degree and size limits of
   :mod:`verify.safe_expr` and on the numbers of variables and fields), and refuses with the estimate and
   the flag that raises it (:func:`refuse_over`);
3. runs under one wall clock of the same budget, counted from the start of the command
   (:func:`clock_start`), a safety net for estimates that are wrong.  It has two stops:

   * the soft one, a :class:`Deadline` (``SIGALRM``): the computation is stopped at the next Python
     bytecode (a main-run check becomes ``unresolved``; a tool stops with one line on stderr and exit 2);
   * the hard one, for work that cannot be interrupted (a long call into C, a stuck worker): under
     ``python -m verify`` the command runs in a child process (:mod:`verify.supervisor`); the command
     tells its parent its budget (:func:`announce`), and the parent kills the child's whole process
     group :func:`hard_grace` seconds after the budget, printing the same one line and exiting 2.

The estimates are deliberately conservative and cheap, fitted to runs on the 2-core reference machine
(docs' Benchmarks page); retune them here, in one place.
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time
from typing import Literal

from .errors import UsageError

__all__ = [
    "BudgetExceeded",
    "Deadline",
    "check_budget",
    "refuse_over",
    "horizon_estimate",
    "nmpc_estimate",
    "MAIN_N_LIMIT",
    "HORIZON_N_LIMIT",
    "NC_LIMIT",
    "TIMER_CAP",
    "start_clock",
    "clock_start",
    "stop_clock",
    "announce",
    "report_exit",
    "stop_message",
    "hard_grace",
    "cleanup",
]

#: Largest n the main run accepts at all (beyond it every estimate is astronomically over any budget).
MAIN_N_LIMIT = 60
#: Largest n the horizon table accepts at all.
HORIZON_N_LIMIT = 60
#: Largest control horizon any command accepts.
NC_LIMIT = 200


class BudgetExceeded(BaseException):
    """The wall-clock budget ran out while the computation was running.

    A ``BaseException`` (like ``KeyboardInterrupt``), so that no ``except Exception`` in the engine or in a
    check can swallow it; the command that set the :class:`Deadline` catches it and reports it."""


def check_budget(value: float, flag: str = "--budget") -> float:
    """A budget must be a finite number of seconds > 0 (``nan`` and ``inf`` would disable every refusal)."""
    if value is None or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise UsageError(f"{flag} must be a finite number of seconds > 0, got {value}")
    return float(value)


def _fmt(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "more than 1e300 s"
    if seconds >= 1e4:
        return f"{seconds:.1e} s"
    if 0 < seconds < 0.1:
        return f"{seconds:.2g} s"
    return f"{seconds:.0f} s" if seconds >= 10 else f"{seconds:.1f} s"


def refuse_over(estimate: float, budget: float, what: str, smaller: str) -> None:
    """Raise a one-line :class:`UsageError` when ``estimate`` exceeds ``budget``.

    >>> refuse_over(3.2e9, 600, "horizon --n 300", "a smaller --n")
    Traceback (most recent call last):
    ...
    verify.errors.UsageError: horizon --n 300: estimated 3.2e+09 s exceeds the budget of 600 s (raise it with --budget,
    or choose a smaller --n)
    """
    if not estimate <= budget:  # also refuses a NaN estimate
        raise UsageError(
            f"{what}: estimated {_fmt(estimate)} exceeds the budget of {_fmt(budget)} "
            f"(raise it with --budget, or choose {smaller})"
        )


def _exp(base: float, power: float) -> float:
    """``base ** power`` without OverflowError (inf instead)."""
    try:
        return base**power
    except OverflowError:
        return math.inf


# --------------------------------------------------------------------------- estimates


def horizon_estimate(n: int, nc_max: int) -> float:
    """Seconds of the horizon table: :func:`liealg.chained.reachability.estimate_seconds` (overflow-safe) for the rows
    up to ``Nc = n + 1``, and the rows beyond at their measured cost (n = 3: 2 s at Nc = 10, 6-8 s at
    Nc = 15-20 on a loaded machine; taken as ``0.03 Nc^2 n / 3`` s each)."""
    from liealg.chained.reachability import estimate_seconds

    if n > HORIZON_N_LIMIT:
        return math.inf
    try:
        base = estimate_seconds(n, min(nc_max, n + 1))
    except OverflowError:
        return math.inf
    extra = sum(0.01 * nc * nc * n for nc in range(n + 2, nc_max + 1))
    return base + extra


#: Seconds of one closed-loop step at the paper's sizes (Np = 10, Nc = 5, n = 5): measured 6.5 ms (200
#: steps in 1.3 s), taken as 10 ms; it grows about like Np * Nc^3 * n^2 (Np = Nc = 30: about 6 s a step).
NMPC_STEP_SECONDS = 1e-2


def nmpc_estimate(steps: int, n: int, Np: int, Nc: int, multistart: int) -> float:
    """Seconds of ``verify nmpc``: steps x cost per step, plus the first step's multistart plans.

    >>> round(nmpc_estimate(40, 5, 10, 5, 4), 2)
    1.44
    """
    per_step = max(1e-3, NMPC_STEP_SECONDS * (Np / 10) * (Nc / 5) ** 3 * (n / 5) ** 2)
    return 1.0 + steps * per_step + multistart * per_step


#: Seconds of one prediction with its Jacobian (Np = 10 moves) of a user's model, by route, and of
#: building the model (measured on the car and the trailers, benchmarks/bench_model_flow.py, with
#: a margin); the scipy route integrates every move with solve_ivp.
MODEL_EVAL_SECONDS = {"exact": 2e-4, "casadi-dop853": 2e-3, "scipy-dop853": 0.3}
MODEL_BUILD_SECONDS = {"exact": 1.0, "casadi-dop853": 3.0, "scipy-dop853": 1.0}


def model_nmpc_estimate(steps: int, kind: str, n: int, m: int, Np: int, Nc: int, starts: int | None) -> float:
    """Seconds of ``verify nmpc`` on a user's model: the first-step search (zero plan and ``starts``
    random plans, 40 exploring iterations each, the lowest refined) and about 30 evaluations a step.

    >>> round(model_nmpc_estimate(40, "casadi-dop853", 4, 2, 10, 4, None), 1)
    8.4
    """
    from liealg.nmpc import MULTISTART

    per = MODEL_EVAL_SECONDS.get(kind, 0.3) * (Np / 10) * max(1.0, n * m * Nc / 32)
    starts = MULTISTART if starts is None else starts
    first = (starts + 1) * 40 + 8 * 60
    return MODEL_BUILD_SECONDS.get(kind, 1.0) + per * (first + 30 * steps)


# --------------------------------------------------------------------------- the command's clock

#: Longest single wait handed to the OS timer: ``setitimer`` overflows ``time_t`` past about 1e9 s on
#: some platforms, so a longer budget is waited in pieces of this size (the alarm re-arms itself).
TIMER_CAP = 1e6


def hard_grace(budget: float) -> float:
    """Seconds the supervisor of ``python -m verify`` (:mod:`verify.supervisor`) waits past a command's
    budget before it kills the command: time for the soft stop (:class:`Deadline`) to unwind and report
    (1 s plus 2% of the budget, at most 10 s)."""
    return min(10.0, 1.0 + 0.02 * budget)


_now = time.monotonic  # one clock for the command, its deadlines and its supervisor (system-wide)
_COMMAND_START: list = [None]  # when the command started (set by verify.cli.main, or by the supervisor)
_CHANNEL: list = [None]  # file descriptor to the supervisor, in a supervised process


def start_clock(t0: float | None = None) -> float:
    """Start the command's one wall clock at ``t0`` (``time.monotonic()`` seconds; default now)."""
    _COMMAND_START[0] = _now() if t0 is None else float(t0)
    return _COMMAND_START[0]


def stop_clock() -> None:
    """The command has ended: :func:`clock_start` is "now" again."""
    _COMMAND_START[0] = None


def clock_start() -> float:
    """When the command's wall clock started (now, if no command is running)."""
    return _COMMAND_START[0] if _COMMAND_START[0] is not None else _now()


def connect_supervisor(fd: int | None) -> None:
    """In a process run by :mod:`verify.supervisor`: where :func:`announce` and :func:`report_exit` write."""
    _CHANNEL[0] = fd


def _tell(message: dict) -> None:
    import json
    import os

    if _CHANNEL[0] is None:
        return
    try:
        os.write(_CHANNEL[0], (json.dumps(message) + "\n").encode("ascii"))
    except OSError:  # the supervisor is gone: nothing to tell
        _CHANNEL[0] = None


def announce(budget: float, what: str, flag: str = "--budget") -> None:
    """Tell the supervisor (if any) that this command must end ``budget`` seconds after its clock started:
    past that and :func:`hard_grace`, it kills the command and prints :func:`stop_message` itself."""
    _tell(
        {
            "start": clock_start(),
            "budget": float(budget),
            "what": what,
            "flag": flag,
            "kill_at": clock_start() + budget + hard_grace(budget),
        }
    )


def report_exit(code: int) -> None:
    """Tell the supervisor that the command finished with ``code`` (it then prints nothing of its own)."""
    _tell({"exit": int(code)})


def stop_message(what: str, elapsed: float, budget: float, flag: str = "--budget") -> str:
    """The one line of a command stopped by its wall clock.

    >>> stop_message("growth", 2.03, 2)
    'growth: stopped after 2.0 s, over the budget of 2.0 s (raise it with --budget)'
    """
    return f"{what}: stopped after {_fmt(elapsed)}, over the budget of {_fmt(budget)} (raise it with {flag})"


# --------------------------------------------------------------------------- the wall-clock net

_STACK: list = []  # the deadlines in force in the main thread, outermost first
_SAVED: dict = {}  # the SIGALRM handler and unraisable hook they replaced
_QUIET: list = [0]  # > 0 inside cleanup(): an expired deadline waits (the supervisor still watches)


class Deadline:
    """``with Deadline(seconds, what): ...`` stops the block with :class:`BudgetExceeded` after ``seconds``.

    Uses ``SIGALRM`` (pure-Python work, such as sympy's, is stopped at the next bytecode; a call into C, such
    as one flint operation, finishes first: the supervisor of ``python -m verify``, :mod:`verify.supervisor`,
    is the hard stop behind it).  :class:`BudgetExceeded` is not an ``Exception``, so a broad
    ``except Exception`` inside the block does not swallow it; once expired the alarm fires again every
    quarter second until the block is left (except inside :func:`cleanup`).  With ``progress``, it calls
    ``progress(message)`` every ``every`` seconds of long work.  ``start`` (``time.monotonic()`` seconds,
    default: when the block is entered) lets a deadline count from the start of the command
    (:func:`clock_start`).  Deadlines nest: the earliest in force stops the block, and every deadline inside
    it reports its message (:meth:`message`).  Any finite ``seconds`` works (the OS timer is re-armed in
    steps of at most :data:`TIMER_CAP`).  Outside the main thread, or where ``SIGALRM`` does not exist, it
    only records time (no stop).
    """

    def __init__(
        self,
        seconds: float,
        what: str = "the computation",
        flag: str = "--budget",
        progress=None,
        every: float = 10.0,
        start: float | None = None,
    ):
        self.seconds, self.what, self.flag = float(seconds), what, flag
        self.progress, self.every = progress, float(every)
        self.expired = False
        self.stopped_by = None  # the enclosing deadline that stopped this block, if not this one
        self._given_start = start
        self.start = _now() if start is None else float(start)
        self._usable = False
        self._tick = math.inf

    @property
    def end(self) -> float:
        """When the deadline expires (``time.monotonic()`` seconds)."""
        return self.start + self.seconds

    def elapsed(self) -> float:
        return _now() - self.start

    def message(self) -> str:
        """The one-line refusal: what, how long it ran, the budget and the flag that raises it (that of the
        enclosing deadline which stopped the block, if it was not this one)."""
        if self.stopped_by is not None:
            return self.stopped_by.message()
        return stop_message(self.what, self.elapsed(), self.seconds, self.flag)

    def __enter__(self) -> Deadline:
        if self._given_start is None:
            self.start = _now()
        self._tick = self.start + self.every if self.progress is not None else math.inf
        self._usable = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
        if self._usable:
            if not _STACK:
                _SAVED["hook"] = sys.unraisablehook
                sys.unraisablehook = _unraisable
                _SAVED["handler"] = signal.signal(signal.SIGALRM, _on_alarm)
            _STACK.append(self)
            _arm()
        return self

    def __exit__(self, *exc) -> Literal[False]:
        if self._usable:
            self._usable = False
            if self in _STACK:
                _STACK.remove(self)
            if _STACK:
                _arm()
            else:
                signal.setitimer(signal.ITIMER_REAL, 0, 0)
                previous = _SAVED.pop("handler", None)
                signal.signal(signal.SIGALRM, previous if previous is not None else signal.SIG_DFL)
                sys.unraisablehook = _SAVED.pop("hook", sys.__unraisablehook__)
        return False


def _arm() -> None:
    """Set the OS timer to the next event of the deadlines in force (an expiry or a progress tick)."""
    if not _STACK:
        return
    if any(d.expired for d in _STACK):
        delay = 0.25
    else:
        delay = min(min(d.end, d._tick) for d in _STACK) - _now()
    signal.setitimer(signal.ITIMER_REAL, min(max(delay, 1e-3), TIMER_CAP), 0)


def _on_alarm(signum, frame) -> None:  # pragma: no cover - timing dependent
    if not _STACK:
        return
    now = _now()
    stopper = next((d for d in _STACK if d.expired or now >= d.end - 1e-3), None)
    if stopper is not None and _QUIET[0]:  # inside cleanup(): look again shortly
        signal.setitimer(signal.ITIMER_REAL, 0.25, 0)
        return
    if stopper is not None:
        stopper.expired = True
        for inner in _STACK[_STACK.index(stopper) + 1 :]:
            inner.expired = True
            if inner.stopped_by is None:
                inner.stopped_by = stopper
        _arm()
        raise BudgetExceeded(stopper.message())
    for d in _STACK:
        if d.progress is not None and now >= d._tick:
            d._tick = now + d.every
            d.progress(f"{d.what}: still working after {_fmt(now - d.start)} (budget {_fmt(d.seconds)})")
    _arm()


def _unraisable(info) -> None:
    """An alarm that lands in a finaliser or weakref callback cannot be raised there: stay quiet (the
    next alarm, a quarter second later, stops the block), and leave every other report as it was."""
    if isinstance(info.exc_value, BudgetExceeded):
        return
    (_SAVED.get("hook") or sys.__unraisablehook__)(info)


class cleanup:
    """``with cleanup(): ...``: code that releases resources after a stop (closing a cluster) runs without
    being stopped again by an expired :class:`Deadline`; the supervisor's hard stop still bounds it."""

    def __enter__(self):
        _QUIET[0] += 1
        return self

    def __exit__(self, *exc) -> Literal[False]:
        _QUIET[0] -= 1
        return False
