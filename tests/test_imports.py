"""How the modules import each other: without a cycle, and through public names.

A lazy import inside a function hides a cycle from Python but not from a reader; so every
``import`` statement anywhere in a module of ``liealg`` counts as an edge here.  A module that takes
another's underscore name (``from .solver import _Problem``, ``solver._Problem``) leans on what that
module does not offer: the last test lists every such import in ``liealg``, ``paper_checks`` and
``verify``.
"""

import ast
from pathlib import Path

import pytest

import liealg

PACKAGE = Path(liealg.__file__).resolve().parent
MODULES = {p.stem for p in PACKAGE.glob("*.py")}


def imports_of(path: Path, modules=MODULES, package: str = "liealg") -> set:
    """Every module of the package that ``path`` imports, wherever the import statement is."""

    def _target(name: str) -> str:  # a dotted name inside the package: its module, or the package itself
        head = name.split(".")[0]
        return head if head in modules else "__init__"

    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1 or (node.level == 0 and (node.module or "").split(".")[0] == package):
                inner = node.module or "" if node.level == 1 else (node.module or "").partition(".")[2]
                if inner:
                    out.add(_target(inner))
                else:  # from . import a, b: submodules, or names of the package
                    out.update(_target(alias.name) for alias in node.names)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == package:
                    out.add(_target(alias.name.partition(".")[2]))
    out.discard(path.stem)
    return out


def import_graph() -> dict:
    return {p.stem: imports_of(p) for p in sorted(PACKAGE.glob("*.py"))}


def find_cycle(graph: dict) -> list | None:
    """A cycle ``[a, b, ..., a]`` of the directed graph, or ``None``."""
    state: dict = {}
    stack: list = []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = "done"
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def test_the_finder_sees_a_cycle_through_a_function_level_import(tmp_path):
    (tmp_path / "a.py").write_text("from .b import f\n")
    (tmp_path / "b.py").write_text("def f():\n    from .a import g\n")
    (tmp_path / "c.py").write_text("import pkg.a\nfrom pkg import b\n")
    graph = {m: imports_of(tmp_path / f"{m}.py", {"a", "b", "c"}, "pkg") for m in ("a", "b", "c")}
    assert graph == {"a": {"b"}, "b": {"a"}, "c": {"a", "b"}}
    assert find_cycle(graph) in (["a", "b", "a"], ["b", "a", "b"])
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_reachability_and_steering_are_imported_in_one_direction():
    graph = import_graph()
    assert "steering" in graph["reachability"] and "reachability" not in graph["steering"]


def test_the_liealg_import_graph_is_acyclic():
    cycle = find_cycle(import_graph())
    assert cycle is None, " -> ".join(cycle)


# --- underscore names across modules (issue 21, point 1) ------------------------------------------
LAYERS = ("liealg", "paper_checks", "verify")


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def private_imports(path: Path, root: Path, packages=LAYERS) -> list:
    """``(module, line, "source.name")`` for each underscore name ``path`` takes from another module.

    Both ``from liealg.x import _name`` and ``module._name`` on a module imported by name count; a
    module's use of its own private names does not.
    """
    mod = _module_name(path, root)
    is_package = path.name == "__init__.py"

    def source(node: ast.ImportFrom) -> str:
        if node.level == 0:
            return node.module or ""
        base = mod.split(".") if is_package else mod.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))

    def is_module(dotted: str) -> bool:
        p = root.joinpath(*dotted.split("."))
        return p.with_suffix(".py").exists() or (p / "__init__.py").exists()

    def private(name: str) -> bool:
        return name.startswith("_") and not name.startswith("__")

    tree = ast.parse(path.read_text(encoding="utf-8"))
    out, bound = [], {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and source(node).split(".")[0] in packages:
            src = source(node)
            for alias in node.names:
                if private(alias.name) and src != mod:
                    out.append((mod, node.lineno, f"{src}.{alias.name}"))
                elif is_module(f"{src}.{alias.name}"):
                    bound[alias.asname or alias.name] = f"{src}.{alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in packages and alias.asname:
                    bound[alias.asname] = alias.name
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and private(node.attr)
            and bound.get(node.value.id, mod) != mod
        ):
            out.append((mod, node.lineno, f"{bound[node.value.id]}.{node.attr}"))
    return out


def test_the_private_import_finder_sees_both_forms(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("_x = 1\ndef f():\n    return _x\n")
    (pkg / "b.py").write_text(
        "from .a import _x, f\nfrom pkg import a\nimport pkg.a as alias\ny = a._x + alias._x + f()\n"
    )
    found = sorted(hit[2] for hit in private_imports(pkg / "b.py", tmp_path, ("pkg",)))
    assert found == ["pkg.a._x", "pkg.a._x", "pkg.a._x"]
    assert private_imports(pkg / "a.py", tmp_path, ("pkg",)) == []


@pytest.mark.xfail(reason="rooms by idea pending", strict=False)
def test_no_module_imports_an_underscore_name_of_another():
    root = PACKAGE.parent
    hits = [hit for top in LAYERS for path in sorted((root / top).rglob("*.py")) for hit in private_imports(path, root)]
    assert not hits, f"{len(hits)} underscore imports across modules, e.g. " + "; ".join(
        f"{m}:{line} takes {name}" for m, line, name in hits[:8]
    )
