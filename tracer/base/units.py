"""How values of intermediates are shown: angles in degrees with a ``°``, other values plain.

The API works in radians; labels, messages and the command line show degrees.
"""

from __future__ import annotations

import math
from typing import Sequence

__all__ = ["format_intermediate", "format_intermediates"]


def format_intermediate(value: float, angle: bool, spec: str = "g") -> str:
    """One value: ``"10°"`` for an angle given in radians, ``"0.5"`` otherwise (``spec`` formats the number).

    A value that prints as zero has no sign:

    >>> format_intermediate(math.radians(-10.0), True), format_intermediate(0.5, False), format_intermediate(1.0, True, ".3g")
    ('-10°', '0.5', '57.3°')
    >>> format_intermediate(-1e-13, True, ".4f")
    '0.0000°'
    """
    number = math.degrees(value) if angle else value
    text = f"{number:{spec}}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return text + ("°" if angle else "")


def format_intermediates(values: Sequence[float], names: Sequence[str], angle_names: Sequence[str],
                         spec: str = "g") -> list[str]:
    """Each value formatted by :func:`format_intermediate`, angles being the ``names`` in ``angle_names``.

    >>> format_intermediates([0.0, math.pi / 6], ["x", "phi"], ["phi"])
    ['0', '30°']
    """
    return [format_intermediate(v, n in angle_names, spec) for v, n in zip(values, names)]
