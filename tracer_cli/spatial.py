"""The command line's 3-D runs: volumes, vertical sections and readings, dextrous sets, fans of planes.

:mod:`tracer_cli.main` parses the arguments and dispatches here; the CLI is
where tracer and graphs meet, so these functions may print.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from tracer.base.errors import InvalidInputError
from tracer.base.mechanism import Mechanism
from tracer.base.options import MapOptions
from tracer.core.standard_form import StandardForm
from tracer.maps.workspace import map_workspace
from tracer.tasks.readings import FIXED, reading_plane
from tracer.tasks.slices import vertical_plane
from tracer_cli.common import floats, intermediates, map_options, mechanism_from_args, write_outputs
from tracer_cli.outputs import Output, commit

__all__ = ["plane_target", "run_spatial", "run_spatial_dextrous", "run_fan", "run_compare"]


def _client(args: argparse.Namespace):
    """A Dask client for ``--workers`` / ``--scheduler``; none (serial) without them."""
    import contextlib

    if getattr(args, "workers", None) is None and getattr(args, "scheduler", None) is None:
        return contextlib.nullcontext(None)
    from tracer_cli.cluster import open_client

    return open_client(args.workers, args.scheduler, quiet=not args.verbose)


def default_reading(args: argparse.Namespace, mech: Mechanism) -> str:
    """``--reading``, or the mechanism's first reading; refused if the mechanism does not offer it."""
    offered = mech.plane_readings()
    reading = args.reading if args.reading is not None else (offered[0] if offered else None)
    if reading is None:
        raise InvalidInputError(f"{mech.name} has no free intermediates in 3-D to read a plane of; "
                                f"give --orientation for a fixed-orientation section")
    if reading not in offered:
        raise InvalidInputError(f"--reading {reading}: {mech.name} offers {', '.join(offered)}")
    return reading


def plane_target(args: argparse.Namespace, target: Mechanism | StandardForm) -> tuple[Mechanism | StandardForm, MapOptions]:
    """``--plane``: the vertical section of a 3-D task or a mechanism's reading, and its map options.

    A mechanism (free orientation) is read as ``--reading`` says
    (:func:`tracer.tasks.readings.reading_plane`, the same reading as every plane of
    ``--fan``), with the reading's probes and boundary-only default; a task (a
    fixed orientation) is sectioned as it is.
    """
    if args.plane is None:
        return target, map_options(args)
    if not math.isfinite(args.plane):
        raise InvalidInputError(f"plane angle {args.plane!r} must be finite")
    theta = math.radians(args.plane)
    if isinstance(target, Mechanism) and target.n_outputs == 3:
        reading = default_reading(args, target)
        spec = target.plane_reading(reading, theta)
        return reading_plane(target, reading, theta), map_options(args, spec.probe_rays, spec.boundary_only)
    if getattr(target, "k", 2) != 3:
        raise InvalidInputError(
            f"--plane needs a workspace with 3 outputs, e.g. '--orientation 0,0,0 --plane 30' of a spatial mechanism; "
            f"{args.mechanism} gives {getattr(target, 'k', 2)}"
        )
    return vertical_plane(target, theta), map_options(args)


def run_spatial(args: argparse.Namespace, form, options: MapOptions) -> int:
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
    written = write_outputs(args, G, save_spatial_plot)
    if not args.quiet:
        if tty:
            sys.stderr.write("\n")
        print(spatial_summary(G, elapsed=elapsed))
        for note in smap.notes:
            print(f"note: {note}")
        for path in written:
            print(f"wrote {path}")
    if smap.status:  # a volume that is not verified says so, even with -q
        print(f"tracer: {smap.status}", file=sys.stderr)
        return 3
    return 0


def run_spatial_dextrous(args: argparse.Namespace, mech, index: int, text: str, options: MapOptions) -> int:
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
    lo, hi = (floats(p, "dextrous range bound")[0] for p in parts)
    fixed = intermediates(mech, args.orientation.strip(), "orientation") if args.orientation else [0.0] * 3
    t0 = time.perf_counter()
    res = map_spatial_dextrous(mech, fixed, index, (math.radians(lo), math.radians(hi)), options=options,
                               volume=not args.no_volume)
    G = build_spatial_graph(res.result)
    G.graph["mid_violation"] = res.mid_violation
    G.graph["exact_violation"] = res.exact_violation
    written = write_outputs(args, G, save_spatial_plot)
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


