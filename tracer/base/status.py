"""Status enums: how a traced curve ended, and how a map went.

Following HomotopyContinuation.jl, numerical trouble is reported as a status
with a reason, never raised.
"""

from __future__ import annotations

from enum import Enum

__all__ = ["CurveStatus", "PointKind", "CurveKind", "Side"]


class CurveStatus(str, Enum):
    """Why the tracing of one curve stopped."""

    #: E1 -- an inactive limit was reached; the end point was located exactly.
    BOUND_REACHED = "bound_reached"
    #: E2 -- a multiplier crossed zero (the curve meets a fold curve).
    TRANSITION = "transition"
    #: E3 -- the curve closed on itself or reached a point already known.
    CLOSED = "closed"
    #: E4 -- the defining system lost rank or the tangent vanished.
    DEGENERATE = "degenerate"
    #: The corrector failed at the smallest admissible step.
    STEP_SIZE_TOO_SMALL = "step_size_too_small"
    #: The step budget was exhausted before any event.
    MAX_STEPS_REACHED = "max_steps_reached"


class PointKind(str, Enum):
    """What a node of the topology is."""

    #: All N free variables pinned by limits (a corner, e.g. ``(1 1 1)``).
    BIFURCATION = "bifurcation"
    #: E2 point: a multiplier vanishes (the curve meets a fold, e.g. A').
    TRANSITION = "transition"
    #: E4 point, or where tracing failed: see its reason.
    DEGENERATE = "degenerate"


class CurveKind(str, Enum):
    """Edge curves are plain systems; fold curves need the multiplier system; singular curves bound a mode."""

    EDGE = "edge"
    FOLD = "fold"
    #: An assembly-mode function is active: the curve lies on a singularity of the mechanism.
    SINGULAR = "singular"


class Side(int, Enum):
    """Which bound of a limited function is active."""

    MIN = 0
    MAX = 1
