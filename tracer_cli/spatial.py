"""The command line's 3-D runs: volumes, vertical sections and readings, dextrous sets, fans of planes.

Split from :mod:`tracer_cli.main` (which parses the arguments and runs planar maps); the
CLI is where tracer and graphs meet, so these functions may print.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from tracer_cli.main import _floats, _intermediates, _mechanism, _write
from tracer.base.errors import InvalidInputError
from tracer.base.mechanism import Mechanism
from tracer.mechanisms import get_mechanism
from tracer.base.options import MapOptions
from tracer.tasks.task import Accessible, FixedIntermediate
from tracer.maps.workspace import map_workspace

__all__: list[str] = []


def _client(args: argparse.Namespace):
    """A Dask client for ``--workers`` / ``--scheduler``; none (serial) without them."""
    import contextlib

    if getattr(args, "workers", None) is None and getattr(args, "scheduler", None) is None:
        return contextlib.nullcontext(None)
    from tracer_cli.cluster import open_client

    return open_client(args.workers, args.scheduler, quiet=not args.verbose)


def _spatial_section(args: argparse.Namespace, target):
    """``--plane``: the vertical section of a 3-D task (the target itself otherwise)."""
    if args.plane is None:
        return target
    reading = None
    if isinstance(target, Mechanism) and target.n_outputs == 3:
        # free orientation: the thesis's reading keeps the first and last angle at 0 (alpha = gamma = 0)
        reading = args.reading
        if reading == "thesis":
            if target.n_intermediates != 3:
                raise InvalidInputError(f"--reading thesis needs three orientation angles; {target.name} has {target.n_intermediates}")
            target = FixedIntermediate(target, [0.0, 0.0], indices=[0, 2])
        else:
            target = Accessible(target)
    if getattr(target, "k", 2) != 3:
        raise InvalidInputError(
            f"--plane needs a workspace with 3 outputs, e.g. 'tracer map stewart-6-3 --orientation 0,0,0 --plane 30'; "
            f"{args.mechanism} gives {getattr(target, 'k', 2)}"
        )
    if not math.isfinite(args.plane):
        raise InvalidInputError(f"plane angle {args.plane!r} must be finite")
    from tracer.tasks.dedup import Deduplicated
    from tracer.tasks.slices import vertical_plane

    section = vertical_plane(target, math.radians(args.plane))
    if reading is None:
        return section
    merged = Deduplicated(section)
    merged.workspace = "reachable"
    merged.reading = "thesis: alpha = gamma = 0" if reading == "thesis" else "free: alpha, beta, gamma free"
    return merged


def _run_spatial(args: argparse.Namespace, form, options: MapOptions) -> int:
    """A 3-D (fixed-orientation) workspace: points, lines, surfaces, z range and volume."""
    from graphs.plot3d import save_spatial_plot
    from graphs.spatial import build_spatial_graph, spatial_summary

    from tracer.maps.spatial import map_spatial

    if args.radiating_point:
        raise InvalidInputError("--radiating-point is not used for 3-D workspaces (the tracer finds the corners itself)")
    tty = sys.stderr.isatty()

    def progress(msg: str) -> None:
        if args.quiet:
            return
        if args.verbose:
            sys.stderr.write(f"  {msg}\n")
        elif tty:
            sys.stderr.write("\r" + f"  {msg}"[:100].ljust(100))
        sys.stderr.flush()

    t0 = time.perf_counter()
    with _client(args) as client:
        smap = map_spatial(form, options=options, volume=not args.no_volume, progress=progress, executor=client)
    elapsed = time.perf_counter() - t0
    G = build_spatial_graph(smap)
    written = _write(args, G, save_spatial_plot)
    if not args.quiet:
        if tty:
            sys.stderr.write("\n")
        print(spatial_summary(G, elapsed=elapsed))
        for path in written:
            print(f"wrote {path}")
    return 0


def _run_spatial_dextrous(args: argparse.Namespace, mech, index: int, text: str, options: MapOptions) -> int:
    """``--dextrous-gamma -30:30``: the intersection of the extreme orientations, checked."""
    from graphs.plot3d import save_spatial_plot
    from graphs.spatial import build_spatial_graph, spatial_summary

    from tracer.maps.spatial_dextrous import map_spatial_dextrous

    if mech.n_intermediates != 3:
        raise InvalidInputError(f"--dextrous-{mech.intermediate_names[index] if index < mech.n_intermediates else 'gamma'} "
                                f"needs a mechanism with three orientation angles; {mech.name} has {mech.n_intermediates}")
    parts = text.strip().split(":")
    if len(parts) != 2:
        raise InvalidInputError(f"dextrous range {text.strip()!r} must be MIN:MAX in degrees, e.g. -30:30")
    lo, hi = (_floats(p, "dextrous range bound")[0] for p in parts)
    fixed = _intermediates(mech, args.orientation.strip(), "orientation") if args.orientation else [0.0] * 3
    t0 = time.perf_counter()
    res = map_spatial_dextrous(mech, fixed, index, (math.radians(lo), math.radians(hi)), options=options,
                               volume=not args.no_volume)
    G = build_spatial_graph(res.result)
    G.graph["mid_violation"] = res.mid_violation
    G.graph["exact_violation"] = res.exact_violation
    written = _write(args, G, save_spatial_plot)
    if not args.quiet:
        print(spatial_summary(G, elapsed=time.perf_counter() - t0))
        print(f"check (2.31) at the mid angle: the intersection leaves A[mid] by {res.mid_violation:.3g}")
        print(f"lines of the intersection, every angle of the range ({res.samples} points): "
              f"largest limit violation {res.exact_violation:.3g}")
        for z, a_int, a_exact, haus in res.exact_slices:
            print(f"exact dextrous slice z = {z:.4f}: area {a_exact:.6f} vs intersection {a_int:.6f}, "
                  f"Hausdorff distance {haus:.3g}")
        print("the exact set equals the intersection on the checked slices" if res.exact_difference < 1e-9
              else f"the exact set is smaller than the intersection by up to {res.exact_difference:.3g}")
        for path in written:
            print(f"wrote {path}")
    return 0


def _run_fan(args: argparse.Namespace, options: MapOptions) -> int:
    """``--fan N``: a fan of vertical planes over one symmetry period and the volume."""
    from dataclasses import replace

    from tracer.maps.fan_stewart63 import map_stewart63_fan

    if args.mechanism != "stewart-6-3" or args.plane is not None:
        raise InvalidInputError("--fan needs 'stewart-6-3' without --plane, e.g. tracer map stewart-6-3 --fan 12")
    if args.fan < 1:
        raise InvalidInputError(f"--fan {args.fan}: give at least one plane")
    if args.orientation is not None:
        reading, orientation = "fixed", _intermediates(get_mechanism("stewart-6-3"), args.orientation.strip(), "orientation")
    else:
        reading, orientation = args.reading, None
    # only the boundaries count for the volume
    options = replace(options, interior=False, probe_rays=options.probe_rays or (0 if reading == "fixed" else 36))
    tty = sys.stderr.isatty()

    def progress(msg: str) -> None:
        if not args.quiet and (tty or args.verbose):
            sys.stderr.write(("\r" + f"  {msg}"[:100].ljust(100)) if tty and not args.verbose else f"  {msg}\n")
            sys.stderr.flush()

    with _client(args) as client:
        res = map_stewart63_fan(reading, orientation=orientation, mechanical=args.mechanical, n_planes=args.fan,
                                options=options, progress=progress, executor=client)
    written = []
    if args.json is not None:
        import json

        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"reading": reading, "mechanical": bool(args.mechanical), **res.summary()},
                                        indent=1))
        written.append(str(args.json))
    if args.plot is not None:
        from graphs.fan_plot import save_fan_plot

        args.plot.parent.mkdir(parents=True, exist_ok=True)
        save_fan_plot(res, args.plot, title=f"stewart-6-3 reachable workspace, {reading} reading"
                      + (", mechanical" if args.mechanical else ""))
        written.append(str(args.plot))
    if not args.quiet:
        if tty:
            sys.stderr.write("\n")
        print(f"stewart-6-3 reachable workspace, {reading} reading{' (mechanical)' if args.mechanical else ''}: "
              f"{len(res.thetas)} planes over {math.degrees(res.period):g}°, {res.seconds:.1f} s")
        for theta, area, moment, status in zip(res.thetas, res.areas, res.moments, res.statuses):
            print(f"  theta = {math.degrees(theta):7.2f}°  area {area:10.4f}  |rho| moment {moment:10.4f}"
                  + (f"  NOT closed: {status}" if status else ""))
        print(f"volume {res.volume:.5f}" + (f" (extrapolated {res.volume_extrapolated:.5f})"
                                            if math.isfinite(res.volume_extrapolated) else ""))
        for path in written:
            print(f"wrote {path}")
    return 0 if not res.failed else 3


def _run_compare(args: argparse.Namespace, options: MapOptions) -> int:
    """``--compare-readings``: three maps of one vertical plane, compared and overlaid."""
    import copy
    from dataclasses import replace

    import graphs
    from graphs.readings import compare_readings, plot_readings

    if args.plane is None or args.orientation is not None or args.mechanism != "stewart-6-3":
        raise InvalidInputError("--compare-readings needs 'stewart-6-3 --plane THETA' without --orientation")
    maps = {}
    t0 = time.perf_counter()
    for name, reading, mechanical in (("thesis", "thesis", False), ("mechanical", "thesis", True), ("free", "free", False)):
        sub = copy.copy(args)
        sub.reading, sub.mechanical = reading, mechanical
        section = _spatial_section(sub, _mechanism(sub))
        opts = options if reading == "thesis" else replace(options, interior=False, probe_rays=options.probe_rays or 36)
        wmap = map_workspace(section, options=opts)
        if wmap.boundary_status:
            raise InvalidInputError(f"--compare-readings: the {name} reading's boundary did not close "
                                    f"({wmap.boundary_status}); try --tolerance or --probes")
        maps[name] = graphs.build_graph(wmap)
    table = compare_readings(maps)
    written = []
    for name, G in maps.items():
        for path, writer in ((args.json, graphs.write_json), (args.graphml, graphs.write_graphml)):
            if path is not None:
                target = path.with_name(f"{path.stem}.{name}{path.suffix}")
                target.parent.mkdir(parents=True, exist_ok=True)
                writer(G, target)
                written.append(str(target))
    if args.plot is not None:
        args.plot.parent.mkdir(parents=True, exist_ok=True)
        plot_readings(maps, title=f"stewart-6-3: reachable plane theta = {args.plane:g}°").savefig(
            args.plot, dpi=150, bbox_inches="tight")
        written.append(str(args.plot))
    if not args.quiet:
        if sys.stderr.isatty():
            sys.stderr.write("\n")
        print(f"stewart-6-3 reachable section theta = {args.plane:g}°, three readings "
              f"({time.perf_counter() - t0:.1f} s):")
        for name, row in table.items():
            others = ", ".join(f"{k.split(':')[1]} {v:.3g}" for k, v in row.items() if k.startswith("outside:"))
            print(f"  {name:<10} area {row['area']:10.4f}   boundary outside the others by: {others}")
        for path in written:
            print(f"wrote {path}")
    return 0
