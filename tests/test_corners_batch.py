"""The corners' batched continuations (:mod:`tracer.topology.corners_batch`) against closed forms.

At a fixed orientation a Gough-Stewart corner is the meeting point of three
spheres ``|P - c_i| = bound_i`` about the shells' centres ``c_i = b_i - R p_i``
(:mod:`oracles.shells`): trilateration gives both meeting points in closed
form.  Every corner the batched path finds must be one of them, and the set of
corners must be every closed-form meeting point above the base that keeps the
other three legs within their limits.  The batched path must also agree with
the one-at-a-time continuation it replaces.
"""

from __future__ import annotations

import itertools

import numpy as np

from tracer.base.active import ActiveSet
from tracer.mechanisms import PlanarStewart, Stewart63
from tracer.mechanisms.stewart63 import _PLATFORM_OF_LEG
from tracer.tasks.task import Accessible, FixedIntermediate
from tracer.topology.corners import all_corners, solve_corner_by_continuation
from tracer.topology.corners_batch import batchable, continue_all
from tracer.topology.seed import radiating_point
from oracles.shells import shell_centres


def _trilaterate(c: np.ndarray, r: np.ndarray) -> list[np.ndarray]:
    """Both points at distances ``r`` from the three centres ``c`` (none if the spheres do not meet)."""
    ex = (c[1] - c[0]) / np.linalg.norm(c[1] - c[0])
    i = float(ex @ (c[2] - c[0]))
    ey = c[2] - c[0] - i * ex
    ey /= np.linalg.norm(ey)
    ez = np.cross(ex, ey)
    d = float(np.linalg.norm(c[1] - c[0]))
    j = float(ey @ (c[2] - c[0]))
    x = (r[0] ** 2 - r[1] ** 2 + d * d) / (2 * d)
    y = (r[0] ** 2 - r[2] ** 2 + i * i + j * j) / (2 * j) - i * x / j
    h2 = r[0] ** 2 - x * x - y * y
    if h2 < 0:
        return []
    h = np.sqrt(h2)
    return [c[0] + x * ex + y * ey + s * h * ez for s in (1.0, -1.0)]


def _closed_form_corners(mech: Stewart63) -> dict[tuple, np.ndarray]:
    c = shell_centres(mech.base, mech.platform[_PLATFORM_OF_LEG], np.eye(3))
    lo, hi = np.asarray(mech.input_limits.lo, float), np.asarray(mech.input_limits.hi, float)
    out = {}
    for legs in itertools.combinations(range(6), 3):
        for sides in itertools.product((0, 1), repeat=3):
            r = np.array([hi[k] if s else lo[k] for k, s in zip(legs, sides)])
            for p in _trilaterate(c[list(legs)], r):
                lengths = np.linalg.norm(p - c, axis=1)
                if p[2] > 0 and np.all(lengths >= lo - 1e-9) and np.all(lengths <= hi + 1e-9):
                    out[(legs, sides)] = p
    return out


def test_the_batched_corners_are_the_closed_form_meeting_points_of_three_spheres():
    mech = Stewart63()
    form = FixedIntermediate(mech, [0.0, 0.0, 0.0])
    assert batchable(form)
    rad = radiating_point(form)
    found = {(a.indices, a.sides): z for a, z in all_corners(form, rad.z, form.mode(rad.z))}
    ref = _closed_form_corners(mech)
    assert len(ref) == 64
    assert set(found) == set(ref)
    assert max(float(np.max(np.abs(found[k] - ref[k]))) for k in ref) < 1e-9


def test_the_batched_continuations_agree_with_the_sequential_ones():
    form = FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0])
    rad = radiating_point(form)
    sets = [ActiveSet(legs, sides) for legs in itertools.combinations(range(6), 3)
            for sides in itertools.product((0, 1), repeat=3)]
    batched = continue_all(form, sets, rad.z)
    for active, zb in zip(sets, batched):
        zs = solve_corner_by_continuation(form, active, rad.z)
        assert (zb is None) == (zs is None), active.key()
        if zs is not None:
            assert float(np.max(np.abs(zb - zs))) < 1e-10, active.key()


def test_tasks_with_mode_functions_keep_the_sequential_continuation():
    assert not batchable(Accessible(PlanarStewart()))  # its singularity is a bounded mode function
    assert batchable(FixedIntermediate(PlanarStewart(), [0.0])) == (not FixedIntermediate(PlanarStewart(), [0.0]).mode_indices)
