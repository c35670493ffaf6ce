"""The gallery's examples (``verify/examples.py``) against the known mathematics, and the gallery page.

The expected values are those of the literature, written here independently of the engine:
growth vectors (Murray 1994; Laumond; Bryant and Hsu for Hilbert–Cartan) and chained-form
convertibility (Murray and Sastry 1993; Sørdalen 1993 for the trailers).
"""

from __future__ import annotations

import html
import importlib.util
import sys
from pathlib import Path

import pytest

from verify.examples import EXAMPLES, by_key

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "docs" / "_build" / "html"

#: Generic growth vectors (dimensions of g_1, g_2, ...).
KNOWN_GROWTH = {
    "unicycle": (2, 3),
    "car": (2, 3, 4),
    "car-chained": (2, 3, 4),
    "trailer-1": (2, 3, 4),
    "trailer-2": (2, 3, 4, 5),
    "trailer-3": (2, 3, 4, 5, 6),  # N trailers: (2, 3, ..., N + 3) at a generic point (Laumond; Sørdalen)
    "disguised-4": (2, 3, 4),  # a change of coordinates keeps the growth vector
    "random-4": (2, 3, 4),  # generic 2-input systems on R^4 grow like the Engel system
    "brockett": (2, 3),
    "free-3-2": (3, 6),  # free nilpotent Lie algebra on 3 generators, step 2: 3 + 3 brackets
    "hilbert-cartan": (2, 3, 5),
}

#: Feedback-equivalent to chained form, generically (2-input systems).
KNOWN_CHAINED = {
    "unicycle": True,
    "car": True,
    "car-chained": True,
    "trailer-1": True,  # Sørdalen: N trailers hitched at the axle centres are chained-form convertible
    "trailer-2": True,
    "trailer-3": True,
    "disguised-4": True,  # a (2,4) chained system in other coordinates
    "random-4": True,  # generic on R^4: Engel's theorem (growth (2,3,4) means locally Engel = chained)
    "brockett": True,
    "hilbert-cartan": False,  # (2,3,5) is not the Goursat growth (2,3,4,5)
}


def test_every_example_has_known_values():
    assert {ex.key for ex in EXAMPLES} == set(KNOWN_GROWTH)
    assert {ex.key for ex in EXAMPLES if ex.inputs == 2} == set(KNOWN_CHAINED)


def test_example_commands_are_what_the_cli_accepts():
    from verify.cli import main

    ex = by_key("brockett")
    assert ex.command("growth") == "python -m verify growth --vars x,y,z --field 1,0,-y --field 0,1,x"
    assert main(list(ex.argv("growth"))) == 0
    with pytest.raises(ValueError):
        by_key("free-3-2").argv("chained")


@pytest.mark.parametrize("key", sorted(KNOWN_GROWTH))
def test_growth_vector_is_the_known_one(key):
    from liealg.lie.filtration import generic_filtration

    system, _ = by_key(key).system()
    result = generic_filtration(system, seed=0)
    assert tuple(result.growth) == KNOWN_GROWTH[key]
    assert result.degree == len(KNOWN_GROWTH[key]) and result.larc


@pytest.mark.parametrize("key", sorted(KNOWN_CHAINED))
def test_chained_verdict_is_the_known_one(key):
    from liealg.chained_form import chained_form

    system, _ = by_key(key).system()
    report = chained_form(system, seed=0, construct=False)
    assert report.convertible is KNOWN_CHAINED[key], report.reason
    if key == "hilbert-cartan":
        derived = next(c for c in report.conditions if c.name.startswith("derived flag"))
        assert derived.holds is False and "(2, 3, 5)" in derived.detail
    if key == "car":
        # the car's fields, hence the chained form, are singular where cos(phi) = 0 (phi = ±pi/2)
        assert any("cos(phi) = 0" in s for s in report.singular), report.singular


def test_gallery_lists_a_run_of_each_tool_for_each_example():
    pytest.importorskip("sphinx")
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        spec = importlib.util.spec_from_file_location("gen_gallery", ROOT / "docs" / "_ext" / "gen_gallery.py")
        gen = importlib.util.module_from_spec(spec)
        sys.modules["gen_gallery"] = gen  # its dataclass resolves its module by name
        spec.loader.exec_module(gen)
    finally:
        sys.path.pop(0)
    argvs = [r.argv for r in gen.runs(None)]
    for ex in EXAMPLES:
        for tool in ("growth", "horizon") + (("chained",) if ex.inputs == 2 else ()):
            assert ex.argv(tool, json="{json}") in argvs, (ex.key, tool)


@pytest.mark.skipif(
    not (SITE / "gallery.html").exists(),
    reason="the docs are not built (sphinx-build -W -b html docs docs/_build/html)",
)
def test_built_gallery_page_shows_every_example():
    # Sphinx sets straight quotes as typographic ones (Brockett's -> Brockett’s)
    page = html.unescape((SITE / "gallery.html").read_text(encoding="utf-8")).replace("\u2019", "'")
    for ex in EXAMPLES:
        assert ex.name in page, ex.key  # in the overview, linked to the example's own page
        own = html.unescape((SITE / "_generated" / "gallery" / f"{ex.key}.html").read_text(encoding="utf-8"))
        assert f"gallery-{ex.key}.json" in own, ex.key
        page += own.replace("\u2019", "'")
    assert page.count("not applicable: 3 inputs") >= 1
