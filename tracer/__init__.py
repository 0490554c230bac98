"""tracer: exact, labeled workspace maps of manipulators by QP-corrected continuation."""

from __future__ import annotations

from tracer.base.active import ActiveSet
from tracer.base.check import MechanismCheck, MechanismCheckError, check_mechanism
from tracer.base.errors import (
    EmptyWorkspaceError,
    GeometryFileError,
    InvalidInputError,
    InvalidLimitsError,
    TracerError,
    UnknownMechanismError,
    UnreachablePointError,
)
from tracer.base.limits import Limits
from tracer.base.mechanism import Case, Mechanism, ParallelMechanism, SerialMechanism
from tracer.base.result import BoundaryPiece, MapCurve, MapPoint, WorkspaceMap
from tracer.core.standard_form import Evaluation, StandardForm
from tracer.base.status import CurveKind, CurveStatus, PointKind, Side
from tracer.tasks.task import Accessible, FixedIntermediate
from tracer.base.options import MapOptions, TraceOptions
from tracer.maps.workspace import map_workspace
from tracer.maps.dextrous import DextrousResult, map_dextrous
from tracer.maps.dextrous_pieces import DextrousPiece
from tracer.tasks.envelope import EnvelopeTask
from tracer.base.reading import PlaneReading
from tracer.base.units import format_intermediate, format_intermediates
from tracer.geometry.cycles import boundary_cycles
from tracer.geometry.polygons import inside, polyline_distance
from tracer.tasks.readings import reading_plane
from tracer.maps.spatial import SpatialMap, map_spatial
from tracer.maps.spatial_dextrous import map_spatial_dextrous
from tracer.maps.fan import FanResult, map_fan, map_reading_fan
from tracer.studies.study import Study, StudyError, load_study
from tracer.studies.sweep import SweepProgress, sweep
from tracer.studies.design import set_mechanism_builder as _set_mechanism_builder
from tracer.mechanisms import mechanism_from_geometry as _mechanism_from_geometry

_set_mechanism_builder(_mechanism_from_geometry)  # the studies' designs name their mechanisms as plain data

__all__ = [
    "Accessible",
    "ActiveSet",
    "check_mechanism",
    "GeometryFileError",
    "MechanismCheck",
    "MechanismCheckError",
    "BoundaryPiece",
    "Case",
    "CurveKind",
    "CurveStatus",
    "DextrousPiece",
    "DextrousResult",
    "EmptyWorkspaceError",
    "EnvelopeTask",
    "Evaluation",
    "FixedIntermediate",
    "InvalidInputError",
    "InvalidLimitsError",
    "Limits",
    "MapCurve",
    "MapPoint",
    "Mechanism",
    "ParallelMechanism",
    "PointKind",
    "SerialMechanism",
    "Side",
    "StandardForm",
    "TracerError",
    "UnknownMechanismError",
    "UnreachablePointError",
    "WorkspaceMap",
    "MapOptions",
    "TraceOptions",
    "map_workspace",
    "map_dextrous",
    "FanResult",
    "PlaneReading",
    "format_intermediate",
    "format_intermediates",
    "SpatialMap",
    "boundary_cycles",
    "inside",
    "map_fan",
    "map_reading_fan",
    "map_spatial",
    "map_spatial_dextrous",
    "polyline_distance",
    "reading_plane",
    "Study",
    "StudyError",
    "SweepProgress",
    "load_study",
    "sweep",
]
__version__ = "0.1.0"
