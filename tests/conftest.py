"""Shared pytest configuration."""

from hypothesis import settings

# Simulations take milliseconds each: no per-example deadline, a modest example count.
settings.register_profile("ppr", deadline=None, max_examples=50, derandomize=True)
settings.load_profile("ppr")
