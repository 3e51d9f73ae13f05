"""The layout a newcomer reads from the folder tree holds: no import cycle (lazy
imports included), ``walking`` never imports the harness, the harness's packages
import in one order only, and every module has a test file at the mirrored path."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("walking", "harness")
#: The harness's layers, lowest first: a module imports its own layer and those below.
LAYERS = ("config", "log", "run", "report", "cli")

def project_modules() -> dict[str, Path]:
    """Every module of the project by dotted name (packages by their ``__init__``)."""
    out = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            out[name] = path
    return out


def imports_of(path: Path, name: str, modules: dict[str, Path]) -> set[str]:
    """The project modules a file imports, anywhere in it (a function's lazy import too)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join([*package.split(".")[:len(package.split(".")) - node.level + 1],
                                 *([base] if base else [])])
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                       for alias in node.names]
        else:
            continue
        out.update(t for t in targets if t in modules and t != name)
    return out


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    modules = project_modules()
    return {name: imports_of(path, name, modules) for name, path in modules.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle, as the chain of modules, or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = 2
        path.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_import_graph_sees_lazy_imports():
    modules = project_modules()
    name = "harness.cli.humanoid"  # imports the trial loop inside a command
    assert "harness.run.trial" in imports_of(modules[name], name, modules)


def test_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle(graph):
    cycle = _cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_walking_never_imports_the_harness(graph):
    bad = {m: sorted(i for i in imports if i.startswith("harness"))
           for m, imports in graph.items() if m.startswith("walking")}
    assert not {m: i for m, i in bad.items() if i}


def _layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


def test_the_harness_imports_downward_only(graph):
    upward = [f"{m} -> {i}" for m, imports in graph.items() if _layer(m) is not None
              for i in imports if _layer(i) is not None and _layer(i) > _layer(m)]
    assert not upward, f"imports against the order {' < '.join(LAYERS)}: {upward}"


def test_every_harness_module_is_in_a_layer():
    strays = [m for m in project_modules() if m.startswith("harness.") and _layer(m) is None]
    assert not strays


#: Modules with nothing of their own to test: the CLI's ``python -m`` entry and the
#: exception types (every test that provokes an error checks them).
UNMIRRORED = {"harness.cli.__main__", "walking.exceptions"}


def test_every_module_has_a_test_file_at_its_mirrored_path():
    missing = []
    for name, path in project_modules().items():
        if path.name == "__init__.py" or name in UNMIRRORED:
            continue
        rel = path.relative_to(ROOT)
        if not (ROOT / "tests" / rel.parent / f"test_{rel.name}").is_file():
            missing.append(str(rel))
    assert not missing, f"no tests/<path>/test_<module>.py for: {missing}"
