"""No import cycle among the modules of tyres/, bikes/ and scenarios/ (module-level and
function-local imports alike), and no import from a package above (tyres <- bikes <- scenarios <-
analysis)."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("tyres", "bikes", "scenarios")
LAYER = {name: i for i, name in enumerate(PACKAGES + ("analysis",))}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path, modules=()) -> set[str]:
    """Modules imported anywhere in the file (relative imports resolved); ``from pkg import sub``
    of a submodule in `modules` counts as an import of the submodule only."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    tree = ast.parse(path.read_text())
    typing_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If) and _is_type_checking(block.test)
                   for stmt in block.body for n in ast.walk(stmt)}
    out = set()
    for node in ast.walk(tree):
        if id(node) in typing_only:  # `if TYPE_CHECKING:` imports never run
            continue
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            subs = {f"{base}.{alias.name}" for alias in node.names}
            out.update(subs & set(modules))
            if subs - set(modules):
                out.add(base)
    return out


def _is_type_checking(test) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


@pytest.fixture(scope="module")
def files() -> dict[str, Path]:
    return {module_name(p): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}


@pytest.fixture(scope="module")
def graph(files) -> dict[str, set[str]]:
    return {name: {m for m in imports(path, files) if m in files and m != name} for name, path in files.items()}


def test_no_import_cycle(graph):
    state: dict[str, int] = {}

    def visit(node, stack):
        state[node] = 1  # on the current path
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(nxt):] + [nxt]))
            if nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])


def test_no_import_from_a_package_above(files):
    for name, path in files.items():
        layer = LAYER[name.split(".")[0]]
        above = sorted(m for m in imports(path) if LAYER.get(m.split(".")[0], -1) > layer)
        assert not above, (name, above)
