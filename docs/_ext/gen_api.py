"""API reference of the engine: one section per module of ``liealg``, found at build time."""
from __future__ import annotations

import importlib
import pkgutil

from render import heading


def modules() -> list[str]:
    import liealg

    return sorted(m.name for m in pkgutil.iter_modules(liealg.__path__, "liealg.") if not m.name.split(".")[-1].startswith("_"))


def reexported(name: str) -> list[str]:
    """Names of ``name.__all__`` defined in another top-level module of ``liealg`` (documented there).

    A module split into pieces keeps the pieces' names importable from it (``liealg.reachability.w_matrix``
    is ``liealg.surjectivity.w_matrix``); each is documented once, under the module that defines it.
    """
    module = importlib.import_module(name)
    out = []
    for attr in getattr(module, "__all__", ()):
        home = getattr(getattr(module, attr, None), "__module__", None) or name
        if home != name and home.startswith("liealg.") and "." not in home[len("liealg."):]:
            out.append(attr)
    return out


def render(config, context):
    out = []
    for name in modules():
        importlib.import_module(name)  # an engine module that does not import stops the build
        out.append(heading(f"``{name}``", "-"))
        out.append(f".. automodule:: {name}\n   :members:\n")
        if reexported(name):
            out[-1] += f"   :exclude-members: {', '.join(reexported(name))}\n"
    return {"api.rst": "\n".join(out)}
