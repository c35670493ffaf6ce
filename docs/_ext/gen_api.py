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


def render(config, context):
    out = []
    for name in modules():
        importlib.import_module(name)  # an engine module that does not import stops the build
        out.append(heading(f"``{name}``", "-"))
        if "." in name[len("liealg."):]:
            # a module of a subpackage, whose ``__init__`` re-exports its public names and documents
            # them once (``liealg.nmpc.simulate``): here the module's docstring only
            out.append(f".. automodule:: {name}\n   :no-members:\n")
        else:
            out.append(f".. automodule:: {name}\n   :members:\n")
    return {"api.rst": "\n".join(out)}
