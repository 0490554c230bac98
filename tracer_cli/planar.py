"""The command line's planar runs: a workspace map and a dextrous set."""

from __future__ import annotations

import argparse
import math
import sys
import time

from tracer.base.errors import InvalidInputError
from tracer.base.mechanism import Mechanism
from tracer.base.options import MapOptions
from tracer.core.standard_form import StandardForm
from tracer.maps.dextrous import map_dextrous
from tracer.maps.workspace import map_workspace
from tracer_cli.common import floats, write_outputs

__all__ = ["run_planar", "run_dextrous"]


def run_planar(args: argparse.Namespace, target: Mechanism | StandardForm, options: MapOptions) -> int:
    """A planar map (a mechanism, a fixed orientation or a section): graph, exports, summary."""
    import graphs

    rp = floats(args.radiating_point, "radiating point") if args.radiating_point else None
    t0 = time.perf_counter()
    wmap = map_workspace(target, radiating_point_at=rp, options=options)
    elapsed = time.perf_counter() - t0
    G = graphs.build_graph(wmap)
    written = write_outputs(args, G, lambda g, path: graphs.save_plot(g, path, labels=args.labels))
    if not args.quiet:
        if sys.stderr.isatty():
            sys.stderr.write("\n")
        print(graphs.summary(G, elapsed=elapsed))
        for path in written:
            print(f"wrote {path}")
    for note in wmap.notes:
        print(f"tracer: note: {note}", file=sys.stderr)
    status = wmap.status
    if status:  # a map that is not right says so, even with -q
        print(f"tracer: {status}", file=sys.stderr)
    return 0 if not status else 3


def run_dextrous(args: argparse.Namespace, mech: Mechanism, options: MapOptions) -> int:
    """``--dextrous MIN:MAX``: the dextrous set of the first intermediate, exact and eq. 2.30."""
    import graphs
    from graphs.dextrous_plot import plot_dextrous

    parts = args.dextrous.strip().split(":")
    if len(parts) != 2:
        raise InvalidInputError(f"dextrous range {args.dextrous.strip()!r} must be MIN:MAX, e.g. -10:10")
    lo, hi = (floats(p, "dextrous range bound")[0] for p in parts)
    name = mech.intermediate_names[0] if mech.n_intermediates else "w"
    if lo > hi:
        raise InvalidInputError(f"dextrous range {args.dextrous.strip()!r}: min {lo:g} is greater than max {hi:g}")
    scale = math.radians if name in mech.angle_names else float
    res = map_dextrous(mech, (scale(lo), scale(hi)), options=options)
    G = graphs.build_graph(res.to_workspace_map())
    fixed = [graphs.build_graph(res.fixed[k]) for k in ("min", "max") if k in res.fixed]
    written = write_outputs(args, G, lambda g, path: plot_dextrous(g, fixed, labels=args.labels).savefig(
        path, dpi=150, bbox_inches="tight"), html=lambda g, path: graphs.save_html(g, path, fixed=fixed))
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
    if res.status:  # a set that is not verified says so, even with -q
        print(f"tracer: {res.status}", file=sys.stderr)
        return 3
    return 0
