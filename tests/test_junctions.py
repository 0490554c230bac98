"""Cycle joints at crossings (tracer.base.junctions): the union of two disks, against its closed form."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from tracer.base.hermite import HermiteCurve
from tracer.base.junctions import cycle_pieces, segment_crossing
from tracer.base.result import BoundaryPiece


def _arc(center: tuple[float, float], radius: float, a0: float, a1: float, n: int) -> SimpleNamespace:
    a = np.linspace(a0, a1, n)
    r = np.c_[center[0] + radius * np.cos(a), center[1] + radius * np.sin(a)]
    t = np.c_[-np.sin(a), np.cos(a)]
    return SimpleNamespace(r=r, tangents=t, n_points=n)


def _union_area(d: float, radius: float = 1.0) -> float:
    """Two disks of equal radius, centres ``d`` apart: 2 pi r^2 minus the lens."""
    lens = 2.0 * radius**2 * math.acos(d / (2.0 * radius)) - 0.5 * d * math.sqrt(4.0 * radius**2 - d**2)
    return 2.0 * math.pi * radius**2 - lens


@pytest.mark.parametrize("d, n", [(1.0, 240), (1.3, 181), (0.7, 317)])
def test_union_of_two_disks_through_its_crossings(d: float, n: int):
    # each disk's traced circle, its points at equal angles (none at the crossings at x = d / 2); the left
    # circle starts inside the right disk, the right one inside the left, so the outer arcs are contiguous
    a0_1, a0_2 = 0.0123, -math.pi + 0.0071
    c1 = _arc((0.0, 0.0), 1.0, a0_1, a0_1 + 2.0 * math.pi, n)
    c2 = _arc((d, 0.0), 1.0, a0_2, a0_2 + 2.0 * math.pi, n)
    curves = [c1, c2]
    x_c, y_c = 0.5 * d, math.sqrt(1.0 - 0.25 * d * d)
    ang1 = np.linspace(a0_1, a0_1 + 2.0 * math.pi, n)
    ang2 = np.linspace(a0_2, a0_2 + 2.0 * math.pi, n)
    a_top1, a_bot1 = math.atan2(y_c, x_c), 2.0 * math.pi + math.atan2(-y_c, x_c)
    a_bot2, a_top2 = math.atan2(-y_c, x_c - d), math.atan2(y_c, x_c - d)
    # the walk leaves each circle at the traced point before a crossing and starts on the other after it:
    # the left circle from the top crossing to the bottom one, the right circle from the bottom to the top
    first1, last1 = int(np.nonzero(ang1 > a_top1)[0].min()), int(np.nonzero(ang1 < a_bot1)[0].max())
    first2, last2 = int(np.nonzero(ang2 > a_bot2)[0].min()), int(np.nonzero(ang2 < a_top2)[0].max())
    cycle = [BoundaryPiece(0, False, first1, last1), BoundaryPiece(1, False, first2, last2)]
    pieces = cycle_pieces(curves, cycle)
    (r1, t1), (r2, t2) = pieces
    # the crossings are the joints, on both circles to the interpolant's accuracy
    assert np.allclose(r1[-1], [x_c, -y_c], atol=1e-5) and np.array_equal(r1[-1], r2[0])
    assert np.allclose(r2[-1], [x_c, y_c], atol=1e-5) and np.array_equal(r2[-1], r1[0])
    area = sum(HermiteCurve(r, t).green_area() for r, t in pieces)
    assert area == pytest.approx(_union_area(d), rel=2e-8)  # the Hermite arcs at 1 to 2 degree steps
    # joined by chords between the traced points (what the crossings replace) it is off by the notches
    chords = sum(HermiteCurve(p.polyline(curves[p.curve].r), p.polyline(curves[p.curve].tangents)).green_area()
                 for p in cycle)
    ends = [(p.polyline(curves[p.curve].r)[-1], q.polyline(curves[q.curve].r)[0])
            for p, q in zip(cycle, cycle[1:] + cycle[:1])]
    chords += sum(HermiteCurve(np.array([a, b])).green_area() for a, b in ends)
    assert abs(chords - _union_area(d)) > 1e3 * abs(area - _union_area(d))


def test_parallel_or_disjoint_segments_have_no_crossing():
    e0 = np.array([1.0, 0.0])
    a = (np.array([0.0, 0.0]), np.array([1.0, 0.0]), e0, e0)
    assert segment_crossing(a, (np.array([0.0, 1e-6]), np.array([1.0, 1e-6]), e0, e0)) is None  # coincident curves
    e1 = np.array([0.0, 1.0])
    assert segment_crossing(a, (np.array([2.0, -1.0]), np.array([2.0, 1.0]), e1, e1)) is None  # beyond the segment


def test_a_cycle_closing_short_of_its_start_follows_its_curve():
    # a closed traced circle (last point = first), walked from point 3 to point n - 2: the cycle goes on
    # along the circle (points n - 1 = 0, 1, 2, 3) to its start, not across the chord
    circle = _arc((0.3, -0.2), 0.8, 0.1, 0.1 + 2.0 * math.pi, 360)
    pieces = cycle_pieces([circle], [BoundaryPiece(0, False, 3, 358)])
    ((r, t),) = pieces
    assert np.array_equal(r[-1], r[0]) and r.shape[0] == 356 + 4
    area = HermiteCurve(r, t).green_area()
    assert area == pytest.approx(math.pi * 0.8**2, rel=1e-8)
    # further than a few points short it is another visit of the curve: left alone
    ((r_far, _),) = cycle_pieces([circle], [BoundaryPiece(0, False, 20, 300)])
    assert r_far.shape[0] == 281
