"""Which inner loop solves the chained NMPC: the compiled one (numba) or the pure-numpy reference.

``NMPCSettings.engine`` chooses: ``"auto"`` (the default) is ``"compiled"`` when numba is installed
(the optional extra ``fast``: ``pip install 'chained-nmpc[fast]'``) and ``"numpy"`` otherwise; the
environment variable ``CHAINED_NMPC_ENGINE=numpy`` makes ``"auto"`` mean ``"numpy"`` (e.g. to keep a
process free of numba's import and first compilation).  Both engines run the same method, step for
step (:mod:`.compiled` against :func:`.solver.levenberg_marquardt`), and the tests compare them.  A user's model
(:class:`.model_problem.ModelProblem`) always runs on the numpy loop.
"""

from __future__ import annotations

import functools
import os

__all__ = ["ENGINES", "compiled_available", "resolve_engine"]

#: The values of ``NMPCSettings.engine``.
ENGINES = ("auto", "compiled", "numpy")


@functools.lru_cache(maxsize=1)
def _kernels():
    """The compiled module (:mod:`.compiled`), or ``None`` when numba cannot be imported."""
    try:
        from . import compiled
    except ImportError:
        return None
    return compiled


def compiled_available() -> bool:
    """Can the compiled engine run here (numba importable)?

    Examples
    --------
    >>> isinstance(compiled_available(), bool)
    True
    """
    return _kernels() is not None


def resolve_engine(name: str):
    """The kernels module for ``name`` (``"compiled"``, or ``"auto"`` with numba), or ``None`` (numpy).

    Raises ``ValueError`` for an unknown name and ``ImportError`` for ``"compiled"`` without numba.
    """
    if name not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)}, got {name!r}")
    if name == "numpy":
        return None
    if name == "auto" and os.environ.get("CHAINED_NMPC_ENGINE", "").strip().lower() == "numpy":
        return None
    kernels = _kernels()
    if kernels is None and name == "compiled":
        raise ImportError("the compiled NMPC engine needs numba (pip install 'chained-nmpc[fast]')")
    return kernels
