"""Shared test set-up: a fixed hypothesis profile so every run checks the same cases."""

from hypothesis import HealthCheck, settings

settings.register_profile("hunting", derandomize=True, max_examples=60, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("hunting")
