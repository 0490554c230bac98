"""Command-line interface: ``tracer map planar-stewart --json out.json --plot out.png``.

The CLI is a thin layer over :func:`tracer.map_workspace` and :mod:`graphs`.
"""

from __future__ import annotations

import argparse
import logging
import math
import re
import sys
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from .mechanism import Mechanism
from .errors import InvalidInputError, TracerError
from .limits import parse_limit_pairs
from .mechanisms import get_mechanism, mechanism_names
from .options import MapOptions, TraceOptions
from .task import Accessible, FixedIntermediate
from .workspace import map_workspace

__all__ = ["main", "build_parser"]

logger = logging.getLogger("tracer")


class _Progress(logging.Handler):
    """Shows one status line per traced curve on stderr."""

    def __init__(self) -> None:
        super().__init__(level=logging.INFO)
        self.count = 0
        self.tty = sys.stderr.isatty()

    def emit(self, record: logging.LogRecord) -> None:
        msg = record.getMessage()
        if record.name.endswith("explore") and msg.startswith("curve"):
            self.count += 1
            text = f"  traced {self.count} curves (last: {msg})"
            if self.tty:
                sys.stderr.write("\r" + text[:100].ljust(100))
                sys.stderr.flush()


def _floats(text: str, what: str) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise InvalidInputError(f"{what} {text!r} is not a comma-separated list of numbers") from None
    if not all(np.isfinite(vals)):
        raise InvalidInputError(f"{what} {text!r} contains NaN or infinity")
    return vals


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (also documents the CLI)."""
    parser = argparse.ArgumentParser(
        prog="tracer",
        description=(
            "Map the workspace of a manipulator exactly: boundary and interior curves, "
            "bifurcation points and their (X1 ... Xn) / [X1 ... Xn] labels, as a graph."
        ),
        epilog="Examples: tracer map planar-stewart --json out.json --graphml out.graphml --plot out.png; "
               "tracer map planar-stewart --orientation 0; tracer map planar-stewart --dextrous -10:10 --plot d.png",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the built-in mechanisms")
    mp = sub.add_parser("map", help="map a workspace and write its graph and plot")
    mp.add_argument("mechanism", help=f"one of: {', '.join(mechanism_names())}")
    mp.add_argument(
        "--limits", nargs="+", metavar="MIN,MAX",
        help="input limits, one MIN,MAX pair per input, e.g. --limits 1.41421356,2 1.41421356,2 1,1.7320508",
    )
    mp.add_argument("--radiating-point", metavar="X,Y", help="radiating point (default: mid-range configuration)")
    mp.add_argument(
        "--tolerance", type=float, default=None,
        help="chord tolerance of the curves in output units (default: 1e-5 times the workspace size)",
    )
    mp.add_argument("--no-interior", action="store_true", help="trace the boundary only")
    which = mp.add_mutually_exclusive_group()
    which.add_argument(
        "--orientation", metavar="W[,W...]",
        help="map the fixed-orientation workspace A[w] (one value per intermediate; degrees for angles), e.g. --orientation 0",
    )
    which.add_argument(
        "--dextrous", metavar="MIN:MAX",
        help="map the dextrous workspace A[MIN - MAX] of the first intermediate (degrees for angles), "
             "e.g. --dextrous -10:10; prints the areas of A[MIN] ∩ A[MAX] (eq. 2.30) and of the exact set",
    )
    for angle in ("alpha", "beta", "gamma"):
        mp.add_argument(
            f"--dextrous-{angle}", metavar="MIN:MAX", dest=f"dextrous_{angle}",
            help=(f"3-D mechanisms: the dextrous workspace with {angle} over MIN:MAX degrees and the other angles "
                  "from --orientation (default 0), e.g. --dextrous-gamma -30:30") if angle == "gamma" else argparse.SUPPRESS,
        )
    mp.add_argument(
        "--plane", type=float, metavar="THETA",
        help="with a 3-D task (stewart-6-3 --orientation a,b,c): map the vertical section at THETA degrees "
             "from the x axis instead of the whole volume, e.g. --plane 30",
    )
    mp.add_argument(
        "--reading", choices=("thesis", "free"), default="thesis",
        help="with --plane and no --orientation: 'thesis' keeps alpha = gamma = 0 (the thesis's optimizer did), "
             "'free' leaves all three angles free (seeded by --probes, default 36; 10-60 s per plane)",
    )
    mp.add_argument(
        "--probes", type=int, metavar="N", default=None,
        help="global probes: solve the ray problem from many starts on N rays; optima no traced curve explains "
             "seed more curves, and every optimum must lie on the walked boundary (default: 36 with --reading free, "
             "else 0)",
    )
    mp.add_argument(
        "--fan", type=int, metavar="N",
        help="stewart-6-3 without --plane: the 3-D reachable workspace from N vertical planes over the 120° of "
             "symmetry (eq. 3.12) and its volume by Pappus; the reading from --reading / --orientation, "
             "with --mechanical, e.g. --fan 12",
    )
    mp.add_argument(
        "--compare-readings", action="store_true",
        help="stewart-6-3 --plane THETA: map the thesis reading, the thesis reading with --mechanical and the free "
             "reading; print their areas and containment, overlay them in --plot and write each graph "
             "(--json/--graphml paths get .thesis/.mechanical/.free before the extension)",
    )
    mp.add_argument(
        "--mechanical", action="store_true",
        help="stewart-6-3: keep the platform joints above the base plane (mechanically feasible reading)",
    )
    mp.add_argument("--no-volume", action="store_true",
                    help="3-D workspaces: skip the volume (horizontal slices); points, lines, surfaces and z range only")
    mp.add_argument("--json", type=Path, help="write the graph as node-link JSON")
    mp.add_argument("--graphml", type=Path, help="write the graph as GraphML")
    mp.add_argument("--plot", type=Path, help="write a plot (PNG, PDF or SVG by extension)")
    mp.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    mp.add_argument("-v", "--verbose", action="store_true", help="log every step of the map")
    return parser


def _mechanism(args: argparse.Namespace):
    kwargs = {}
    if args.limits:
        proto = get_mechanism(args.mechanism)
        lo, hi = parse_limit_pairs(args.limits, proto.input_names)
        kwargs = {"lo": lo, "hi": hi}
    if args.mechanical:
        if args.mechanism != "stewart-6-3":
            raise InvalidInputError(f"--mechanical is defined for stewart-6-3 (platform joints above the base), not {args.mechanism}")
        kwargs["mechanical"] = True
    return get_mechanism(args.mechanism, **kwargs)


def _intermediates(mech, text: str, what: str) -> list[float]:
    """Values of the intermediates from the command line: degrees -> radians for angles."""
    vals = _floats(text, what)
    if len(vals) != mech.n_intermediates:
        raise InvalidInputError(
            f"{what} {text!r}: give {mech.n_intermediates} value(s), one per intermediate {list(mech.intermediate_names)}"
        )
    return [math.radians(v) if n in mech.angle_names else v for v, n in zip(vals, mech.intermediate_names)]


def _run_dextrous(args: argparse.Namespace, mech, options: MapOptions) -> int:
    import graphs
    from .dextrous import map_dextrous

    parts = args.dextrous.strip().split(":")
    if len(parts) != 2:
        raise InvalidInputError(f"dextrous range {args.dextrous.strip()!r} must be MIN:MAX, e.g. -10:10")
    lo, hi = (_floats(p, "dextrous range bound")[0] for p in parts)
    name = mech.intermediate_names[0] if mech.n_intermediates else "w"
    if lo > hi:
        raise InvalidInputError(f"dextrous range {args.dextrous.strip()!r}: min {lo:g} is greater than max {hi:g}")
    scale = math.radians if name in mech.angle_names else float
    res = map_dextrous(mech, (scale(lo), scale(hi)), options=options)
    G = graphs.build_graph(res.to_workspace_map())
    written = _write_outputs(args, G, res)
    if not args.quiet:
        if sys.stderr.isatty():
            sys.stderr.write("\n")
        print(graphs.summary(G, elapsed=res.stats.get("seconds")))
        unit = "°" if name in mech.angle_names else ""
        print(f"A[{lo:g}{unit}] ∩ A[{hi:g}{unit}] (eq. 2.30): area {res.area_intersection:.6f}")
        print(f"exact dextrous set (every {name} in range): area {res.area_exact:.6f}")
        print(f"difference: area {res.difference_area:.3g}, Hausdorff distance {res.hausdorff:.3g}"
              + (" (the exact set differs from eq. 2.30)" if res.differs else " (eq. 2.30 holds)"))
        print(f"check (2.31) at {name} = {(lo + hi) / 2:g}{unit}: the intersection leaves A[mid] by {res.check_2_31:.3g}")
        if res.note:
            print(f"note: {res.note}")
        for path in written:
            print(f"wrote {path}")
    return 0


def _write(args: argparse.Namespace, G, plot) -> list[str]:
    """Write ``--json``, ``--graphml`` and ``--plot`` (``plot(G, path)`` draws); the paths written."""
    import graphs

    written = []
    for path, writer in ((args.json, graphs.write_json), (args.graphml, graphs.write_graphml)):
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            writer(G, path)
            written.append(str(path))
    if args.plot is not None:
        args.plot.parent.mkdir(parents=True, exist_ok=True)
        plot(G, args.plot)
        written.append(str(args.plot))
    return written


def _write_outputs(args: argparse.Namespace, G, res) -> list[str]:
    import graphs
    from graphs.dextrous_plot import plot_dextrous

    fixed = [graphs.build_graph(res.fixed[k]) for k in ("min", "max") if k in res.fixed]
    return _write(args, G, lambda g, path: plot_dextrous(g, fixed).savefig(path, dpi=150, bbox_inches="tight"))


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
    from .dedup import Deduplicated
    from .slices import vertical_plane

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

    from .spatial import map_spatial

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
    smap = map_spatial(form, options=options, volume=not args.no_volume, progress=progress)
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

    from .spatial_dextrous import map_spatial_dextrous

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


def _map_options(args: argparse.Namespace) -> MapOptions:
    """Map options from the command line; the free reading maps its boundary only, seeded by probes."""
    free = args.reading == "free" and args.plane is not None and args.orientation is None
    probes = args.probes if args.probes is not None else (36 if free else 0)
    if probes < 0:
        raise InvalidInputError(f"--probes {probes} must be 0 or more rays")
    return MapOptions(trace=TraceOptions(chord_tolerance=args.tolerance), interior=not (args.no_interior or free),
                      probe_rays=probes)


def _run_fan(args: argparse.Namespace, options: MapOptions) -> int:
    """``--fan N``: a fan of vertical planes over one symmetry period and the volume."""
    from dataclasses import replace

    from .fan import map_stewart63_fan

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

    res = map_stewart63_fan(reading, orientation=orientation, mechanical=args.mechanical, n_planes=args.fan,
                            options=options, progress=progress)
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


def _run_map(args: argparse.Namespace) -> int:
    import graphs  # the CLI is where tracer and graphs meet

    if args.compare_readings:
        return _run_compare(args, _map_options(args))
    if args.fan is not None:
        return _run_fan(args, _map_options(args))
    mech = _mechanism(args)
    options = _map_options(args)
    if args.dextrous is not None:
        return _run_dextrous(args, mech, options)
    for index, angle in enumerate(("alpha", "beta", "gamma")):
        text = getattr(args, f"dextrous_{angle}")
        if text is not None:
            return _run_spatial_dextrous(args, mech, index, text, options)
    rp = _floats(args.radiating_point, "radiating point") if args.radiating_point else None
    target = mech
    if args.orientation is not None:
        target = FixedIntermediate(mech, _intermediates(mech, args.orientation.strip(), "orientation"))
    target = _spatial_section(args, target)
    if getattr(target, "k", 2) == 3:
        return _run_spatial(args, target, options)
    t0 = time.perf_counter()
    wmap = map_workspace(target, radiating_point_at=rp, options=options)
    elapsed = time.perf_counter() - t0
    G = graphs.build_graph(wmap)
    written = _write(args, G, graphs.save_plot)
    if not args.quiet:
        if sys.stderr.isatty():
            sys.stderr.write("\n")
        print(graphs.summary(G, elapsed=elapsed))
        for path in written:
            print(f"wrote {path}")
    return 0 if not wmap.boundary_status else 3


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tracer`` command."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    # negative numbers such as "-1.047,1.047" are values, not options
    argv = [" " + a if re.match(r"^-[0-9.]", a) else a for a in argv]
    args = parser.parse_args(argv)
    if args.command == "list":
        for name in mechanism_names():
            print(name)
        return 0
    level = logging.DEBUG if args.verbose else logging.WARNING
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    for handler in logging.getLogger().handlers:
        handler.setLevel(level)
    progress = None
    if not args.quiet and not args.verbose:
        progress = _Progress()
        logging.getLogger("tracer").addHandler(progress)
        logging.getLogger("tracer").setLevel(logging.INFO)
    try:
        return _run_map(args)
    except TracerError as exc:
        if progress is not None and progress.tty:
            sys.stderr.write("\n")
        print(f"tracer: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if progress is not None:
            logging.getLogger("tracer").removeHandler(progress)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
