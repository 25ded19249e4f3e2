"""The package's import structure (DESIGN.md, "Python layering"): the imports of
python/taskgrasp form no circle, not even through a function-level import (which hides a circle
from the interpreter, not from the reader), and no import reaches up the
layers errors, geometry, cloud, config < perception, registration, mapping, grasp, robot,
planning, drivers < sim, physics < modelling < mission < experiments, cli; mission never
imports the simulator. Read from the source with ``ast``, so nothing is imported to check it."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "python" / "taskgrasp"

#: Layer of each top-level part of the package (a module imports only from its layer or below).
#: ``viz`` and ``_core`` (the extension) import nothing of the package above the core, so any
#: layer may use them; ``nbv`` wraps the core like perception does.
LAYERS = {
    "_core": 0, "errors": 0, "names": 0, "geometry": 0, "cloud": 0, "config": 0, "viz": 0, "viz3d": 0,
    "inputs": 0, "files": 0, "outputs": 0, "surface_distance": 0,
    "perception": 1, "registration": 1, "mapping": 1, "grasp": 1, "robot": 1, "planning": 1,
    "drivers": 1, "nbv": 1, "backend": 1, "localisation": 1, "raw_cloud": 1,
    "sim": 2, "physics": 2,
    "modelling": 3, "modelling_localise": 3, "modelling_records": 3,
    "mission": 4,
    "experiments": 5, "cli": 5, "cli_lidar": 5, "cli_raw": 5, "cli_common": 5, "simulation": 5, "__init__": 5, "__main__": 5,
}
#: What mission/ may not import at all, whatever the layers say.
SIMULATOR = ("sim", "physics")


def _module_name(path: Path) -> str:
    parts = ("taskgrasp",) + path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _resolve(importer: str, node: ast.ImportFrom | ast.Import, is_package: bool) -> list[str]:
    """The package modules an import statement loads (``from taskgrasp.x import y`` loads the
    module taskgrasp.x.y when there is one, else taskgrasp.x)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name.split(".")[0] == "taskgrasp"]
    base = node.module or ""
    if node.level:
        anchor = importer.split(".")
        anchor = anchor if is_package else anchor[:-1]
        anchor = anchor[: len(anchor) - (node.level - 1)]
        base = ".".join(anchor + ([base] if base else []))
    if base.split(".")[0] != "taskgrasp":
        return []
    out = []
    for alias in node.names:
        sub = f"{base}.{alias.name}"
        out.append(sub if sub in MODULES or sub == "taskgrasp._core" else base)
    return out


def _imports() -> list[tuple[str, str, bool, int]]:
    """(importer, imported, at module level, line) for every import of the package's modules;
    imports under ``if TYPE_CHECKING:`` are left out (they never run)."""
    found = []
    for name, path in MODULES.items():
        tree = ast.parse(path.read_text(), str(path))
        is_package = path.name == "__init__.py"

        def walk(node: ast.AST, top: bool) -> None:
            for child in ast.iter_child_nodes(node):
                if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                    continue
                if isinstance(child, (ast.Import, ast.ImportFrom)):
                    for target in _resolve(name, child, is_package):
                        found.append((name, target, top, child.lineno))
                inner = isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
                walk(child, top and not inner)

        walk(tree, True)
    return found


IMPORTS = _imports()


def _layer(module: str) -> int:
    part = module.split(".")[1] if "." in module else "__init__"
    assert part in LAYERS, f"{module}: add its package part '{part}' to LAYERS (and to DESIGN.md)"
    return LAYERS[part]


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One circle of ``graph`` (a list of modules, first == last), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_the_graph_is_read_from_the_package():
    # The reader finds the imports it must, so the checks below have something to check.
    edges = {(a, b) for a, b, top, _ in IMPORTS if top}
    assert len(MODULES) > 50
    assert ("taskgrasp.sim.scene", "taskgrasp.sim.scene_yaml") in edges
    assert ("taskgrasp.planning.arm", "taskgrasp.robot") in edges
    assert ("taskgrasp.grasp.planner", "taskgrasp.perception") in edges


def test_imports_form_no_circle():
    graph: dict[str, set[str]] = {}
    for a, b, _, _ in IMPORTS:
        if b in MODULES and a != b:
            graph.setdefault(a, set()).add(b)
    circle = _cycle(graph)
    assert circle is None, "import circle: " + " -> ".join(circle)


def test_the_cycle_finder_finds_a_circle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b", "c"}, "b": {"c"}}) is None


def test_no_import_reaches_up_the_layers():
    upward = [f"{a} (line {line}) imports {b}" for a, b, _, line in IMPORTS
              if _layer(b) > _layer(a)]
    assert not upward, "imports against DESIGN.md's layering:\n" + "\n".join(upward)


def test_mission_does_not_import_the_simulator():
    used = {(a, b) for a, b, _, _ in IMPORTS
            if a.startswith("taskgrasp.mission") and b.split(".")[1] in SIMULATOR}
    assert not used, f"simulator imports in mission/: {sorted(used)}"
    # ... and the mission is built on the simulated robot only above both (taskgrasp.simulation)
    assert ("taskgrasp.simulation", "taskgrasp.sim.robot") in {(a, b) for a, b, _, _ in IMPORTS}


@pytest.mark.parametrize("module", ["taskgrasp.sim.scene", "taskgrasp.sim.scene_yaml"])
def test_scene_and_its_yaml_reader_depend_one_way(module):
    # The circle this issue removed: scene_yaml builds the C++ scene, Scene wraps it.
    targets = {b for a, b, _, _ in IMPORTS if a == module}
    other = {"taskgrasp.sim.scene": "taskgrasp.sim.scene_yaml",
             "taskgrasp.sim.scene_yaml": "taskgrasp.sim.scene"}[module]
    assert (other in targets) == (module == "taskgrasp.sim.scene")
