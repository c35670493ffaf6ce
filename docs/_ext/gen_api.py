"""API reference of the engine: one page per module of ``liealg`` (subpackages included), found at
build time, each with an autosummary table of its public names and each name documented once, on
the page of the module that defines it.

* A module's public names are its ``__all__``, else the functions, classes and constants it defines
  whose names do not start with ``_``.
* A name a module offers but another defines (``liealg.chained.reachability.w_matrix`` is
  ``liealg.chained.surjectivity.w_matrix``; ``liealg.nmpc.simulate``) is listed with a link to its home,
  never described twice.
* ``api.rst`` shows ``import liealg``'s names (``liealg.__all__``) as one table linking to their
  homes, then the modules.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

from render import heading

PACKAGE = "liealg"


def modules() -> list[str]:
    """Every public module of ``liealg``, subpackages' modules included (``liealg.nmpc.solver``)."""
    import liealg

    return sorted(
        m.name
        for m in pkgutil.walk_packages(liealg.__path__, "liealg.")
        if not any(part.startswith("_") for part in m.name.split("."))
    )


def home(obj, fallback: str) -> str:
    """The module that defines ``obj`` (its ``__module__``), else ``fallback``."""
    return (
        getattr(obj, "__module__", None) or fallback if (inspect.isfunction(obj) or inspect.isclass(obj)) else fallback
    )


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


def split(name: str) -> tuple[list[str], list[tuple[str, str]]]:
    """``(defined here, [(offered name, its home)])`` for a module."""
    module = importlib.import_module(name)
    here, elsewhere = [], []
    for attr in public_names(name):
        obj = getattr(module, attr, None)
        where = home(obj, name)
        (here if where == name else elsewhere).append(attr if where == name else (attr, where))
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


def module_page(name: str) -> str:
    here, elsewhere = split(name)
    module = importlib.import_module(name)
    out = [heading(f"``{name}``", "="), f".. automodule:: {name}\n   :no-members:\n"]
    if hasattr(module, "__path__"):
        subs = [m for m in modules() if m.startswith(name + ".") and "." not in m[len(name) + 1 :]]
        if subs:
            out.append(".. rubric:: Modules\n\n" + "\n".join(f"* :mod:`{m}`" for m in subs) + "\n")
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
                f"* :{role(getattr(module, a))}:`{name}.{a} <{where}.{a}>` (defined in :mod:`{where}`)"
                for a, where in elsewhere
            )
            + "\n"
        )
    for attr in here:
        out.append(directive(name, attr))
    return "\n".join(out)


def render(config, context):
    import liealg

    files = {}
    for name in modules():
        importlib.import_module(name)  # an engine module that does not import stops the build
        files[f"api/{name}.rst"] = module_page(name)
    top = [a for a in liealg.__all__ if not a.startswith("__") and not inspect.ismodule(getattr(liealg, a))]
    rows = [f"   {home(getattr(liealg, a), PACKAGE)[len(PACKAGE) + 1 :]}.{a}\n" for a in top]
    files["api-names.rst"] = f".. currentmodule:: {PACKAGE}\n\n.. autosummary::\n   :nosignatures:\n\n" + "".join(rows)
    groups: dict[str, list[str]] = {}
    for name in modules():
        groups.setdefault(name.split(".")[1] if name.count(".") > 1 else "", []).append(name)
    toc = [
        ".. toctree::\n   :maxdepth: 1\n   :caption: Modules\n\n"
        + "".join(f"   _generated/api/{m}\n" for m in modules())
    ]
    files["api-toc.rst"] = "\n".join(toc)
    return files
