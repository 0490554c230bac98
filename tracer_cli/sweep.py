"""``tracer sweep STUDY.toml``: a design study on Dask, one CSV row per design.

By default the command starts a local cluster of one worker process per
core (``--workers N`` for another size); ``--scheduler tcp://HOST:PORT``
uses a running cluster instead.  Rows are appended as they complete;
``--resume`` maps only the designs not yet in the CSV.  Exit codes: 0 all
designs mapped, 3 some designs failed (their rows say why), 2 a bad study,
130 interrupted (run again with ``--resume``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from tracer.base.errors import TracerError

__all__ = ["add_parser", "run", "write_graph"]


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Register ``sweep`` on the ``tracer`` subparsers."""
    from tracer_cli.cluster import add_cluster_options

    sp = sub.add_parser(
        "sweep", help="map every design of a study file (TOML) on a Dask cluster; one CSV row per design",
        description="Map every design of a study: a base geometry, the parameters varied by key path, a task and "
                    "the measures to record. Rows are appended to the CSV as designs complete.",
        epilog="Example: tracer sweep examples/sweep_planar.toml --workers 2. On a cluster: 'dask scheduler', "
               "'dask worker tcp://HOST:8786' on each machine, then tracer sweep STUDY.toml --scheduler tcp://HOST:8786",
    )
    sp.add_argument("study", type=Path, help="the study file (TOML)")
    add_cluster_options(sp, default_local=True)
    sp.add_argument("--serial", action="store_true", help="map the designs here, one by one, without Dask")
    sp.add_argument("-o", "--output", type=Path, help="the CSV (default: the study's output, else STUDY.csv beside it)")
    sp.add_argument("--graphs", type=Path, help="keep each design's graph as JSON in this folder (default: the study's graphs)")
    sp.add_argument("--resume", action="store_true", help="keep the rows already in the CSV; map only the missing designs")
    sp.add_argument("--overwrite", action="store_true", help="start the CSV again if it exists")
    sp.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    sp.add_argument("-v", "--verbose", action="store_true", help="log every step")
    return sp


def write_graph(result: Any, path: str) -> None:
    """Write a design's map as JSON: the networkx graph of a planar or 3-D map, the summary of a fan.

    Runs where the design runs (a worker), so it ships nothing back.
    """
    import graphs

    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    if hasattr(result, "summary") and hasattr(result, "thetas"):  # a fan
        target.write_text(json.dumps(result.summary(), indent=1))
        return
    if hasattr(result, "surfaces"):  # a 3-D map
        from graphs.spatial import build_spatial_graph

        graphs.write_json(build_spatial_graph(result), target)
        return
    graphs.write_json(graphs.build_graph(result), target)


class _Line:
    """The progress line on stderr: rewritten in place on a terminal, silent otherwise."""

    def __init__(self, enabled: bool) -> None:
        self.tty = enabled and sys.stderr.isatty()
        self.last = 0.0
        self.shown = False

    def __call__(self, state: Any) -> None:
        now = time.monotonic()
        if not self.tty or (now - self.last < 0.2 and state.done < state.total):
            return
        self.last = now
        sys.stderr.write("\r  " + state.line().ljust(78))
        sys.stderr.flush()
        self.shown = True

    def end(self) -> None:
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()
            self.shown = False


def run(args: argparse.Namespace) -> int:
    """Run ``tracer sweep``; the exit code."""
    import tracer
    from tracer.studies.sweep import SweepProgress

    study = tracer.load_study(args.study)
    output = args.output or study.output
    line = _Line(not args.quiet)
    counts: dict[str, Any] = {}

    def progress(state: SweepProgress) -> None:
        counts["state"] = state
        line(state)

    kwargs = dict(output=output, resume=args.resume, overwrite=args.overwrite, graphs=args.graphs,
                  graph_writer="tracer_cli.sweep:write_graph", progress=progress)
    t0 = time.perf_counter()
    try:
        if args.serial:
            if args.workers is not None or args.scheduler is not None:
                raise tracer.InvalidInputError("--serial maps here; give no --workers or --scheduler with it")
            rows = tracer.sweep(study, None, **kwargs)
            where = "here"
        else:
            from tracer_cli.cluster import open_client

            with open_client(args.workers, args.scheduler, quiet=not args.verbose) as client:
                n = len(client.nthreads())
                where = f"{n} worker{'s' if n != 1 else ''}" + (f" at {args.scheduler}" if args.scheduler else "")
                rows = tracer.sweep(study, client, **kwargs)
    except KeyboardInterrupt:
        line.end()
        state = counts.get("state")
        done = f"{state.done} of {state.total} designs" if state else "the finished designs"
        print(f"tracer: interrupted: {done} are in {output}; run again with --resume to finish", file=sys.stderr)
        return 130
    except TracerError:
        line.end()
        raise
    line.end()
    failed = [r for r in rows if r.get("status") != "ok"]
    if not args.quiet:
        state = counts.get("state")
        skipped = f", {state.skipped} already written" if state and state.skipped else ""
        print(f"{len(rows)} designs ({len(failed)} failed{skipped}) on {where} in {time.perf_counter() - t0:.1f} s")
        for r in failed[:5]:
            print(f"  design {r['design']}: {r['status']}")
        print(f"wrote {output}")
    return 3 if failed else 0
