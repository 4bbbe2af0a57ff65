"""Hypothesis profiles: ``ci`` (default: quick and derandomized, so CI runs are reproducible) and
``thorough`` (HYPOTHESIS_PROFILE=thorough: many more random examples)."""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("thorough", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
