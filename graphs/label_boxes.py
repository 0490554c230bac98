"""Measuring a drawn figure's labels: their display boxes and which of them overlap."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from matplotlib.text import Text
from matplotlib.transforms import Bbox

__all__ = ["label_boxes", "overlapping_pairs"]


def label_boxes(texts: Iterable[Text], renderer: Any = None, with_patch: bool = True) -> list[Bbox]:
    """Display boxes of drawn texts (the text and, with ``with_patch``, its bbox patch; leader lines are left out).

    Examples
    --------
    >>> from graphs._figure import new_axes
    >>> fig, ax = new_axes(None)
    >>> t = ax.text(0.5, 0.5, "A")
    >>> [bool(b.width > 0) for b in label_boxes([t])]
    [True]
    """
    texts = list(texts)
    if not texts:
        return []
    fig = texts[0].get_figure()
    if renderer is None:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
    out = []
    for t in texts:
        box = Text.get_window_extent(t, renderer)  # the text, not an annotation's leader line
        patch = t.get_bbox_patch()
        if with_patch and patch is not None:
            box = Bbox.union([box, patch.get_window_extent(renderer)])
        out.append(box)
    return out


def overlapping_pairs(boxes: Sequence[Bbox], tol: float = 0.0) -> list[tuple[int, int]]:
    """Index pairs of boxes whose interiors overlap by more than ``tol`` pixels each way.

    Examples
    --------
    >>> from matplotlib.transforms import Bbox
    >>> overlapping_pairs([Bbox([[0, 0], [2, 2]]), Bbox([[1, 1], [3, 3]]), Bbox([[2, 0], [4, 1]])])
    [(0, 1)]
    """
    out = []
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            a, b = boxes[i], boxes[j]
            dx = min(a.x1, b.x1) - max(a.x0, b.x0)
            dy = min(a.y1, b.y1) - max(a.y0, b.y0)
            if dx > tol and dy > tol:
                out.append((i, j))
    return out
