"""The thesis's label notation for points ``(1 1 0)`` and curves ``[1 - -]``.

One entry per mechanism input, in input order: ``1`` when the input is at its
maximum, ``0`` at its minimum, ``-`` when it is free, or a number when the
input is free but constant along a curve at a value that is not a bound
(docs/method.md, §6; thesis sections 2.5.3 and 2.6.3).  A point shows the
value of every input that is not active there (:func:`point_inputs`): the
serial arm's point c is ``(1 0.0 0.0)``.  A task's suffix, such as
``" phi = 0°"``, is appended verbatim.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from tracer import ActiveSet

__all__ = ["format_value", "label_entries", "point_inputs", "point_label", "curve_label", "constant_inputs"]


def format_value(value: float, digits: int = 4, zero_tol: float = 1e-9) -> str:
    """Print a constant input value the way labels show it.

    The value is rounded to ``digits`` significant digits, printed without an
    exponent, with trailing zeros stripped but at least one decimal kept.
    Positive numbers carry no ``+``; ``|value| < zero_tol`` prints ``0.0``.

    Parameters
    ----------
    value : float
    digits : int, optional
        Significant digits (4 by default).
    zero_tol : float, optional
        Magnitudes below this are printed as ``0.0`` (numerical noise).

    Returns
    -------
    str

    Examples
    --------
    >>> [format_value(x) for x in (0.0, -0.33347, 0.71372, 0.5, -1e-13, 12345.6)]
    ['0.0', '-0.3335', '0.7137', '0.5', '0.0', '12350.0']
    >>> format_value(-0.71372, digits=3)
    '-0.714'
    """
    x = float(value)
    if not math.isfinite(x):
        return str(x)
    if abs(x) < zero_tol:
        return "0.0"
    decimals = digits - 1 - math.floor(math.log10(abs(x)))
    rounded = round(x, decimals)
    text = f"{rounded:.{max(decimals, 0)}f}"
    if "." in text:
        text = text.rstrip("0")
        if text.endswith("."):
            text += "0"
    else:
        text += ".0"
    return "0.0" if text == "-0.0" else text


def label_entries(
    active: ActiveSet,
    label_indices: Sequence[int],
    n_inputs: int,
    constants: Mapping[int, float] | None = None,
) -> list[str]:
    """The label entries, one per input: ``"1"``, ``"0"``, ``"-"`` or a number.

    Parameters
    ----------
    active : ActiveSet
        Active bounded functions (indices into ``g``) and their sides.
    label_indices : sequence of int
        ``label_indices[i]`` is the position in ``g`` of input ``i``.
    n_inputs : int
        Number of inputs; must equal ``len(label_indices)``.
    constants : mapping of int to float, optional
        Input index -> value for free inputs held constant at a non-bound value.

    Returns
    -------
    list of str

    Raises
    ------
    ValueError
        If ``len(label_indices) != n_inputs``.

    Examples
    --------
    >>> label_entries(ActiveSet.of({0: 1, 2: 0}), (0, 1, 2), 3, {1: -0.33347})
    ['1', '-0.3335', '0']
    """
    if len(label_indices) != n_inputs:
        raise ValueError(f"label_indices has {len(label_indices)} entries for {n_inputs} inputs")
    sides = active.as_dict()
    constants = constants or {}
    entries = []
    for i, gi in enumerate(label_indices):
        side = sides.get(int(gi))
        if side is not None:
            entries.append("1" if side else "0")
        elif i in constants:
            entries.append(format_value(constants[i]))
        else:
            entries.append("-")
    return entries


def point_inputs(
    active: ActiveSet,
    label_indices: Sequence[int],
    v: np.ndarray | Sequence[float],
    lo: np.ndarray | Sequence[float],
    hi: np.ndarray | Sequence[float],
    rel_tol: float = 1e-9,
) -> tuple[ActiveSet, dict[int, float]]:
    """What a point's label shows: the sides of its bound inputs and the values of the others.

    An active input keeps its side.  An input that is not active is printed
    as ``0``/``1`` when its value lies within ``rel_tol * (hi - lo)`` of a
    bound, else as its value (thesis: point c of the serial arm is
    ``(1 0.0 0.0)``).  Inputs without a finite value stay ``-``.

    Parameters
    ----------
    active : ActiveSet
        The point's active set (indices into ``g``).
    label_indices : sequence of int
        ``label_indices[i]`` is the position in ``g`` of input ``i``.
    v : array_like, shape (n_inputs,)
        The inputs at the point, in input order.
    lo, hi : array_like, shape (n_inputs,)
        The input limits, in input order.
    rel_tol : float, optional
        Tolerance relative to the input's range (absolute when the range is
        zero or not finite).

    Returns
    -------
    sides : ActiveSet
        ``active`` plus the inputs found at a bound.
    constants : dict of int to float
        Input index -> value for the other free inputs; pass both to
        :func:`point_label`.

    Examples
    --------
    >>> import math
    >>> lim = math.pi / 3
    >>> sides, consts = point_inputs(ActiveSet.of({0: 1}), (0, 1, 2), [lim, -0.0, 0.5], [-lim] * 3, [lim] * 3)
    >>> point_label(sides, (0, 1, 2), 3, consts)
    '(1 0.0 0.5)'
    >>> point_inputs(ActiveSet.of({0: 1}), (0, 1), [2.0, 1.0 + 1e-12], [1, 1], [2, 2])  # l2 at its minimum
    (ActiveSet(indices=(0, 1), sides=(1, 0)), {})
    """
    values = np.asarray(v, dtype=float).ravel()
    lo = np.asarray(lo, dtype=float).ravel()
    hi = np.asarray(hi, dtype=float).ravel()
    sides = active.as_dict()
    constants: dict[int, float] = {}
    for i, gi in enumerate(label_indices):
        if int(gi) in sides or i >= min(len(values), len(lo), len(hi)) or not math.isfinite(values[i]):
            continue
        span = float(hi[i] - lo[i])
        tol = rel_tol * span if math.isfinite(span) and span > 0 else rel_tol
        if abs(values[i] - hi[i]) <= tol:
            sides[int(gi)] = 1
        elif abs(values[i] - lo[i]) <= tol:
            sides[int(gi)] = 0
        else:
            constants[i] = float(values[i])
    return ActiveSet.of(sides), constants


def point_label(
    active: ActiveSet,
    label_indices: Sequence[int],
    n_inputs: int,
    constants: Mapping[int, float] | None = None,
    suffix: str = "",
) -> str:
    """Label of a point, e.g. ``"(1 1 0)"`` or ``"(1 0 -) phi = 0°"``.

    Parameters are those of :func:`label_entries`; ``suffix`` is appended verbatim.

    Examples
    --------
    >>> point_label(ActiveSet.of({0: 1, 1: 1, 2: 0}), (0, 1, 2), 3)
    '(1 1 0)'
    >>> point_label(ActiveSet.of({0: 1, 1: 0}), (0, 1, 2), 3, suffix=" phi = 0°")
    '(1 0 -) phi = 0°'
    """
    return "(" + " ".join(label_entries(active, label_indices, n_inputs, constants)) + ")" + suffix


def curve_label(
    active: ActiveSet,
    label_indices: Sequence[int],
    n_inputs: int,
    constants: Mapping[int, float] | None = None,
    suffix: str = "",
) -> str:
    """Label of a curve, e.g. ``"[1 1 -]"``, ``"[- 0.0 0.0]"`` or ``"[1 - -] phi = 0°"``.

    Parameters are those of :func:`label_entries`; ``suffix`` is appended verbatim.

    Examples
    --------
    >>> curve_label(ActiveSet.of({0: 1, 1: 1}), (0, 1, 2), 3)
    '[1 1 -]'
    >>> curve_label(ActiveSet.of({0: 1}), (0, 1, 2), 3, suffix=" phi = 0°")
    '[1 - -] phi = 0°'
    >>> curve_label(ActiveSet(), (0, 1, 2), 3, {1: 0.0, 2: 0.0})
    '[- 0.0 0.0]'
    """
    return "[" + " ".join(label_entries(active, label_indices, n_inputs, constants)) + "]" + suffix


def constant_inputs(
    v_polyline: np.ndarray,
    free_inputs: Sequence[int],
    lo: np.ndarray | Sequence[float],
    hi: np.ndarray | Sequence[float],
    tol: float = 1e-7,
) -> dict[int, float]:
    """Free inputs that stay constant along a curve, at a value that is not a bound.

    Parameters
    ----------
    v_polyline : ndarray, shape (n, nv)
        The inputs along the curve, one row per traced point.
    free_inputs : sequence of int
        Input indices (columns of ``v_polyline``) not in the curve's active set.
    lo, hi : array_like, shape (nv,)
        The input limits, in input order.
    tol : float, optional
        Absolute tolerance: an input is constant when ``max - min <= tol`` and
        off a bound when its mean is farther than ``tol`` from both limits.

    Returns
    -------
    dict of int to float
        Input index -> mean value along the curve.  Empty for fewer than two points.

    Examples
    --------
    >>> import numpy as np
    >>> v = np.array([[0.0, -0.33347, 1.0], [0.5, -0.33347, 1.0], [1.0, -0.33347, 1.0]])
    >>> constant_inputs(v, [0, 1, 2], lo=[0, -1, 0], hi=[1, 1, 1])
    {1: -0.33347}
    """
    v = np.asarray(v_polyline, dtype=float)
    if v.ndim != 2 or v.shape[0] < 2:
        return {}
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    out: dict[int, float] = {}
    for i in free_inputs:
        col = v[:, int(i)]
        if not np.all(np.isfinite(col)) or float(col.max() - col.min()) > tol:
            continue
        value = float(np.mean(col))
        if abs(value - lo[i]) > tol and abs(value - hi[i]) > tol:
            out[int(i)] = value
    return out
