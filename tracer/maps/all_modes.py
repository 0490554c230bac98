"""``mode="all"``: one map per assembly mode, joined into the map of their union.

For each sign combination of the mechanism's mode functions the task is
restricted to that mode (:meth:`~tracer.tasks.task.Accessible.in_mode`: each
mode function bounded by 0 on its side) and mapped like a home-mode map,
every component and the self-check included.  The home mode is mapped from
the home configuration's radiating point; every other mode from the most
interior of its random feasible draws (:func:`tracer.maps.mode_union.mode_draws`).
The union (:func:`tracer.maps.mode_union.union_map`) is then checked as a whole
with the mode functions dropped: samples of any mode must lie in it, and every
face of its curves must be reachable.

A mode no draw finds is listed in ``stats["modes_missing"]`` (the union's own
check still samples it).  A mode whose map is refused refuses the union: its
status, prefixed by the mode's name, is the union's status.
"""

from __future__ import annotations

import logging
import math
import time
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import least_squares

from tracer.base.errors import EmptyWorkspaceError, TracerError
from tracer.base.options import MapOptions
from tracer.base.result import WorkspaceMap
from tracer.core.standard_form import StandardForm
from tracer.maps.check_draws import DrawSpace, draw_box
from tracer.maps.mode_union import mode_combinations, mode_draws, union_map
from tracer.maps.selfcheck import map_region, self_check
from tracer.topology.seed import Radiating, locate_point, radiating_point

__all__ = ["map_all_modes", "union_applies"]

logger = logging.getLogger(__name__)

#: Further attempts (other draws) when a mode's map fails from its first draw.
MODE_ATTEMPTS = 3


def union_applies(form: StandardForm) -> bool:
    """Whether ``form`` maps all modes of a parallel mechanism with mode functions and free intermediates.

    Without free intermediates the outputs fix the configuration, so one map
    with the mode functions dropped is already the union (no sheets overlap).
    """
    mech = getattr(form, "mechanism", None)
    return (mech is not None and getattr(form, "mode_selection", "home") == "all" and hasattr(form, "in_mode")
            and mech.case.value == "i" and bool(mech.mode_function_names()) and len(getattr(form, "free_w", ())) > 0
            and form.k == 2)


def _mode_name(form: StandardForm, signs: Sequence[float], z: np.ndarray | None) -> str:
    """The mechanism's name of the mode (e.g. ``A+B-``), else the signs of the mode functions."""
    if z is not None:
        name = form.mode(z)
        if name and name != "default":
            return name
    names = form.mechanism.mode_function_names()
    return ", ".join(f"{n} {'>' if s > 0 else '<'} 0" for n, s in zip(names, signs))


def _signs_of(form: StandardForm, z: np.ndarray) -> tuple[float, ...] | None:
    mv = np.asarray(form.mechanism.mode_values(z[: form.nz_main], form._w(z)), float)
    if not np.all(np.isfinite(mv)) or np.any(mv == 0.0):
        return None
    return tuple(float(s) for s in np.sign(mv))


def _radiating(fm: StandardForm, z: np.ndarray) -> Radiating:
    """A radiating configuration in ``fm``'s mode from the feasible ``z``: moved toward mid-range inputs if it stays.

    Least squares on the bounded inputs' distance from mid-range (eq. 2.11), started at ``z``; the result is
    kept only when it satisfies every limit of ``fm`` (the mode's sign included), else ``z`` itself.
    """
    mask = np.isfinite(fm.lo) & np.isfinite(fm.hi)
    mid = 0.5 * (fm.lo + fm.hi)
    best = z
    if np.any(mask):
        try:
            sol = least_squares(lambda x: fm.evaluate(x).g[mask] - mid[mask], z,
                                jac=lambda x: fm.evaluate(x).dg[mask], max_nfev=40)
            ev = fm.evaluate(sol.x)
            if np.all(np.isfinite(ev.g)) and np.all(ev.g >= fm.lo) and np.all(ev.g <= fm.hi) \
                    and np.all(np.sign(ev.g[list(fm.mode_indices)]) == fm.mode_signs):
                best = sol.x
        except (ValueError, np.linalg.LinAlgError):
            pass
    return Radiating(best.copy(), fm.evaluate(best).r.copy(), True)


