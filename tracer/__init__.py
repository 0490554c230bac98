"""tracer: exact, labeled workspace maps of manipulators by QP-corrected continuation."""

from __future__ import annotations

from .active import ActiveSet
from .errors import (
    EmptyWorkspaceError,
    InvalidInputError,
    InvalidLimitsError,
    TracerError,
    UnknownMechanismError,
    UnreachablePointError,
)
from .limits import Limits
from .mechanism import Case, Mechanism, ParallelMechanism, SerialMechanism
from .result import BoundaryPiece, MapCurve, MapPoint, WorkspaceMap
from .standard_form import Evaluation, StandardForm
from .status import CurveKind, CurveStatus, PointKind, Side
from .task import Accessible, FixedIntermediate
from .options import MapOptions, TraceOptions
from .workspace import map_workspace
from .dextrous import DextrousResult, map_dextrous
from .dextrous_pieces import DextrousPiece
from .envelope import EnvelopeTask

__all__ = [
    "Accessible",
    "ActiveSet",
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
]
__version__ = "0.1.0"
