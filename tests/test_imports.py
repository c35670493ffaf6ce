"""The modules of ``liealg`` import each other without a cycle, counting imports inside functions.

A lazy import inside a function hides a cycle from Python but not from a reader; so every
``import`` statement anywhere in a module counts as an edge here.
"""
import ast
from pathlib import Path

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
                return stack[stack.index(nxt):] + [nxt]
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
