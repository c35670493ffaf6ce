"""The documentation's executable examples, and its generators on hand-made claim records.

* Every ``>>>`` example in the pages ``docs/*.rst`` runs as a doctest (pytest collects one test per
  page), so the code shown to readers is the code that works.
* The formatting helpers of ``docs/_ext/render.py`` run their own doctests.
* The errata and claims generators turn a claims JSON into pages: checked on a record made here,
  so a wrong field or a dropped counterexample is caught without running the engine.
"""

from __future__ import annotations

import doctest
import importlib.util
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parent.parent / "docs"
#: The pages that show ``>>>`` examples.
PAGES = [p for p in sorted(DOCS.glob("*.rst")) if doctest.DocTestParser().get_examples(p.read_text(encoding="utf-8"))]
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _load(name: str):
    """Import a module of docs/_ext by file path (docs/_ext is not a package).

    The generators import their siblings by name, as Sphinx does with docs/_ext on its path, so
    each is registered in ``sys.modules`` under that name.
    """
    if name in sys.modules and getattr(sys.modules[name], "__file__", "").startswith(str(DOCS)):
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, DOCS / "_ext" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]  # no half-imported module for the next test
        raise
    return module


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_docs_page_examples_run(page):
    text = page.read_text(encoding="utf-8")
    parser = doctest.DocTestParser()
    test = parser.get_doctest(text, {}, page.name, str(page), 0)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {page.name} failed"


def test_docs_have_executable_examples():
    """The getting-started page shows running code: at least one example must exist."""
    text = (DOCS / "getting-started.rst").read_text(encoding="utf-8")
    assert len(doctest.DocTestParser().get_examples(text)) >= 3


def test_render_helpers_doctests():
    render = _load("render")
    failed, attempted = doctest.testmod(render, optionflags=FLAGS)
    assert attempted > 0 and failed == 0


def test_aligned_sum_breaks_long_sums_one_group_per_line():
    import sympy

    render = _load("render")
    xs = sympy.symbols("x0:40")
    lines = render.sum_lines(sum(x**3 for x in xs), width=40)
    text = render.aligned_sum("s", sum(x**3 for x in xs), width=40)
    assert text.startswith(r"\begin{aligned}") and text.endswith(r"\end{aligned}")
    assert all(line in text for line in lines)
    body = lines
    assert len(body) > 5
    assert all(render.visual_len(line) <= 40 + 12 for line in body)
    # every term is shown exactly once
    assert sum(line.count("^{3}") for line in body) == 40


def test_text_with_math_turns_dollars_into_math_roles():
    render = _load("render")
    out = render.text_with_math(r"$b_{i,j} = 0$ for all $i$")
    assert out == r":math:`b_{i,j} = 0` for all :math:`i`"


def test_escape_keeps_a_summary_from_starting_a_list_or_field():
    """``(8) maps ...`` would be an enumerated list, ``:name: x`` a field: both are escaped."""
    publish_doctree = pytest.importorskip("docutils.core", reason="docutils comes with the docs extra").publish_doctree

    render = _load("render")
    for text in ("(8) maps (7) onto (9)", "3. three", "- minus", ":key: value", "* star"):
        tree = publish_doctree(render.escape(text), settings_overrides={"report_level": 5})
        assert tree.children[0].tagname == "paragraph", text
        assert tree.astext() == text


def _fake_context(claims_n5):
    pytest.importorskip("sphinx")
    for name in ("render", "engine_pages", "gen_claims", "gen_errata"):
        _load(name)
    engine_pages, gen_claims = sys.modules["engine_pages"], sys.modules["gen_claims"]
    run = gen_claims.claims_run(5)
    result = engine_pages.Result(run, 0, "", "", 0.1, json={"n": 5, "seed": 0, "claims": claims_n5, "seconds": 1.0})

    class Config:
        engine_pages_claims_n = (5,)

    return Config, {"results": {run: result}, "machine": engine_pages.machine()}


def _claim(cid, status, correction=None, evidence=None):
    return {
        "id": cid,
        "ref": f"Appendix, eq. ({cid})",
        "statement": f"$x_{{{cid}}} = 1$",
        "reading": "as printed",
        "status": status,
        "correction": correction,
        "method": "exact",
        "sizes": {"n": 5, "Nc": [3, 4, 5]},
        "evidence": {"summary": "one line", **(evidence or {})},
        "seconds": 0.5,
    }


