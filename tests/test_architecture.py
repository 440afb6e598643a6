"""The import rules of docs/ARCHITECTURE.md, read from the code itself.

* The core (everything but ``ompl/``, ``bench/`` and the console script) never imports OMPL,
  nor the layers above it; ``ompl/`` never imports the harness.
* The compiled kernels (``_kernels/``), the ground floor, import no other module of ours.
* No module imports itself back through others (no import cycles, function-level imports
  included).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "improved_astar"
ABOVE_THE_CORE = ("improved_astar.ompl", "improved_astar.bench", "improved_astar.cli")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Every module ``path`` imports, at any level of the file, as absolute names (for
    ``from pkg import name``: ``pkg.name`` when that is a module of ours, else ``pkg``)."""
    here = _module_name(path)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            for a in node.names:
                sub = f"{mod}.{a.name}"
                out.add(sub if sub in _MODULES else mod)
    return out


_FILES = sorted(PACKAGE.rglob("*.py"))
_MODULES = {_module_name(f) for f in _FILES}


def _is_core(module: str) -> bool:
    return not module.startswith(ABOVE_THE_CORE)


def test_the_core_never_imports_ompl_nor_the_layers_above_it():
    offences = []
    for f in _FILES:
        name = _module_name(f)
        if name == "improved_astar" or not _is_core(name):
            continue  # the package's face hands OMPL names on lazily (checked below)
        for mod in _imports(f):
            if mod == "ompl" or mod.startswith("ompl.") or mod.startswith(ABOVE_THE_CORE):
                offences.append(f"{name} imports {mod}")
    assert offences == []


def test_the_ompl_layer_never_imports_the_harness():
    offences = [f"{_module_name(f)} imports {mod}" for f in _FILES
                if _module_name(f).startswith("improved_astar.ompl")
                for mod in _imports(f) if mod.startswith(("improved_astar.bench",
                                                          "improved_astar.cli"))]
    assert offences == []


def test_the_kernels_import_nothing_of_ours_above_them():
    offences = [f"{_module_name(f)} imports {mod}" for f in _FILES
                if _module_name(f).startswith("improved_astar._kernels")
                for mod in _imports(f) if mod.startswith("improved_astar")
                and not mod.startswith("improved_astar._kernels")]
    assert offences == []


def test_no_import_cycles():
    graph = {_module_name(f): {m for m in _imports(f) if m in _MODULES} for f in _FILES}
    # a package's face re-exports its modules; the modules import each other, not the face
    cycles, state = [], {}

    def visit(node, stack):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    assert cycles == []


def test_using_the_core_loads_no_ompl():
    code = """
import sys
import numpy as np
import improved_astar as ia
from improved_astar import metrics, plotting
grid = ia.GridMap(np.zeros((8, 8), bool))
result = ia.plan(grid, (0, 0), (7, 5))
smoothed, report = ia.smooth_rk4(result.path, grid)
metrics.path_metrics(smoothed, grid)
print(sorted(m for m in sys.modules if m == "ompl" or m.startswith(("ompl.", "fcl"))))
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300, env={"PYTHONPATH": str(PACKAGE.parent), "PATH": ""})
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
