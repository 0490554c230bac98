"""Fixed-orientation workspaces of the 6-3 Stewart platform (thesis section 4.2, Fig. 4.1-4.3).

Maps A[0°, 0°, 0°] and A[0°, 0°, -30°] in 3-D (points, lines, surfaces, z
range, volume) and the vertical sections of A[0°, 0°, 0°] at theta = 0°, 30°
and 60° (Fig. 4.2 (a)-(c)); writes the graphs (JSON, GraphML) and plots.

Run from the repository root: ``python examples/stewart63.py [--no-volume]`` (with the
package installed, or ``PYTHONPATH=.``); writes into ``out/``.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import graphs
import tracer
from tracer.mechanisms import Stewart63
from tracer.tasks.slices import vertical_plane
from tracer.maps.spatial import map_spatial
from tracer.tasks.task import FixedIntermediate


def _tag(deg: float) -> str:
    return f"{deg:g}".replace("-", "m")


def main(out: Path = Path("out"), volume: bool = True) -> None:
    out.mkdir(exist_ok=True)
    for orientation, suffix in (((0.0, 0.0, 0.0), ""), ((0.0, 0.0, -30.0), "'")):
        form = FixedIntermediate(Stewart63(), [math.radians(a) for a in orientation])
        stem = "stewart63-A-" + "_".join(_tag(a) for a in orientation)
        t0 = time.perf_counter()
        smap = map_spatial(form, volume=volume)
        # A[0°, 0°, -30°] is lettered A', B', ... as in thesis Fig. 4.3
        G = graphs.build_spatial_graph(smap, name_suffix=suffix)
        graphs.write_json(G, out / f"{stem}.json")
        graphs.write_graphml(G, out / f"{stem}.graphml")
        graphs.save_spatial_plot(G, out / f"{stem}.png")
        print(graphs.spatial_summary(G, elapsed=time.perf_counter() - t0), end="\n\n")

    form = FixedIntermediate(Stewart63(), [0.0, 0.0, 0.0])
    for theta in (0.0, 30.0, 60.0):
        wmap = tracer.map_workspace(vertical_plane(form, math.radians(theta)),
                                    options=tracer.MapOptions(interior=False))
        G = graphs.build_graph(wmap)
        stem = f"stewart63-A-0_0_0-theta{_tag(theta)}"
        graphs.write_json(G, out / f"{stem}.json")
        graphs.save_plot(G, out / f"{stem}.png")
        print(graphs.summary(G, elapsed=wmap.stats.get("seconds")), end="\n\n")


if __name__ == "__main__":
    main(volume="--no-volume" not in sys.argv[1:])
