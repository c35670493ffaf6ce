"""The horizon profile of a user's driftless system: for ``Nc = 1, 2, ...`` held moves, rank and reach.

- :mod:`.horizon` -- the profile and its rows (:func:`horizon_profile`);
- :mod:`.data` -- the records: settings, one target, one row, the profile;
- :mod:`.targets` -- the default targets (the top layer of the filtration) and the (2,n) chained
  system recognised;
- :mod:`.ranks` -- the generic rank of a row's endpoint map, with its strength;
- :mod:`.witness_search` -- whether one target is reached: exact moves, a multistart search, a
  Groebner basis;
- :mod:`.existence` -- Krawczyk's test: an exact solution lies within a stated radius of printed
  moves;
- :mod:`.casadi_flow` -- numerical flows for the search (CasADi's fixed-step DOP853), polished and
  replayed by ``solve_ivp``.

May use: :mod:`liealg.exact`, :mod:`liealg.lie`, :mod:`liealg.models`, :mod:`liealg.flows`,
:mod:`liealg.chained` (a system recognised as chained takes its rows from Proposition 1's table).
"""

from .casadi_flow import REPLAY_TOLERANCE, CasadiFlow, polish, polish_on_solve_ivp, replay_endpoint, search_flow
from .data import Profile, ProfileRow, ProfileSettings, TargetResult
from .existence import krawczyk
from .horizon import estimate_seconds, horizon_profile, profile_row
from .targets import (
    as_chained,
    bracket_flow,
    default_targets,
    top_layer_directions,
    top_layer_fields,
    top_layer_targets,
)

__all__ = [
    # data
    "ProfileSettings",
    "TargetResult",
    "ProfileRow",
    "Profile",
    # horizon
    "profile_row",
    "horizon_profile",
    "estimate_seconds",
    # targets
    "as_chained",
    "top_layer_directions",
    "top_layer_fields",
    "bracket_flow",
    "top_layer_targets",
    "default_targets",
    # existence
    "krawczyk",
    # casadi_flow
    "CasadiFlow",
    "search_flow",
    "replay_endpoint",
    "polish_on_solve_ivp",
    "polish",
    "REPLAY_TOLERANCE",
]
