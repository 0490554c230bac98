"""Benchmark: where the 6-3 platform's probed planes spend their time (probes, push-outs, tracing, checks).

CPU seconds on one core (``time.process_time``, the least of ``--repeat`` runs
after a warm-up) of the free-reading plane at theta = 0 (36 probe rays, the
boundary only) and, without ``--quick``, the thesis-reading fan of 24 planes,
split by phase: the probes' ray problems (Problem (i), ``probe_boundary``),
the push-outs of the walk's vertices (``push_out``), the curve tracer
(``CurveTracer.trace``), the departures at corners and transitions, the
self-check, and the rest.  A phase is counted once where it nests in another.

Usage::

    PYTHONPATH=. python benchmarks/bench_probes.py [--quick] [--repeat N]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from typing import Any, Callable, Sequence  # noqa: E402

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import tracer  # noqa: E402
import tracer.maps.workspace as _workspace  # noqa: E402
from tracer.base.options import MapOptions  # noqa: E402
from tracer.core import trace as _trace  # noqa: E402
from tracer.mechanisms import Stewart63  # noqa: E402
from tracer.tasks.dedup import Deduplicated  # noqa: E402
from tracer.tasks.slices import vertical_plane  # noqa: E402
from tracer.tasks.task import Accessible  # noqa: E402
from tracer.topology import explore as _explore  # noqa: E402

PHASES = (
    (_workspace, "probe_boundary", "probes"),
    (_workspace, "push_out", "push-outs"),
    (_trace.CurveTracer, "trace", "tracing"),
    (_explore.Explorer, "departures", "departures"),
    (_workspace, "self_check", "self-check"),
)


def _instrument(acc: dict[str, float]) -> Callable[[], None]:
    """Wrap the phases' functions to add their outermost CPU time to ``acc``; returns the undo."""
    stack: list[str] = []
    saved = []
    for owner, name, key in PHASES:
        original = getattr(owner, name)
        saved.append((owner, name, original))

        def timed(*args: Any, _f: Callable = original, _key: str = key, **kwargs: Any) -> Any:
            t0 = time.process_time()
            stack.append(_key)
            try:
                return _f(*args, **kwargs)
            finally:
                stack.pop()
                if _key not in stack:
                    acc[_key] = acc.get(_key, 0.0) + time.process_time() - t0

        setattr(owner, name, timed)

    def undo() -> None:
        for owner, name, original in saved:
            setattr(owner, name, original)

    return undo


def split(fn: Callable[[], Any], repeat: int) -> tuple[float, dict[str, float], Any]:
    """The least total CPU time of ``repeat`` runs after a warm-up, that run's phases, and the last result."""
    result = fn()
    best: tuple[float, dict[str, float]] = (math.inf, {})
    for _ in range(repeat):
        acc: dict[str, float] = {}
        undo = _instrument(acc)
        try:
            t0 = time.process_time()
            result = fn()
            total = time.process_time() - t0
        finally:
            undo()
        if total < best[0]:
            best = (total, acc)
    return best[0], best[1], result


def _line(case: str, total: float, acc: dict[str, float], note: str) -> str:
    parts = [f"{key} {acc.get(key, 0.0):.3f} ({100 * acc.get(key, 0.0) / total:.0f}%)" for _, _, key in PHASES]
    rest = total - sum(acc.values())
    return f"{case:28s} {total:7.3f} s | " + " | ".join(parts) + f" | rest {rest:.3f} ({100 * rest / total:.0f}%)  {note}"


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="leave out the 24-plane fan")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    free = Deduplicated(vertical_plane(Accessible(Stewart63()), 0.0))
    total, acc, wmap = split(lambda: tracer.map_workspace(free, options=MapOptions(interior=False, probe_rays=36)),
                             args.repeat)
    print(_line("free-reading plane theta=0", total, acc, f"area {wmap.area():.12f}"))
    if not args.quick:
        from tracer.maps.fan import map_reading_fan

        total, acc, res = split(lambda: map_reading_fan(Stewart63(), "thesis", n_planes=24), max(1, args.repeat // 2))
        areas = ", ".join(f"{a:.10f}" for a in res.areas[:7])
        print(_line("thesis-reading fan (24)", total, acc, f"areas {areas}, ...; failed planes {len(res.failed)}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
