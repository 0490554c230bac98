"""What a map returns: points, curves, the boundary cycle (plain data).

These dataclasses are the only thing :mod:`graphs` reads.  Every point and
curve carries the mechanism coordinates ``u``, ``v``, ``w`` besides the
standard-form variables ``z`` and outputs ``r``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tracer.base.active import ActiveSet
from tracer.base.hermite import HermiteCurve
from tracer.base.junctions import cycle_pieces
from tracer.base.rings import inside, shoelace_area
from tracer.base.status import CurveKind, CurveStatus, PointKind

__all__ = ["MapPoint", "MapCurve", "BoundaryPiece", "WorkspaceMap"]


@dataclass
class MapPoint:
    """A node: a corner (bifurcation point), a transition point or a degenerate point."""

    index: int
    kind: PointKind
    active: ActiveSet
    z: np.ndarray
    r: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    g: np.ndarray
    mode: str
    on_boundary: bool = False
    #: Largest violation of the active limits' equations at the point.
    residual: float = 0.0
    reason: str = ""
    #: Letter given by the topology (``"A"``, ``"B"``, ...), or ``""``.
    name: str = ""


@dataclass
class MapCurve:
    """A traced curve with a fixed active set: a polyline in z, outputs and coordinates."""

    index: int
    kind: CurveKind
    active: ActiveSet
    z: np.ndarray  #: (n, N)
    r: np.ndarray  #: (n, k)
    u: np.ndarray  #: (n, nu)
    v: np.ndarray  #: (n, nv)
    w: np.ndarray  #: (n, nw)
    g: np.ndarray  #: (n, p) values of every bounded function
    normals: np.ndarray  #: (n, k) unit normal in output space (outward where on the boundary)
    multipliers: np.ndarray  #: (n, s) multipliers of the active functions
    status: CurveStatus
    reason: str
    start: int | None  #: index of the start point in ``WorkspaceMap.points``
    end: int | None
    mode: str
    on_boundary: bool = False
    #: Values of the active functions' multipliers agree with the outer-boundary signs.
    boundary_consistent: bool = False
    name: str = ""
    #: (n, k) unit output tangents in the direction of the polyline (empty if unknown).
    tangents: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    #: Names of the active assembly-mode functions (a singularity curve), e.g. ``("A_y",)``.
    singular: tuple[str, ...] = ()

    @property
    def n_points(self) -> int:
        return int(self.z.shape[0])

    def length(self) -> float:
        """Arc length of the output polyline."""
        return float(np.sum(np.linalg.norm(np.diff(self.r, axis=0), axis=1)))


@dataclass(frozen=True)
class BoundaryPiece:
    """A stretch of one curve on the boundary cycle: polyline indices ``first`` to ``last``.

    ``reversed`` is ``last < first``.  Most pieces are whole curves; a piece
    that starts or ends where another curve coincides with it is partial.
    """

    curve: int
    reversed: bool
    first: int | None = None
    last: int | None = None

    def indices(self, n_points: int) -> tuple[int, int]:
        """``(first, last)`` polyline indices, resolving a whole-curve piece."""
        if self.first is None or self.last is None:
            return (n_points - 1, 0) if self.reversed else (0, n_points - 1)
        return self.first, self.last

    def polyline(self, r: np.ndarray) -> np.ndarray:
        """The piece's output points in walking order."""
        first, last = self.indices(r.shape[0])
        if first <= last:
            return r[first : last + 1]
        return r[last : first + 1][::-1]


