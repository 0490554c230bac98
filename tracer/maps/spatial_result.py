"""The result of a 3-D map: its points, lines, surfaces, z range, volume and status."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tracer.base.active import ActiveSet
from tracer.base.result import MapCurve, MapPoint

__all__ = ["Surface", "SpatialMap"]


@dataclass
class Surface:
    """A boundary surface: one limit at one bound, with the lines and points on its rim."""

    active: ActiveSet
    lines: list[int]
    points: list[int]


@dataclass
class SpatialMap:
    """The topology, extent and volume of a 3-D workspace."""

    mechanism: dict[str, Any]
    workspace: str
    task: dict[str, Any]
    input_names: tuple[str, ...]
    label_indices: tuple[int, ...]
    lo: np.ndarray
    hi: np.ndarray
    radiating_point: np.ndarray
    mode: str
    label_suffix: str
    points: list[MapPoint] = field(default_factory=list)
    lines: list[MapCurve] = field(default_factory=list)
    surfaces: list[Surface] = field(default_factory=list)
    z_min: float = float("nan")
    z_max: float = float("nan")
    #: Configurations ``z`` where the z extremes are attained.
    z_argmin: np.ndarray | None = None
    z_argmax: np.ndarray | None = None
    volume: float = float("nan")
    #: ``(z, area)`` of the slices the volume was integrated from.
    slices: list[tuple[float, float]] = field(default_factory=list)
    #: Boundary of each slice: ``(z, [(active set of the piece, (n, 2) polyline in x, y), ...])``;
    #: the active set names the surface the piece lies on.
    contours: list[tuple[float, list[tuple[ActiveSet, np.ndarray]]]] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)
    #: ``""`` when every slice closed and the self-check passed (or did not run), else what failed,
    #: e.g. ``"not verified: 140 of 300 samples outside the z range [6.16, 12.9]"``.
    check_status: str = ""
    #: What the map could not check or changed on its own.
    notes: list[str] = field(default_factory=list)

    @property
    def status(self) -> str:
        """``""`` for a volume that closed and passed its self-check, else why not."""
        return self.check_status
