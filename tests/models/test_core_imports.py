"""The learning core's imports form no cycle: no module of ``core/`` imports a module that
imports it back, directly or through others (issue 19, "a circle in the core"). The graph
is read from the source with ``ast``, imports inside functions included."""

import ast
from pathlib import Path

CORE = (Path(__file__).resolve().parents[2]
        / "src" / "pushlearn_models" / "pushlearn_models" / "core")
PACKAGE = "pushlearn_models.core"


def core_imports(source: str, modules: set[str]) -> set[str]:
    """The core modules (by file stem) a core module's source imports."""
    imported = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                base = node.module or ""
            elif node.level == 1:
                base = f"{PACKAGE}.{node.module}" if node.module else PACKAGE
            else:
                continue  # beyond core/ (``from .. import``)
            names = [base] + [f"{base}.{alias.name}" for alias in node.names]
        else:
            continue
        for name in names:
            head, _, stem = name.rpartition(".")
            if head == PACKAGE and stem in modules:
                imported.add(stem)
    return imported


def import_graph(directory: Path) -> dict[str, set[str]]:
    files = {path.stem: path for path in directory.glob("*.py")}
    return {stem: core_imports(path.read_text(), set(files)) for stem, path in files.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph as [a, b, ..., a], or None when it is acyclic."""
    done: set[str] = set()
    path: list[str] = []

    def visit(module: str) -> list[str] | None:
        if module in path:
            return path[path.index(module):] + [module]
        if module in done:
            return None
        path.append(module)
        for imported in sorted(graph[module]):
            cycle = visit(imported)
            if cycle:
                return cycle
        path.pop()
        done.add(module)
        return None

    for module in sorted(graph):
        cycle = visit(module)
        if cycle:
            return cycle
    return None


def test_core_import_graph_is_acyclic():
    graph = import_graph(CORE)
    # the graph is really read: the models import the interface, the registry the models
    assert {"model", "aim", "aitm"} <= graph["gating"]
    assert {"gating", "interaction", "model"} <= graph["registry"]
    assert find_cycle(graph) is None, f"import cycle in core/: {' -> '.join(find_cycle(graph))}"


def test_nothing_in_core_imports_the_registry():
    graph = import_graph(CORE)
    assert [module for module, imported in graph.items() if "registry" in imported] == []


def test_import_reader_sees_every_form_and_find_cycle_finds_the_old_circle():
    modules = {"model", "gating", "interaction", "config"}
    source = ("from .config import ModelConfig\n"
              "import pushlearn_models.core.interaction\n"
              "from pushlearn_models.core import config\n"
              "from ..evaluation import offline\n"
              "def later():\n"
              "    from . import gating, interaction\n")
    assert core_imports(source, modules) == {"config", "interaction", "gating"}
    circle = {"model": {"gating", "config"}, "gating": {"model"}, "config": set()}
    assert find_cycle(circle) == ["gating", "model", "gating"]
    assert find_cycle({"model": {"config"}, "gating": {"model"}, "config": set()}) is None
