"""How the modules import each other: without a cycle, in rooms that import one way, through public names.

A lazy import inside a function hides a cycle from Python but not from a reader; so every
``import`` statement anywhere in a module of ``liealg`` counts as an edge here, relative imports of
any level included.  The rooms (subpackages: ``liealg.exact``, ``liealg.lie``, ...) say in their
docstring which other rooms they may use (``May use: ...``), and the room graph has no cycle.  A
module that takes another's underscore name (``from .solver import _Problem``, ``solver._Problem``)
leans on what that module does not offer: one test lists every such import in ``liealg``,
``paper_checks`` and ``verify``.  The flat module paths of before the rooms still import.
"""

import ast
import importlib
import re
from pathlib import Path

import pytest

import liealg

PACKAGE = Path(liealg.__file__).resolve().parent
ROOT = PACKAGE.parent


def module_name(path: Path, root: Path = ROOT) -> str:
    """The dotted name of a module file (a package's ``__init__.py`` is the package)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules_of(package_dir: Path, root: Path = ROOT) -> dict:
    """``{dotted name: path}`` of every module of a package, its subpackages' included."""
    return {module_name(p, root): p for p in sorted(package_dir.rglob("*.py"))}


def imports_of(path: Path, modules: dict, root: Path = ROOT) -> set:
    """Every module of ``modules`` that ``path`` imports, wherever the import statement is.

    A dotted name inside the package counts as its longest prefix that is a module (``from .x import
    f`` names ``x``, ``from . import x`` the submodule ``x`` or, for a name, the package itself).
    """
    here = module_name(path, root)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    top = here.split(".")[0]

    def target(name: str) -> str | None:
        pieces = name.split(".")
        for k in range(len(pieces), 0, -1):
            if ".".join(pieces[:k]) in modules:
                return ".".join(pieces[:k])
        return None

    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            if base.split(".")[0] == top:
                names.extend(f"{base}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            names.extend(alias.name for alias in node.names if alias.name.split(".")[0] == top)
    out = {target(name) for name in names} - {None, here}
    return out


def import_graph(package_dir: Path = PACKAGE, root: Path = ROOT) -> dict:
    modules = modules_of(package_dir, root)
    return {name: imports_of(path, modules, root) for name, path in modules.items()}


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
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .b import f\n")
    (pkg / "b.py").write_text("def f():\n    from .a import g\n")
    (pkg / "c.py").write_text("import pkg.a\nfrom pkg import b\n")
    (pkg / "sub" / "d.py").write_text("from ..a import f\nfrom .. import c\nfrom ...pkg.b import f\n")
    graph = import_graph(pkg, tmp_path)
    assert graph == {
        "pkg": set(),
        "pkg.a": {"pkg.b"},
        "pkg.b": {"pkg.a"},
        "pkg.c": {"pkg.a", "pkg.b"},
        "pkg.sub": set(),
        "pkg.sub.d": {"pkg.a", "pkg.b", "pkg.c"},
    }
    assert find_cycle(graph) in (["pkg.a", "pkg.b", "pkg.a"], ["pkg.b", "pkg.a", "pkg.b"])
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_the_graph_sees_the_modules_of_every_room():
    graph = import_graph()
    assert {"liealg.lie.filtration", "liealg.nmpc.closed_loop", "liealg.profile.horizon"} <= set(graph)
    # a level-2 relative import (``from ..chained.group import ...`` in liealg.nmpc)
    assert "liealg.chained.group" in graph["liealg.nmpc.closed_loop"]


def test_reachability_and_steering_are_imported_in_one_direction():
    graph = import_graph()
    assert "liealg.chained.steering" in graph["liealg.chained.reachability"]
    assert "liealg.chained.reachability" not in graph["liealg.chained.steering"]


def test_the_liealg_import_graph_is_acyclic():
    cycle = find_cycle(import_graph())
    assert cycle is None, " -> ".join(cycle)


# --- rooms (issue 21, point 1) ----------------------------------------------------------------------
#: The rooms of ``liealg`` (subpackages) and its flat modules, each a node of the room graph.
ROOMS = ("exact", "lie", "flows", "chained_form", "chained", "profile", "car", "nmpc")
FLAT = ("arguments", "models", "_compat")


def room_of(module: str) -> str:
    """``liealg.lie.fields`` -> ``lie``; ``liealg`` itself (its ``__init__``) -> ``liealg``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "liealg"


def room_graph() -> dict:
    rooms: dict = {}
    for module, targets in import_graph().items():
        rooms.setdefault(room_of(module), set()).update(room_of(t) for t in targets)
    return {room: targets - {room} for room, targets in rooms.items()}


def may_use(room: str) -> set:
    """The rooms a room's docstring allows it to import (its line ``May use: ...``)."""
    doc = importlib.import_module(f"liealg.{room}").__doc__ or ""
    match = re.search(r"^May use: (.*?)(?:\n\n|\Z)", doc, re.M | re.S)
    assert match, f"liealg.{room}: no 'May use:' line in its docstring"
    return set(re.findall(r":mod:`liealg\.(\w+)`", match.group(1)))


def test_the_rooms_and_flat_modules_are_all_there_are():
    assert set(room_graph()) == {"liealg", *ROOMS, *FLAT}


def test_the_room_graph_is_acyclic():
    cycle = find_cycle(room_graph())
    assert cycle is None, " -> ".join(cycle)


@pytest.mark.parametrize("room", ROOMS)
def test_each_room_imports_only_the_rooms_its_docstring_names(room):
    extra = room_graph()[room] - may_use(room)
    assert not extra, f"liealg.{room} imports {sorted(extra)}, not in its 'May use:' line"


@pytest.mark.parametrize("room", ROOMS)
def test_each_room_offers_its_names_once_and_no_name_hides_a_module(room):
    package = importlib.import_module(f"liealg.{room}")
    names = package.__all__
    assert len(names) == len(set(names))
    assert all(hasattr(package, name) for name in names)
    submodules = {p.stem for p in Path(package.__file__).parent.glob("*.py")}
    assert not submodules & set(names), "a name of the room is also a module of it (import liealg.room.x breaks)"


# --- the flat paths of before the rooms ---------------------------------------------------------------
#: Every module of ``liealg`` before the rooms (``git ls-tree --name-only main liealg/ liealg/nmpc/`` at
#: commit 4cb6379).
OLD_PATHS = [
    "liealg",
    "liealg.appendix",
    "liealg.arguments",
    "liealg.car",
    "liealg.car_rotation",
    "liealg.car_search",
    "liealg.car_symmetry",
    "liealg.car_validated",
    "liealg.certificate",
    "liealg.chained_form",
    "liealg.chained_transform",
    "liealg.compiled_move",
    "liealg.endpoint_jacobian",
    "liealg.feedback",
    "liealg.field_model",
    "liealg.fields",
    "liealg.filtration",
    "liealg.flags",
    "liealg.flows",
    "liealg.fracs",
    "liealg.function_field",
    "liealg.group",
    "liealg.horizon_profile",
    "liealg.krawczyk",
    "liealg.model_steering",
    "liealg.models",
    "liealg.nmpc",
    "liealg.nmpc.closed_loop",
    "liealg.nmpc.compiled",
    "liealg.nmpc.engine",
    "liealg.nmpc.first_step",
    "liealg.nmpc.model_problem",
    "liealg.nmpc.prediction",
    "liealg.nmpc.reference",
    "liealg.nmpc.samples",
    "liealg.nmpc.settings",
    "liealg.nmpc.solver",
    "liealg.polyring",
    "liealg.profile_data",
    "liealg.profile_flow",
    "liealg.profile_ranks",
    "liealg.profile_targets",
    "liealg.qq",
    "liealg.ratfun",
    "liealg.rational_chart",
    "liealg.reachability",
    "liealg.replay",
    "liealg.singular_set",
    "liealg.steering",
    "liealg.surjectivity",
    "liealg.sweep",
    "liealg.unreachability",
    "liealg.witness_search",
]
#: The ``__all__`` of the three old modules whose names are now rooms (packages), and of ``liealg``.
OLD_ALL = {
    "liealg.car": [
        "move_mp",
        "moves_mp",
        "heading_integral_mp",
        "theta_max_abs",
        "is_retracing",
        "moves_float",
        "heading_integral_float",
        "solve_three_moves_mp",
        "solve_three_moves_float",
    ],
    "liealg.chained_form": [
        "Condition",
        "Flag",
        "Transform",
        "ChainedReport",
        "derived_flag",
        "lie_flag",
        "derived_flag_at",
        "murray_sastry",
        "verify_transform",
        "construct_transform",
        "chained_form",
    ],
    "liealg.flows": [
        "triangular_order",
        "is_polynomial_system",
        "PolynomialFlow",
        "LieSeriesFlow",
        "ClosedFormFlow",
        "NumericalFlow",
        "held_flow",
        "NotEnclosable",
        "ball_evaluator",
    ],
    "liealg": [
        "__version__",
        "DriftlessSystem",
        "bracket",
        "jacobian",
        "models",
        "chained",
        "unicycle",
        "trailers",
        "Filtration",
        "generic_filtration",
        "filtration_at",
        "growth_vector",
        "degree_of_nonholonomy",
        "rank_condition",
        "is_regular",
        "group_product",
        "group_inverse",
        "flow",
        "trajectory",
        "endpoint",
        "steer",
        "steer_float",
        "horizon_row",
        "horizon_table",
        "NMPCSettings",
        "paper_settings",
        "simulate",
        "FieldModel",
        "model_settings",
    ],
}


@pytest.mark.parametrize("old", OLD_PATHS)
def test_every_old_module_path_imports_with_its_names(old):
    if old == "liealg.nmpc.compiled":
        pytest.importorskip("numba", reason="liealg.nmpc.compiled is the optional extra 'fast'")
    module = importlib.import_module(old)
    names = module.__all__
    missing = [name for name in names if not hasattr(module, name)]
    assert not missing, f"{old} lacks {missing}"
    assert not set(OLD_ALL.get(old, ())) - set(names), f"{old} lost names of its __all__"


@pytest.mark.parametrize("old", [p for p in OLD_PATHS if p.count(".") == 1])
def test_an_old_flat_path_is_the_module_that_holds_its_code_now(old):
    import liealg._compat as compat

    name = old.partition(".")[2]
    module = importlib.import_module(old)
    assert getattr(liealg, name) is module  # also as an attribute of the package, after ``import liealg``
    if name in compat.MOVED:
        new = importlib.import_module(f"liealg.{compat.MOVED[name]}")
        assert module is new and module.__name__ == new.__spec__.name == f"liealg.{compat.MOVED[name]}"


# --- underscore names across modules (issue 21, point 1) ------------------------------------------
LAYERS = ("liealg", "paper_checks", "verify")


def private_imports(path: Path, root: Path, packages=LAYERS) -> list:
    """``(module, line, "source.name")`` for each underscore name ``path`` takes from another module.

    Both ``from liealg.x import _name`` and ``module._name`` on a module imported by name count; a
    module's use of its own private names does not.
    """
    mod = module_name(path, root)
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


def test_no_module_imports_an_underscore_name_of_another():
    root = PACKAGE.parent
    hits = [hit for top in LAYERS for path in sorted((root / top).rglob("*.py")) for hit in private_imports(path, root)]
    assert not hits, f"{len(hits)} underscore imports across modules, e.g. " + "; ".join(
        f"{m}:{line} takes {name}" for m, line, name in hits[:8]
    )


def test_the_readme_layout_names_each_room_its_modules_and_what_it_may_use():
    """README's Layout has one line per room: its modules and the rooms it may use, as the code has them."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    layout = text[text.index("## Layout") :]
    for room in ROOMS:
        match = re.search(rf"^- `liealg\.{room}` \(([^)]*)\) — (.*?)(?=^- |^\n|\Z)", layout, re.M | re.S)
        assert match, f"README's Layout has no line for liealg.{room}"
        listed = set(re.findall(r"`(\w+)`", match.group(1)))
        package = Path(importlib.import_module(f"liealg.{room}").__file__).parent
        assert listed == {p.stem for p in package.glob("*.py")} - {"__init__"}, room
        uses = re.split(r"\buses\s+", match.group(2))[-1]
        assert set(re.findall(r"`(\w+)`", uses)) == may_use(room), room
