"""Map the standard and the modified planar Stewart platform; write graphs and plots.

Run: ``python examples/map_planar_stewart.py`` (writes into ``out/``).
"""

from __future__ import annotations

from pathlib import Path

import graphs
import tracer
from tracer.mechanisms import MODIFIED_LIMITS, STANDARD_LIMITS, PlanarStewart


def main(out: Path = Path("out")) -> None:
    out.mkdir(exist_ok=True)
    for name, limits in (("standard", STANDARD_LIMITS), ("modified", MODIFIED_LIMITS)):
        wmap = tracer.map_workspace(PlanarStewart(*limits))
        G = graphs.build_graph(wmap)
        graphs.write_json(G, out / f"planar-{name}.json")
        graphs.save_plot(G, out / f"planar-{name}.png")
        print(graphs.summary(G, elapsed=wmap.stats["seconds"]))


if __name__ == "__main__":
    main()
