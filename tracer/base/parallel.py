"""Run independent pieces of one map on an executor: a Dask ``Client``, a ``concurrent.futures`` pool, or none.

Anything with ``submit(fn, *args) -> future`` and ``future.result()`` will do,
so the maps need no import of Dask.  Without an executor the calls run here,
one after the other; with one the results come back in the order given, so a
map built from them is the same as the serial one.

Each call runs with its BLAS on one thread (:func:`single_threaded`), here as
on a worker: a threaded BLAS sums in another order and moves the last bits of
a result, and Dask's workers run single-threaded BLAS.  The pieces are small
matrices, for which one thread is as fast.
"""

from __future__ import annotations

import contextlib
from typing import Any, Callable, ContextManager, Iterable, Protocol, Sequence

__all__ = ["Executor", "run_all", "single_threaded", "call_single_threaded"]


def single_threaded() -> ContextManager[Any]:
    """Limit the BLAS libraries to one thread inside the block (needs ``threadpoolctl``; else no effect).

    >>> with single_threaded():
    ...     pass
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a dependency
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def call_single_threaded(fn: Callable[..., Any], *args: Any) -> Any:
    """``fn(*args)`` with single-threaded BLAS (:func:`single_threaded`): the same bits here and on any worker.

    >>> call_single_threaded(pow, 2, 10)
    1024
    """
    with single_threaded():
        return fn(*args)


class Executor(Protocol):
    """What :func:`run_all` needs: ``submit`` returning a future with ``result()``."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Any: ...  # pragma: no cover


def run_all(fn: Callable[..., Any], calls: Sequence[tuple[Any, ...]], executor: Executor | None = None,
            on_result: Callable[[int, Any], None] | None = None) -> list[Any]:
    """``[fn(*args) for args in calls]``, on ``executor`` when one is given; results in the order of ``calls``.

    Parameters
    ----------
    fn : callable
        A module-level (picklable) function; its arguments should be small.
    calls : sequence of tuple
        The positional arguments of each call.
    executor : Executor, optional
        ``distributed.Client``, ``concurrent.futures.ProcessPoolExecutor``, ...
        All calls are submitted at once.
    on_result : callable, optional
        ``on_result(i, result)`` for each call, in order (for progress lines).

    Examples
    --------
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> run_all(pow, [(2, 3), (3, 2)])
    [8, 9]
    >>> with ThreadPoolExecutor(2) as pool:
    ...     run_all(pow, [(2, 3), (3, 2)], pool)
    [8, 9]
    """
    results: list[Any] = []
    if executor is None:
        for i, args in enumerate(calls):
            results.append(call_single_threaded(fn, *args))
            if on_result is not None:
                on_result(i, results[-1])
        return results
    futures = [_submit(executor, fn, args) for args in calls]
    for i, fut in enumerate(futures):
        results.append(fut.result())
        if on_result is not None:
            on_result(i, results[-1])
    return results


def _submit(executor: Executor, fn: Callable[..., Any], args: Iterable[Any]) -> Any:
    # a Dask client dedups calls by a hash of their arguments (pure=True); the pieces of a map are
    # distinct anyway, and hashing a section object is not always cheap, so ask for fresh keys
    if type(executor).__module__.startswith("distributed"):
        return executor.submit(call_single_threaded, fn, *args, pure=False)
    return executor.submit(call_single_threaded, fn, *args)
