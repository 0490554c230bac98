"""Slices of a 3-D volume traced from another slice's boundary (``tracer.maps.spatial_reuse``).

Independent check: the exact arc-geometry slice areas of the 6-3 platform at A[0,0,0]
(``oracles.stewart63_exact.slice_area``, circles of the leg shells intersected exactly).
"""

from __future__ import annotations

import numpy as np
import pytest

import oracles.stewart63_exact as ex
from tracer.base.options import MapOptions, TraceOptions
from tracer.maps import spatial
from tracer.maps.spatial_reuse import labeled_crossings, slice_from_template
from tracer.mechanisms import Stewart63
from tracer.tasks.slices import horizontal_slice
from tracer.tasks.task import FixedIntermediate

W0 = [0.0, 0.0, 0.0]


@pytest.fixture(scope="module")
def setup():
    form = FixedIntermediate(Stewart63(), W0)
    sm = spatial.map_spatial(form, volume=False)
    size = 2.0 * max(float(np.linalg.norm(p.r[:2])) for p in sm.points)
    opts = MapOptions(trace=TraceOptions(), interior=False, relative_tolerance=1e-4).resolved(size)
    return form, sm, opts


def _template(form, sm, opts, z):
    _, pieces, info = spatial._slice_task(form, sm.lines, z, opts, 0, 0, None, True)
    assert pieces is not None
    return info["template"]


@pytest.mark.parametrize(("z_ref", "z"), [(5.0, 3.2), (5.0, 6.5), (7.0, 6.7), (7.55, 7.70), (10.0, 12.9)])
def test_a_slice_from_a_template_of_its_interval_is_exact(setup, z_ref, z):
    """The intervals between the breaks 2.6458, 6.6130, 7.3800, 7.7103, 12.9615: a slice traced from the
    template of another slice of its interval has the exact area to 1e-6 relative."""
    form, sm, opts = setup
    template = _template(form, sm, opts, z_ref)
    assert template is not None
    wmap = slice_from_template(horizontal_slice(form, z), sm.lines, z, opts, template)
    assert wmap is not None and not wmap.boundary_status
    assert len(wmap.curves) == len(template.curves)
    assert wmap.area() == pytest.approx(ex.slice_area(Stewart63(), W0, z), rel=1e-6)


@pytest.mark.parametrize(("z_ref", "z"), [(7.55, 8.5), (10.0, 7.55), (5.0, 7.0)])
def test_a_template_of_another_interval_is_refused(setup, z_ref, z):
    """Across a break the corners differ: the template does not apply (None: the slice is mapped in full)."""
    form, sm, opts = setup
    template = _template(form, sm, opts, z_ref)
    assert template is not None
    assert slice_from_template(horizontal_slice(form, z), sm.lines, z, opts, template) is None


def test_labels_name_the_same_crossings_across_an_interval(setup):
    form, sm, _ = setup
    a = [lab for lab, _ in labeled_crossings(horizontal_slice(form, 6.7), sm.lines, 6.7)]
    b = [lab for lab, _ in labeled_crossings(horizontal_slice(form, 7.3), sm.lines, 7.3)]
    assert a == b and len(a) == len(set(a)) == 12


def test_the_volume_reuses_all_but_one_slice_per_interval():
    """A[0,0,0]: 4 intervals, 28 slices, 24 of them from templates; the volume within 1e-6 of the exact
    317.877237138 (currently 2.1e-7)."""
    sm = spatial.map_spatial(FixedIntermediate(Stewart63(), W0))
    assert len(sm.slices) == 28 and sm.stats["slices_reused"] == 24
    assert sm.volume == pytest.approx(317.877237138, rel=1e-6)
    assert sm.check_status == ""
