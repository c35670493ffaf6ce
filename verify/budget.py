"""One budget for every long computation of the command line: ``--budget SECONDS``.

Each command

1. validates the budget (:func:`check_budget`: finite and positive, else a usage error);
2. estimates its cost *before* starting, from its sizes (the main run: the estimate of each check,
   :func:`paper_checks.claim.plan`, and :data:`MAIN_N_LIMIT`; :func:`horizon_estimate`,
   :func:`nmpc_estimate`; ``growth`` by the degree and size limits of
   :mod:`verify.safe_expr` and on the numbers of variables and fields), and refuses with the estimate and
   the flag that raises it (:func:`refuse_over`);
3. runs under a wall-clock :class:`Deadline` of the same budget, a safety net for estimates that are
   wrong: when it expires the computation is stopped (a main-run check becomes ``unresolved``; a tool
   stops with one line on stderr and exit 2).

The estimates are deliberately conservative and cheap, fitted to runs on the 2-core reference machine
(docs' Benchmarks page); retune them here, in one place.
"""
from __future__ import annotations

import math
import signal
import sys
import threading
import time

from .errors import UsageError

__all__ = ["BudgetExceeded", "Deadline", "check_budget", "refuse_over", "horizon_estimate",
           "nmpc_estimate", "MAIN_N_LIMIT", "HORIZON_N_LIMIT", "NC_LIMIT"]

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
    return f"{seconds:.0f} s" if seconds >= 10 else f"{seconds:.1f} s"


def refuse_over(estimate: float, budget: float, what: str, smaller: str) -> None:
    """Raise a one-line :class:`UsageError` when ``estimate`` exceeds ``budget``.

    >>> refuse_over(3.2e9, 600, "horizon --n 300", "a smaller --n")
    Traceback (most recent call last):
    ...
    verify.errors.UsageError: horizon --n 300: estimated 3.2e+09 s exceeds the budget of 600 s (raise it with --budget, or choose a smaller --n)
    """
    if not estimate <= budget:  # also refuses a NaN estimate
        raise UsageError(f"{what}: estimated {_fmt(estimate)} exceeds the budget of {_fmt(budget)} "
                         f"(raise it with --budget, or choose {smaller})")


def _exp(base: float, power: float) -> float:
    """``base ** power`` without OverflowError (inf instead)."""
    try:
        return base ** power
    except OverflowError:
        return math.inf


# --------------------------------------------------------------------------- estimates

def horizon_estimate(n: int, nc_max: int) -> float:
    """Seconds of the horizon table: :func:`liealg.reachability.estimate_seconds` (overflow-safe) for the rows
    up to ``Nc = n + 1``, and the rows beyond at their measured cost (n = 3: 2 s at Nc = 10, 6-8 s at
    Nc = 15-20 on a loaded machine; taken as ``0.03 Nc^2 n / 3`` s each)."""
    from liealg.reachability import estimate_seconds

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


# --------------------------------------------------------------------------- the wall-clock net

class Deadline:
    """``with Deadline(seconds, what): ...`` stops the block with :class:`BudgetExceeded` after ``seconds``.

    Uses ``SIGALRM`` (pure-Python work, such as sympy's, is stopped at the next bytecode; a call into C, such
    as one flint operation, finishes first).  :class:`BudgetExceeded` is not an ``Exception``, so a broad
    ``except Exception`` inside the block does not swallow it; once expired the alarm fires again every
    quarter second until the block is left.  With ``progress``, it calls ``progress(message)`` every
    ``every`` seconds of long work.  Outside the main thread, or where ``SIGALRM`` does not exist, it only
    records time (no stop).  Deadlines do not nest: an inner one replaces the outer one's timer.
    """

    def __init__(self, seconds: float, what: str = "the computation", flag: str = "--budget",
                 progress=None, every: float = 10.0):
        self.seconds, self.what, self.flag = float(seconds), what, flag
        self.progress, self.every = progress, float(every)
        self.expired = False
        self._armed = False
        self.start = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def message(self) -> str:
        """The one-line refusal: what, how long it ran, the budget and the flag that raises it."""
        return (f"{self.what}: stopped after {_fmt(self.elapsed())}, over the budget of {_fmt(self.seconds)} "
                f"(raise it with {self.flag})")

    def _fire(self, signum, frame):  # pragma: no cover - timing dependent
        if not self._armed:
            return
        if self.elapsed() >= self.seconds - 1e-3 or self.expired:
            if not self.expired:
                self.expired = True
                signal.setitimer(signal.ITIMER_REAL, 0.25, 0.25)
            raise BudgetExceeded(self.message())
        if self.progress is not None:
            self.progress(f"{self.what}: still working after {_fmt(self.elapsed())} (budget {_fmt(self.seconds)})")
        signal.setitimer(signal.ITIMER_REAL, max(1e-3, min(self.every, self.seconds - self.elapsed())), 0)

    def __enter__(self) -> "Deadline":
        self.start = time.perf_counter()
        self._usable = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
        if self._usable:
            self._previous_hook = sys.unraisablehook
            sys.unraisablehook = self._unraisable
            self._previous = signal.signal(signal.SIGALRM, self._fire)
            self._armed = True
            first = self.seconds if self.progress is None else min(self.every, self.seconds)
            signal.setitimer(signal.ITIMER_REAL, max(first, 1e-3), 0)
        return self

    def __exit__(self, *exc) -> bool:
        if self._usable:
            self._armed = False
            signal.setitimer(signal.ITIMER_REAL, 0, 0)
            signal.signal(signal.SIGALRM, self._previous if self._previous is not None else signal.SIG_DFL)
            sys.unraisablehook = self._previous_hook
        return False

    def _unraisable(self, info) -> None:
        """An alarm that lands in a finaliser or weakref callback cannot be raised there: stay quiet (the
        next alarm, a quarter second later, stops the block), and leave every other report as it was."""
        if isinstance(info.exc_value, BudgetExceeded):
            return
        self._previous_hook(info)