def test_errata_page_shows_printed_formula_beside_correction_and_counterexample():
    claims = [
        _claim("A.20", "holds"),
        _claim("A.22", "corrected", correction="$x = 2$", evidence={"counterexample": {"v": ["1/2", "3"]}}),
        _claim("A.30", "fails", evidence={"witness": [1, 2]}),
    ]
    config, context = _fake_context(claims)
    page = sys.modules["gen_errata"].render(config, context)["errata.rst"]
    assert "A.20" not in page.replace("A.20)", "")  # a claim that holds is no erratum
    assert ":math:`x = 2`" in page and ":math:`x_{A.22} = 1`" in page
    assert '"1/2"' in page and "A.30" in page and "no formula that holds was found" in page


def test_claims_page_lists_every_claim_with_verdict_and_sizes():
    claims = [_claim("A.20", "holds"), _claim("A.22", "unresolved", evidence={"traceback": "Traceback ...boom"})]
    config, context = _fake_context(claims)
    files = sys.modules["gen_claims"].render(config, context)
    page = files["claims.rst"]
    assert ":v-holds:`holds`" in page and ":v-unresolved:`unresolved`" in page
    # the records are on the page of their part of the paper (the Appendix for both), listed from the overview
    assert "_generated/claims/appendix" in page and set(files) >= {"claims/appendix.rst"}
    records = files["claims/appendix.rst"]
    assert "Nc = 3..5" in records and "boom" in records
    assert '"id": "A.22"' in files["claims-n5.json"]


def test_benchmarks_page_flags_a_recording_made_with_other_code():
    """record.py and the benchmarks page hash the same files: a fresh recording is not flagged, an old one is."""
    pytest.importorskip("sphinx")
    for name in ("render", "engine_pages", "gen_benchmarks"):
        _load(name)
    gen = sys.modules["gen_benchmarks"]
    spec = importlib.util.spec_from_file_location("record_measurements", DOCS / "_measurements" / "record.py")
    record = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(record)
    script = "benchmarks/bench_growth.py"
    path = DOCS.parent / script
    if not path.exists():
        pytest.skip("no benchmark script to hash")
    fresh = {"code_sha256": record.code_sha256(script)}
    assert gen._stale(fresh, path) == ""
    assert "has changed since this recording" in gen._stale({"code_sha256": "0" * 64}, path)


def test_a_recording_depends_on_the_modules_imported_by_name():
    """The claims run imports its check modules by name (importlib over paper_checks.SECTIONS): a change in
    any of them must mark the recording of bench_claims stale, so they are among its hashed files."""
    spec = importlib.util.spec_from_file_location("record_measurements", DOCS / "_measurements" / "record.py")
    record = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(record)
    if not (DOCS.parent / "benchmarks" / "bench_claims.py").exists():
        pytest.skip("no benchmark script to hash")
    files = {p.relative_to(DOCS.parent).as_posix() for p in record.dependencies("benchmarks/bench_claims.py")}
    import paper_checks

    for name in paper_checks.SECTIONS:
        assert name.replace(".", "/") + ".py" in files
    assert "liealg/car/rotation.py" in files  # imported by a check module, transitively


EXTENSIONS = sorted(p.stem for p in (DOCS / "_ext").glob("*.py"))


@pytest.mark.parametrize("name", EXTENSIONS)
def test_every_docs_extension_module_passes_its_doctests(name, monkeypatch):
    """The doctests of every module of docs/_ext run (they are not in a package pytest collects)."""
    pytest.importorskip("sphinx")
    monkeypatch.syspath_prepend(str(DOCS / "_ext"))  # the extensions import each other by name, as in Sphinx
    module = _load(name)
    failed, _ = doctest.testmod(module, optionflags=FLAGS)
    assert failed == 0


def test_evidence_values_render_as_typeset_text_not_json():
    render = _load("render")
    evidence = {
        "counterexample": {"v": ["1/2", "-3"], "w": [1, 2]},
        "rank": 3,
        "residual": 0.00031622776601683794,
        "rows": [{"n": 3, "seconds": 0.5}, {"n": 4, "seconds": 1.25}],
        "n_asked": 5,
        "parts": [{"name": "ring", "verdict": "holds", "strength": "exact", "terms": 12}],
    }
    text = render.evidence_table(evidence)
    assert r"\tfrac{1}{2}" in text and "3.162×10⁻⁴" in text and "0.00031622776601683794" not in text
    assert "n asked" not in text and "n_asked" not in text  # bookkeeping keys stay out
    assert ":v-holds:`holds` :s-exact:`exact`" in text  # a part's verdict and strength
    assert '"v"' not in text and "{" not in text.replace("\\tfrac{", "").replace("{2}", "").replace("{1}", "")


