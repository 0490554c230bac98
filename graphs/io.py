"""Export and load workspace graphs: node-link JSON and GraphML.

JSON keeps every attribute as is (floats are written with ``repr``, so they
come back bit for bit).  GraphML stores only scalars, so every attribute key
that holds a non-scalar value (list, dict, ``None``, non-finite float) or
mixed types anywhere in its scope is written as a JSON string; the encoded
keys are recorded in the graph attribute ``_json_keys`` and decoded on load.
"""

from __future__ import annotations

import json
import os
from typing import Any

import networkx as nx

from graphs._plain import is_scalar, plain
from graphs.atomic import write_atomic
from tracer import TracerError

__all__ = ["GraphFileError", "to_json_dict", "from_json_dict", "write_json", "read_json", "write_graphml",
           "read_graphml"]


class GraphFileError(TracerError, ValueError):
    """A graph file that cannot be read: not JSON/GraphML, or not a graph this package wrote."""

PathLike = str | os.PathLike[str]

#: Graph attribute naming the JSON-encoded keys of a GraphML file.
JSON_KEYS = "_json_keys"
_SCOPES = ("graph", "node", "edge")


def to_json_dict(G: nx.MultiGraph) -> dict[str, Any]:
    """Node-link data of ``G`` (``edges="edges"``), as a fresh plain dict.

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> d = to_json_dict(build_graph(square_map()))
    >>> sorted(d), len(d["nodes"]), d["edges"][0]["key"]
    (['directed', 'edges', 'graph', 'multigraph', 'nodes'], 6, 0)
    """
    return plain(nx.node_link_data(G, edges="edges"))


def from_json_dict(d: dict[str, Any]) -> nx.MultiGraph:
    """Inverse of :func:`to_json_dict`; always returns an undirected ``MultiGraph``.

    Examples
    --------
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> G = build_graph(square_map())
    >>> H = from_json_dict(to_json_dict(G))
    >>> sorted(H.edges(keys=True)) == sorted(G.edges(keys=True)), H.graph == G.graph
    (True, True)
    """
    H = nx.node_link_graph(d, directed=False, multigraph=True, edges="edges")
    return H if isinstance(H, nx.MultiGraph) and not H.is_directed() else nx.MultiGraph(H)


def write_json(G: nx.MultiGraph, path: PathLike, indent: int | None = None) -> None:
    """Write ``G`` as node-link JSON (UTF-8).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> G = build_graph(square_map())
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "square.json"
    >>> write_json(G, path)
    >>> read_json(path).nodes[0]["label"]
    '(1 1 1)'
    """
    text = json.dumps(to_json_dict(G), indent=indent, ensure_ascii=False)

    def write(tmp: os.PathLike[str]) -> None:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)

    write_atomic(path, write)


def read_json(path: PathLike) -> nx.MultiGraph:
    """Load a graph written by :func:`write_json`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "square.json"
    >>> write_json(build_graph(square_map()), path)
    >>> H = read_json(path)
    >>> sorted(H.nodes)[:3], round(H.graph["area"], 12), H.edges[1, 0, 3]["name"]
    ([0, 1, 2], 1.0, 'AB')
    """
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise GraphFileError(f"{os.fspath(path)}: not a JSON graph file ({exc})") from None
    try:
        return from_json_dict(data)
    except (KeyError, TypeError, ValueError, AttributeError, nx.NetworkXError) as exc:
        raise GraphFileError(f"{os.fspath(path)}: not a workspace graph written by graphs.write_json "
                             f"({type(exc).__name__}: {exc})") from None


def _encoded_keys(dicts: list[dict[str, Any]]) -> list[str]:
    """Keys that are non-scalar somewhere, or of mixed types, in ``dicts``."""
    types: dict[str, set[type]] = {}
    bad: set[str] = set()
    for d in dicts:
        for k, v in d.items():
            types.setdefault(k, set()).add(type(v))
            if not is_scalar(v):
                bad.add(k)
    return sorted(bad | {k for k, t in types.items() if len(t) > 1})


def _encode(d: dict[str, Any], keys: list[str]) -> dict[str, Any]:
    return {k: (json.dumps(plain(v), ensure_ascii=False) if k in keys else v) for k, v in d.items()}


def _decode(d: dict[str, Any], keys: list[str]) -> dict[str, Any]:
    return {k: (json.loads(v) if k in keys and isinstance(v, str) else v) for k, v in d.items()}


def write_graphml(G: nx.MultiGraph, path: PathLike) -> None:
    """Write ``G`` as GraphML, JSON-encoding non-scalar attributes.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> G = build_graph(square_map())
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "square.graphml"
    >>> write_graphml(G, path)
    >>> H = read_graphml(path)
    >>> H.nodes[0]["u"], H.edges[4, 5, 4]["label"], H.graph == G.graph
    ([1.0, 1.0], '[0.25 - -]', True)
    """
    if JSON_KEYS in G.graph:
        raise ValueError(f"graph attribute {JSON_KEYS!r} is reserved")
    edges = list(G.edges(keys=True, data=True))
    keys = {
        "graph": _encoded_keys([G.graph]),
        "node": _encoded_keys([d for _, d in G.nodes(data=True)]),
        "edge": _encoded_keys([d for *_, d in edges]),
    }
    H = nx.MultiGraph()
    H.graph.update(_encode(G.graph, keys["graph"]))
    H.graph[JSON_KEYS] = json.dumps(keys)
    for n, d in G.nodes(data=True):
        H.add_node(n, **_encode(d, keys["node"]))
    for u, v, k, d in edges:
        H.add_edge(u, v, key=k, **_encode(d, keys["edge"]))
    write_atomic(path, lambda tmp: nx.write_graphml(H, tmp))


def read_graphml(path: PathLike) -> nx.MultiGraph:
    """Load a graph written by :func:`write_graphml`; node and edge keys come back as ``int``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from graphs.build import build_graph
    >>> from graphs.demo import square_map
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "square.graphml"
    >>> write_graphml(build_graph(square_map()), path)
    >>> H = read_graphml(path)
    >>> sorted(H.edges(keys=True))[0], H.graph["boundary"][0], H.nodes[3]["on_boundary"]
    ((0, 1, 3), [0, False, 0, 10], True)
    """
    try:
        H = nx.read_graphml(path, node_type=int, edge_key_type=int, force_multigraph=True)
    except (ValueError, TypeError, nx.NetworkXError, SyntaxError) as exc:  # ElementTree's ParseError is a SyntaxError
        raise GraphFileError(f"{os.fspath(path)}: not a GraphML graph file ({type(exc).__name__}: {exc})") from None
    graph = dict(H.graph)
    for extra in ("node_default", "edge_default"):
        graph.pop(extra, None)
    keys: dict[str, list[str]] = {s: [] for s in _SCOPES}
    keys.update(json.loads(graph.pop(JSON_KEYS, "{}")))
    G = nx.MultiGraph()
    G.graph.update(_decode(graph, keys["graph"]))
    for n, d in H.nodes(data=True):
        G.add_node(n, **_decode(d, keys["node"]))
    for u, v, k, d in H.edges(keys=True, data=True):
        G.add_edge(u, v, key=k, **_decode(d, keys["edge"]))
    return G
