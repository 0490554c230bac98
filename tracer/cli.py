"""Command-line interface: ``tracer map planar-stewart --json out.json --plot out.png``.

The CLI is a thin layer over :func:`tracer.map_workspace` and :mod:`graphs`.
"""

from __future__ import annotations

import argparse
import logging
import re
import sys
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from .errors import InvalidInputError, TracerError
from .limits import parse_limit_pairs
from .mechanisms import get_mechanism, mechanism_names
from .options import MapOptions, TraceOptions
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
        epilog="Example: tracer map planar-stewart --json out.json --graphml out.graphml --plot out.png",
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
    return get_mechanism(args.mechanism, **kwargs)


def _run_map(args: argparse.Namespace) -> int:
    import graphs  # the CLI is where tracer and graphs meet

    mech = _mechanism(args)
    options = MapOptions(trace=TraceOptions(chord_tolerance=args.tolerance), interior=not args.no_interior)
    rp = _floats(args.radiating_point, "radiating point") if args.radiating_point else None
    t0 = time.perf_counter()
    wmap = map_workspace(mech, radiating_point_at=rp, options=options)
    elapsed = time.perf_counter() - t0
    G = graphs.build_graph(wmap)
    written = []
    for path, writer in ((args.json, graphs.write_json), (args.graphml, graphs.write_graphml)):
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            writer(G, path)
            written.append(str(path))
    if args.plot is not None:
        args.plot.parent.mkdir(parents=True, exist_ok=True)
        graphs.save_plot(G, args.plot)
        written.append(str(args.plot))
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
