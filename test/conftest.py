"""Shared test set-up: a fixed hypothesis profile so every run checks the same cases."""

from hypothesis import HealthCheck, settings

settings.register_profile("hunting", derandomize=True, max_examples=60, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("hunting")

import os
import random

# Isolate every test run on its own DDS domain, on this host only, with field type checks
# (without them a Float64(data=30) int is silently sent as 5e-324).
os.environ["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 100))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["ROS_PYTHON_CHECK_FIELDS"] = "1"