def run_fan(args: argparse.Namespace, mech: Mechanism) -> int:
    """``--fan N``: a fan of vertical planes over the mechanism's symmetry period and the volume."""
    from tracer.maps.fan import map_reading_fan

    if mech.n_outputs != 3 or args.plane is not None:
        raise InvalidInputError(f"--fan needs a spatial mechanism without --plane; {args.mechanism} has "
                                f"{mech.n_outputs} outputs" if mech.n_outputs != 3 else "--fan and --plane exclude each other")
    if args.fan < 1:
        raise InvalidInputError(f"--fan {args.fan}: give at least one plane")
    if args.orientation is not None:
        reading, orientation = FIXED, intermediates(mech, args.orientation.strip(), "orientation")
        probes = 0
    else:
        reading, orientation = default_reading(args, mech), None
        probes = mech.plane_reading(reading, 0.0).probe_rays
    # only the boundaries count for the volume
    options = map_options(args, probes, boundary_only=True)
    tty = sys.stderr.isatty()

    def progress(msg: str) -> None:
        if not args.quiet and (tty or args.verbose):
            sys.stderr.write(("\r" + f"  {msg}"[:100].ljust(100)) if tty and not args.verbose else f"  {msg}\n")
            sys.stderr.flush()

    with _client(args) as client:
        res = map_reading_fan(mech, reading, orientation=orientation, n_planes=args.fan, options=options,
                              progress=progress, executor=client)
    switches = [name for name in mech.switches if getattr(mech, name, False)]
    flags = {name: bool(getattr(mech, name, False)) for name in mech.switches}
    title = f"{mech.name} reachable workspace, {reading} reading" + "".join(f", {name}" for name in switches)
    outputs = []
    if args.json is not None:
        import json

        text = json.dumps({"reading": reading, **flags, **res.summary()}, indent=1)
        outputs.append(Output("json", args.json, lambda path: path.write_text(text)))
    if args.plot is not None:
        from graphs.fan_plot import save_fan_plot

        outputs.append(Output("plot", args.plot, lambda path: save_fan_plot(res, path, title=title)))
    if getattr(args, "html", None) is not None:
        from graphs.html import save_fan_html

        outputs.append(Output("html", args.html, lambda path: save_fan_html(res, path, title=title)))
    written = commit(outputs, quiet=args.quiet)
    if not args.quiet:
        if tty:
            sys.stderr.write("\n")
        print(f"{title}: {len(res.thetas)} planes over {math.degrees(res.period):g}°, {res.seconds:.1f} s")
        for theta, area, moment, status in zip(res.thetas, res.areas, res.moments, res.statuses):
            print(f"  theta = {math.degrees(theta):7.2f}°  area {area:10.4f}  |rho| moment {moment:10.4f}"
                  + (f"  NOT closed: {status}" if status else ""))
        print(f"volume {res.volume:.5f}" + (f" (extrapolated {res.volume_extrapolated:.5f})"
                                            if math.isfinite(res.volume_extrapolated) else ""))
        for path in written:
            print(f"wrote {path}")
    return 0 if not res.failed else 3


def run_compare(args: argparse.Namespace) -> int:
    """``--compare-readings``: three maps of one vertical plane, compared and overlaid."""
    import graphs
    from graphs.readings import compare_readings, plot_readings

    proto = mechanism_from_args(args, switches=())
    if args.plane is None or args.orientation is not None or not proto.plane_readings():
        raise InvalidInputError("--compare-readings needs a spatial mechanism with free orientation and --plane THETA, "
                                "without --orientation")
    maps = {}
    t0 = time.perf_counter()
    theta = math.radians(args.plane)
    for name, reading, switches in proto.reading_comparison():
        mech = mechanism_from_args(args, switches=switches)
        spec = mech.plane_reading(reading, theta)
        wmap = map_workspace(reading_plane(mech, reading, theta),
                             options=map_options(args, spec.probe_rays, spec.boundary_only))
        if wmap.boundary_status:
            raise InvalidInputError(f"--compare-readings: the {name} reading's boundary did not close "
                                    f"({wmap.boundary_status}); try --tolerance or --probes")
        maps[name] = graphs.build_graph(wmap)
    table = compare_readings(maps)
    outputs = []
    for name, G in maps.items():
        for option, path, writer in (("json", args.json, graphs.write_json), ("graphml", args.graphml, graphs.write_graphml)):
            if path is not None:
                outputs.append(Output(option, path.with_name(f"{path.stem}.{name}{path.suffix}"),
                                      lambda target, G=G, writer=writer: writer(G, target)))
    if args.plot is not None:
        figure = plot_readings(maps, title=f"{proto.name}: reachable plane theta = {args.plane:g}°")
        outputs.append(Output("plot", args.plot, lambda path: figure.savefig(path, dpi=150, bbox_inches="tight")))
    if getattr(args, "html", None) is not None:
        for name, G in maps.items():
            outputs.append(Output("html", args.html.with_name(f"{args.html.stem}.{name}{args.html.suffix}"),
                                  lambda path, G=G, name=name: graphs.save_html(
                                      G, path, title=f"{proto.name} plane theta = {args.plane:g}°, {name} reading")))
    written = commit(outputs, quiet=args.quiet)
    if not args.quiet:
        if sys.stderr.isatty():
            sys.stderr.write("\n")
        print(f"{proto.name} reachable section theta = {args.plane:g}°, {len(maps)} readings "
              f"({time.perf_counter() - t0:.1f} s):")
        for name, row in table.items():
            others = ", ".join(f"{k.split(':')[1]} {v:.3g}" for k, v in row.items() if k.startswith("outside:"))
            print(f"  {name:<10} area {row['area']:10.4f}   boundary outside the others by: {others}")
        for path in written:
            print(f"wrote {path}")
    return 0
