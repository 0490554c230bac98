"""The layers of docs/architecture.md, read from the source (ast), lazy imports included.

* inside ``tracer`` imports go one way, down: base <- geometry <- core <- tasks
  <- topology <- maps <- studies; ``tracer/__init__`` (the public API) sits on top;
* a mechanism package imports only ``tracer.base`` (and its own package);
* nothing in ``tracer`` imports ``graphs`` or ``tracer_cli``;
* ``graphs`` reads the tracer only through its public top level (``tracer``);
* ``tracer_cli`` is on top of both;
* no module imports itself back through a cycle;
* no module outside the mechanisms' packages names a built-in mechanism.
"""

from __future__ import annotations

import ast
import pathlib
import re

import networkx as nx
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = ("tracer", "tracer_cli", "graphs")
LAYERS = ["base", "geometry", "core", "tasks", "topology", "maps", "studies"]


def module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def source_modules() -> dict[str, pathlib.Path]:
    out = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            out[module_name(path)] = path
    return out


MODULES = source_modules()


def imports_of(name: str, path: pathlib.Path) -> set[str]:
    """Every project module ``name`` imports, at any depth of the file (lazy imports too)."""
    tree = ast.parse(path.read_text())
    is_package = path.name == "__init__.py"
    found: set[str] = set()
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_package else name.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [module] + [f"{module}.{alias.name}" for alias in node.names]
        for target in targets:
            # the longest prefix that is a project module
            parts = target.split(".")
            while parts and ".".join(parts) not in MODULES:
                parts.pop()
            if parts and ".".join(parts) != name:
                found.add(".".join(parts))
    return found


GRAPH = nx.DiGraph()
for _name, _path in MODULES.items():
    GRAPH.add_node(_name)
    for _dep in imports_of(_name, _path):
        GRAPH.add_edge(_name, _dep)


def layer_of(name: str) -> tuple[str, int]:
    parts = name.split(".")
    if parts[0] != "tracer":
        return parts[0], -1
    if len(parts) == 1:
        return "api", len(LAYERS)
    if parts[1] == "mechanisms":
        return "mechanisms", -1
    if parts[1] in LAYERS:
        return parts[1], LAYERS.index(parts[1])
    return "api", len(LAYERS)


def test_the_layers_are_packages():
    for layer in LAYERS + ["mechanisms"]:
        assert (ROOT / "tracer" / layer / "__init__.py").exists(), layer
    stray = sorted(n for n in MODULES if n.startswith("tracer.") and layer_of(n)[0] == "api")
    assert stray == [], f"modules outside the layers: {stray}"


def test_no_import_cycles():
    # a package's __init__ re-exporting its own modules is not a cycle of code
    code = GRAPH.copy()
    for name, dep in list(code.edges):
        if dep.startswith(name + ".") or name.startswith(dep + ".") and MODULES[dep].name == "__init__.py":
            code.remove_edge(name, dep)
    cycles = list(nx.simple_cycles(code))
    assert cycles == [], f"import cycles: {cycles[:5]}"


@pytest.mark.parametrize("name", sorted(n for n in MODULES if n.startswith("tracer")))
def test_tracer_imports_go_down(name):
    kind, level = layer_of(name)
    for dep in GRAPH.successors(name):
        if name.startswith("tracer_cli"):
            assert not dep.startswith("tracer_cli") or dep.startswith("tracer_cli"), dep
            continue
        assert not dep.startswith(("graphs", "tracer_cli")), f"{name} imports {dep}"
        dep_kind, dep_level = layer_of(dep)
        if kind == "mechanisms":
            assert dep_kind in ("base", "mechanisms"), \
                f"mechanism module {name} imports {dep}; mechanisms import only tracer.base (and each other)"
        elif dep_kind == "mechanisms":
            assert kind == "api", f"{name} ({kind}) imports the mechanism {dep}"
        elif kind != "api":
            assert dep_level <= level, f"{name} ({kind}) imports upward: {dep} ({dep_kind})"


@pytest.mark.parametrize("name", sorted(n for n in MODULES if n.startswith("graphs")))
def test_graphs_read_only_the_public_api(name):
    for dep in GRAPH.successors(name):
        if dep.startswith("tracer_cli"):
            pytest.fail(f"{name} imports the command line {dep}")
        if dep.startswith("tracer"):
            assert dep == "tracer", f"{name} imports the tracer internal {dep}; use the names `tracer` exports"


BUILT_IN = re.compile(r"PlanarStewart|Serial3R|Stewart63|planar-stewart|serial-3r|stewart-6-3")


@pytest.mark.parametrize("name", sorted(n for n in MODULES
                                        if n.startswith(("tracer.", "tracer_cli", "graphs"))
                                        and layer_of(n)[0] != "mechanisms"))
def test_only_the_mechanisms_name_a_built_in(name):
    """Code outside tracer/mechanisms never names a built-in; the CLI's help texts may show one as an example."""
    code = MODULES[name].read_text()
    strings_allowed = name.startswith(("tracer_cli", "graphs"))
    # docstring examples may use a built-in; code may not
    tree = ast.parse(code)
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and BUILT_IN.search(node.id):
            pytest.fail(f"{name} names {node.id} (line {node.lineno})")
        if isinstance(node, ast.Attribute) and BUILT_IN.search(node.attr):
            pytest.fail(f"{name} names {node.attr} (line {node.lineno})")
        if isinstance(node, ast.alias) and BUILT_IN.search(node.name):
            pytest.fail(f"{name} imports {node.name}")
        if isinstance(node, ast.Compare) and any(isinstance(c, ast.Constant) and isinstance(c.value, str)
                                                 and BUILT_IN.search(c.value) for c in node.comparators):
            pytest.fail(f"{name} compares with a built-in's name (line {node.lineno})")
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and BUILT_IN.search(node.value) \
                and not strings_allowed and not _is_docstring(tree, node):
            pytest.fail(f"{name} names {node.value!r} (line {node.lineno})")


def _is_docstring(tree: ast.AST, const: ast.Constant) -> bool:
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)):
            body = getattr(node, "body", [])
            if body and isinstance(body[0], ast.Expr) and body[0].value is const:
                return True
    return False


def test_the_checker_sees_a_lazy_upward_import(tmp_path):
    """The reader itself: an import inside a function counts."""
    path = tmp_path / "m.py"
    path.write_text("def f():\n    from tracer.maps.workspace import map_workspace\n    return map_workspace\n")
    assert "tracer.maps.workspace" in imports_of("tracer.core.m", path)
