"""Command-line interface: ``tracer map planar-stewart --json out.json --plot out.png``.

The CLI is a thin layer over :mod:`tracer` and :mod:`graphs`: this module
parses the arguments and dispatches to :mod:`tracer_cli.planar` and
:mod:`tracer_cli.spatial`; :mod:`tracer_cli.common` holds what they share.
"""

from __future__ import annotations

import argparse
import logging
import re
import signal
import sys
import threading
import traceback
from pathlib import Path
from typing import Sequence

from tracer.base.errors import InvalidInputError, TracerError
from tracer.mechanisms import mechanism_names
from tracer.tasks.task import FixedIntermediate
from tracer_cli.common import intermediates, known_switches, map_options, mechanism_from_args
from tracer_cli import Terminated, _on_sigterm
from tracer_cli.outputs import OutputError, check_outputs
from tracer_cli.planar import run_dextrous, run_planar
from tracer_cli.spatial import plane_target, run_compare, run_fan, run_spatial, run_spatial_dextrous

__all__ = ["main", "build_parser"]

logger = logging.getLogger("tracer")


#: Exit codes of the ``tracer`` command (README, ``--help``).
EXIT_CODES = {
    0: "success",
    1: "internal error (a bug: the message says where; please report it)",
    2: "bad input: an option, a value or a file named in the message",
    3: "the map is not complete: its boundary did not close or it failed its self-check",
    4: "an output cannot be written (nothing of the run was written)",
    130: "interrupted (Ctrl-C)",
    143: "terminated (SIGTERM)",
}

