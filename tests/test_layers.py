"""The package's import graph: each layer imports only from itself and the layers below, no circle.

Every ``import`` statement counts, also those inside functions (the lazy ones), since a lazy
import is still a dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import sesac

SRC = Path(sesac.__file__).parent

LAYERS: tuple[tuple[str, ...], ...] = (
    ("sesac.hooks", "sesac.missions", "sesac.provenance", "sesac.threads", "sesac.viz"),
    ("sesac.sim",),
    ("sesac", "sesac.envs"),  # importing the package registers the environments
    ("sesac.checks", "sesac.config", "sesac.presets", "sesac.train_config", "sesac.options"),  # --aircraft reads JSBSim
    ("sesac.agents", "sesac.pilots"),
    ("sesac.curriculum", "sesac.metrics", "sesac.rollout", "sesac.run_folder", "sesac.run_lock", "sesac.suites",
     "sesac.hold_report", "sesac.prior_data"),
    ("sesac.training", "sesac.evaluation", "sesac.fly", "sesac.pretrained"),
    ("sesac.bench", "sesac.bench_competence", "sesac.bench_learner", "sesac.experiments"),
    ("sesac.cli",),
)
"""Lowest first. A module belongs to the layer of its longest listed prefix."""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in SRC.rglob("*.py")}


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The sesac modules ``name`` imports (``from sesac import x`` counts as ``sesac.x``)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            submodules = {f"{node.module}.{a.name}" for a in node.names} & known
            found |= submodules
            if len(submodules) < len(node.names):  # a name defined in the module itself
                found.add(node.module)
    return {m for m in found if m in known and m != name}


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    known = set(modules)
    return {name: _imports(name, path, known) for name, path in modules.items()}


def _layer(name: str) -> int:
    best, layer = -1, None
    for i, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (name == prefix or name.startswith(prefix + ".")) and len(prefix) > best:
                best, layer = len(prefix), i
    assert layer is not None, f"{name} is in no layer of tests/test_layers.py: add it"
    return layer


def test_every_module_has_a_layer():
    for name in _modules():
        _layer(name)


def test_no_module_imports_a_higher_layer():
    wrong = [
        f"{name} (layer {_layer(name)}) imports {target} (layer {_layer(target)})"
        for name, targets in sorted(_graph().items())
        for target in sorted(targets)
        if _layer(target) > _layer(name)
    ]
    assert not wrong, "\n".join(wrong)


def test_the_low_layers_import_nothing_of_the_runner():
    runner = ("sesac.training", "sesac.evaluation", "sesac.experiments", "sesac.cli", "sesac.curriculum")
    for name, targets in _graph().items():
        if name.startswith(("sesac.agents", "sesac.envs", "sesac.sim")):
            assert not [t for t in targets if t.startswith(runner)], name


def test_the_import_graph_has_no_circle():
    graph = _graph()
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(name: str) -> None:
        state[name] = 1
        path.append(name)
        for target in sorted(graph[name]):
            if state.get(target) == 1:
                circle = path[path.index(target):] + [target]
                raise AssertionError("import circle: " + " -> ".join(circle))
            if target not in state:
                visit(target)
        path.pop()
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name)
