"""API reference of the engine: one section per module of ``liealg``, found at build time."""
from __future__ import annotations

import importlib
import pkgutil

from render import heading


def modules() -> list[str]:
    import liealg

    return sorted(m.name for m in pkgutil.iter_modules(liealg.__path__, "liealg.") if not m.name.split(".")[-1].startswith("_"))


def render(config, context):
    out = []
    for name in modules():
        importlib.import_module(name)  # an engine module that does not import stops the build
        out.append(heading(f"``{name}``", "-"))
        out.append(f".. automodule:: {name}\n   :members:\n")
    return {"api.rst": "\n".join(out)}
