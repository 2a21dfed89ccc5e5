"""The import graph of tyres, bikes, scenarios and analysis, read from the sources with `ast`.

Every import counts, at module level and inside functions (a function-local import only hides a
cycle). The layers are tyres <- bikes <- scenarios <- analysis (no package imports one above it),
`analysis.cli` sits on top of everything (nothing else imports it or argparse), and no two modules
import each other, directly or round a loop.
"""
from __future__ import annotations

import ast
from pathlib import Path


ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("tyres", "bikes", "scenarios", "analysis")  # lowest first
CLI = "analysis.cli"
# helper B's cycle (bikes.reduced <-> bikes.simulate); the only one allowed until it is removed


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _sources() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


def _imports(name: str, path: Path, modules) -> set[str]:
    """Modules of the four packages that `name` imports (any import statement anywhere in the file).
    `from a.b import c` is an edge to a.b.c when that is a module, else to a.b (a name of its __init__)."""
    is_package = path.name == "__init__.py"
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")
                base = base[:len(base) - node.level + (1 if is_package else 0)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [f"{module}.{a.name}" if f"{module}.{a.name}" in modules else module for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in modules:  # `import a.b.c` of a non-module name: its package
                t = t.rpartition(".")[0]
            if t and t != name:
                out.add(t)
    return out


def _graph() -> dict[str, set[str]]:
    src = _sources()
    return {name: _imports(name, path, src) for name, path in src.items()}


def _cycles(graph: dict[str, set[str]]) -> list[frozenset]:
    """Strongly connected components with more than one module (Tarjan, iterative)."""
    index, low, on_stack, stack, out, counter = {}, {}, set(), [], [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = set()
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.add(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(frozenset(comp))
    return out


def _imports_argparse(path: Path) -> bool:
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                 else [node.module or ""] if isinstance(node, ast.ImportFrom) and not node.level else [])
        if any(n == "argparse" or n.startswith("argparse.") for n in names):
            return True
    return False


def test_the_graph_sees_function_local_imports():
    """The reader itself: a function-local import is an edge (analysis.report.build imports
    bikes.reduced inside build_report only)."""
    g = _graph()
    assert "bikes.reduced" in g["analysis.report.build"]
    assert len(g) > 60 and all(any(n == p or n.startswith(p + ".") for p in PACKAGES) for n in g)


def test_layers_point_down():
    rank = {p: i for i, p in enumerate(PACKAGES)}
    bad = [(a, b) for a, deps in _graph().items() for b in deps
           if rank[b.split(".")[0]] > rank[a.split(".")[0]]]
    assert not bad, f"imports from a higher layer: {bad}"


def test_nothing_below_the_cli_imports_it():
    bad = sorted((a, b) for a, deps in _graph().items() for b in deps
                 if (b == CLI or b.startswith(CLI + ".")) and not (a == CLI or a.startswith(CLI + ".")))
    assert not bad, f"imports of {CLI} from below it: {bad}"


def test_only_the_cli_imports_argparse():
    bad = sorted(n for n, p in _sources().items() if _imports_argparse(p) and not (n == CLI or n.startswith(CLI + ".")))
    assert not bad, f"modules outside {CLI} importing argparse: {bad}"


def test_no_import_cycles():
    cycles = [sorted(c) for c in _cycles(_graph())]
    assert not cycles, f"import cycles: {cycles}"
