"""Record one benchmark run for the benchmarks page (run by hand, never during the build).

Usage, from the repository root::

    python docs/_measurements/record.py benchmarks/bench_growth.py [ARGS...]

runs the script with its arguments (adding ``--json FILE`` when the script accepts ``--json``),
and writes ``docs/_measurements/<script name>.json`` with the command, the date, the machine,
the wall time, everything the script printed and its JSON output if any.  The benchmarks page
renders every such file as it was measured; re-run this to refresh a table after the code changes.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent


#: The packages of this repository whose modules a recording depends on when a benchmark imports them.
PACKAGES = ("liealg", "paper_checks", "verify", "benchmarks")
#: A string that names a module of these packages (``"paper_checks.appendix"``).
_MODULE_NAME = re.compile(rf"(?:{'|'.join(PACKAGES)})(?:\.\w+)+")


def _module_file(name: str) -> Path | None:
    """The file of module ``name`` in this repository (``a.b`` -> ``a/b.py`` or ``a/b/__init__.py``), or None."""
    if name.split(".")[0] not in PACKAGES:
        return None
    base = ROOT.joinpath(*name.split("."))
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every module name ``path`` imports anywhere (functions included), resolved against its package;
    ``from a import b`` also names ``a.b`` (it may be a submodule), and every parent package runs too."""
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = _module_name(path) if path.is_relative_to(ROOT) else ""
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".") if package else []
                base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and _MODULE_NAME.fullmatch(node.value):
            # a module imported by name (importlib.import_module over a tuple of names, as paper_checks does)
            names.add(node.value)
    out = set()
    for name in names:
        pieces = name.split(".")
        out.update(".".join(pieces[:k]) for k in range(1, len(pieces) + 1))
    return out


def dependencies(script: str) -> list[Path]:
    """The script and every module of this repository it imports, transitively (sorted, the script first).

    Examples
    --------
    >>> deps = dependencies("benchmarks/bench_growth.py")
    >>> deps[0].name, any(p.parts[-3:] == ("liealg", "lie", "filtration.py") for p in deps)
    ('bench_growth.py', True)
    """
    start = (ROOT / script).resolve()
    seen: dict[Path, None] = {start: None}
    todo = [start]
    while todo:
        for name in _imports(todo.pop()):
            path = _module_file(name)
            if path is not None and path not in seen:
                seen[path] = None
                todo.append(path)
    return [start] + sorted(p for p in seen if p != start)


def code_sha256(script: str) -> str:
    """Hash of the benchmark script and of every module of this repository it imports, transitively
    (:func:`dependencies`): what the numbers depend on."""
    digest = hashlib.sha256()
    for path in dependencies(script):
        digest.update(str(path.relative_to(ROOT)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def machine() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = None
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "system": f"{platform.system()} {platform.release()}",
        "load_1min_at_start": load,
    }


def main(argv: list[str]) -> int:
    if not argv or not argv[0].endswith(".py"):
        print("usage: python docs/_measurements/record.py benchmarks/bench_xxx.py [ARGS...]", file=sys.stderr)
        return 2
    script, args = argv[0], argv[1:]
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
    help_text = subprocess.run(
        [sys.executable, script, "--help"], cwd=ROOT, capture_output=True, text=True, env=env
    ).stdout
    json_path = None
    if "--json" in help_text and "--json" not in args:
        json_path = Path(tempfile.mkdtemp()) / "out.json"
        args = args + ["--json", str(json_path)]
    info = machine()
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, script, *args], cwd=ROOT, capture_output=True, text=True, env=env)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        print(proc.stdout + proc.stderr, file=sys.stderr)
        print(f"{script} exited {proc.returncode}: nothing recorded", file=sys.stderr)
        return 1
    shown_args = [a for a in args if not (json_path and a in ("--json", str(json_path)))]
    doc = subprocess.run(
        [
            sys.executable,
            "-c",
            "import ast,sys; print((ast.get_docstring(ast.parse(open(sys.argv[1]).read())) or '').split(chr(10))[0])",
            script,
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    ).stdout.strip()
    record = {
        "title": doc or Path(script).stem,
        "command": " ".join(["python", script, *shown_args]),
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": info,
        "seconds": round(seconds, 1),
        "code_sha256": code_sha256(script),
        "code_files": [str(p.relative_to(ROOT)) for p in dependencies(script)],
        "stdout": proc.stdout,
        "data": json.loads(json_path.read_text()) if json_path and json_path.exists() else None,
    }
    out = HERE / f"{Path(script).stem}.json"
    out.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    print(f"recorded {out.relative_to(ROOT)} ({seconds:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
