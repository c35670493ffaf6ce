"""``python -m verify``: run the paper's claims, or one of the tools (``growth``, ...).

Exit status: 0 when every claim was decided (a claim that ``fails`` is a finding about the
paper, not an error of the tool), 1 when a check errored or stayed ``unresolved`` (and, with
``--strict``, when a claim fails), 2 on bad usage.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import importlib
import os
import sys
import time
from typing import NoReturn

from .budget import BudgetExceeded
from .errors import UsageError

#: Subcommand name -> module with ``add_arguments(parser)`` and ``run(args) -> int``.
#:
#: Every command gets, from :func:`main`: its ``--json`` / ``--plot`` / ``--parquet`` paths checked before
#: ``run`` (:func:`verify.paths.check_output`, no two naming one file), an empty ``--at`` refused, its
#: ``--budget`` validated and enforced as one wall clock from the start of the command (a
#: :class:`~verify.budget.Deadline`, and the supervisor's hard stop under ``python -m verify``), ``--json -``
#: with only JSON on stdout (the human output goes to stderr), ASCII output where the terminal cannot encode
#: it (:mod:`verify.text`), and one-line errors.  A command reading expressions uses
#: :func:`verify.safe_expr.parse_expression`; one doing long work estimates its cost with :mod:`verify.budget`.
SUBCOMMANDS = {
    "growth": "verify.growth",
    "nmpc": "verify.nmpc",
    "horizon": "verify.horizon",
    "sweep": "verify.sweep",
    "chained": "verify.chained",
}


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr and exit 2."""

    def error(self, message: str) -> NoReturn:  # noqa: D401 - argparse API
        raise UsageError(f"{self.prog}: {message}")


