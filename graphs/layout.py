"""Label layout for 2-D figures: no label overlaps another label, a marker or a curve it does not belong to.

The layout works in display space after the figure's layout is fixed.  Every
curve is rasterised (at the canvas resolution, widened by its line width and
a margin) into an occupancy grid, one layer per curve, so a candidate label
box is tested by summing the grid over the box less the layers of the curves
the label belongs to.  Each label has a list of candidate positions, cheapest
first: the first one is the classic placement (a point label just outside its
point, away from the centre; a boundary curve's label along the outward
normal), then positions further away and round the anchor, and along the
curve for a curve label.  The first candidate that is free (inside the axes,
off every other label, leader line, marker and foreign curve) is taken; a
label moved away from its anchor gets a thin leader line.  A label with no
free candidate is replaced by a small number next to its anchor (placed the
same way) and listed in a numbered legend under the axes.

:mod:`graphs.label_modes` says which labels are drawn; :mod:`graphs.label_boxes`
measures a drawn figure (the tests count overlapping label boxes with it).

Examples
--------
>>> import numpy as np
>>> from graphs._figure import new_axes
>>> fig, ax = new_axes(None)
>>> _ = ax.plot([0, 1], [0, 1], gid="curve-0")
>>> layout = LabelLayout(ax, [(0, np.array([[0.0, 0.0], [1.0, 1.0]]), 1.0)], [])
>>> first = layout.add(LabelRequest("A", (0.0, 0.0), direction=(-1.0, -1.0)))
>>> second = layout.add(LabelRequest("B", (0.0, 0.0), direction=(-1.0, -1.0)))
>>> placed = layout.finish()
>>> [t.get_text() for t in placed], overlapping_pairs(label_boxes(placed))
(['A', 'B'], [])
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.text import Annotation, Text

from graphs.label_boxes import label_boxes, overlapping_pairs
from graphs.label_modes import LABEL_MODES, LabelMode, check_label_mode

__all__ = ["LabelMode", "LABEL_MODES", "LabelRequest", "LabelLayout", "check_label_mode", "label_boxes",
           "overlapping_pairs", "freeze_layout", "place_labels"]

_DIRECTIONS = 16
_POINT_RADII = (7.0, 10.0, 14.0, 19.0, 25.0, 32.0, 40.0, 50.0, 62.0, 76.0, 92.0, 110.0, 130.0)
_CURVE_RADII = (4.0, 7.0, 10.0, 14.0, 19.0, 25.0, 32.0, 40.0, 50.0, 62.0, 76.0, 92.0)
_CURVE_FRACTIONS = (0.5, 0.42, 0.58, 0.34, 0.66, 0.26, 0.74, 0.18, 0.82, 0.12, 0.88)
_LEADER_FROM = 13.0  # points: labels further from their anchor get a leader line
_LEADER_TRIES = 40  # free candidates with a leader line compared for the curves their leader crosses
_CROSSING_COST = 18.0  # points of distance one crossed curve is worth


def freeze_layout(ax: Axes) -> None:
    """Draw once so the layout engine places the axes, then fix the axes' position and limits.

    Labels placed afterwards in display space stay where they were placed
    (their offsets are in points, their anchors in data coordinates).
    """
    fig = ax.get_figure()
    fig.canvas.draw()
    engine = fig.get_layout_engine()
    if engine is not None:
        fig.set_layout_engine("none")
    ax.set_position(ax.get_position())
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    ax.set_autoscale_on(False)
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)


@dataclass
class LabelRequest:
    """One label to place.

    Parameters
    ----------
    text : str
    anchor : (x, y)
        The labeled point (data coordinates); for a curve label, the
        curve's middle (``path`` gives the other anchors along it).
    direction : (dx, dy), optional
        Preferred direction away from the anchor (data coordinates);
        ``None`` for a label centred on its anchor first.
    distance : float
        Offset in points of the first (classic) candidate.
    path : (n, 2) array, optional
        A curve label's polyline: further anchors along it.
    owners : iterable of int
        Keys of the curves the label belongs to (it may touch them).
    style : dict
        Keyword arguments of :meth:`matplotlib.axes.Axes.annotate` (``fontsize``, ``color``, ``bbox``, ...).
    legend_text : str, optional
        The numbered legend's entry if the label cannot be placed (default: ``text``).
    """

    text: str
    anchor: tuple[float, float]
    direction: tuple[float, float] | None = (0.0, 1.0)
    distance: float = 7.0
    path: np.ndarray | None = None
    owners: Iterable[int] = ()
    style: dict[str, Any] = field(default_factory=dict)
    legend_text: str | None = None
    own_touch: bool = False  #: the first candidate may sit on the owner curves (a label on its curve)
    first: tuple[tuple[float, float], str, str] | None = None  #: the classic candidate: (offset in points, ha, va)


def _align(d: np.ndarray) -> tuple[str, str]:
    ha = "left" if d[0] > 0.3 else "right" if d[0] < -0.3 else "center"
    va = "bottom" if d[1] > 0.3 else "top" if d[1] < -0.3 else "center"
    return ha, va


def _unit(v: Any) -> np.ndarray | None:
    a = np.asarray(v, dtype=float)[:2]
    n = float(np.hypot(*a))
    return a / n if n > 1e-12 else None


class LabelLayout:
    """Place labels one by one in an axes whose layout is fixed (see :func:`freeze_layout`).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    curves : sequence of (key, (n, 2) array, linewidth in points)
        The curves drawn (data coordinates).
    markers : sequence of ((x, y), radius in points)
        Point markers no label may cover.
    margin : float
        Free space in points kept round every label.
    """

    def __init__(self, ax: Axes, curves: Sequence[tuple[int, np.ndarray, float]],
                 markers: Sequence[tuple[Sequence[float], float]], margin: float = 1.5) -> None:
        self.ax = ax
        self.fig = ax.get_figure()
        self.renderer = self.fig.canvas.get_renderer()
        self.px = self.fig.dpi / 72.0  # pixels per point
        w, h = (int(math.ceil(x)) for x in self.fig.canvas.get_width_height())
        self.shape = (h + 1, w + 1)
        self.margin = margin * self.px
        self.count = np.zeros(self.shape, dtype=np.int16)
        self.layers: dict[int, np.ndarray] = {}
        self.blocked = np.zeros(self.shape, dtype=bool)  # markers and placed labels
        self.leaders = np.zeros(self.shape, dtype=bool)  # leader lines
        self.frame = ax.get_window_extent(self.renderer)
        self._strict: np.ndarray | None = None  # integral image of what no label may cover
        self.requests: list[LabelRequest] = []
        self.placed: list[Annotation] = []
        self.badges: list[Annotation] = []
        self.legend_rows: list[str] = []
        self.legend: Legend | None = None  #: the numbered legend, when some labels went there
        for key, poly, lw in curves:
            layer = self._raster(np.asarray(poly, float), 0.5 * lw * self.px + 0.6 * self.px)
            if layer is None:
                continue
            self.layers[key] = layer if key not in self.layers else (self.layers[key] | layer)
        for layer in self.layers.values():
            self.count += layer
        for xy, radius in markers:
            p = self._disp(xy)
            self._block_disc(p, radius * self.px)

    # --- geometry in display pixels -------------------------------------------------
    def _disp(self, xy: Sequence[float]) -> np.ndarray:
        return np.asarray(self.ax.transData.transform(np.asarray(xy, float)[:2]), float)

    def _raster(self, poly: np.ndarray, half_width: float) -> np.ndarray | None:
        if poly.ndim != 2 or len(poly) == 0:
            return None
        pts = self.ax.transData.transform(poly[:, :2])
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if not len(pts):
            return None
        dense = [pts[:1]]
        for a, b in zip(pts[:-1], pts[1:]):
            n = max(1, int(math.ceil(float(np.hypot(*(b - a))) / 0.7)))
            t = np.arange(1, n + 1)[:, None] / n
            dense.append(a + (b - a) * t)
        p = np.vstack(dense)
        layer = np.zeros(self.shape, dtype=bool)
        r = int(math.ceil(half_width))
        ix, iy = np.round(p[:, 0]).astype(int), np.round(p[:, 1]).astype(int)
        for dx in range(-r, r + 1):
            for dy in range(-r, r + 1):
                if dx * dx + dy * dy > (half_width + 0.5) ** 2:
                    continue
                x, y = ix + dx, iy + dy
                ok = (x >= 0) & (x < self.shape[1]) & (y >= 0) & (y < self.shape[0])
                layer[y[ok], x[ok]] = True
        return layer

    def _block_disc(self, p: np.ndarray, radius: float) -> None:
        r = int(math.ceil(radius))
        x0, y0 = int(round(p[0])), int(round(p[1]))
        for dx in range(-r, r + 1):
            for dy in range(-r, r + 1):
                if dx * dx + dy * dy <= radius * radius:
                    x, y = x0 + dx, y0 + dy
                    if 0 <= x < self.shape[1] and 0 <= y < self.shape[0]:
                        self.blocked[y, x] = True

    def _block_segment(self, a: np.ndarray, b: np.ndarray, half_width: float = 1.0) -> None:
        layer = self._raster(self.ax.transData.inverted().transform(np.vstack([a, b])), half_width)
        if layer is not None:
            self.leaders |= layer

    def _leader_crossings(self, a: np.ndarray, b: np.ndarray, owners: list[int]) -> int | None:
        """How many foreign curves a leader line from ``a`` to ``b`` crosses; ``None`` if it crosses a label."""
        n = max(2, int(float(np.hypot(*(b - a))) / 1.5))
        t = np.linspace(0.0, 1.0, n)[:, None]
        p = a + (b - a) * t
        p = p[np.hypot(*(p - a).T) > 6.0 * self.px]  # leave the anchor's own marker
        ix, iy = np.round(p[:, 0]).astype(int), np.round(p[:, 1]).astype(int)
        keep = (ix >= 0) & (ix < self.shape[1]) & (iy >= 0) & (iy < self.shape[0])
        ix, iy = ix[keep], iy[keep]
        if self.blocked[iy, ix].any() or self.leaders[iy, ix].any():
            return None
        on = self.count[iy, ix].astype(np.int32)
        for key in owners:
            on = on - self.layers[key][iy, ix]
        on = on > 0
        return int(np.count_nonzero(on[1:] & ~on[:-1]) + (1 if len(on) and on[0] else 0))

    # --- candidates ------------------------------------------------------------------
    def _size(self, req: LabelRequest) -> tuple[float, float]:
        style = {k: v for k, v in req.style.items() if k not in ("arrowprops",)}
        t = Text(0, 0, req.text, figure=self.fig, **{k: v for k, v in style.items() if k in ("fontsize", "fontweight", "family", "bbox")})
        ext = t.get_window_extent(self.renderer)
        w, h = ext.width, ext.height
        bbox = req.style.get("bbox")
        if bbox:
            pad = 0.3
            text_bs = str(bbox.get("boxstyle", ""))
            if "pad=" in text_bs:
                pad = float(text_bs.split("pad=")[1].split(",")[0])
            extra = 2.0 * pad * float(req.style.get("fontsize", 8.0)) * self.px
            w, h = w + extra, h + extra
        return w, h

    def _candidates(self, req: LabelRequest) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str], list[str], np.ndarray]:
        """Candidates, cheapest first: cost, anchor (data), offset (points), ha, va and whether owners may be touched."""
        anchor = np.asarray(req.anchor, float)[:2]
        costs: list[float] = []
        anchors: list[np.ndarray] = []
        offsets: list[np.ndarray] = []
        has: list[str] = []
        vas: list[str] = []
        touch: list[bool] = []

        def push(cost: float, p: np.ndarray, off: np.ndarray, ha: str, va: str, t: bool) -> None:
            costs.append(cost)
            anchors.append(p)
            offsets.append(off)
            has.append(ha)
            vas.append(va)
            touch.append(t)

        # the classic placement first (kept exactly, so default figures do not move)
        if req.first is not None:
            (ox, oy), ha, va = req.first
            push(-2.0, anchor, np.array([ox, oy], float), ha, va, req.own_touch)
        d0 = None
        if req.direction is None:
            push(-1.0, anchor, np.zeros(2), "center", "center", req.own_touch)
        else:
            d0 = self._display_dir(anchor, req.direction)
            if d0 is not None:
                ha, va = _align(d0)
                push(-1.0, anchor, d0 * req.distance, ha, va, req.own_touch)
        angles = np.array([2.0 * math.pi * k / _DIRECTIONS for k in range(_DIRECTIONS)])
        dirs = np.column_stack([np.cos(angles), np.sin(angles)])
        aligns = [_align(d) for d in dirs]
        spots: list[tuple[np.ndarray, np.ndarray | None, float]] = []
        if req.path is not None and len(req.path) >= 2:
            path = np.asarray(req.path, float)[:, :2]
            seg = np.hypot(*np.diff(path, axis=0).T)
            s = np.concatenate([[0.0], np.cumsum(seg)])
            for f in _CURVE_FRACTIONS:
                if s[-1] <= 0:
                    break
                t = f * s[-1]
                i = int(min(np.searchsorted(s, t, side="right") - 1, len(path) - 2))
                lam = (t - s[i]) / (seg[i] or 1.0)
                p = path[i] + lam * (path[i + 1] - path[i])
                tangent = self._display_dir(p, path[i + 1] - path[i])
                normal = None if tangent is None else np.array([-tangent[1], tangent[0]])
                spots.append((p, normal, 60.0 * abs(f - 0.5)))
            radii = _CURVE_RADII
        else:
            spots.append((anchor, None, 0.0))
            radii = _POINT_RADII
        grid_costs: list[np.ndarray] = []
        grid_anchors: list[np.ndarray] = []
        grid_offsets: list[np.ndarray] = []
        grid_align: list[np.ndarray] = []
        for p, normal, pos_cost in spots:
            if d0 is not None:
                turn = np.degrees(np.arccos(np.clip(dirs @ d0, -1.0, 1.0)))
            elif normal is not None:
                turn = np.degrees(np.arccos(np.clip(np.abs(dirs @ normal), 0.0, 1.0)))
            else:
                turn = np.zeros(len(dirs))
            rr = np.repeat(np.asarray(radii, float), len(dirs))
            kk = np.tile(np.arange(len(dirs)), len(radii))
            grid_costs.append(rr + pos_cost + 0.06 * turn[kk])
            grid_anchors.append(np.repeat(p[None, :], len(rr), axis=0))
            grid_offsets.append(dirs[kk] * rr[:, None])
            grid_align.append(kk)
        n0 = len(costs)
        all_costs = np.concatenate([np.asarray(costs, float)] + grid_costs)
        all_anchors = np.vstack([np.asarray(anchors, float).reshape(-1, 2)] + grid_anchors)
        all_offsets = np.vstack([np.asarray(offsets, float).reshape(-1, 2)] + grid_offsets)
        kk_all = np.concatenate([np.zeros(0, int)] + grid_align)
        all_ha = np.array(has + [aligns[k][0] for k in kk_all], dtype=object)
        all_va = np.array(vas + [aligns[k][1] for k in kk_all], dtype=object)
        all_touch = np.concatenate([np.asarray(touch, bool), np.zeros(len(all_costs) - n0, bool)])
        order = np.argsort(all_costs, kind="stable")
        return (all_costs[order], all_anchors[order], all_offsets[order], list(all_ha[order]), list(all_va[order]),
                all_touch[order])

    def _display_dir(self, anchor: np.ndarray, direction: Any) -> np.ndarray | None:
        d = _unit(direction)
        if d is None:
            return None
        a = self._disp(anchor)
        b = self._disp(anchor + d * 1e-3 * max(1e-12, float(np.ptp(self.ax.get_xlim()))))
        return _unit(b - a)

    # --- placing ---------------------------------------------------------------------
    def _foreign(self, owners: list[int], sl: tuple[slice, slice] | None = None) -> np.ndarray:
        """How many curves other than ``owners`` cover each pixel (of the window ``sl``)."""
        sl = sl if sl is not None else (slice(None), slice(None))
        foreign = self.count[sl].astype(np.int32)
        for key in owners:
            foreign = foreign - self.layers[key][sl]
        return foreign

    @staticmethod
    def _integral(occupied: np.ndarray) -> np.ndarray:
        s = np.zeros((occupied.shape[0] + 1, occupied.shape[1] + 1), dtype=np.int32)
        s[1:, 1:] = np.cumsum(np.cumsum(occupied, axis=0, dtype=np.int32), axis=1)
        return s

    def _try(self, req: LabelRequest, w: float, h: float, relax: bool, over_leaders: bool = False) -> tuple | None:
        owners = [k for k in set(req.owners) if k in self.layers]
        costs, anchors, offsets, has, vas, touch = self._candidates(req)
        if not len(costs):
            return None
        disp = self.ax.transData.transform(anchors)
        ref = disp + offsets * self.px
        fx = np.array([{"left": 0.0, "center": 0.5, "right": 1.0}[a] for a in has])
        fy = np.array([{"bottom": 0.0, "center": 0.5, "top": 1.0}[a] for a in vas])
        x0, y0 = ref[:, 0] - fx * w, ref[:, 1] - fy * h
        x1, y1 = x0 + w, y0 + h
        m = self.margin
        fr = self.frame
        inside = (x0 - m >= fr.x0) & (y0 - m >= fr.y0) & (x1 + m <= fr.x1) & (y1 + m <= fr.y1)
        ix0 = np.clip(np.floor(x0 - m).astype(int), 0, self.shape[1])
        iy0 = np.clip(np.floor(y0 - m).astype(int), 0, self.shape[0])
        ix1 = np.clip(np.ceil(x1 + m).astype(int) + 1, 0, self.shape[1])
        iy1 = np.clip(np.ceil(y1 + m).astype(int) + 1, 0, self.shape[0])

        def hits(S: np.ndarray) -> np.ndarray:
            return S[iy1, ix1] - S[iy0, ix1] - S[iy1, ix0] + S[iy0, ix0]

        hard = self.blocked if over_leaders else (self.blocked | self.leaders)
        if over_leaders:
            strict = self._integral(hard | (self.count > 0))
        else:
            if self._strict is None:
                self._strict = self._integral(hard | (self.count > 0))
            strict = self._strict
        ok = inside & (hits(strict) == 0)
        if relax and owners:
            ok |= inside & (hits(self._integral(hard | (self._foreign(owners) > 0))) == 0)
        elif owners:
            for i in np.flatnonzero(touch & inside & ~ok):  # a label on its own curve: the first candidates only
                sl = (slice(iy0[i], iy1[i]), slice(ix0[i], ix1[i]))
                ok[i] = not hard[sl].any() and not (self._foreign(owners, sl) > 0).any()
        best: tuple[float, tuple] | None = None
        looked = 0
        for i in np.flatnonzero(ok):
            if best is not None and (costs[i] >= best[0] or looked >= _LEADER_TRIES):
                break
            box = (float(x0[i]), float(y0[i]), float(x1[i]), float(y1[i]))
            off, p = offsets[i], anchors[i]
            leader = float(np.hypot(*off)) > _LEADER_FROM and costs[i] > -2.0  # the classic place has none
            if not leader:
                return p, off, has[i], vas[i], box, None
            a = disp[i]
            b = np.array([min(max(a[0], box[0]), box[2]), min(max(a[1], box[1]), box[3])])
            crossings = self._leader_crossings(a, b, owners)
            if crossings is None:
                continue
            looked += 1
            score = float(costs[i]) + _CROSSING_COST * crossings
            if best is None or score < best[0]:
                best = (score, (p, off, has[i], vas[i], box, (a, b)))
        return None if best is None else best[1]

    def _commit(self, req: LabelRequest, text: str, found: tuple, style: dict[str, Any]) -> Annotation:
        p, off, ha, va, box, leader = found
        kw = dict(style)
        if leader is not None:
            kw["arrowprops"] = dict(arrowstyle="-", lw=0.6, color=kw.get("color", "0.3"), shrinkA=0.0, shrinkB=1.5,
                                    alpha=0.8)
        ann = self.ax.annotate(text, xy=(float(p[0]), float(p[1])), xytext=(float(off[0]), float(off[1])),
                               textcoords="offset points", ha=ha, va=va, annotation_clip=False, **kw)
        x0, y0, x1, y1 = box
        self._strict = None
        self.blocked[max(0, int(math.floor(y0))):int(math.ceil(y1)) + 1, max(0, int(math.floor(x0))):int(math.ceil(x1)) + 1] = True
        if leader is not None:
            self._block_segment(*leader, half_width=1.0)
            self._strict = None
        return ann

    def add(self, req: LabelRequest) -> Annotation | None:
        """Place ``req``; on failure put a number badge at its anchor and a row in the numbered legend."""
        w, h = self._size(req)
        found = self._try(req, w, h, relax=False)
        if found is not None:
            ann = self._commit(req, req.text, found, req.style)
            self.placed.append(ann)
            return ann
        number = len(self.legend_rows) + 1
        badge = LabelRequest(str(number), req.anchor, direction=req.direction, distance=4.0, owners=req.owners,
                             path=req.path,
                             style=dict(fontsize=max(5.5, float(req.style.get("fontsize", 8.0)) - 1.0),
                                        fontweight="bold", color=req.style.get("color", "k"), zorder=8))
        bw, bh = self._size(badge)
        found = (self._try(badge, bw, bh, relax=False) or self._try(badge, bw, bh, relax=True)
                 or self._try(badge, bw, bh, relax=True, over_leaders=True))  # a small number may cross a leader line
        row = req.legend_text or req.text
        if found is not None:
            self.badges.append(self._commit(badge, badge.text, found, badge.style))
            self.legend_rows.append(f"{number}  {row}")
        else:
            self.legend_rows.append(f"{number}  {row} (not marked)")
        return None

    def finish(self, fontsize: float = 7.0) -> list[Annotation]:
        """Add the numbered legend (under the axes) when some labels went there; the placed labels."""
        if self.legend_rows:
            ncol = 1 if len(self.legend_rows) <= 4 else 2 if len(self.legend_rows) <= 16 else 3
            handles = [Line2D([], [], ls="none") for _ in self.legend_rows]
            leg = Legend(self.ax, handles, self.legend_rows, loc="upper center", bbox_to_anchor=(0.5, -0.09),
                         ncol=ncol, fontsize=fontsize, handlelength=0, handletextpad=0, columnspacing=1.5,
                         frameon=True, framealpha=0.9, title="labels by number", title_fontsize=fontsize)
            leg.set_gid("label-legend")
            self.ax.add_artist(leg)
            leg.set_clip_on(False)
            self.legend = leg
        return self.placed + self.badges


def place_labels(ax: Axes, requests: list[tuple[int, "LabelRequest"]], curves: list[tuple[int, np.ndarray, float]],
                 markers: list[tuple[np.ndarray, float]], fontsize: float = 7.0) -> LabelLayout:
    """Fix the figure's layout, then place the labels by priority (lowest first); see :mod:`graphs.layout`."""
    freeze_layout(ax)
    layout = LabelLayout(ax, curves, markers)
    for _, req in sorted(requests, key=lambda pr: pr[0]):
        layout.add(req)
    layout.finish(fontsize)
    return layout
