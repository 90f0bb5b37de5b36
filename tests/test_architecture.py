"""The import structure, read from the source with `ast`: one direction of dependency and no file-level cycles.

Layers, lowest first (a module may import its own layer or a lower one):
  presets (data files and finding them; imports nothing of ours)
  <- solver core (model, case schema, gears, manufacturing errors, kernels, analysis, results and their I/O)
  <- reports, and the CLI (solver/cli/, solver/__main__.py)
  <- dashboard (and run_dashboard.py).
The CLI and reports sit side by side: neither imports the other, except that the `reproduce` command reaches
reports lazily (inside a function), so every other command starts without plotly. Every import counts, module-level
or inside a function, absolute or relative. An edge goes to the module named (`from solver.analysis import shoot`
is an edge to solver/analysis/__init__.py, `from . import maps` to solver/analysis/maps.py); the parent packages
Python also initialises are not edges, or every package __init__ would sit in a cycle with its children.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("presets", "solver", "reports", "dashboard")
SCRIPTS = ("run_dashboard.py",)
LAYER = {"presets": 0, "core": 1, "cli": 2, "reports": 2, "dashboard": 3}
# (importer, imported package, why): the only import allowed against the layer rule, and only inside a function
ALLOWED_LAZY = {("solver.cli.reproduce", "reports"): "the reproduce command builds the report (plotly) on demand"}


def layer_of(module: str) -> str:
    top = module.split(".")[0]
    if top == "solver":
        return "cli" if module.startswith(("solver.cli", "solver.__main__")) else "core"
    if top == "run_dashboard":
        return "dashboard"
    return top


def source_tree(root: Path = ROOT) -> dict[str, tuple[str, bool]]:
    """{module name: (source, is_package)} of every .py in the checked packages and scripts."""
    out = {}
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            is_pkg = parts[-1] == "__init__"
            if is_pkg:
                parts.pop()
            out[".".join(parts)] = (path.read_text(encoding="utf-8"), is_pkg)
    for script in SCRIPTS:
        out[Path(script).stem] = ((root / script).read_text(encoding="utf-8"), False)
    return out


def _imports(source: str, module: str, is_pkg: bool):
    """(name imported, lazy) for each import statement: names are absolute; `from a import b` yields a.b and a."""
    tree = ast.parse(source)
    lazy_nodes = set()
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            lazy_nodes.update(id(n) for n in ast.walk(fn) if n is not fn)
    package = module.split(".") if is_pkg else module.split(".")[:-1]
    for node in ast.walk(tree):
        lazy = id(node) in lazy_nodes
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield [alias.name], lazy
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module
            yield [f"{base}.{alias.name}" for alias in node.names] + [base], lazy


def import_graph(tree: dict[str, tuple[str, bool]]) -> dict[str, dict[str, bool]]:
    """{importer: {imported module of the tree: lazy}} (lazy only if every import of that edge is in a function)."""
    graph: dict[str, dict[str, bool]] = {}
    for module, (source, is_pkg) in tree.items():
        edges = graph.setdefault(module, {})
        for candidates, lazy in _imports(source, module, is_pkg):
            targets = [c for c in candidates[:-1] if c in tree] or [candidates[-1]]
            for name in targets:
                while name and name not in tree:  # `import solver.sweep.x` of a non-module: its nearest module
                    name = name.rpartition(".")[0]
                if name and name != module:
                    edges[name] = edges.get(name, True) and lazy
    return graph


def layer_violations(graph) -> list[str]:
    out = []
    for src, edges in sorted(graph.items()):
        for dst, lazy in sorted(edges.items()):
            a, b = layer_of(src), layer_of(dst)
            if a == b or LAYER[b] < LAYER[a]:
                continue
            if lazy and (src, b) in ALLOWED_LAZY:
                continue
            how = "lazily " if lazy else ""
            out.append(f"{src} ({a}) {how}imports {dst} ({b})")
    return out


def cycles(graph, package: str | None = None) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), within `package` if given."""
    def inside(m):
        return package is None or m == package or m.startswith(package + ".")

    nodes = sorted(m for m in graph if inside(m))
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):  # recursion depth is bounded by the module count (a few hundred)
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, {})):
            if not inside(w) or w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in nodes:
        if v not in index:
            visit(v)
    return out


