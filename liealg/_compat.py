"""The flat module paths of ``liealg`` before its rooms (issue 21), kept importable.

Until the rooms, ``liealg`` was one folder of modules (``liealg.qq``, ``liealg.horizon_profile``,
...).  Each old path is now a name of the module that holds its code: ``import liealg.qq`` gives
:mod:`liealg.exact.qq` itself, one module object under two names (so a name read or patched
through either is the same).  The three old modules whose names are now rooms (``liealg.car``,
``liealg.chained_form``, ``liealg.flows``) are those packages, which import the old names.

:data:`MOVED` is the whole table; :class:`OldPaths`, appended to ``sys.meta_path`` when this module
is imported (by ``import liealg``), resolves an old path on its first import.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types

#: Each old module of ``liealg`` (a flat path) and the module, under ``liealg``, that holds it now.
MOVED = {
    "qq": "exact.qq",
    "fracs": "exact.fracs",
    "polyring": "exact.polyring",
    "ratfun": "exact.ratfun",
    "fields": "lie.fields",
    "filtration": "lie.filtration",
    "rational_chart": "lie.charts",
    "function_field": "lie.function_field",
    "flags": "lie.flags",
    "replay": "flows.independent_replay",
    "field_model": "flows.field_model",
    "compiled_move": "flows.compiled_move",
    "chained_transform": "chained_form.transform",
    "singular_set": "chained_form.singularities",
    "feedback": "chained_form.feedback",
    "group": "chained.group",
    "endpoint_jacobian": "chained.endpoint_jacobian",
    "surjectivity": "chained.surjectivity",
    "steering": "chained.steering",
    "certificate": "chained.certificate",
    "unreachability": "chained.unreachability",
    "reachability": "chained.reachability",
    "appendix": "chained.appendix",
    "horizon_profile": "profile.horizon",
    "profile_data": "profile.data",
    "profile_ranks": "profile.ranks",
    "profile_targets": "profile.targets",
    "profile_flow": "profile.casadi_flow",
    "witness_search": "profile.witness_search",
    "krawczyk": "profile.existence",
    "car_search": "car.search",
    "car_symmetry": "car.symmetry",
    "car_validated": "car.validated",
    "car_rotation": "car.rotation",
    "sweep": "nmpc.sweep",
    "model_steering": "nmpc.model_steering",
}


class OldPaths(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Import ``liealg.<old>`` as the module :data:`MOVED` names (itself, not a copy)."""

    def __init__(self) -> None:
        self._specs: dict[str, importlib.machinery.ModuleSpec | None] = {}

    def find_spec(self, fullname, path=None, target=None):
        package, _, old = fullname.partition(".")
        if package != "liealg" or old not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        module = importlib.import_module(f"liealg.{MOVED[spec.name.partition('.')[2]]}")
        self._specs[spec.name] = module.__spec__  # the import system sets ``__spec__`` to the old path's
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        """Nothing to run (the module was imported under its own name): its own spec is put back."""
        alias = module.__spec__
        assert alias is not None  # set by the import system to the old path's spec
        module.__spec__ = self._specs.pop(alias.name)


def install() -> None:
    """Append one :class:`OldPaths` to ``sys.meta_path`` (once): real modules are found first."""
    if not any(isinstance(finder, OldPaths) for finder in sys.meta_path):
        sys.meta_path.append(OldPaths())


install()
