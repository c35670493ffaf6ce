"""The per-check time table of ``python -m verify -v``: where the seconds of a run went."""

from __future__ import annotations

from collections.abc import Sequence

from .report import table

__all__ = ["time_table"]


def time_table(claims: Sequence, total: float) -> str:
    """The checks by time, slowest first, with their share of the run and the running share.

    Parameters
    ----------
    claims : sequence of objects with ``id`` and ``seconds``
        The checks of the run (:class:`paper_checks.claim.Claim`).
    total : float
        Wall seconds of the whole run (checks and what lies between them).

    Returns
    -------
    str
        A text table: id, seconds, % of the run, cumulative %; and a last line with the time
        outside the checks.

    Examples
    --------
    >>> from types import SimpleNamespace as C
    >>> print(time_table([C(id="a", seconds=1.0), C(id="b", seconds=3.0)], 5.0))
    check  seconds  share  cumulative
    -----  -------  -----  ----------
    b      3.00     60.0%  60.0%
    a      1.00     20.0%  80.0%
    outside the checks: 1.00 s (20.0%)
    """
    total = max(float(total), 1e-12)
    rows, running = [], 0.0
    for c in sorted(claims, key=lambda c: -float(c.seconds)):
        running += float(c.seconds)
        rows.append(
            (c.id, f"{float(c.seconds):.2f}", f"{100 * float(c.seconds) / total:.1f}%", f"{100 * running / total:.1f}%")
        )
    rest = max(total - running, 0.0)
    return (
        table(("check", "seconds", "share", "cumulative"), rows)
        + f"\noutside the checks: {rest:.2f} s ({100 * rest / total:.1f}%)"
    )
