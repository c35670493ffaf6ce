"""API reference of the engine: one page per room (subpackage) and per module of ``liealg``, found at
build time, each name documented once, on the page of the module that defines it.

* A module's public names are its ``__all__``, else the functions, classes and constants it defines
  whose names do not start with ``_``; modules and names that start with ``_`` are left out.
* A name a module offers but another defines (``liealg.chained.reachability.w_matrix`` is
  ``liealg.chained.surjectivity.w_matrix``) is listed with a link to its home, never described
  twice.  The home of a constant is the module that assigns it (read from its source).
* A room's page is its docstring (what it holds, which rooms it may use), a table of the names it
  offers, linking to their homes, and its modules' pages.
* ``api.rst`` shows ``import liealg``'s names (``liealg.__all__``) as one table linking to their
  homes, then the rooms and the flat modules.
"""

from __future__ import annotations

import ast
import functools
import importlib
import inspect
import pkgutil
from pathlib import Path

from render import heading

PACKAGE = "liealg"


def modules() -> list[str]:
    """Every public module of ``liealg``, the rooms' modules included (``liealg.nmpc.solver``).

    Examples
    --------
    >>> names = modules()
    >>> "liealg.profile" in names and "liealg.profile.horizon" in names and "liealg._compat" not in names
    True
    """
    import liealg

    return sorted(
        m.name
        for m in pkgutil.walk_packages(liealg.__path__, "liealg.")
        if not any(part.startswith("_") for part in m.name.split("."))
    )


def rooms() -> list[str]:
    """The subpackages of ``liealg`` (its rooms), e.g. ``liealg.exact``."""
    return [m for m in modules() if hasattr(importlib.import_module(m), "__path__")]


def submodules(room: str) -> list[str]:
    """The modules of one room."""
    return [m for m in modules() if m.startswith(room + ".") and "." not in m[len(room) + 1 :]]


@functools.cache
def assigned(name: str) -> frozenset:
    """The names a module defines at its top level (``def``, ``class``, assignments), read from its source."""
    path = getattr(importlib.import_module(name), "__file__", None)
    if not path:
        return frozenset()
    out = set()
    for node in ast.parse(Path(path).read_text(encoding="utf-8")).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out.add(node.name)
        targets = (
            node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
        )
        out.update(t.id for t in targets if isinstance(t, ast.Name))
    return frozenset(out)


def home(obj, attr: str, fallback: str) -> str:
    """The module that defines ``obj``, offered as ``attr``: a function's or class's ``__module__``
    (a decorated one's too); for a constant, the module that assigns it (``fallback`` if it does, or
    if none is found)."""
    module = getattr(obj, "__module__", None)
    if (inspect.isfunction(obj) or inspect.isclass(obj) or callable(obj)) and isinstance(module, str):
        return module
    if attr in assigned(fallback):
        return fallback
    for name in modules():
        if attr in assigned(name) and getattr(importlib.import_module(name), attr, None) is obj:
            return name
    return fallback


def alias_of(module, attr: str) -> str | None:
    """The name under which a function offered twice by its module is documented (``exact_rank = rank``)."""
    obj = getattr(module, attr, None)
    own = getattr(obj, "__name__", attr)
    return own if callable(obj) and own != attr and getattr(module, own, None) is obj else None


def public_names(name: str) -> list[str]:
    """The module's public names: ``__all__``, else what it defines without a leading ``_``."""
    module = importlib.import_module(name)
    if hasattr(module, "__all__"):
        return [n for n in module.__all__ if not n.startswith("_") and not inspect.ismodule(getattr(module, n, None))]
    out = []
    for attr, obj in vars(module).items():
        if attr.startswith("_") or inspect.ismodule(obj):
            continue
        if (inspect.isfunction(obj) or inspect.isclass(obj)) and obj.__module__ == name:
            out.append(attr)
    return out


def split(name: str) -> tuple[list[str], list[tuple[str, str, str]]]:
    """``(defined here, [(offered name, its home, its name there)])`` for a module; a second name of a
    function of the module (``exact_rank = rank``) is offered, not described again."""
    module = importlib.import_module(name)
    here, elsewhere = [], []
    for attr in public_names(name):
        where = home(getattr(module, attr, None), attr, name)
        if where != name:
            elsewhere.append((attr, where, attr))
        elif alias_of(module, attr):
            elsewhere.append((attr, name, str(alias_of(module, attr))))
        else:
            here.append(attr)
    return here, elsewhere