def positive_int(minimum: int, name: str):
    """argparse type: an integer >= ``minimum``, with a one-line message otherwise."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{name} must be >= {minimum}, got {value}")
        return value

    return parse


def _main_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="python -m verify",
        description="Check every claim of Courtial-Fruchard-Allibert (ICRA 2012) for a (2,n) chained system. "
        f"Tools: {', '.join(SUBCOMMANDS)} (python -m verify TOOL --help).",
    )
    parser.add_argument(
        "--n", type=positive_int(2, "--n"), default=5, help="dimension of the (2,n) chained system (default 5)"
    )
    from .budget import NC_LIMIT
    from .numbers import SEED_LIMIT, integer, real

    parser.add_argument(
        "--seed", type=integer("--seed", 0, SEED_LIMIT - 1), default=0, help="seed of every random point (default 0)"
    )
    parser.add_argument(
        "--nc-max",
        type=integer("--nc-max", 1, NC_LIMIT),
        default=None,
        help="largest control horizon for the identities that do not depend on n (default n)",
    )
    parser.add_argument(
        "--budget",
        type=real("--budget"),
        default=600.0,
        help="seconds the run may take: refused up front when estimated longer, and a check still "
        "running at the end of it is stopped (unresolved) (default 600)",
    )
    parser.add_argument("--only", default=None, help="comma-separated claim ids to run")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the results as JSON (- for stdout)")
    parser.add_argument("--strict", action="store_true", help="also exit 1 when a claim fails")
    parser.add_argument("-v", "--verbose", action="store_true", help="print each claim's evidence summary")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")
    parser.add_argument("--list", action="store_true", help="list the claim ids and exit")
    return parser


def _run_claims(args: argparse.Namespace) -> int:
    import paper_checks
    from paper_checks.claim import REGISTRY, STATUSES, Context

    from .report import format_sizes, table, verdict_summary, write_json

    if args.list:
        for claim_id in REGISTRY:
            print(claim_id)
        if args.json:
            write_json(
                args.json,
                {
                    "claims": [
                        {"id": claim_id, "statement": _first_line(func.__doc__)} for claim_id, func in REGISTRY.items()
                    ]
                },
            )
        return 0
    only = None
    if args.only is not None:
        only = [c.strip() for c in args.only.split(",")]
        if any(not c for c in only):
            raise UsageError(f"--only: empty claim id in {args.only!r} (give comma-separated ids, see --list)")
        unknown = [c for c in only if c not in REGISTRY]
        if unknown:
            raise UsageError(f"unknown claim id(s): {', '.join(unknown)} (see --list)")
    from .budget import MAIN_N_LIMIT, check_budget, refuse_over

    budget = check_budget(args.budget)
    if args.n > MAIN_N_LIMIT:  # every estimate is astronomically over any budget there
        refuse_over(float("inf"), budget, f"python -m verify --n {args.n}", f"--n <= {MAIN_N_LIMIT}")

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"  … {message}", file=sys.stderr, flush=True)

    def on_start(index: int, total: int, claim_id: str) -> None:
        if not args.quiet:
            print(f"[{index}/{total}] {claim_id}", file=sys.stderr, flush=True)

    ctx = Context(n=args.n, seed=args.seed, nc_max=args.nc_max, progress=progress, budget=budget)
    try:  # every check's own estimate, added up: the run is refused up front when over the budget
        paper_checks.plan(ctx, only or list(REGISTRY), budget)
    except paper_checks.TooLarge as exc:
        raise UsageError(str(exc)) from None
    start = time.perf_counter()
    skipped: list = []
    claims = _run_within_budget(ctx, only, on_start, skipped, budget)
    total = time.perf_counter() - start

    rows = [
        (c.id, c.ref, c.status, c.strength or "-", c.method, format_sizes(c.sizes), f"{c.seconds:.2f}s") for c in claims
    ]
    print(
        table(
            ("id", "reference", "verdict", "strength", "method", "sizes", "time"),
            rows,
            max_width=(22, 32, 10, 13, 44, 32, 9),
        )
    )
    if args.verbose:
        from .timing import time_table

        print("\n" + time_table(claims, total))
        print()
        for c in claims:
            print(f"{c.id}: {c.evidence.get('summary', '')}")
            if c.correction:
                print(f"    holds instead: {c.correction}")
    counts = {s: sum(c.status == s for c in claims) for s in STATUSES}
    summary = verdict_summary(claims)
    print(f"\n{len(claims)} claims for n = {args.n} (seed {args.seed}): {summary}; {total:.1f} s")
    for c in claims:
        if c.status in ("fails", "corrected", "unresolved"):
            print(f"  {c.id} {c.status}: {c.evidence.get('summary', '')}")
    reasons: dict = {}
    for item in skipped:
        reasons.setdefault(item["reason"], []).append(item["id"])
    for reason, ids in reasons.items():
        print(f"  not applicable for n = {args.n}: {', '.join(ids)} ({reason})")
    if args.json:
        write_json(
            args.json,
            {
                "n": args.n,
                "seed": args.seed,
                "claims": [c.to_json() for c in claims],
                "skipped": skipped,
                "seconds": round(total, 3),
            },
        )
    if counts["unresolved"]:
        return 1
    if args.strict and counts["fails"]:
        return 1
    return 0


def _first_line(doc: str | None) -> str:
    return doc.strip().splitlines()[0] if doc and doc.strip() else ""


def _run_within_budget(ctx, only, on_start, skipped: list, budget: float) -> list:
    """:func:`paper_checks.run_all`, each check under a :class:`~verify.budget.Deadline` that ends with the
    run's budget (counted from the start of the command): a check still running when it ends is stopped and
    reported ``unresolved``, and the checks after it are not started."""
    import paper_checks
    from paper_checks.claim import REGISTRY, Claim, NotApplicable

    from .budget import BudgetExceeded, Deadline, clock_start

    ids = [cid for cid in REGISTRY if only is None or cid in only]
    results = []
    start = clock_start()
    for index, claim_id in enumerate(ids, 1):
        on_start(index, len(ids), claim_id)
        func = REGISTRY[claim_id]
        deadline = Deadline(budget, claim_id, start=start)
        stop = Claim(
            id=claim_id,
            ref=getattr(func, "ref", ""),
            statement=_first_line(func.__doc__),
            reading="",
            status="unresolved",
            method="not decided: the run's budget ran out",
            evidence={"summary": f"not started: the run's budget of {budget:g} s ran out (raise it with --budget)"},
        )
        if deadline.elapsed() >= budget:
            results.append(stop)
            continue
        began = time.perf_counter()
        try:
            with deadline:
                results.append(paper_checks.run_check(claim_id, ctx))
        except NotApplicable as exc:
            skipped.append({"id": claim_id, "reason": str(exc)})
        except BudgetExceeded:
            ran = time.perf_counter() - began
            stop.seconds = round(ran, 4)
            stop.evidence["summary"] = (
                f"stopped after {ran:.1f} s, when the run's budget of {budget:g} s ran out (raise it with --budget)"
            )
            results.append(stop)
    return results


def _check_outputs(args) -> None:
    """Every command's output paths, validated once, before any work; no two of them may name one file."""
    from .paths import check_output, same_file

    if getattr(args, "json", None) == "-" and sys.stdout is None:
        raise UsageError("--json -: standard output is closed; give a file name")
    named = []
    for flag, kind in (("--json", "json"), ("--plot", "plot"), ("--parquet", "json")):
        path = getattr(args, flag[2:], None)
        if path is not None:
            check_output(path, flag, kind)
            if path != "-":
                named.append((flag, path))
    for i, (flag, path) in enumerate(named):
        for other, other_path in named[i + 1 :]:
            if same_file(path, other_path):
                raise UsageError(f"{flag} and {other} name the same file {path!r}: give each its own path")


def _check_points(args) -> None:
    """An empty ``--at`` is an error (leave the option out for the generic case), never "no point"."""
    at = getattr(args, "at", None)
    if at is not None and not at.strip():
        raise UsageError("--at: empty point; give name=value pairs (e.g. theta=0), or leave --at out")


#: The main run's label in messages.
MAIN = "python -m verify"


