"""Run a study: every design mapped, here or on a Dask cluster, each row written as it completes.

The engine submits one task per design, :func:`tracer.studies.design.run_design`
with the design's small spec, and writes the rows in the order they complete.
A worker that dies takes only its running designs with it, and the scheduler
runs them again elsewhere; a design that fails to map is a row with its
status.  Rows already in the CSV are skipped with ``resume=True``.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

from tracer.base.errors import InvalidInputError
from tracer.studies.design import columns_of, run_design
from tracer.studies.rows import RowWriter, read_rows
from tracer.studies.study import Study, load_study

__all__ = ["SweepProgress", "sweep"]

logger = logging.getLogger(__name__)


@dataclass
class SweepProgress:
    """Where a sweep is: designs done (this run and resumed), failed, running; the time left."""

    total: int
    done: int = 0
    failed: int = 0
    running: int = 0
    skipped: int = 0
    elapsed: float = 0.0

    @property
    def eta(self) -> float:
        """Seconds left at this run's rate so far (NaN before the first design completes)."""
        ran = self.done - self.skipped
        left = self.total - self.done
        if left <= 0:
            return 0.0
        return self.elapsed / ran * left if ran > 0 else math.nan

    def line(self) -> str:
        """``12/40 done, 1 failed, 2 running, ETA 0:31``."""
        eta = self.eta
        text = "--:--" if not math.isfinite(eta) else f"{int(eta) // 60}:{int(eta) % 60:02d}"
        return f"{self.done}/{self.total} done, {self.failed} failed, {self.running} running, ETA {text}"


def _failed(row: Mapping[str, Any]) -> bool:
    return row.get("status", "ok") != "ok"


