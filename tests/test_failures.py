"""Bad input raises a clear error; numerical failure is a status with a reason."""

from __future__ import annotations


import pytest

import tracer
from tracer import CurveStatus, MapOptions, TraceOptions
from tracer.base.errors import EmptyWorkspaceError, InvalidInputError, InvalidLimitsError, UnreachablePointError
from tracer.mechanisms import PlanarStewart


@pytest.mark.parametrize(
    "lo, hi, needle",
    [
        ((2.1, 1.5, 1.0), (2.0, 2.0, 1.7), "min 2.1 is greater than max 2"),
        ((float("nan"), 1.5, 1.0), (2.0, 2.0, 1.7), "NaN"),
        ((-1.0, 1.5, 1.0), (2.0, 2.0, 1.7), "l1: min -1 must be positive"),
    ],
)
def test_bad_limits(lo, hi, needle):
    with pytest.raises(InvalidLimitsError, match=needle):
        PlanarStewart(lo, hi)


def test_unreachable_radiating_point_named():
    with pytest.raises(UnreachablePointError, match=r"\[3.0, 0.5\]"):
        tracer.map_workspace(PlanarStewart(), radiating_point_at=(3.0, 0.5))


def test_nan_radiating_point():
    with pytest.raises(InvalidInputError, match="finite"):
        tracer.map_workspace(PlanarStewart(), radiating_point_at=(float("nan"), 1.0))


def test_given_radiating_point_inside_works():
    wmap = tracer.map_workspace(PlanarStewart(), radiating_point_at=(1.0, 1.3))
    assert wmap.boundary_status == ""
    assert len(wmap.boundary) == 6


def test_empty_workspace():
    # legs 1 and 2 cannot both be that short and that long at once: |C D| = 2 > 0.4 + 0.4
    with pytest.raises(EmptyWorkspaceError, match="admit no configuration"):
        tracer.map_workspace(PlanarStewart((0.3, 0.3, 1.0), (0.4, 0.4, 1.7)))


def test_bad_options():
    with pytest.raises(InvalidInputError, match="chord_tolerance"):
        TraceOptions(chord_tolerance=-1.0)
    with pytest.raises(InvalidInputError, match="min_step"):
        TraceOptions(min_step=1.0, max_step=0.1)


def test_step_budget_is_a_status_not_a_hang():
    # 3 steps: the Hermite-controlled steps are long enough for some curves to end within 5
    opts = MapOptions(trace=TraceOptions(max_steps=3))
    wmap = tracer.map_workspace(PlanarStewart(), options=opts)
    assert "max_steps_reached" in wmap.boundary_status
    curves = [c for c in wmap.curves if c.status is CurveStatus.MAX_STEPS_REACHED]
    assert curves and all("within 3 steps" in c.reason for c in curves)


def test_min_step_failure_is_a_status():
    opts = MapOptions(trace=TraceOptions(chord_tolerance=1e-14, min_step=1e-3, initial_step=1e-3))
    wmap = tracer.map_workspace(PlanarStewart(), options=opts)
    assert wmap.boundary_status
    assert any(c.status is CurveStatus.STEP_SIZE_TOO_SMALL and c.reason for c in wmap.curves)
