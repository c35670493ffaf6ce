"""Nothing a reader sees about this build's results is typed by hand (issue 19, point 10).

The hand-written documentation pages (``docs/*.rst``; everything under ``_generated`` is made from
computations at build time) may state a number only if the paper prints it
(:data:`paper_checks.printed.PRINTED_NUMBERS`: equation numbers, the paper's sizes and data).  Not
counted: ``.. include::`` lines, doctest examples (their output is checked when the tests run),
inline literals (commands a reader types) and integers inside formulas (indices and constants of
the mathematics; a decimal inside a formula is still counted).
"""

import re
from pathlib import Path

import pytest

from paper_checks.printed import PRINTED_NUMBERS

DOCS = Path(__file__).resolve().parent.parent / "docs"
NUMBER = re.compile(r"(?<![\w.])[-−]?\d+(?:[.,]\d+)?(?:[eE][-+]?\d+)?(?![\w])")


def stated_numbers(text: str) -> list[tuple[int, str]]:
    """``(line, number)`` for every number a page states, outside the parts that are not counted.

    Examples
    --------
    >>> stated_numbers("the floor is 1.2e-6 ``--n 16`` :math:`x_2` :math:`0.5` (A.20)\\n>>> 1 + 1\\n2\\n")
    [(1, '1.2e-6'), (1, '0.5')]
    """
    out = []
    in_doctest = in_math = False
    for number, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if stripped.startswith(".. include::"):
            continue
        if stripped.startswith((">>>", "...")):
            in_doctest = True
            continue
        if in_doctest:
            if stripped:
                continue  # the expected output of an example
            in_doctest = False
        if stripped.startswith(".. math::"):
            in_math = True
            continue
        if in_math and (not stripped or line.startswith((" ", "\t"))):
            out += [(number, m) for m in re.findall(r"\d+\.\d+", line)]
            continue
        in_math = False
        line = re.sub(r"``[^`]*``", " ", line)
        decimals = [m for math in re.findall(r":math:`([^`]*)`", line) for m in re.findall(r"\d+\.\d+", math)]
        line = re.sub(r":math:`[^`]*`", " ", line)
        out += [(number, m) for m in NUMBER.findall(line)]
        out += [(number, m) for m in decimals]
    return out


PAGES = sorted(DOCS.glob("*.rst"))


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_a_hand_written_page_states_no_number_the_paper_does_not_print(page):
    typed = [
        (line, n)
        for line, n in stated_numbers(page.read_text(encoding="utf-8"))
        if n.lstrip("-−").replace(",", ".") not in PRINTED_NUMBERS
    ]
    assert not typed, f"{page.name} states numbers that are neither the paper's nor generated: {typed}"


def test_the_rule_catches_a_typed_result():
    assert stated_numbers("the loop settles in 6 samples, floor 1e-5")[-1] == (1, "1e-5")
    assert [n for _, n in stated_numbers("within about 1e-5 of pi/2") if n not in PRINTED_NUMBERS] == ["1e-5"]