def directive(name: str, attr: str) -> str:
    obj = getattr(importlib.import_module(name), attr)
    if inspect.isclass(obj):
        return f".. autoclass:: {name}.{attr}\n   :members:\n"
    if inspect.isfunction(obj) or callable(obj):
        return f".. autofunction:: {name}.{attr}\n"
    return f".. autodata:: {name}.{attr}\n   :no-value:\n"


def role(obj) -> str:
    return "class" if inspect.isclass(obj) else "func" if callable(obj) else "data"


def relative(module: str, room: str) -> str:
    """``module`` as autosummary wants it on the page of ``room`` (the current module there)."""
    return module[len(room) + 1 :] if module.startswith(room + ".") else module


def room_page(name: str) -> str:
    """A room: its docstring, the names it offers (one table per module that defines them), its modules."""
    here, elsewhere = split(name)
    out = [heading(f"``{name}``", "="), f".. automodule:: {name}\n   :no-members:\n"]
    by_home: dict[str, list[str]] = {}
    for attr in here:  # a room defines nothing itself, but a name it did define would be documented here
        by_home.setdefault(name, []).append(attr)
    for _, where, attr in elsewhere:
        by_home.setdefault(where, []).append(attr)
    if by_home:
        out.append(".. rubric:: The names it offers\n")
        for where, attrs in by_home.items():
            out.append(
                f"From :mod:`{where}`:\n\n.. autosummary::\n   :nosignatures:\n\n"
                + "".join(f"   ~{relative(where, name)}.{attr}\n" for attr in dict.fromkeys(attrs))
            )
    for attr in here:
        out.append(directive(name, attr))
    subs = submodules(name)
    out.append(".. rubric:: Modules\n\n.. toctree::\n   :maxdepth: 1\n\n" + "".join(f"   {m}\n" for m in subs))
    return "\n".join(out)


def module_page(name: str) -> str:
    here, elsewhere = split(name)
    module = importlib.import_module(name)
    out = [heading(f"``{name}``", "="), f".. automodule:: {name}\n   :no-members:\n"]
    if here:
        # names relative to the current module (set by automodule), as autosummary wants them
        out.append(
            ".. rubric:: Defined here\n\n.. autosummary::\n   :nosignatures:\n\n"
            + "".join(f"   {attr}\n" for attr in here)
        )
    if elsewhere:
        out.append(
            ".. rubric:: Also offered here\n\n"
            + "\n".join(
                f"* :{role(getattr(module, a))}:`{name}.{a} <{where}.{there}>` "
                + (f"(defined in :mod:`{where}`)" if where != name else f"(another name of :func:`{there}`)")
                for a, where, there in elsewhere
            )
            + "\n"
        )
    for attr in here:
        out.append(directive(name, attr))
    return "\n".join(out)


def render(config, context):
    import liealg

    files = {}
    packages = set(rooms())
    for name in modules():
        importlib.import_module(name)  # an engine module that does not import stops the build
        files[f"api/{name}.rst"] = room_page(name) if name in packages else module_page(name)
    top = [a for a in liealg.__all__ if not a.startswith("__") and not inspect.ismodule(getattr(liealg, a))]
    rows = [f"   {home(getattr(liealg, a), a, PACKAGE)[len(PACKAGE) + 1 :]}.{a}\n" for a in top]
    files["api-names.rst"] = f".. currentmodule:: {PACKAGE}\n\n.. autosummary::\n   :nosignatures:\n\n" + "".join(rows)
    flat = [m for m in modules() if m.count(".") == 1 and m not in packages]
    files["api-toc.rst"] = (
        ".. toctree::\n   :maxdepth: 2\n   :caption: Rooms\n\n"
        + "".join(f"   _generated/api/{m}\n" for m in sorted(packages))
        + "\n.. toctree::\n   :maxdepth: 1\n   :caption: Flat modules\n\n"
        + "".join(f"   _generated/api/{m}\n" for m in flat)
    )
    return files
