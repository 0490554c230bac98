"""The self-check of a 3-D map: its slices' checks, and random configurations against its z range.

Each slice is checked where it is mapped (``tracer.maps.spatial``); here the
slices' reports are gathered and random feasible configurations of the whole
task must lie within the map's z range (``docs/modes-and-checks.md``).
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from tracer.base.options import MapOptions
from tracer.core.standard_form import StandardForm
from tracer.base.result import MapCurve
from tracer.maps.spatial_result import SpatialMap

__all__ = ["check_volume", "z_range_samples", "empty_slice_check"]

logger = logging.getLogger(__name__)


def check_volume(form: StandardForm, smap: SpatialMap, slice_checks: list[dict[str, Any]], options: MapOptions) -> None:
    """The volume's self-check: every slice closed and checked, and random feasible configurations within the z range.

    Each slice was checked where it was mapped (:func:`_slice_task`): random
    configurations in its plane must map into its region, and at one slice
    per interval between the breakpoints also face points and corners (the
    planar self-check).  Here random configurations of the whole task
    (outputs over the mechanism's reach) must lie within ``[z_min, z_max]``:
    a component above, below or between the traced ones is caught.
    """
    problems = []
    failed = [c for c in slice_checks if c.get("failed")]
    if failed:
        problems.append(f"{len(failed)} of {len(slice_checks)} slices did not close (first at z = {failed[0]['z']:.6g}: "
                        f"{failed[0]['failed']})")
    bad = [c for c in slice_checks if c.get("status")]
    if bad:
        problems.append(f"{len(bad)} of {len(slice_checks)} slices failed their self-check (first at z = "
                        f"{bad[0]['z']:.6g}: {bad[0]['status'].removeprefix('not verified: ')})")
    unchecked = [c for c in slice_checks if c.get("unchecked")]
    if unchecked:
        smap.notes.append(f"{len(unchecked)} slices not self-checked: {unchecked[0]['unchecked']}")
    samples, outside, largest, mirror = 0, 0, 0.0, 0
    if options.check_samples and hasattr(form, "values_many") and getattr(form, "mechanism", None) is not None:
        samples, outside, largest, mirror = z_range_samples(form, smap, options.check_samples, options.check_seed)
        if mirror:
            smap.notes.append(f"the mirror image beyond the base plane is not mapped ({mirror} of {samples} samples "
                              "there): the volume is the home side's, as the thesis's")
        if outside:
            problems.append(f"{outside} of {samples} samples outside the z range [{smap.z_min:.6g}, {smap.z_max:.6g}], "
                            f"largest distance {largest:.3g}")
        elif samples == 0:
            problems.append("no feasible sample of the task was drawn")
    elif options.check_samples:
        smap.notes.append("the z range is not self-checked: the task cannot draw configurations")
    smap.stats["check"] = {"samples": samples, "outside": outside, "largest_distance": largest, "seed": options.check_seed,
                           "mirror": mirror if options.check_samples else 0,
                           "slices_checked": sum(1 for c in slice_checks if c.get("samples")),
                           "slices_failed": len(failed), "slices_outside": len(bad),
                           "slice_samples": int(sum(c.get("samples", 0) for c in slice_checks)),
                           "slice_outside": int(sum(c.get("outside", 0) for c in slice_checks))}
    smap.check_status = ("not verified: " + "; ".join(problems)) if problems else ""
    if smap.check_status:
        logger.warning("volume: %s", smap.check_status)


def z_range_samples(form: StandardForm, smap: SpatialMap, samples: int, seed: int) -> tuple[int, int, float, int]:
    """``(samples, outside, largest distance, mirror)``: feasible random configurations, those beyond the z range
    on the map's side of the base plane, and those on the other side (the mirror image, which a map of the home
    side does not include: the thesis's volumes are the platform above the base)."""
    rng = np.random.default_rng(seed + 7919)
    mech = form.mechanism
    pts = [p.r for p in smap.points] + [c.r for c in smap.lines if c.n_points]
    rs = np.vstack([np.atleast_2d(x) for x in pts]) if pts else np.zeros((0, 3))
    height = max(smap.z_max - smap.z_min, 1e-9)
    if rs.shape[0]:
        lo3, hi3 = rs.min(axis=0), rs.max(axis=0)
    else:
        lo3, hi3 = np.array([-1.0, -1.0, smap.z_min]), np.array([1.0, 1.0, smap.z_max])
    span = max(float(np.max(hi3[:2] - lo3[:2])), height)
    lo3, hi3 = lo3 - span, hi3 + span
    lo3[2], hi3[2] = min(lo3[2], smap.z_min - 2.0 * height), max(hi3[2], smap.z_max + 2.0 * height)
    own = mech.output_box() if hasattr(mech, "output_box") else None
    if own is not None and np.asarray(own).shape == (2, 3):
        lo3, hi3 = np.asarray(own[0], float), np.asarray(own[1], float)  # every feasible pose lies in the reach
    nz = getattr(form, "nz_main", 3)
    zs_known = np.vstack([p.z for p in smap.points] + [c.z for c in smap.lines if c.n_points]) if pts else None
    wlo = whi = np.zeros(0)
    if form.N > nz:
        wl = mech.intermediate_limits
        free = list(getattr(form, "free_w", ()))
        wlo = np.array([wl.lo[j] if np.isfinite(wl.lo[j]) else -np.pi for j in free], float)
        whi = np.array([wl.hi[j] if np.isfinite(wl.hi[j]) else np.pi for j in free], float)
        if zs_known is not None:  # unbounded angles: a full turn about the traced ones
            mid = 0.5 * (zs_known[:, nz:].min(axis=0) + zs_known[:, nz:].max(axis=0))
            unb = ~(np.isfinite([wl.lo[j] for j in free]) & np.isfinite([wl.hi[j] for j in free]))
            wlo = np.where(unb, mid - np.pi, wlo)
            whi = np.where(unb, mid + np.pi, whi)
    tol = 1e-6 * max(1.0, span)
    n_ok, n_out, largest, n_mirror = 0, 0, 0.0, 0
    drawn, budget = 0, 20 * samples
    joints = np.asarray(getattr(mech, "base", np.zeros((0, 3))), float)
    base_z = home_z = None
    if joints.ndim == 2 and joints.shape[1] == 3 and joints.shape[0]:
        home_z = 0.5 * (smap.z_min + smap.z_max)
        if home_z > float(joints[:, 2].max()):
            base_z = float(joints[:, 2].max())
        elif home_z < float(joints[:, 2].min()):
            base_z = float(joints[:, 2].min())
    n_lim = form.p - len(getattr(form, "mode_indices", ()))
    while n_ok < samples and drawn < budget:
        n = min(4096, budget - drawn)
        drawn += n
        u = lo3 + (hi3 - lo3) * rng.random((n, 3))
        zs = np.hstack([u, wlo + (whi - wlo) * rng.random((n, wlo.size))]) if form.N > nz else u
        _, g = form.values_many(zs, modes=True)
        with np.errstate(invalid="ignore"):
            ok = np.all((g >= form.lo) & (g <= form.hi), axis=1)
        idx = np.flatnonzero(ok)[: samples - n_ok]
        n_ok += idx.size
        zval = zs[idx, 2]
        d = np.maximum(smap.z_min - zval, zval - smap.z_max)
        far = d > tol
        if base_z is not None:
            other = (zval - base_z) * (home_z - base_z) < 0.0
            n_mirror += int(np.sum(far & other))
            far &= ~other
        n_out += int(np.sum(far))
        if np.any(far):
            largest = max(largest, float(np.max(d[far])))
    del n_lim
    return n_ok, n_out, largest, n_mirror


def empty_slice_check(section: StandardForm, lines: list[MapCurve], samples: int, seed: int) -> dict[str, Any]:
    """Random configurations in a slice with no corner: ``{"samples": drawn, "outside": feasible ones}``."""
    mech = section.mechanism
    own = mech.output_box() if hasattr(mech, "output_box") else None
    if own is None or np.asarray(own).shape != (2, 3) or section.N != 3:
        return {}
    rng = np.random.default_rng(seed)
    n = 20 * samples
    xy = own[0][:2] + (own[1][:2] - own[0][:2]) * rng.random((n, 2))
    zs = np.hstack([xy, np.full((n, 1), section.offset)])
    _, g = section.values_many(zs, modes=True)
    with np.errstate(invalid="ignore"):
        ok = np.all((g >= section.lo) & (g <= section.hi), axis=1)
    return {"samples": n, "outside": int(np.sum(ok))}