def test_wide_benchmark_records_are_split_into_tables_that_repeat_their_key_columns():
    pytest.importorskip("sphinx")
    for name in ("render", "engine_pages", "gen_benchmarks"):
        _load(name)
    gen = sys.modules["gen_benchmarks"]
    rows = [
        {"sim": s, "nc": nc, **{f"field_{k}_seconds": 0.1 * k * nc for k in range(12)}} for s in (1, 2) for nc in (3, 5)
    ]
    text = gen.records_tables(rows)
    tables = text.count(".. list-table::")
    assert tables >= 2 and "more columns" in text  # folded, one click away
    assert text.count("     - Nc") == tables  # every table repeats the key columns
    for block in text.split(".. list-table::")[1:]:
        header = block.split("   * - ", 2)[1]
        assert header.count("\n     - ") + 1 <= gen.MAX_COLUMNS


def test_command_output_is_wrapped_to_100_columns():
    render = _load("render")
    line = "$ python -m verify horizon " + " ".join(f"--target {k},0,0" for k in range(40))
    block = render.code_block(line + "\n" + "x" * 250, "none")
    assert max(len(s) for s in block.splitlines()) <= render.CODE_COLUMNS + 3  # the directive's indent
    assert block.count(" \\\n") >= 1  # a command continues as a shell reads it


def test_cite_page_and_citation_file_name_the_same_paper():
    """The paper's reference on the cite page is the one CITATION.cff gives (title, pages, HAL id)."""
    page = (DOCS / "cite.rst").read_text(encoding="utf-8")
    cff = (DOCS.parent / "CITATION.cff").read_text(encoding="utf-8")
    import re

    title = re.search(r'preferred-citation:.*?title: "([^"]+)"', cff, re.S).group(1)
    start, end = re.search(r"start: (\d+)", cff).group(1), re.search(r"end: (\d+)", cff).group(1)
    hal = re.search(r'value: "(hal-\d+)"', cff).group(1)
    assert title in " ".join(page.split()) and f"{start}–{end}" in page and hal in page
    assert "doi" not in cff.lower()  # the paper's copy prints none


def test_docstring_formulas_are_typeset_and_code_stays_code():
    math = _load("docstring_math")
    lines = [
        "The bracket ``[X, Z_i]`` with ``max_length`` steps, ``Nc >= n``.",
        "",
        "Example::",
        "",
        "    ``Nc >= n`` in a literal block",
        ">>> f(``x``)",
    ]
    math.typeset_literals(lines)
    assert lines[0] == "The bracket :math:`[X, Z_i]` with ``max_length`` steps, :math:`N_c \\ge n`."
    assert lines[4] == "    ``Nc >= n`` in a literal block" and lines[5] == ">>> f(``x``)"


def test_every_formula_literal_of_the_engine_becomes_balanced_tex():
    """Each literal of a ``liealg`` docstring that is read as a formula gives TeX with balanced braces."""
    import re

    math = _load("docstring_math")
    root = DOCS.parent / "liealg"
    literals = {
        m
        for path in root.rglob("*.py")
        for m in re.findall(r"(?<![`\w])``([^`]+?)``(?![`\w])", path.read_text(encoding="utf-8"))
    }
    converted = {lit: tex for lit in literals if (tex := math.formula_tex(lit))}
    assert len(converted) > 100  # most formulas of the engine
    for lit, tex in converted.items():
        depth = 0
        for ch in tex.replace("\\{", "").replace("\\}", ""):
            depth += {"{": 1, "}": -1}.get(ch, 0)
            assert depth >= 0, (lit, tex)
        assert depth == 0, (lit, tex)


def test_the_api_pages_document_each_name_once_and_no_private_one(monkeypatch):
    """One page per room and per module (issue 21.8): every object is described by one directive, on its
    home's page, no module or name starting with ``_`` is described, and every page is in a toctree."""
    import re
    from collections import Counter

    monkeypatch.syspath_prepend(str(DOCS / "_ext"))
    gen = _load("gen_api")
    files = gen.render(None, None)
    described = Counter()
    for text in files.values():
        for match in re.finditer(r"^\.\. auto(?:function|class|data):: (\S+)", text, re.M):
            module, attr = match.group(1).rsplit(".", 1)
            assert not any(part.startswith("_") for part in match.group(1).split(".")), match.group(1)
            obj = getattr(importlib.import_module(module), attr)
            described[(module, attr) if isinstance(obj, (int, float, str, tuple)) else id(obj)] += 1
    assert described and max(described.values()) == 1
    pages = {name[len("api/") : -len(".rst")] for name in files if name.startswith("api/")}
    assert {"liealg.lie", "liealg.lie.filtration", "liealg.nmpc.solver"} <= pages
    listed = set(re.findall(r"_generated/api/(\S+)", files["api-toc.rst"]))
    for text in files.values():
        for block in re.findall(r"\.\. toctree::\n(?:   :.*\n)*\n((?:   \S+\n)+)", text):
            listed.update(line.strip() for line in block.splitlines())
    assert pages <= listed
