"""A 3-D picture of a fan of vertical planes: each plane's boundary swept around the z axis by symmetry."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

__all__ = ["plot_fan", "save_fan_plot"]


def plot_fan(res: Any, title: str | None = None) -> Figure:
    """Boundaries of the mapped planes of a :class:`tracer.maps.fan.FanResult`, turned by its symmetry period.

    Each full plane theta is drawn at theta (rho >= 0 side) and theta + 180°
    (rho <= 0 side) and copied by the fan's symmetry period; planes the fan
    took from another by symmetry are not drawn again.  The left axes show
    the sections in (rho, z), the right axes the 3-D object.
    """
    from tracer import boundary_cycles

    fig = Figure(figsize=(12, 5.5))
    ax2 = fig.add_subplot(1, 2, 1)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    copies = max(1, int(round(2 * math.pi / res.period)))
    sources = list(getattr(res, "sources", []) or range(len(res.thetas)))
    for i, (theta, wmap) in enumerate(zip(res.thetas, res.maps)):
        if wmap is None or res.statuses[i] or sources[i] != i:
            continue  # planes equal to another by symmetry may be its mirror image in rho: draw mapped planes only
        colour = f"C{i % 10}"
        for ring in boundary_cycles(wmap):
            ring = np.asarray(ring, float)
            ax2.plot(ring[:, 0], ring[:, 1], color=colour, lw=1.0, label=f"{math.degrees(theta):.1f}°")
            for c in range(copies):
                t = float(theta) + c * res.period
                ax3.plot(ring[:, 0] * math.cos(t), ring[:, 0] * math.sin(t), ring[:, 1], color=colour, lw=0.6)
    ax2.set_xlabel("rho")
    ax2.set_ylabel("z")
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.grid(True, alpha=0.3)
    handles, labels = ax2.get_legend_handles_labels()
    seen = {}
    for h, lab in zip(handles, labels):
        seen.setdefault(lab, h)
    ax2.legend(seen.values(), seen.keys(), title="theta_i", fontsize=7, loc="best")
    ax3.set_xlabel("x")
    ax3.set_ylabel("y")
    ax3.set_zlabel("z")
    vol = getattr(res, "volume", float("nan"))
    fig.suptitle((title or "workspace from a fan of planes") + f"   volume {vol:.4f}")
    return fig


def save_fan_plot(res: Any, path: str | Path, title: str | None = None) -> None:
    """Write :func:`plot_fan` to ``path`` (format from the extension)."""
    plot_fan(res, title).savefig(path, dpi=130, bbox_inches="tight")
