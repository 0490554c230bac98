"""Fixed-orientation and dextrous workspaces of the planar Stewart platform (thesis Fig. 2.13-2.15).

Run: ``python examples/dextrous_planar.py`` (writes three PNGs into ``out/``):

* ``fig-2-13-fixed-orientation.png`` -- A[0°] inside A, both labeled;
* ``fig-2-14-dextrous-10.png`` -- A[-10°], A[10°] and the dextrous set A[(-10°) - (10°)];
* ``fig-2-15-dextrous-family.png`` -- the dextrous sets for ±5°, ±10°, ±15° with A[0°] and A.
"""

from __future__ import annotations

import math
from pathlib import Path

import graphs
import tracer
from graphs.dextrous_plot import plot_dextrous, plot_dextrous_family, plot_fixed_in_accessible
from tracer.mechanisms import PlanarStewart


def main(out: Path = Path("out")) -> None:
    out.mkdir(exist_ok=True)
    mech = PlanarStewart()
    G_acc = graphs.build_graph(tracer.map_workspace(mech))
    G_0 = graphs.build_graph(tracer.map_workspace(tracer.FixedIntermediate(mech, [0.0])))
    fig = plot_fixed_in_accessible(G_acc, G_0)
    fig.savefig(out / "fig-2-13-fixed-orientation.png", dpi=150, bbox_inches="tight")
    print(f"A area {G_acc.graph['area']:.5f}, A[0°] area {G_0.graph['area']:.5f}")

    family = []
    for deg in (5, 10, 15):
        res = tracer.map_dextrous(mech, (math.radians(-deg), math.radians(deg)))
        G = graphs.build_graph(res.to_workspace_map())
        family.append(G)
        print(f"±{deg}°: intersection (eq. 2.30) {res.area_intersection:.6f}, exact {res.area_exact:.6f}, "
              f"difference {res.difference_area:.2g}, Hausdorff {res.hausdorff:.2g}, check (2.31) {res.check_2_31:.2g}, "
              f"{res.stats['seconds']:.2f} s")
        if deg == 10:
            fixed = [graphs.build_graph(res.fixed[k]) for k in ("min", "max")]
            fig = plot_dextrous(G, fixed)
            fig.savefig(out / "fig-2-14-dextrous-10.png", dpi=150, bbox_inches="tight")
            graphs.write_json(G, out / "dextrous-10.json")
    fig = plot_dextrous_family(family, mid=G_0, accessible=G_acc)
    fig.savefig(out / "fig-2-15-dextrous-family.png", dpi=150, bbox_inches="tight")


if __name__ == "__main__":
    main()
