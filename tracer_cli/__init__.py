"""The command line: ``tracer map ...``, on top of :mod:`tracer` and :mod:`graphs`.

:func:`main` is the console script.  It catches Ctrl-C and SIGTERM from the
first instant, before the numerical packages are imported, so that an
interrupt at any time ends in one line and exit code 130 (143), never a
traceback.
"""

from __future__ import annotations

import signal
import sys
import threading
from typing import Sequence

__all__ = ["main"]


class Terminated(BaseException):
    """SIGTERM arrived (a BaseException, as KeyboardInterrupt, so that no ``except Exception`` swallows it)."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise Terminated()


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``tracer`` with ``argv`` (default: the command line); returns the exit code."""
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        from tracer_cli.main import main as run

        return run(argv)
    except KeyboardInterrupt:
        print("tracer: interrupted; nothing was written", file=sys.stderr)
        return 130
    except Terminated:
        print("tracer: terminated; nothing was written", file=sys.stderr)
        return 143
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
