"""Root pytest configuration: what applies to the doctests of the packages as well as to ``tests/``."""

from __future__ import annotations

import pytest

#: Doctests of tens of seconds (each maps what a test module's fixture maps too): they run with ``-m slow``.
SLOW_DOCTESTS = frozenset({"tracer.maps.spatial_dextrous.map_spatial_dextrous"})


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark :data:`SLOW_DOCTESTS` slow."""
    for item in items:
        if item.name in SLOW_DOCTESTS:
            item.add_marker(pytest.mark.slow)
