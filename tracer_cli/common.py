"""What every run of the command line shares: number lists, the mechanism, its intermediates, the writers.

The CLI is where tracer and graphs meet; these helpers may print.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Callable

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.limits import parse_limit_pairs
from tracer.base.mechanism import Mechanism
from tracer.base.options import MapOptions, TraceOptions
from tracer.mechanisms import REGISTRY, get_mechanism
from tracer_cli.outputs import Output, commit

__all__ = ["floats", "intermediates", "mechanism_from_args", "known_switches", "map_options", "write_outputs"]


#: The finest ``--tolerance`` accepted, relative to the workspace size (documented in ``--help``).
FINEST_RELATIVE = 1e-9


def floats(text: str, what: str) -> list[float]:
    """Comma-separated finite numbers; the error names ``what`` and the text."""
    text = text.strip()
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise InvalidInputError(f"{what} {text!r} is not a comma-separated list of numbers") from None
    if not all(np.isfinite(vals)):
        raise InvalidInputError(f"{what} {text!r} contains NaN or infinity")
    return vals


def known_switches() -> dict[str, str]:
    """Every on/off variant a registered mechanism offers (``Mechanism.switches``), name -> help."""
    out: dict[str, str] = {}
    for factory in REGISTRY.values():
        for name, text in getattr(factory, "switches", {}).items():
            out.setdefault(name, text)
    return out


def mechanism_from_args(args: argparse.Namespace, switches: tuple[str, ...] | None = None) -> Mechanism:
    """The mechanism named on the command line, with ``--limits`` and its switches (``--mechanical``).

    ``switches`` overrides the switches given on the command line (``--compare-readings``).
    """
    proto = get_mechanism(args.mechanism)
    kwargs: dict[str, object] = {}
    if args.limits:
        lo, hi = parse_limit_pairs(args.limits, proto.input_names)
        angles = set(proto.input_angle_names)  # joint angles: degrees on the command line, radians in Python
        lo = [math.radians(x) if n in angles else x for x, n in zip(lo, proto.input_names)]
        hi = [math.radians(x) if n in angles else x for x, n in zip(hi, proto.input_names)]
        kwargs = {"lo": lo, "hi": hi}
    chosen = switches if switches is not None else tuple(
        name for name in known_switches() if getattr(args, name.replace("-", "_"), False))
    for name in chosen:
        if name not in proto.switches:
            offered = ", ".join(f"--{s}" for s in proto.switches) or "none"
            raise InvalidInputError(f"--{name} is not an option of {args.mechanism} (it offers: {offered})")
        kwargs[name] = True
    return get_mechanism(args.mechanism, **kwargs)


def intermediates(mech: Mechanism, text: str, what: str) -> list[float]:
    """Values of the intermediates from the command line: degrees -> radians for angles."""
    vals = floats(text, what)
    if len(vals) != mech.n_intermediates:
        raise InvalidInputError(
            f"{what} {text!r}: give {mech.n_intermediates} value(s), one per intermediate {list(mech.intermediate_names)}"
        )
    for v, n in zip(vals, mech.intermediate_names):
        if n in mech.angle_names and abs(v) > 360.0:
            raise InvalidInputError(f"{what} {text!r}: {n} = {v:g}° is outside -360°..360°; give degrees")
    return [math.radians(v) if n in mech.angle_names else v for v, n in zip(vals, mech.intermediate_names)]


def map_options(args: argparse.Namespace, probes: int = 0, boundary_only: bool = False) -> MapOptions:
    """Map options from the command line; ``probes`` and ``boundary_only`` are the reading's defaults."""
    if args.tolerance is not None and not (math.isfinite(args.tolerance) and args.tolerance > 0):
        raise InvalidInputError(f"--tolerance {args.tolerance!r}: give a positive finite chord tolerance "
                                f"(output units; the finest accepted is {FINEST_RELATIVE:g} of the workspace size)")
    probe_rays = args.probes if args.probes is not None else probes
    if probe_rays < 0:
        raise InvalidInputError(f"--probes {probe_rays} must be 0 or more rays")
    if args.check_samples < 0:
        raise InvalidInputError(f"--check-samples {args.check_samples} must be 0 or more")
    return MapOptions(trace=TraceOptions(chord_tolerance=args.tolerance),
                      interior=not (args.no_interior or boundary_only), probe_rays=probe_rays,
                      finest_relative=FINEST_RELATIVE, mode=args.mode or "home",
                      check_samples=args.check_samples, check_seed=args.check_seed)


def write_outputs(args: argparse.Namespace, G, plot: Callable[[object, Path], None],
                  html: Callable[[object, Path], None] | None = None) -> list[str]:
    """Write ``--json``, ``--graphml``, ``--plot`` (``plot(G, path)`` draws) and ``--html`` all or nothing.

    ``html(G, path)`` writes the interactive view (default :func:`graphs.save_html`).  Returns the paths written.
    """
    import graphs
    from graphs.thin import LARGE_EXPORT

    if getattr(args, "max_points", None) is not None:
        G = graphs.thin_graph(G, args.max_points)
    if args.json is not None or args.graphml is not None:
        size = graphs.json_size(G)
        if size > LARGE_EXPORT:
            print(f"tracer: warning: the graph export is about {size / 1e6:.0f} MB "
                  f"({sum(len(d.get('u', [])) for *_, d in G.edges(data=True))} polyline points); "
                  f"--max-points N thins every curve to N points, a coarser --tolerance makes fewer", file=sys.stderr)
    outputs = []
    if args.json is not None:
        outputs.append(Output("json", args.json, lambda path: graphs.write_json(G, path)))
    if args.graphml is not None:
        outputs.append(Output("graphml", args.graphml, lambda path: graphs.write_graphml(G, path)))
    if args.plot is not None:
        outputs.append(Output("plot", args.plot, lambda path: plot(G, path)))
    if getattr(args, "html", None) is not None:
        outputs.append(Output("html", args.html, lambda path: (html or graphs.save_html)(G, path)))
    return commit(outputs, quiet=args.quiet)