def _fallback_box(form: StandardForm, box_r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A box in z without any map: outputs over ``box_r``, intermediates over their limits or a turn."""
    mech = form.mechanism
    z0 = form.initial_guess()
    lo, hi = z0 - 1.0, z0 + 1.0
    nz = form.nz_main
    lo[:nz], hi[:nz] = box_r[0], box_r[1]
    wl = mech.intermediate_limits
    for k, j in enumerate(form.free_w):
        i = nz + k
        if math.isfinite(wl.lo[j]) and math.isfinite(wl.hi[j]):
            lo[i], hi[i] = wl.lo[j], wl.hi[j]
        elif mech.intermediate_names[j] in mech.angle_names:
            lo[i], hi[i] = z0[i] - math.pi, z0[i] + math.pi
    return lo, hi


def map_all_modes(form: StandardForm, options: MapOptions, radiating_point_at: Sequence[float] | None,
                  corners: Sequence[np.ndarray], t0: float, *,
                  map_mode: Callable[[StandardForm, Radiating, list[np.ndarray]], WorkspaceMap],
                  merge: Callable[[WorkspaceMap, WorkspaceMap], None]) -> WorkspaceMap:
    """The map of every mode of ``form`` (mode ``"all"``) as the union of per-mode maps (module docstring).

    ``map_mode(task, radiating, corners)`` maps one mode's task with every component and the self-check
    (:func:`tracer.maps.workspace.map_workspace` passes its own); ``merge(a, b)`` appends map ``b``'s
    component to map ``a``.
    """
    mech = form.mechanism
    n_modes = len(mech.mode_function_names())
    u_h, w_h = mech.home()
    m_h = np.asarray(mech.mode_values(np.asarray(u_h, float), np.asarray(w_h, float)), float)
    home_signs = np.sign(m_h) if np.all(np.isfinite(m_h)) and np.all(m_h != 0.0) else None
    combos = mode_combinations(n_modes, home_signs)
    corners = [np.asarray(z, float) for z in corners]
    parts: dict[tuple[float, ...], WorkspaceMap] = {}
    info: dict[tuple[float, ...], dict] = {c: {"signs": list(c), "draws": 0, "found": False} for c in combos}
    names: dict[tuple[float, ...], str] = {}
    refused = ""
    check_seconds = 0.0

    def one(signs: tuple[float, ...], rad: Radiating) -> WorkspaceMap:
        nonlocal check_seconds
        fm = form.in_mode(signs)
        mine = [z for z in corners if _signs_of(form, z) == signs]
        tm = time.perf_counter()
        wmap = map_mode(fm, rad, mine)
        wmap.stats["seconds"] = time.perf_counter() - tm
        check_seconds += float(wmap.stats.get("check_seconds", 0.0))
        return wmap

    home_map = None
    if home_signs is not None:
        signs = combos[0]
        fm = form.in_mode(signs)
        try:
            rad = radiating_point(fm)
            if radiating_point_at is not None:
                rad = locate_point(fm, np.asarray(radiating_point_at, dtype=float), rad.z)
            home_map = one(signs, rad)
        except TracerError as exc:
            logger.info("mode all: the home mode has no map (%s)", exc)
            info[signs]["error"] = str(exc)
        if home_map is not None:
            parts[signs] = home_map
            names[signs] = _mode_name(form, signs, rad.z)
            info[signs].update(found=True, home=True)
    # a box of configurations for the draws: the outputs over the home map's region widened by its size
    own = mech.output_box() if hasattr(mech, "output_box") else None
    region = map_region(home_map) if home_map is not None and not home_map.boundary_status else None
    if region is not None and not region.is_empty:
        x0, y0, x1, y1 = region.bounds
        size = max(x1 - x0, y1 - y0)
        box_r = np.array([[x0 - size, y0 - size], [x1 + size, y1 + size]])
        if own is not None:
            box_r = np.array([np.minimum(box_r[0], own[0]), np.maximum(box_r[1], own[1])])
        zlo, zhi = draw_box(DrawSpace(form), home_map, box_r)
    elif own is not None:
        zlo, zhi = _fallback_box(form, np.asarray(own, float))
    else:
        zlo = zhi = None
    draws = mode_draws(form, zlo, zhi, draws=options.mode_draws, seed=options.check_seed + 1) \
        if zlo is not None and options.mode_draws else None
    for signs in combos:
        info[signs]["draws"] = draws.count(signs) if draws is not None else 0
        if signs in parts:
            continue
        found = draws.found.get(signs, []) if draws is not None else []
        if not found:
            continue
        info[signs]["found"] = True
        names[signs] = _mode_name(form, signs, found[0])
        last = None
        for z in found[:MODE_ATTEMPTS]:
            fm = form.in_mode(signs)
            try:
                last = one(signs, _radiating(fm, z))
            except TracerError as exc:
                logger.info("mode all: mode %s failed from a draw: %s", names[signs], exc)
                last = None
                info[signs]["error"] = str(exc)
                continue
            if not last.boundary_status:
                break
        if last is None:
            refused = refused or f"mode {names[signs]}: {info[signs].get('error', 'no map')}"
            continue
        parts[signs] = last
    for signs, wmap in parts.items():
        info[signs].update(area=wmap.area(), status=wmap.status, seconds=wmap.stats.get("seconds", 0.0),
                           check_seconds=wmap.stats.get("check_seconds", 0.0), mode=names[signs])
        if wmap.status and not refused:
            refused = f"mode {names[signs]}: {wmap.status}"
    if not parts:
        raise_from = info[combos[0]].get("error", "")
        raise EmptyWorkspaceError(f"{mech.name}: no assembly mode has a feasible configuration in "
                                  f"{draws.drawn if draws is not None else 0} draws{': ' + raise_from if raise_from else ''}")
    order = [c for c in combos if c in parts]
    union = union_map(form, [parts[c] for c in order], [names[c] for c in order], 0)
    tol = 10.0 * max(float(parts[c].stats.get("chord_tolerance", 0.0)) for c in order) + 1e-9
    reseeds = 0
    rep = None
    if refused:
        _status(union, refused)
    elif not union.boundary_status and options.check_samples:
        kw = dict(samples=options.check_samples, seed=options.check_seed, tol=tol)
        rep = self_check(form, union, **kw)
        check_seconds += rep.seconds
        while rep.failing and reseeds < options.max_reseeds and not refused:
            # a sample outside the union: map its mode from it (a mode the draws missed, or a further component);
            # a sample the map does not close from gives way to the next one
            reseeds += 1
            added = None
            for z in rep.failing[:MODE_ATTEMPTS]:
                signs = _signs_of(form, z)
                if signs is None:
                    continue
                fm = form.in_mode(signs)
                try:
                    sub = one(signs, _radiating(fm, z))
                except TracerError as exc:
                    logger.info("mode all: reseed from a failing sample failed: %s", exc)
                    continue
                if sub.status:
                    logger.info("mode all: reseeded map did not close: %s", sub.status)
                    continue
                if signs in parts:
                    have, new = map_region(parts[signs]), map_region(sub)
                    if have.intersection(new).area > 1e-6 * max(have.area, new.area):
                        logger.info("mode all: reseeded component overlaps its mode's map")
                        continue
                added = (signs, sub, z)
                break
            if added is None:
                break
            signs, sub, z = added
            names.setdefault(signs, _mode_name(form, signs, z))
            if signs in parts:
                merge(parts[signs], sub)
            else:
                parts[signs] = sub
                info[signs].update(found=True, reseeded=True)
            info[signs].update(area=parts[signs].area(), mode=names[signs])
            order = [c for c in combos if c in parts]
            union = union_map(form, [parts[c] for c in order], [names[c] for c in order], 0)
            if union.boundary_status:
                break
            rep = self_check(form, union, **kw)
            check_seconds += rep.seconds
        if not union.boundary_status:
            union.check_status = rep.status
        union.stats["check"] = rep.as_dict() | {"reseeds": reseeds}
    missing = [_mode_name(form, c, None) for c in combos if c not in parts]
    notes: list[str] = []
    for c in order:
        for note in parts[c].notes:
            if note not in notes:
                notes.append(note)
    if missing:
        notes.append(f"mode all: no feasible configuration found in {', '.join(missing)}")
    union.notes = notes
    union.stats.update({
        "modes": [dict(info[c], mode=names.get(c, _mode_name(form, c, None))) for c in combos],
        "modes_missing": missing,
        "curves": len(union.curves),
        "points_traced": int(sum(c.n_points for c in union.curves)),
        "chord_tolerance": max(float(parts[c].stats.get("chord_tolerance", 0.0)) for c in order),
        "qp_calls": int(sum(parts[c].stats.get("qp_calls", 0) for c in order)),
        "mode_draws": draws.drawn if draws is not None else 0,
        "check_seconds": check_seconds,
        "seconds": time.perf_counter() - t0,
    })
    return union


def _status(union: WorkspaceMap, why: str) -> None:
    """Refuse the union: a boundary reason stays a boundary status, a failed check a check status."""
    if why.split(": ", 1)[-1].startswith("not verified:"):
        union.check_status = "not verified: " + why.replace("not verified: ", "")
    else:
        union.boundary_status = why

