"""A small hand-made :class:`~tracer.base.result.WorkspaceMap`: the unit square (a documented public example).

``graphs.square_map()`` is part of the public API on purpose: it is the
smallest complete map (corners, a transition, a fold, a closed boundary), so
the docstrings of :mod:`graphs` run on it, and it shows what
:func:`graphs.build_graph` expects from the tracer.  The tracer never imports
it; the independent references the tests check the tracer against live in
``tests/oracles/``.
"""

from __future__ import annotations

import numpy as np

from tracer import ActiveSet
from tracer import BoundaryPiece, MapCurve, MapPoint, WorkspaceMap
from tracer import CurveKind, CurveStatus, PointKind

__all__ = ["square_map"]

# Corner and transition points of the square: (x, y) and active set {g index: side}.
_POINTS = (
    ((1.0, 1.0), {0: 1, 1: 1, 2: 1}, PointKind.BIFURCATION, True),  # A (1 1 1)
    ((1.0, 0.0), {0: 1, 1: 0, 2: 1}, PointKind.BIFURCATION, True),  # B (1 0 1)
    ((0.0, 0.0), {0: 0, 1: 0, 2: 1}, PointKind.BIFURCATION, True),  # C (0 0 1)
    ((0.0, 1.0), {0: 0, 1: 1, 2: 1}, PointKind.BIFURCATION, True),  # D (0 1 1)
    ((0.25, 0.0), {1: 0, 2: 1}, PointKind.TRANSITION, True),  # T1 (- 0 1)
    ((0.25, 1.0), {1: 1, 2: 1}, PointKind.TRANSITION, True),  # T2 (- 1 1)
)
# Curves, traced counter-clockwise: start, end, active set, outward normal, on the boundary.
_CURVES = (
    (0, 3, {1: 1, 2: 1}, (0.0, 1.0), True),  # top, AD [- 1 1]
    (3, 2, {0: 0, 2: 1}, (-1.0, 0.0), True),  # left, DC [0 - 1]
    (2, 1, {1: 0, 2: 1}, (0.0, -1.0), True),  # bottom, CB [- 0 1]
    (1, 0, {0: 1, 2: 1}, (1.0, 0.0), True),  # right, BA [1 - 1]
    (4, 5, {}, (1.0, 0.0), False),  # interior x = 0.25, T1T2 [0.25 - -]
)


def _inputs(r: np.ndarray, interior: bool) -> np.ndarray:
    """Inputs (l1, l2, l3) = (x, y, l3): l3 = 1 on the boundary, dips inside."""
    l3 = 1.0 - 0.5 * np.sin(np.pi * r[:, 1]) if interior else np.ones(len(r))
    return np.column_stack([r[:, 0], r[:, 1], l3])


def square_map(n: int = 11, suffix: str = "") -> WorkspaceMap:
    """The unit square as a traced map: four corners, four boundary curves, one interior curve.

    Inputs are ``l1 = x``, ``l2 = y`` in ``[0, 1]`` and a third input ``l3``
    in ``[0, 1]`` that is at its maximum on the boundary.  The boundary cycle
    runs counter-clockwise from ``A = (1, 1)`` (curves 0-3: top, left,
    bottom, right); points 0-3 are the corners ``A (1 1 1)``, ``B (1 0 1)``,
    ``C (0 0 1)``, ``D (0 1 1)``, lettered clockwise as in the thesis, and
    points 4, 5 the transition points ``T1``, ``T2``.  The interior fold curve
    ``x = 0.25`` joins two transition points on the bottom and top edges and
    holds ``l1`` at 0.25 (label ``[0.25 - -]``).  Points carry no names.

    Parameters
    ----------
    n : int, optional
        Points per curve (at least 2).
    suffix : str, optional
        Label suffix, e.g. ``" phi = 0°"``.

    Returns
    -------
    WorkspaceMap

    Examples
    --------
    >>> m = square_map()
    >>> len(m.points), len(m.curves), round(m.area(), 12)
    (6, 5, 1.0)
    """
    if n < 2:
        raise ValueError(f"n must be at least 2, got {n}")
    points = []
    for i, (r, act, kind, on_b) in enumerate(_POINTS):
        rr = np.array(r)
        v = _inputs(rr[None, :], interior=False)[0]
        points.append(
            MapPoint(
                index=i, kind=kind, active=ActiveSet.of(act), z=v.copy(), r=rr, u=rr.copy(),
                v=v, w=v[2:].copy(), g=v.copy(), mode="default", on_boundary=on_b,
            )
        )
    curves = []
    for i, (a, b, act, normal, on_b) in enumerate(_CURVES):
        t = np.linspace(0.0, 1.0, n)[:, None]
        r = (1.0 - t) * points[a].r + t * points[b].r
        v = _inputs(r, interior=not on_b)
        s = ActiveSet.of(act)
        curves.append(
            MapCurve(
                index=i, kind=CurveKind.EDGE if on_b else CurveKind.FOLD, active=s,
                z=v.copy(), r=r, u=r.copy(), v=v, w=v[:, 2:].copy(), g=v.copy(),
                normals=np.tile(normal, (n, 1)), multipliers=np.tile(s.signs(), (n, 1)).reshape(n, len(s)),
                status=CurveStatus.BOUND_REACHED, reason="", start=a, end=b, mode="default",
                on_boundary=on_b, boundary_consistent=on_b,
            )
        )
    return WorkspaceMap(
        mechanism={"name": "square", "outputs": ["x", "y"], "inputs": ["l1", "l2", "l3"]},
        workspace="accessible",
        task={"workspace": "accessible"},
        input_names=("l1", "l2", "l3"),
        label_indices=(0, 1, 2),
        g_names=("l1", "l2", "l3"),
        lo=np.zeros(3),
        hi=np.ones(3),
        radiating_point=np.array([0.5, 0.5]),
        mode="default",
        points=points,
        curves=curves,
        boundary=[BoundaryPiece(i, False) for i in range(4)],
        label_suffix=suffix,
        stats={"curves": len(curves)},
    )
