"""The command line's Dask client: a ``LocalCluster`` it starts itself, or a running cluster by its address."""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
from typing import Any, Iterator

from tracer.base.errors import InvalidInputError

__all__ = ["add_cluster_options", "cores", "open_client"]


def cores() -> int:
    """Cores this process may use (one worker process per core by default)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def add_cluster_options(parser: argparse.ArgumentParser, default_local: bool) -> None:
    """``--workers N`` and ``--scheduler tcp://HOST:PORT``."""
    parser.add_argument(
        "--workers", type=int, metavar="N", default=None,
        help="start a local Dask cluster of N worker processes" + (f" (default: one per core, {cores()} here)"
                                                                   if default_local else
                                                                   " for the --fan planes or the 3-D volume's slices "
                                                                   "(default: map them here, one by one)")
    )
    parser.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", default=None,
        help="use the running Dask cluster with this scheduler (started by 'dask scheduler' and 'dask worker ADDRESS')",
    )


def _quiet_worker_logs() -> None:  # pragma: no cover - runs on the workers
    logging.getLogger("tracer").setLevel(logging.ERROR)


@contextlib.contextmanager
def open_client(workers: int | None, scheduler: str | None, *, quiet: bool = True) -> Iterator[Any]:
    """A ``distributed.Client``: on ``scheduler`` if given, else on a local cluster of ``workers`` processes.

    The local cluster (one thread per worker, no dashboard) is closed on exit; a
    remote cluster is left running.
    """
    if workers is not None and workers < 1:
        raise InvalidInputError(f"--workers {workers}: give at least one worker")
    if workers is not None and scheduler is not None:
        raise InvalidInputError("give --workers (a local cluster) or --scheduler (a running one), not both")
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - a dependency
        raise InvalidInputError("Dask's distributed scheduler is not installed: pip install distributed") from None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise InvalidInputError(f"--scheduler {scheduler!r}: cannot reach it ({exc}); start one with "
                                    "'dask scheduler' and workers with 'dask worker ADDRESS'") from None
        try:
            if quiet:
                client.run(_quiet_worker_logs)
            yield client
        finally:
            client.close()
        return
    if quiet:  # e.g. "Worker process still alive after 4.0 seconds, killing" when the cluster closes
        logging.getLogger("distributed").setLevel(logging.ERROR)
    import dask

    # no statistical profiler on the workers: its 10 ms stack samples cost CPU the maps could use
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        cluster = LocalCluster(n_workers=workers or cores(), threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
    try:
        with Client(cluster) as client:
            if quiet:
                client.run(_quiet_worker_logs)
            yield client
    finally:
        cluster.close()