@pytest.fixture(scope="module")
def graph():
    return import_graph(source_tree())


def test_the_tree_is_read(graph):
    """Guards the guard: the checker sees the modules and the edges it is about (a glob gone wrong finds none)."""
    assert {"presets", "solver.model", "solver.cli", "solver.cli.reproduce", "reports.paper", "dashboard.app",
            "run_dashboard"} <= set(graph)
    assert "solver.model" in graph["solver.simulate"]  # relative, module level
    assert graph["solver.cli.reproduce"].get("reports.paper") is True  # absolute, inside run()


def test_one_direction_of_dependency(graph):
    assert layer_violations(graph) == []


def test_presets_import_nothing_of_ours(graph):
    ours = {m for m in graph if not m.startswith("presets")}
    assert {(m, d) for m in graph if m.startswith("presets") for d in graph[m] if d in ours} == set()


@pytest.mark.parametrize("package", ["presets", "solver", "reports", "dashboard"])
def test_no_import_cycles(graph, package):
    assert cycles(graph, package) == []


def test_no_import_cycles_across_the_tree(graph):
    """Per-package checks plus the layer rule rule out a cross-package cycle; this checks it directly."""
    assert cycles(graph) == []


# -- the checker itself, on synthetic sources --------------------------------------------------------------------

def _synthetic(extra: dict[str, str]) -> dict:
    base = {"solver": ("", True), "solver.model": ("import numpy\n", False),
            "solver.cli": ("from ..model import Model\n", True),
            "solver.cli.reproduce": ("def run():\n    from reports.paper import build\n", False),
            "reports": ("", True), "reports.paper": ("from solver.model import Model\n", False),
            "presets": ("from pathlib import Path\n", True),
            "dashboard": ("", True), "dashboard.app": ("from solver import model\n", False)}
    return {**base, **{k: (v, False) for k, v in extra.items()}}


def test_the_checker_passes_a_clean_tree():
    g = import_graph(_synthetic({}))
    assert layer_violations(g) == [] and cycles(g) == []
    assert g["dashboard.app"] == {"solver.model": False}  # `from solver import model` is the module model.py
    assert g["solver.cli.reproduce"] == {"reports.paper": True}


@pytest.mark.parametrize("module, source, expected", [
    ("solver.x", "from dashboard import app\n", "solver.x (core) imports dashboard.app (dashboard)"),
    ("solver.x", "def f():\n    import dashboard.app\n", "solver.x (core) lazily imports dashboard.app (dashboard)"),
    ("solver.x", "from .cli import reproduce\n", "solver.x (core) imports solver.cli.reproduce (cli)"),
    ("solver.x", "from reports.paper import build\n", "solver.x (core) imports reports.paper (reports)"),
    ("presets.x", "from solver.model import Model\n", "presets.x (presets) imports solver.model (core)"),
    ("reports.x", "from solver.cli import main\n", "reports.x (reports) imports solver.cli (cli)"),
    ("solver.cli.sweep", "def run():\n    from reports import paper\n",
     "solver.cli.sweep (cli) lazily imports reports.paper (reports)"),
    ("solver.cli.y", "import reports.paper\n", "solver.cli.y (cli) imports reports.paper (reports)"),
])
def test_the_checker_reports_a_forbidden_import(module, source, expected):
    assert expected in layer_violations(import_graph(_synthetic({module: source})))


def test_the_allowed_lazy_edge_is_allowed_only_lazily():
    g = import_graph(_synthetic({"solver.cli.reproduce": "from reports.paper import build\n"}))
    assert layer_violations(g) == ["solver.cli.reproduce (cli) imports reports.paper (reports)"]


def test_the_checker_finds_a_cycle_through_a_lazy_relative_import():
    g = import_graph(_synthetic({"solver.a": "from . import b\n", "solver.b": "def f():\n    from .a import g\n"}))
    assert cycles(g, "solver") == [["solver.a", "solver.b"]]
    assert cycles(g, "reports") == []
