"""Shared pytest configuration."""

from __future__ import annotations

import os

from hypothesis import settings

# Deterministic property tests on CI; a little more exploration locally.
settings.register_profile("ci", derandomize=True, deadline=None, max_examples=50)
settings.register_profile("dev", deadline=None, max_examples=100)
settings.load_profile("ci" if os.environ.get("CI") else "dev")
