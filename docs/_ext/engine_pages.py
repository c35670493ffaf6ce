"""Sphinx extension: generate the pages' content from the engine at build time.

On ``builder-inited`` every page listed in ``engine_pages_toc`` that has a generator (a module
``gen_<page>`` in this folder, dashes as underscores) is produced:

1. each generator's ``runs(config)`` names the command-line runs it needs
   (``python -m verify ...``, with ``{json}`` and ``{plot}`` standing for output files);
2. the runs are executed, ``engine_pages_jobs`` at a time, in subprocesses of the checkout;
3. each generator's ``render(config, results)`` returns ``{file name: text}`` written into
   ``docs/_generated/`` (pages include them); figures go to ``docs/_generated/fig/``.

A run is cached in ``docs/_generated/cache`` under a key made of its arguments and a hash of
every source file of ``liealg``, ``paper_checks``, ``verify`` and ``benchmarks``, so a cache entry is
never reused once the code changes (``DOCS_NO_CACHE=1`` ignores the cache).  A run that crashes,
exits with an unexpected status or does not write its JSON stops the build with its stderr: a
page never shows placeholder text in place of a result.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from sphinx.errors import ExtensionError
from sphinx.util import logging

DOCS = Path(__file__).resolve().parent.parent
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"
FIGURES = GENERATED / "fig"
CACHE = GENERATED / "cache"
CODE_DIRS = ("liealg", "paper_checks", "verify", "benchmarks")
#: Figures of the runs are SVG: sharp at any width, their text legible when shown at their size.
PLOT_SUFFIX = ".svg"

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Run:
    """One command-line run of the package: ``python -m verify *argv``."""

    argv: tuple[str, ...]
    """Arguments after ``python -m verify``; ``{json}`` / ``{plot}`` are replaced by file paths."""
    ok: tuple[int, ...] = (0,)
    """Exit statuses that are results (``(0, 1)`` for a claims run: 1 means a claim is unresolved)."""
    timeout: float = 600.0
    """Seconds after which the run is killed and the build fails."""
    module: str = "verify"
    """The module run with ``python -m``, or a script of the checkout (a path ending in ``.py``, run
    as ``python PATH``)."""

    def command(self, json_path: Path, plot_path: Path) -> list[str]:
        args = [a.replace("{json}", str(json_path)).replace("{plot}", str(plot_path)) for a in self.argv]
        if self.module.endswith(".py"):
            return [sys.executable, str(ROOT / self.module), *args]
        return [sys.executable, "-m", self.module, *args]

    def shown(self) -> str:
        """The command as a reader would type it (output files named generically)."""
        args = [a.replace("{json}", "out.json").replace("{plot}", "out" + PLOT_SUFFIX) for a in self.argv]
        head = ["python", self.module] if self.module.endswith(".py") else ["python", "-m", self.module]
        return " ".join(head + [_quote(a) for a in args])


@dataclass
class Result:
    """What a run produced."""

    run: Run
    returncode: int
    stdout: str
    stderr: str
    seconds: float
    json: object = None
    plot: Path | None = None
    cached: bool = False
    extra: dict = field(default_factory=dict)


def _quote(arg: str) -> str:
    return f'"{arg}"' if any(c in arg for c in " ,()*;") else arg


def code_hash() -> str:
    """Hash of every Python source file the runs depend on (the cache key's code part)."""
    digest = hashlib.sha256()
    for folder in CODE_DIRS:
        for path in sorted((ROOT / folder).rglob("*.py")):
            digest.update(str(path.relative_to(ROOT)).encode())
            digest.update(path.read_bytes())
    digest.update(sys.version.encode())
    return digest.hexdigest()


def execute(run: Run, code: str, use_cache: bool = True) -> Result:
    """Run (or fetch from the cache) one command; raise :class:`ExtensionError` on failure."""
    script = ROOT / run.module if run.module.endswith(".py") else None
    code += hashlib.sha256(script.read_bytes()).hexdigest() if script else ""  # a script is code too
    key = hashlib.sha256((code + "\0" + json.dumps([run.module, *run.argv, PLOT_SUFFIX])).encode()).hexdigest()[:24]
    folder = CACHE / key
    meta_path = folder / "result.json"
    if use_cache and meta_path.exists():
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
        plot = folder / ("plot" + PLOT_SUFFIX)
        return Result(
            run,
            meta["returncode"],
            meta["stdout"],
            meta["stderr"],
            meta["seconds"],
            json=meta["json"],
            plot=plot if plot.exists() else None,
            cached=True,
        )
    tmp = folder.with_name(key + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    json_path, plot_path = tmp / "out.json", tmp / ("plot" + PLOT_SUFFIX)
    env = dict(
        os.environ,
        PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
        MPLBACKEND="Agg",
        PYTHONHASHSEED="0",
    )
    start = time.perf_counter()
    try:
        proc = subprocess.run(
            run.command(json_path, plot_path),
            cwd=ROOT,
            env=env,
            capture_output=True,
            text=True,
            timeout=run.timeout,
            stdin=subprocess.DEVNULL,
        )
    except subprocess.TimeoutExpired as exc:
        raise ExtensionError(f"engine run `{run.shown()}` took more than {run.timeout:.0f} s") from exc
    seconds = time.perf_counter() - start
    if proc.returncode not in run.ok:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-25:])
        raise ExtensionError(f"engine run `{run.shown()}` exited {proc.returncode}:\n{tail}")
    data = None
    if any("{json}" in a for a in run.argv):
        if not json_path.exists():
            tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-25:])
            raise ExtensionError(f"engine run `{run.shown()}` exited {proc.returncode} and wrote no JSON file:\n{tail}")
        data = json.loads(json_path.read_text(encoding="utf-8"))
    if any("{plot}" in a for a in run.argv) and not plot_path.exists():
        raise ExtensionError(f"engine run `{run.shown()}` wrote no figure")
    meta = {
        "returncode": proc.returncode,
        "stdout": proc.stdout,
        "stderr": proc.stderr,
        "seconds": round(seconds, 3),
        "json": data,
    }
    (tmp / "result.json").write_text(json.dumps(meta), encoding="utf-8")
    shutil.rmtree(folder, ignore_errors=True)
    tmp.rename(folder)
    plot = folder / ("plot" + PLOT_SUFFIX)
    return Result(
        run, proc.returncode, proc.stdout, proc.stderr, seconds, json=data, plot=plot if plot.exists() else None
    )


