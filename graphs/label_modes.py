"""Which labels a 2-D figure draws: ``labels="all" | "points" | "boundary" | "none"``."""

from __future__ import annotations

from typing import Any, Literal

__all__ = ["LabelMode", "LABEL_MODES", "check_label_mode"]

#: Which labels a 2-D figure draws.
LabelMode = Literal["all", "points", "boundary", "none"]
LABEL_MODES: tuple[str, ...] = ("all", "points", "boundary", "none")


def check_label_mode(labels: Any) -> str:
    """Validate a ``labels=`` argument (``True``/``False`` mean ``"all"``/``"none"``).

    Examples
    --------
    >>> check_label_mode("points"), check_label_mode(False)
    ('points', 'none')
    """
    if labels is True:
        return "all"
    if labels is False or labels is None:
        return "none"
    if labels not in LABEL_MODES:
        raise ValueError(f"labels={labels!r}: choose one of {', '.join(LABEL_MODES)}")
    return str(labels)
