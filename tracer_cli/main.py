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

from tracer.base.errors import InvalidInputError, TracerError
from tracer.base.limits import parse_limit_pairs
from tracer.mechanisms import get_mechanism, mechanism_names
from tracer.base.options import MapOptions, TraceOptions
from tracer.tasks.task import FixedIntermediate
from tracer.maps.workspace import map_workspace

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
    sub.add_parser("list", help="list the registered mechanisms (built-ins and installed entry points)")
    mp = sub.add_parser("map", help="map a workspace and write its graph and plot")
    mp.add_argument("mechanism", help=f"one of: {', '.join(mechanism_names())}; or a geometry file FILE.toml "
                                      "(kind planar-parallel, gough-stewart or planar-serial; see examples/)")
    mp.add_argument(
        "--limits", nargs="+", metavar="MIN,MAX",
        help="input limits, one MIN,MAX pair per input: leg lengths, or joint angles in degrees for serial arms, "
             "e.g. --limits 1.41421356,2 1.41421356,2 1,1.7320508 or (serial-3r) --limits -60,60 -60,60 -90,90",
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
    from tracer_cli.cluster import add_cluster_options
    from tracer_cli.sweep import add_parser as add_sweep_parser

    add_cluster_options(mp, default_local=False)  # --fan planes and 3-D volume slices on Dask
    add_sweep_parser(sub)
    return parser


def _mechanism(args: argparse.Namespace):
    kwargs = {}
    if args.limits:
        proto = get_mechanism(args.mechanism)
        lo, hi = parse_limit_pairs(args.limits, proto.input_names)
        angles = set(proto.input_angle_names)  # joint angles: degrees on the command line, radians in Python
        lo = [math.radians(x) if n in angles else x for x, n in zip(lo, proto.input_names)]
        hi = [math.radians(x) if n in angles else x for x, n in zip(hi, proto.input_names)]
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
    from tracer.maps.dextrous import map_dextrous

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


def _map_options(args: argparse.Namespace) -> MapOptions:
    """Map options from the command line; the free reading maps its boundary only, seeded by probes."""
    free = args.reading == "free" and args.plane is not None and args.orientation is None
    probes = args.probes if args.probes is not None else (36 if free else 0)
    if probes < 0:
        raise InvalidInputError(f"--probes {probes} must be 0 or more rays")
    return MapOptions(trace=TraceOptions(chord_tolerance=args.tolerance), interior=not (args.no_interior or free),
                      probe_rays=probes)


def _run_map(args: argparse.Namespace) -> int:
    import graphs  # the CLI is where tracer and graphs meet

    from tracer_cli.spatial import _run_compare, _run_fan, _run_spatial, _run_spatial_dextrous, _spatial_section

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
        print("FILE.toml  (a geometry file: kind = planar-parallel, gough-stewart or planar-serial; see examples/)")
        return 0
    level = logging.DEBUG if args.verbose else logging.WARNING
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    for handler in logging.getLogger().handlers:
        handler.setLevel(level)
    progress = None
    if not args.quiet and not args.verbose and args.command == "map":
        progress = _Progress()
        logging.getLogger("tracer").addHandler(progress)
        logging.getLogger("tracer").setLevel(logging.INFO)
    try:
        if args.command == "sweep":
            from tracer_cli.sweep import run as run_sweep

            return run_sweep(args)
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