def machine() -> dict:
    """The machine the build ran on (for the pages that show measured times): as a benchmark recording has it."""
    sys.path.insert(0, str(DOCS / "_measurements"))
    try:
        from record import machine as recorded_machine
    finally:
        sys.path.pop(0)
    return recorded_machine()


def write_if_changed(path: Path, text: str | bytes) -> None:
    """Write a generated file only when its content changes (keeps incremental builds quiet)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    data = text.encode("utf-8") if isinstance(text, str) else text
    if not path.exists() or path.read_bytes() != data:
        path.write_bytes(data)


def generator_for(page: str):
    """The generator module of a page, or ``None`` for a page with only hand-written text."""
    name = "gen_" + page.replace("-", "_")
    if not (Path(__file__).parent / f"{name}.py").exists():
        return None
    return importlib.import_module(name)


def generate(app) -> None:
    config = app.config
    start = time.perf_counter()
    toc = list(config.engine_pages_toc)
    write_if_changed(
        GENERATED / "toctree.rst", ".. toctree::\n   :maxdepth: 1\n\n" + "".join(f"   {page}\n" for page in toc)
    )
    generators = {page: mod for page in toc if (mod := generator_for(page)) is not None}
    runs: list[Run] = []
    for mod in generators.values():
        for run in getattr(mod, "runs", lambda c: [])(config):
            if run not in runs:
                runs.append(run)
    runs.sort(key=lambda r: r.timeout, reverse=True)  # the long claims runs first, one per core
    code = code_hash()
    use_cache = os.environ.get("DOCS_NO_CACHE", "") not in ("1", "true", "yes")
    results: dict[Run, Result] = {}
    jobs = max(1, int(config.engine_pages_jobs))
    logger.info(f"[engine] {len(runs)} engine runs for {len(generators)} generated pages, {jobs} at a time")

    def one(run: Run) -> Result:
        result = execute(run, code, use_cache)
        logger.info(f"[engine] {run.shown()}: {result.seconds:.1f} s" + (" (cached)" if result.cached else ""))
        return result

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for run, result in zip(runs, pool.map(one, runs)):
            results[run] = result
    context = {"machine": machine(), "results": results, "generated": GENERATED, "figures": FIGURES}
    for page, mod in generators.items():
        t0 = time.perf_counter()
        try:
            files = mod.render(config, context)
        except ExtensionError:
            raise
        except Exception as exc:  # a generator that cannot render its page stops the build
            raise ExtensionError(f"generator of page {page!r} failed: {type(exc).__name__}: {exc}") from exc
        for name, text in files.items():
            write_if_changed(GENERATED / name, text)
        logger.info(f"[engine] page {page}: {len(files)} file(s), {time.perf_counter() - t0:.1f} s")
    logger.info(f"[engine] generated pages in {time.perf_counter() - start:.1f} s")


def setup(app):
    app.add_config_value("engine_pages_toc", (), "env")
    app.add_config_value("engine_pages_claims_n", (5,), "env")
    app.add_config_value("engine_pages_horizon_n", (3, 4, 5, 6), "env")
    app.add_config_value("engine_pages_jobs", 2, "env")
    app.connect("builder-inited", generate)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