@dataclass
class WorkspaceMap:
    """The result of mapping one workspace."""

    mechanism: dict[str, Any]
    workspace: str
    task: dict[str, Any]
    input_names: tuple[str, ...]
    #: Positions in ``g`` of the mechanism inputs (the label entries), in input order.
    label_indices: tuple[int, ...]
    g_names: tuple[str, ...]
    lo: np.ndarray
    hi: np.ndarray
    radiating_point: np.ndarray
    mode: str
    points: list[MapPoint] = field(default_factory=list)
    curves: list[MapCurve] = field(default_factory=list)
    #: The outer boundary as a closed cycle, counter-clockwise.
    boundary: list[BoundaryPiece] = field(default_factory=list)
    #: ``""`` when the boundary closed, else why it did not.
    boundary_status: str = ""
    #: Closed boundaries of further components (``all_components=True``), counted in the area.
    extra_cycles: list[list[BoundaryPiece]] = field(default_factory=list)
    #: Label suffix of the task, e.g. ``" phi = 0°"``.
    label_suffix: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    #: ``""`` when the self-check passed (or did not run), else what it found,
    #: e.g. ``"not verified: 12 of 20000 samples outside, largest distance 0.03"``.
    check_status: str = ""
    #: What the map changed on its own and the user should know (e.g. a tightened tolerance).
    notes: list[str] = field(default_factory=list)

    @property
    def status(self) -> str:
        """``""`` for a closed and verified map, else why it is not (boundary first, then the self-check)."""
        return self.boundary_status or self.check_status

    def boundary_polyline(self) -> np.ndarray:
        """The closed outer boundary as one ``(n, k)`` array of outputs (CCW)."""
        parts = []
        for piece in self.boundary:
            parts.append(piece.polyline(self.curves[piece.curve].r))
        if not parts:
            return np.zeros((0, 2))
        return np.vstack([p[:-1] for p in parts] + [parts[0][:1]])

    def area(self) -> float:
        """Area enclosed by the boundary cycle, 0 if open.

        Each polyline segment is replaced by the cubic Hermite curve through
        its end points with the traced tangents, and Green's formula is
        integrated exactly on it (3-point Gauss,
        :meth:`~tracer.base.hermite.HermiteCurve.green_area`), so the area is
        accurate to far below the chord tolerance.  Without tangents the
        segments are straight (the shoelace formula).
        """
        if self.boundary_status or not self.boundary:
            return 0.0
        cycles = [self.boundary, *self.extra_cycles]
        roles = self.cycle_roles()
        return float(sum((1.0 if role == "outer" else -1.0) * abs(self._cycle_area(c))
                         for c, (role, _) in zip(cycles, roles)))

    def cycles(self) -> list[list[BoundaryPiece]]:
        """Every closed cycle: the outer boundary first, then ``extra_cycles``."""
        return [self.boundary, *self.extra_cycles] if self.boundary else []

    def cycle_roles(self) -> list[tuple[str, int]]:
        """``(role, component)`` per cycle of :meth:`cycles`: ``"outer"`` or ``"hole"`` by nesting depth.

        A cycle inside an even number of other cycles bounds a component from
        outside (its component id is its own position); inside an odd number it
        is a hole of the innermost outer cycle around it.  The area is the outer
        cycles' minus the holes' (the even-odd rule, as the self-check's region).
        """
        cycles = self.cycles()
        rings = [np.vstack([p.polyline(self.curves[p.curve].r) for p in c]) for c in cycles]
        probes = []
        for c in cycles:
            # a point of the cycle's longest piece, away from the corners other cycles may share
            piece = max(c, key=lambda p: abs(p.indices(self.curves[p.curve].n_points)[1]
                                             - p.indices(self.curves[p.curve].n_points)[0]))
            r = piece.polyline(self.curves[piece.curve].r)
            probes.append(r[r.shape[0] // 2])
        within = [[j for j in range(len(rings)) if j != i and inside(probes[i], rings[j])] for i in range(len(rings))]
        areas = [abs(shoelace_area(r)) for r in rings]
        out: list[tuple[str, int]] = []
        for i in range(len(rings)):
            if len(within[i]) % 2 == 0:
                out.append(("outer", i))
                continue
            outers = [j for j in within[i] if len(within[j]) % 2 == 0]
            out.append(("hole", min(outers, key=lambda j: areas[j]) if outers else -1))
        return out

    def _cycle_area(self, cycle: list[BoundaryPiece]) -> float:
        total = 0.0
        ends = []
        # the crossings where the walk changed curve between traced points are put at the pieces' joints
        for r, t in cycle_pieces(self.curves, cycle):
            ends.append((r[0], r[-1]))
            total += HermiteCurve(r, t).green_area()
        # straight closing segments where consecutive pieces meet only approximately
        for (_, end), (start, _) in zip(ends, ends[1:] + ends[:1]):
            total += HermiteCurve(np.array([end, start])).green_area()
        return total