def sweep(
    study: Study | Mapping[str, Any] | str | Path,
    client: Any = None,
    *,
    output: str | Path | None = None,
    resume: bool = False,
    overwrite: bool = False,
    graphs: str | Path | None = None,
    graph_writer: Callable[[Any, str], None] | str | None = None,
    progress: Callable[[SweepProgress], None] | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Map every design of a study; the rows, in design order.

    Parameters
    ----------
    study : Study, dict, str or Path
        A study file, its parsed data (relative paths from the current folder)
        or a :class:`~tracer.studies.study.Study`.
    client : distributed.Client, optional
        Where the designs run; anything with ``submit`` (a
        ``concurrent.futures`` pool) will do.  None runs them here, one by one.
    output : str or Path, optional
        The CSV (default: the study's ``output``; a study file's is
        ``NAME.csv`` beside it; none for a dict without ``output``).
    resume : bool
        Keep the rows already in the CSV and map only the designs missing there.
    overwrite : bool
        Start the CSV again when it exists (without ``resume`` an existing
        CSV is an error, so that no results are lost).
    graphs : str or Path, optional
        Folder for each design's graph (default: the study's ``graphs``); needs ``graph_writer``.
    graph_writer : callable or str, optional
        ``writer(result, path)``, run where the design runs, e.g.
        ``"tracer_cli.sweep:write_graph"`` (the networkx graph as JSON).
    progress : callable, optional
        Called with a :class:`SweepProgress` after each design.
    on_row : callable, optional
        Called with each new row once it is written.

    Returns
    -------
    list of dict
        One row per design: ``design``, ``key``, the parameters, ``status``
        and the measures' columns.

    Raises
    ------
    InvalidInputError
        For a bad study (naming the key), an existing CSV without ``resume``
        or ``overwrite``, or a CSV whose columns are not the study's.

    Examples
    --------
    >>> rows = sweep({"geometry": {"mechanism": "planar-stewart"}, "parameters": {"limits.2.1": [1.7, 1.8]},
    ...               "task": {"kind": "fixed", "orientation": [0]}, "measures": ["area", "status"]})
    >>> [(r["limits.2.1"], r["status"], round(r["area"], 4)) for r in rows]
    [(1.7, 'ok', 0.3617), (1.8, 'ok', 0.3635)]
    """
    if isinstance(study, (str, Path)):
        study = load_study(study)
    elif not isinstance(study, Study):
        study = Study.from_dict(study)
    path = Path(output) if output is not None else study.output
    graph_dir = Path(graphs) if graphs is not None else study.graphs
    if graph_dir is not None and graph_writer is None:
        raise InvalidInputError(f"graphs = {str(graph_dir)!r} needs a graph_writer (e.g. 'tracer_cli.sweep:write_graph')")
    columns = study.columns
    designs = study.designs()
    done_rows: dict[str, dict[str, Any]] = {}
    if path is not None and path.exists() and path.stat().st_size > 0:
        if resume:
            for row in read_rows(path, columns):
                done_rows.setdefault(str(row["key"]), row)
        elif not overwrite:
            raise InvalidInputError(f"{str(path)!r} exists: pass resume to continue it (--resume) "
                                    "or overwrite to start again (--overwrite)")
        else:
            path.unlink()
    if graph_dir is not None:
        graph_dir.mkdir(parents=True, exist_ok=True)
    todo = []
    for spec in designs:
        if spec["key"] in done_rows:
            continue
        if graph_dir is not None:
            spec["graph"] = str(graph_dir / f"design-{spec['design']:05d}-{spec['key']}.json")
        todo.append(spec)
    state = SweepProgress(total=len(designs), done=len(designs) - len(todo), skipped=len(designs) - len(todo))
    state.failed = sum(1 for r in done_rows.values() if _failed(r))
    logger.info("sweep of %d designs: %d to map, %d already written", len(designs), len(todo), state.skipped)
    writer = RowWriter(path, columns) if path is not None else None
    new_rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()

    def record(row: dict[str, Any], running: int) -> None:
        if row["key"] in done_rows:  # never twice
            return
        done_rows[row["key"]] = row
        if writer is not None:
            writer.write(row)
        new_rows.append(row)
        state.done += 1
        state.failed += int(_failed(row))
        state.running = running
        state.elapsed = time.perf_counter() - t0
        if on_row is not None:
            on_row(row)
        if progress is not None:
            progress(state)

    try:
        if progress is not None:
            progress(state)
        if client is None:
            for k, spec in enumerate(todo):
                record(run_design(spec, graph_writer), 1 if k + 1 < len(todo) else 0)
        else:
            _run_on(client, todo, graph_writer, record)
    finally:
        if writer is not None:
            writer.close()
    keep = set(columns_of(study.measures)) | {"design", "key", *study.parameters}
    rows = [{k: v for k, v in r.items() if k in keep} for r in done_rows.values()]
    return sorted(rows, key=lambda r: int(r["design"]))


def _run_on(client: Any, todo: list[dict[str, Any]], graph_writer: Any,
            record: Callable[[dict[str, Any], int], None]) -> None:
    """Submit every design to ``client`` and record the rows as they complete."""
    dask = type(client).__module__.startswith("distributed")
    if dask:
        from distributed import as_completed

        futures = {client.submit(run_design, spec, graph_writer, pure=False,
                                 key=f"tracer-design-{spec['design']}-{spec['key']}-{time.time_ns()}"): spec
                   for spec in todo}
        slots = lambda: max(1, sum(client.nthreads().values()))  # noqa: E731
    else:
        from concurrent.futures import as_completed

        futures = {client.submit(run_design, spec, graph_writer): spec for spec in todo}
        slots = lambda: getattr(client, "_max_workers", 1)  # noqa: E731
    pending = len(futures)
    try:
        for fut in as_completed(list(futures)):
            spec = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:  # the task itself was lost, e.g. KilledWorker after repeated deaths
                row = _lost_row(spec, exc)
            pending -= 1
            record(row, min(pending, slots()) if dask else min(pending, slots()))
    finally:
        if dask and pending:
            client.cancel([f for f in futures if not f.done()])
        elif not dask:
            for f in futures:
                f.cancel()


def _lost_row(spec: Mapping[str, Any], exc: BaseException) -> dict[str, Any]:
    row: dict[str, Any] = {"design": int(spec["design"]), "key": spec["key"], **dict(spec.get("params", {}))}
    for col in columns_of(list(spec.get("measures", []))):
        row[col] = math.nan
    row["status"] = f"failed: {type(exc).__name__}: {exc}"
    if "verified" in row:
        row["verified"] = False
    return row