_EPILOG = ("examples:\n  tracer map planar-stewart --json out.json --graphml out.graphml --plot out.png --html out.html\n"
           "  tracer map planar-stewart --orientation 0\n  tracer map planar-stewart --dextrous -10:10 --plot d.png\n\n"
           "exit codes:\n" + "".join(f"  {code:>3}  {text}\n" for code, text in EXIT_CODES.items()))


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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (also documents the CLI)."""
    parser = argparse.ArgumentParser(
        prog="tracer",
        description=(
            "Map the workspace of a manipulator exactly: boundary and interior curves, "
            "bifurcation points and their (X1 ... Xn) / [X1 ... Xn] labels, as a graph."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the registered mechanisms (built-ins and installed entry points)")
    mp = sub.add_parser("map", help="map a workspace and write its graph and plot", epilog=_EPILOG,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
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
        help="chord tolerance of the curves in output units (default: 1e-5 times the workspace size; at least 1e-9 "
             "times the size, finer ones only make huge polylines)",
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
        "--reading", default=None, metavar="NAME",
        help="with --plane or --fan and no --orientation: how the free orientation is read in each plane, one of "
             "the mechanism's readings (stewart-6-3: 'thesis', the default, tilts the platform only within the plane "
             "as the thesis did; 'free' leaves all three angles free, boundary only, seeded by global probes, "
             "10-60 s per plane)",
    )
    mp.add_argument(
        "--probes", type=int, metavar="N", default=None,
        help="global probes: solve the ray problem from many starts on N rays; optima no traced curve explains "
             "seed more curves, and every optimum must lie on the walked boundary (default: the reading's, 36 for "
             "the 6-3 platform's readings, else 0)",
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
    for name, text in known_switches().items():
        mp.add_argument(f"--{name}", action="store_true", help=f"{text} (where the mechanism offers it)")
    mp.add_argument("--no-volume", action="store_true",
                    help="3-D workspaces: skip the volume (horizontal slices); points, lines, surfaces and z range only")
    mp.add_argument("--max-points", type=int, metavar="N", default=None,
                    help="thin every curve of the exported graph to at most N polyline points (N >= 2); "
                         "the area and the labels stay as mapped")
    mp.add_argument("--mode", choices=("home", "all"), default=None,
                    help="assembly modes: 'home' (default) maps the home configuration's mode, bounded by its "
                         "singularity curves; 'all' maps the union over all modes (default with --orientation: "
                         "'all', a fixed pose does not depend on the mode)")
    mp.add_argument("--check-samples", type=int, default=1000, metavar="N",
                    help="self-check: N random feasible configurations must map into the region (0: no check; "
                         "default 1000, at most 10 N drawn)")
    mp.add_argument("--check-seed", type=int, default=0, metavar="S", help="seed of the self-check's samples")
    mp.add_argument("--json", type=Path, help="write the graph as node-link JSON")
    mp.add_argument("--graphml", type=Path, help="write the graph as GraphML")
    mp.add_argument("--plot", type=Path, help="write a plot (PNG, PDF or SVG by extension)")
    mp.add_argument("--labels", choices=("all", "points", "boundary", "none"), default="all",
                    help="2-D plots: which labels to write (they never overlap; one without room goes into a "
                         "numbered legend)")
    mp.add_argument("--html", type=Path, help="write an interactive, self-contained HTML view (plotly; opens offline)")
    mp.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    mp.add_argument("-v", "--verbose", action="store_true", help="log every step of the map")
    from tracer_cli.cluster import add_cluster_options
    from tracer_cli.sweep import add_parser as add_sweep_parser

    add_cluster_options(mp, default_local=False)  # --fan planes and 3-D volume slices on Dask
    add_sweep_parser(sub)
    return parser


def _run_map(args: argparse.Namespace) -> int:
    if args.compare_readings:
        return run_compare(args)
    mech = mechanism_from_args(args)
    if args.fan is not None:
        return run_fan(args, mech)
    if args.dextrous is not None:
        return run_dextrous(args, mech, map_options(args))
    for index, angle in enumerate(("alpha", "beta", "gamma")):
        text = getattr(args, f"dextrous_{angle}")
        if text is not None:
            return run_spatial_dextrous(args, mech, index, text, map_options(args))
    target = mech
    if args.orientation is not None:
        target = FixedIntermediate(mech, intermediates(mech, args.orientation.strip(), "orientation"), mode=args.mode)
    target, options = plane_target(args, target)
    if getattr(target, "k", 2) == 3:
        return run_spatial(args, target, options)
    return run_planar(args, target, options)


#: A value such as "-1.047,1.047", "-inf" or "-nan,2" is a value, not an option.
_NEGATIVE = re.compile(r"^-(?:[0-9.]|inf|nan|infinity)", re.IGNORECASE)


def _output_paths(args: argparse.Namespace) -> list[tuple[str, Path | None]]:
    return [(name, getattr(args, name, None)) for name in ("json", "graphml", "plot", "html")]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tracer`` command; returns its exit code (:data:`EXIT_CODES`)."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    argv = [" " + a if _NEGATIVE.match(a) else a for a in argv]
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse has printed its message (exit 2) or the help (exit 0)
        return int(exc.code or 0)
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
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _on_sigterm)

    def say(message: str) -> None:
        if progress is not None and progress.tty:
            sys.stderr.write("\n")
        print(f"tracer: {message}", file=sys.stderr)

    try:
        if args.command == "sweep":
            from tracer_cli.sweep import run as run_sweep

            return run_sweep(args)
        if args.max_points is not None and args.max_points < 2:
            raise InvalidInputError(f"--max-points {args.max_points}: give 2 or more points per curve")
        check_outputs(_output_paths(args), quiet=args.quiet)
        code = _run_map(args)
        if code == 3:
            say("the map is not complete (see its status above); exit code 3")
        return code
    except OutputError as exc:
        say(f"error: {exc}")
        return 4
    except TracerError as exc:
        say(f"error: {exc}")
        return 2
    except KeyboardInterrupt:
        say("interrupted; nothing was written")
        return 130
    except Terminated:
        say("terminated; nothing was written")
        return 143
    except Exception as exc:  # a bug: one line, not a traceback
        where = traceback.extract_tb(exc.__traceback__)[-1]
        say(f"internal error: {type(exc).__name__}: {exc} (at {Path(where.filename).name}:{where.lineno}); "
            f"please report it")
        logging.getLogger("tracer").debug("internal error", exc_info=True)
        return 1
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        if progress is not None:
            logging.getLogger("tracer").removeHandler(progress)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
