"""What every run of the command line shares: number lists, the mechanism, its intermediates, the writers.

The CLI is where tracer and graphs meet; these helpers may print.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Callable

import numpy as np

from tracer.base.errors import InvalidInputError
from tracer.base.limits import parse_limit_pairs
from tracer.base.mechanism import Mechanism
from tracer.base.options import MapOptions, TraceOptions
from tracer.mechanisms import REGISTRY, get_mechanism

__all__ = ["floats", "intermediates", "mechanism_from_args", "known_switches", "map_options", "write_outputs"]


def floats(text: str, what: str) -> list[float]:
    """Comma-separated finite numbers; the error names ``what`` and the text."""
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
    return [math.radians(v) if n in mech.angle_names else v for v, n in zip(vals, mech.intermediate_names)]


def map_options(args: argparse.Namespace, probes: int = 0, boundary_only: bool = False) -> MapOptions:
    """Map options from the command line; ``probes`` and ``boundary_only`` are the reading's defaults."""
    probe_rays = args.probes if args.probes is not None else probes
    if probe_rays < 0:
        raise InvalidInputError(f"--probes {probe_rays} must be 0 or more rays")
    return MapOptions(trace=TraceOptions(chord_tolerance=args.tolerance),
                      interior=not (args.no_interior or boundary_only), probe_rays=probe_rays)


def write_outputs(args: argparse.Namespace, G, plot: Callable[[object, Path], None]) -> list[str]:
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
