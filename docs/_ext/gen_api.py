"""API reference of the engine: one section per module of ``liealg``, found at build time."""
from __future__ import annotations

import importlib
import pkgutil

from render import heading


def modules() -> list[str]:
    """Every public module of ``liealg``, subpackages' modules included (``liealg.nmpc.solver``)."""
    import liealg

    return sorted(m.name for m in pkgutil.walk_packages(liealg.__path__, "liealg.")
                  if not any(part.startswith("_") for part in m.name.split(".")))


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
        if "." in name[len("liealg."):]:
            # a module of a subpackage, whose ``__init__`` re-exports its public names and documents
            # them once (``liealg.nmpc.solve``): here the module's docstring only
            out.append(f".. automodule:: {name}\n   :no-members:\n")
        elif hasattr(importlib.import_module(name), "__path__"):
            # a subpackage: its names, less those of ``liealg.__all__`` (documented on this page's top
            # as ``liealg.simulate``: two aliases of one object would be two descriptions of it)
            import liealg

            top = [a for a in getattr(importlib.import_module(name), "__all__", ()) if a in liealg.__all__]
            out.append(f".. automodule:: {name}\n   :members:\n")
            if top:
                out[-1] += f"   :exclude-members: {', '.join(top)}\n"
        else:
            out.append(f".. automodule:: {name}\n   :members:\n")
            if reexported(name):
                out[-1] += f"   :exclude-members: {', '.join(reexported(name))}\n"
    return {"api.rst": "\n".join(out)}
