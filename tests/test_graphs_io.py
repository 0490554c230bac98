"""JSON and GraphML round trips give equal graphs, floats bit for bit."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import Any, Callable

import networkx as nx
import numpy as np
import pytest

from graphs import (
    build_graph,
    from_json_dict,
    read_graphml,
    read_json,
    square_map,
    to_json_dict,
    write_graphml,
    write_json,
)

AWKWARD = [0.1 + 0.2, 1.0 / 3.0, -1e-300, 5e-324, 1.7976931348623157e308, -0.0, 2.0**0.5]


def _graph() -> nx.MultiGraph:
    m = square_map(n=7, suffix=" phi = 0°")
    rng = np.random.default_rng(3)
    for c in m.curves:
        c.r = c.r + rng.normal(scale=1e-3, size=c.r.shape)  # non-round floats
    m.curves[4].end = None
    m.curves[4].reason = "degenerate: rank 1 < 2 of the 'fold' system"
    m.points[0].name = "A''"
    m.stats = {"steps": 42, "time": 0.123456789, "nested": {"k": [1, 2.5, None, True]}}
    G = build_graph(m)
    G.nodes[1]["u"] = AWKWARD[:2]
    G.graph["awkward"] = AWKWARD
    G.graph["scalar"] = 1.0 / 7.0
    return G


def _edge_map(G: nx.MultiGraph) -> dict[tuple[int, int, int], dict[str, Any]]:
    return {(min(u, v), max(u, v), k): d for u, v, k, d in G.edges(keys=True, data=True)}


def _assert_same(G: nx.MultiGraph, H: nx.MultiGraph) -> None:
    assert isinstance(H, nx.MultiGraph) and not H.is_directed()
    assert list(H.nodes) == list(G.nodes)
    assert all(type(n) is int for n in H.nodes)
    assert H.graph == G.graph
    assert dict(H.nodes(data=True)) == dict(G.nodes(data=True))
    assert _edge_map(H) == _edge_map(G)
    assert all(type(k) is int for *_, k in H.edges(keys=True))
    # exact floats, including the sign of zero
    got = H.graph["awkward"]
    assert [x.hex() for x in got] == [x.hex() for x in AWKWARD]
    for key, d in _edge_map(G).items():
        assert np.array_equal(np.array(_edge_map(H)[key]["r"]), np.array(d["r"]))
    # types survive: bools stay bools, ints ints
    assert H.nodes[0]["on_boundary"] is True
    assert type(H.edges[0, 3, 0]["index"]) is int and type(H.graph["area"]) is float


ROUND_TRIPS: dict[str, Callable[[nx.MultiGraph, Path], nx.MultiGraph]] = {
    "json": lambda G, p: (write_json(G, p / "g.json"), read_json(p / "g.json"))[1],
    "json-indent": lambda G, p: (write_json(G, p / "g.json", indent=2), read_json(p / "g.json"))[1],
    "graphml": lambda G, p: (write_graphml(G, p / "g.graphml"), read_graphml(p / "g.graphml"))[1],
    "dict": lambda G, p: from_json_dict(json.loads(json.dumps(to_json_dict(G)))),
}


@pytest.mark.parametrize("how", sorted(ROUND_TRIPS))
def test_round_trip(how: str, tmp_path: Path) -> None:
    G = _graph()
    H = ROUND_TRIPS[how](G, tmp_path)
    _assert_same(G, H)
    assert H.nodes[0]["name"] == "A''" and H.nodes[0]["label"] == "(1 1 1) phi = 0°"
    end = [n for n, d in H.nodes(data=True) if d["kind"] == "end"]
    assert end == [6] and H.nodes[6]["residual"] is None
    assert H.edges[4, 6, 4]["reason"] == "degenerate: rank 1 < 2 of the 'fold' system"
    assert H.graph["stats"] == {"steps": 42, "time": 0.123456789, "nested": {"k": [1, 2.5, None, True]}}
    assert [b[:2] for b in H.graph["boundary"]] == [[0, False], [1, False], [2, False], [3, False]]


def test_round_trip_twice_is_stable(tmp_path: Path) -> None:
    G = _graph()
    write_graphml(G, tmp_path / "a.graphml")
    H = read_graphml(tmp_path / "a.graphml")
    write_graphml(H, tmp_path / "b.graphml")
    assert (tmp_path / "a.graphml").read_text(encoding="utf-8") == (tmp_path / "b.graphml").read_text(encoding="utf-8")
    write_json(G, tmp_path / "a.json")
    write_json(read_json(tmp_path / "a.json"), tmp_path / "b.json")
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()


def test_json_file_is_node_link(tmp_path: Path) -> None:
    G = build_graph(square_map(n=3))
    write_json(G, tmp_path / "g.json")
    d = json.loads((tmp_path / "g.json").read_text(encoding="utf-8"))
    assert d["directed"] is False and d["multigraph"] is True
    assert [n["id"] for n in d["nodes"]] == [0, 1, 2, 3, 4, 5]
    assert sorted((e["source"], e["target"], e["key"]) for e in d["edges"])[0] == (0, 1, 3)
    assert d["graph"]["area"] == 1.0
    # to_json_dict is a copy: editing it leaves the graph alone
    d2 = to_json_dict(G)
    d2["nodes"][0]["u"][0] = 99.0
    assert G.nodes[0]["u"] == [1.0, 1.0]


def test_graphml_encodes_non_scalars_as_json(tmp_path: Path) -> None:
    G = build_graph(square_map(n=3))
    write_graphml(G, tmp_path / "g.graphml")
    raw = nx.read_graphml(tmp_path / "g.graphml")
    keys = json.loads(raw.graph["_json_keys"])
    assert {"u", "v", "w", "z", "r"} <= set(keys["node"]) and "label" not in keys["node"]
    assert {"r", "normals", "multipliers", "constants"} <= set(keys["edge"]) and "index" not in keys["edge"]
    assert {"task", "limits", "boundary", "stats"} <= set(keys["graph"]) and "area" not in keys["graph"]
    assert json.loads(raw.nodes["0"]["u"]) == [1.0, 1.0]


def test_graphml_mixed_types_and_non_finite(tmp_path: Path) -> None:
    G = build_graph(square_map(n=3))
    G.nodes[0]["residual"] = math.inf
    G.nodes[1]["residual"] = 2  # int among floats
    write_graphml(G, tmp_path / "g.graphml")
    H = read_graphml(tmp_path / "g.graphml")
    assert H.nodes[0]["residual"] == math.inf and H.nodes[1]["residual"] == 2
    assert type(H.nodes[1]["residual"]) is int and type(H.nodes[2]["residual"]) is float


def test_reserved_graphml_key(tmp_path: Path) -> None:
    G = build_graph(square_map(n=3))
    G.graph["_json_keys"] = "mine"
    with pytest.raises(ValueError, match="reserved"):
        write_graphml(G, tmp_path / "g.graphml")


def test_no_future_warning(tmp_path: Path) -> None:
    G = build_graph(square_map(n=3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        write_json(G, tmp_path / "g.json")
        read_json(tmp_path / "g.json")
        from_json_dict(to_json_dict(G))