def _refuse_what_list_ignores(argv: list) -> None:
    """``--list`` prints the claim ids (``--json`` too); any other option given with it is an error, not ignored."""
    parser = _main_parser()
    for action in parser._actions:  # parse again with no defaults: only what was given is in the namespace
        action.default = argparse.SUPPRESS
    given = vars(parser.parse_args(argv))
    flags = {a.dest: a.option_strings[-1] for a in parser._actions if a.option_strings}
    ignored = [flags[d] for d in given if d not in ("list", "json", "quiet")]
    if ignored:
        raise UsageError(
            f"--list prints the claim ids and takes only --json and -q; it does not use {', '.join(sorted(ignored))}"
        )


def _run(func, args, command: str) -> int:
    """Run a command under its one wall clock (``--budget``, from the start of the command: the soft
    :class:`~verify.budget.Deadline` for a tool, the supervisor's hard stop for every command); with
    ``--json -`` only the JSON goes to stdout (the human output goes to stderr)."""
    from . import report
    from .budget import Deadline, announce, check_budget, clock_start

    _check_outputs(args)
    _check_points(args)
    with contextlib.ExitStack() as stack:
        budget = getattr(args, "budget", None)
        if budget is not None and not getattr(args, "list", False):
            budget = check_budget(budget)
            announce(budget, command)
            if command != MAIN:  # the main run stops its checks itself (unresolved) and still reports
                stack.enter_context(Deadline(budget, command, start=clock_start()))
        if getattr(args, "json", None) == "-":
            stack.enter_context(report.json_stream(sys.stdout))
            stack.enter_context(contextlib.redirect_stdout(sys.stderr))
        return func(args)


def main(argv: list[str] | None = None, start: float | None = None) -> int:
    """Entry point of ``python -m verify``; returns the exit status.

    ``start`` (``time.monotonic()`` seconds) is when the command began, for its wall clock (default now);
    :mod:`verify.supervisor` passes the start of the process."""
    from .budget import start_clock, stop_clock
    from .text import ascii_fallback

    start_clock(start)
    try:
        ascii_fallback(sys.stdout, sys.stderr)
        argv = list(sys.argv[1:] if argv is None else argv)
        return _flushed(_main(argv))
    finally:
        stop_clock()


def _flushed(code: int) -> int:
    """Flush stdout now, so that a failed write (a full disk) is one line and exit 2, not a report at exit."""
    try:
        if sys.stdout is not None:  # None: started with stdout closed (print then writes nothing)
            sys.stdout.flush()
    except OSError as exc:
        _silence_stdout()
        print(f"error: cannot write the output: {exc.strerror or type(exc).__name__}", file=sys.stderr)
        return 2
    except ValueError:  # stdout closed by the caller
        pass
    return code


def _silence_stdout() -> None:
    """Point the stdout file descriptor at /dev/null, so that the interpreter's last flush succeeds."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


#: errno values of a write that cannot succeed (full disk, quota, file too large, I/O error).
_WRITE_ERRORS = {getattr(errno, name) for name in ("ENOSPC", "EDQUOT", "EFBIG", "EIO") if hasattr(errno, name)}


def _main(argv: list) -> int:
    try:
        if argv and argv[0] in SUBCOMMANDS:
            module = importlib.import_module(SUBCOMMANDS[argv[0]])
            parser = _Parser(prog=f"python -m verify {argv[0]}", description=module.__doc__)
            module.add_arguments(parser)
            args = parser.parse_args(argv[1:])
            return _run(module.run, args, argv[0])
        if argv and not argv[0].startswith("-"):
            raise UsageError(f"unknown command {argv[0]!r}; the tools are: {', '.join(SUBCOMMANDS)}")
        args = _main_parser().parse_args(argv)
        if args.list:
            _refuse_what_list_ignores(argv)
        return _run(_run_claims, args, MAIN)
    except UsageError as exc:
        print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `python -m verify --list | head -3`: the reader left, nothing to report
        _silence_stdout()
        return 1
    except OSError as exc:
        if exc.errno not in _WRITE_ERRORS or os.environ.get("VERIFY_DEBUG"):
            return _internal(exc)
        _silence_stdout()
        print(f"error: cannot write the output: {exc.strerror or type(exc).__name__}", file=sys.stderr)
        return 2
    except BudgetExceeded as exc:  # a deadline that no command caught (a BaseException, not an Exception)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (RecursionError, MemoryError) as exc:
        print(f"error: the input is too large to handle ({type(exc).__name__})", file=sys.stderr)
        return 2
    except Exception as exc:  # never a traceback on the command line (VERIFY_DEBUG=1 shows it)
        return _internal(exc)


def _internal(exc: Exception) -> int:
    if os.environ.get("VERIFY_DEBUG"):
        raise exc
    print(
        f"error: internal error, please report it: {type(exc).__name__}: {' '.join(str(exc).split())[:300]}",
        file=sys.stderr,
    )
    return 1
