"""Shared test settings: a ``ci`` hypothesis profile when ``CI=true``."""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    deadline=None,
    print_blob=True,
    max_examples=60,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", deadline=None, max_examples=40)
_ci = os.environ.get("CI", "").lower() == "true"
settings.load_profile("ci" if _ci else os.environ.get("HYPOTHESIS_PROFILE", "dev"))
